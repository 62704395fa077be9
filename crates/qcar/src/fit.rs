//! Force laws fitted to measured data: a damper's force against velocity from a dyno, a
//! spring's force against deflection from a rig.
//!
//! [`fit`] fits the study's polynomial form by linear least squares (through the origin,
//! as the model's laws pass through it), with each coefficient's standard error from
//! the residual variance, `se = sqrt(s^2 diag((A^T A)^-1))`, `s^2 = RSS / (n - p)`,
//! solved by singular value decomposition (nalgebra). With [`FitOptions::table_points`]
//! it also fits a smoothed table: a piecewise-linear curve on that many evenly spaced
//! knots whose values minimise the squared residuals (for data with more scatter or
//! more shape than the polynomial can follow).
//!
//! The data are in the model's sign convention: extension (rebound) positive, force
//! positive when it resists extension. [`fit`] refuses what it cannot fit honestly:
//! non-finite values, too few points for the coefficients and their errors, data in one
//! direction of motion only for the literal form (whose even powers make the law
//! asymmetric, and so need both directions to be told apart), or data that leave a
//! coefficient undetermined.

use crate::error::{invalid, Error};
use crate::model::PolynomialForm;
use crate::strut::{Interpolation, Table};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// Which element the data measure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum Element {
    /// Force against relative velocity: `c1 w + c2 w^2 + c3 w^3`.
    Damper,
    /// Force against deflection: `k1 d + k2 d^2 + k3 d^3 + k4 d^4`.
    Spring,
}

impl Element {
    /// `damper` or `spring`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Damper => "damper",
            Self::Spring => "spring",
        }
    }

    /// The abscissa and its unit: `velocity`, `m/s` or `deflection`, `m`.
    pub fn abscissa(self) -> (&'static str, &'static str) {
        match self {
            Self::Damper => ("velocity", "m/s"),
            Self::Spring => ("deflection", "m"),
        }
    }

    /// The polynomial's coefficients, in order, with their units.
    pub fn coefficients(self) -> &'static [(&'static str, &'static str)] {
        match self {
            Self::Damper => &[("c1", "N s/m"), ("c2", "N s^2/m^2"), ("c3", "N s^3/m^3")],
            Self::Spring => &[
                ("k1", "N/m"),
                ("k2", "N/m^2"),
                ("k3", "N/m^3"),
                ("k4", "N/m^4"),
            ],
        }
    }
}

/// Options of [`fit`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitOptions {
    /// Form of the even powers (as the model will use them). Default literal.
    pub form: PolynomialForm,
    /// How many of the polynomial's coefficients to fit, from the linear one: 1 to 3
    /// for a damper, 1 to 4 for a spring. Default: all.
    pub terms: Option<usize>,
    /// Knots of the smoothed table, 0 for none (else at least 2). Default 0.
    pub table_points: usize,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            form: PolynomialForm::Literal,
            terms: None,
            table_points: 0,
        }
    }
}

/// One fitted coefficient.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Coefficient {
    /// Its name, e.g. `c1`.
    pub name: &'static str,
    /// Its unit.
    pub unit: &'static str,
    /// The estimate.
    pub value: f64,
    /// Its standard error.
    pub standard_error: f64,
}

/// A smoothed table fitted to the data.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TableFit {
    /// Knot abscissae (velocity or deflection).
    pub x: Vec<f64>,
    /// Fitted forces at the knots, N.
    pub force: Vec<f64>,
    /// Residual r.m.s. of the table, N.
    pub residual_rms: f64,
}

/// A fit of a force law to data: a result object, for front ends to print or save.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fit {
    /// What was fitted.
    pub element: Element,
    /// Form of the even powers.
    pub form: PolynomialForm,
    /// The coefficients, from the linear one.
    pub coefficients: Vec<Coefficient>,
    /// Points fitted.
    pub points: usize,
    /// Root mean square of the residuals (data minus fit), N.
    pub residual_rms: f64,
    /// The residual standard deviation `s = sqrt(RSS / (n - p))`, N.
    pub residual_sd: f64,
    /// Share of the force's variance about zero the fit explains, `1 - RSS / sum F^2`.
    pub r_squared: f64,
    /// The data's abscissae.
    pub x: Vec<f64>,
    /// The measured forces, N.
    pub force: Vec<f64>,
    /// The polynomial's forces at the data, N.
    pub fitted: Vec<f64>,
    /// The smoothed table, when asked for.
    pub table: Option<TableFit>,
    /// The interval about zero over which the fitted polynomial's slope stays positive
    /// (searched out to three times the data's reach; `±inf` when it does not end
    /// there). A fitted law whose slope ends inside the data's range cannot follow them:
    /// beyond that point a damper's force falls with speed (and eventually turns round),
    /// which no real element does.
    pub rising: (f64, f64),
}

/// The polynomial's basis at `x`: `x`, `x s`, `x^3`, `x^3 s` with `s = x` or `|x|`.
fn basis(x: f64, form: PolynomialForm, p: usize) -> impl Iterator<Item = f64> {
    let s = if form == PolynomialForm::SignPreserving {
        x.abs()
    } else {
        x
    };
    [x, x * s, x * x * x, x * x * x * s].into_iter().take(p)
}

/// Least squares `A c = y` by SVD: the solution and `(A^T A)^-1`'s diagonal; `None` when
/// `A` is rank-deficient to rounding.
fn least_squares(a: &DMatrix<f64>, y: &DVector<f64>) -> Option<(DVector<f64>, Vec<f64>)> {
    let svd = a.clone().svd(true, true);
    let s = &svd.singular_values;
    let largest = s.iter().copied().fold(0.0, f64::max);
    if largest.is_nan() || largest <= 0.0 || s.iter().any(|&v| v <= 1e-12 * largest) {
        return None;
    }
    let c = svd.solve(y, 0.0).ok()?;
    let v_t = svd.v_t.as_ref()?;
    // (A^T A)^-1 = V diag(1/s^2) V^T: its diagonal.
    let diag = (0..a.ncols())
        .map(|j| {
            (0..s.len())
                .map(|k| (v_t[(k, j)] / s[k]).powi(2))
                .sum::<f64>()
        })
        .collect();
    Some((c, diag))
}

/// Fit `element`'s polynomial (and, optionally, a smoothed table) to the points
/// `(x[i], force[i])`. Errors are [`Error::Invalid`] about the data (`data`), the
/// number of terms (`terms`) or the table's knots (`table_points`).
pub fn fit(element: Element, x: &[f64], force: &[f64], opts: &FitOptions) -> Result<Fit, Error> {
    let names = element.coefficients();
    let p = opts.terms.unwrap_or(names.len());
    if !(1..=names.len()).contains(&p) {
        return Err(invalid(
            "terms",
            p,
            format!(
                "1 to {} coefficients of the {}",
                names.len(),
                element.name()
            ),
        ));
    }
    let n = x.len().min(force.len());
    if let Some(i) = (0..n).find(|&i| !(x[i].is_finite() && force[i].is_finite())) {
        return Err(invalid(
            format!("data[{i}]"),
            format!("{}, {}", x[i], force[i]),
            "finite numbers",
        ));
    }
    // Two points more than coefficients: the residual variance then has degrees of
    // freedom enough to mean something.
    if n < p + 2 {
        return Err(invalid(
            "data",
            format!("{n} point(s)"),
            format!(
                "at least {} points to fit {p} coefficient(s) with their standard errors",
                p + 2
            ),
        ));
    }
    let (neg, pos) = (
        x.iter().filter(|&&v| v < 0.0).count(),
        x.iter().filter(|&&v| v > 0.0).count(),
    );
    let (what, _) = element.abscissa();
    if opts.form == PolynomialForm::Literal && p >= 2 && (neg < 2 || pos < 2) {
        return Err(invalid(
            "data",
            format!("{neg} point(s) at negative {what}, {pos} at positive"),
            "at least 2 points in each direction of motion: the literal form's even powers \
             make the law asymmetric, so one direction cannot determine it (or fit the \
             sign-preserving form, symmetric by construction)",
        ));
    }
    let a = DMatrix::from_fn(n, p, |i, j| basis(x[i], opts.form, p).nth(j).unwrap_or(0.0));
    let y = DVector::from_column_slice(&force[..n]);
    let Some((c, diag)) = least_squares(&a, &y) else {
        return Err(invalid(
            "data",
            format!("{n} points"),
            format!("points spread enough in {what} to determine {p} coefficient(s) (the fit is singular)"),
        ));
    };
    let fitted: Vec<f64> = (0..n).map(|i| (a.row(i) * &c)[(0, 0)]).collect();
    let rss: f64 = (0..n).map(|i| (force[i] - fitted[i]).powi(2)).sum();
    let total: f64 = force[..n].iter().map(|f| f * f).sum();
    let s2 = rss / (n - p) as f64;
    let coefficients = (0..p)
        .map(|j| Coefficient {
            name: names[j].0,
            unit: names[j].1,
            value: c[j],
            standard_error: (s2 * diag[j]).sqrt(),
        })
        .collect();
    let table = match opts.table_points {
        0 => None,
        k => Some(fit_table(&x[..n], &force[..n], k)?),
    };
    let reach = x[..n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let rising = rising_interval(|v| slope(&c, v, opts.form), 3.0 * reach);
    let out = Fit {
        rising,
        element,
        form: opts.form,
        coefficients,
        points: n,
        residual_rms: (rss / n as f64).sqrt(),
        residual_sd: s2.sqrt(),
        r_squared: if total > 0.0 { 1.0 - rss / total } else { 0.0 },
        x: x[..n].to_vec(),
        force: force[..n].to_vec(),
        fitted,
        table,
    };
    let finite = out
        .coefficients
        .iter()
        .all(|c| c.value.is_finite() && c.standard_error.is_finite())
        && out.residual_rms.is_finite();
    if !finite {
        return Err(Error::NonFinite {
            quantity: format!("the {} fit", element.name()),
            value: f64::NAN,
        });
    }
    Ok(out)
}

/// A piecewise-linear curve on `k` evenly spaced knots over the data's range, the
/// knots' values by least squares (each point weighs on the two knots about it).
fn fit_table(x: &[f64], force: &[f64], k: usize) -> Result<TableFit, Error> {
    let n = x.len();
    if k < 2 || k > n / 2 {
        return Err(invalid(
            "table_points",
            k,
            format!(
                "2 to {} knots (at least two points per knot; {n} points)",
                (n / 2).max(2)
            ),
        ));
    }
    let lo = x.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let knots: Vec<f64> = (0..k)
        .map(|j| lo + (hi - lo) * j as f64 / (k - 1) as f64)
        .collect();
    let h = (hi - lo) / (k - 1) as f64;
    let mut a = DMatrix::zeros(n, k);
    for (i, &v) in x.iter().enumerate() {
        let u = ((v - lo) / h).clamp(0.0, (k - 1) as f64);
        let j = (u.floor() as usize).min(k - 2);
        let f = u - j as f64;
        a[(i, j)] = 1.0 - f;
        a[(i, j + 1)] = f;
    }
    let y = DVector::from_column_slice(force);
    let Some((c, _)) = least_squares(&a, &y) else {
        return Err(invalid(
            "table_points",
            k,
            "fewer knots: some lie where there are no data",
        ));
    };
    let values: Vec<f64> = c.iter().copied().collect();
    let table = Table::new(knots.clone(), values.clone(), Interpolation::Linear)
        .map_err(|e| e.for_points("table", "knot"))?;
    let rss: f64 = x
        .iter()
        .zip(force)
        .map(|(&v, &f)| (f - table.eval(v)).powi(2))
        .sum();
    Ok(TableFit {
        x: knots,
        force: values,
        residual_rms: (rss / n as f64).sqrt(),
    })
}

/// The derivative of the polynomial with coefficients `c` at `x`.
fn slope(c: &DVector<f64>, x: f64, form: PolynomialForm) -> f64 {
    let s = if form == PolynomialForm::SignPreserving {
        x.abs()
    } else {
        x
    };
    let d = [1.0, 2.0 * s, 3.0 * x * x, 4.0 * x * x * s];
    c.iter().zip(d).map(|(c, d)| c * d).sum()
}

/// The widest interval about 0 within `[-reach, reach]` on which `slope > 0`, on a fine
/// grid: its ends, each `±inf` where the slope stays positive to `reach`.
fn rising_interval(slope: impl Fn(f64) -> f64, reach: f64) -> (f64, f64) {
    let steps = 3000;
    let end = |sign: f64| {
        (1..=steps)
            .map(|i| sign * reach * i as f64 / steps as f64)
            .find(|&v| slope(v) <= 0.0)
            .unwrap_or(sign * f64::INFINITY)
    };
    (end(-1.0), end(1.0))
}

impl Fit {
    /// Whether the fitted polynomial rises over the whole range of the data.
    pub fn rises_over_the_data(&self) -> bool {
        let lo = self.x.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = self.x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        self.rising.0 < lo && self.rising.1 > hi
    }

    /// The polynomial's force at `x`, N.
    pub fn eval(&self, x: f64) -> f64 {
        let p = self.coefficients.len();
        basis(x, self.form, p)
            .zip(&self.coefficients)
            .map(|(b, c)| b * c.value)
            .sum()
    }

    /// A `[vehicle]` fragment for a scenario file: the fitted coefficients (every
    /// coefficient of the law not fitted set to 0), or with `table`, the smoothed table
    /// as `[vehicle.damper]` or `[vehicle.spring]`. `origin` names the data in a comment.
    pub fn vehicle_toml(&self, origin: &str, table: bool) -> String {
        let mut out = format!(
            "# {} fitted by qcar to {origin}: {} points, residual r.m.s. {} N\n",
            self.element.name(),
            self.points,
            short(match (&self.table, table) {
                (Some(t), true) => t.residual_rms,
                _ => self.residual_rms,
            })
        );
        match (&self.table, table) {
            (Some(t), true) => {
                let (what, unit) = self.element.abscissa();
                out.push_str(&format!(
                    "[vehicle.{}]\ntype = \"table\"\ninterpolation = \"linear\"\n# [{what} {unit}, force N]\npoints = [\n",
                    self.element.name()
                ));
                for (x, f) in t.x.iter().zip(&t.force) {
                    out.push_str(&format!("    [{}, {}],\n", float(*x), float(*f)));
                }
                out.push_str("]\n");
            }
            _ => {
                if !self.rises_over_the_data() {
                    out.push_str(&format!(
                        "# Beware: this polynomial's slope is positive only from {} to {} {},\n\
                         # inside the data's range; beyond it the force falls (see the table fit).\n",
                        short(self.rising.0),
                        short(self.rising.1),
                        self.element.abscissa().1
                    ));
                }
                out.push_str(&format!(
                    "[vehicle]\nmodel = \"nonlinear\"\nform = \"{}\"\n",
                    self.form.name()
                ));
                for (j, (name, unit)) in self.element.coefficients().iter().enumerate() {
                    let (v, note) = match self.coefficients.get(j) {
                        Some(c) => (c.value, format!("+- {} {unit}", short(c.standard_error))),
                        None => (0.0, format!("{unit}, not fitted")),
                    };
                    out.push_str(&format!("{name} = {}  # {note}\n", float(v)));
                }
            }
        }
        out
    }
}

/// `v` to four significant digits, for comments.
fn short(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let decimals = (3 - v.abs().log10().floor() as i32).clamp(0, 12) as usize;
    format!("{v:.decimals$}")
}

/// A number as TOML writes a float: always with a decimal point or exponent, and in
/// full precision (so the fragment reproduces the fit exactly).
fn float(v: f64) -> String {
    let s = format!("{v:?}");
    if s.contains(['.', 'e', 'E']) || !v.is_finite() {
        s
    } else {
        format!("{s}.0")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// Gaussian noise by Box-Muller from a seeded generator.
    fn noise(rng: &mut rand_chacha::ChaCha8Rng, sd: f64) -> f64 {
        let u: f64 = rng.random::<f64>().max(1e-300);
        let v: f64 = rng.random();
        sd * (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }

    #[test]
    fn the_fit_recovers_known_coefficients_within_their_standard_errors() {
        // The study's non-linear damper and spring, with noise.
        let cases = [
            (Element::Damper, vec![1385.4, 524.0, 70.0], 25.0, 1.2),
            (Element::Spring, vec![20e3, -1.2e5, 1.2e6, 6e7], 40.0, 0.12),
        ];
        let mut within = 0;
        let mut total = 0;
        for (element, truth, sd, range) in cases {
            for seed in 0..20u64 {
                let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
                let n = 60;
                let x: Vec<f64> = (0..n)
                    .map(|i| -range + 2.0 * range * i as f64 / (n - 1) as f64)
                    .collect();
                let f: Vec<f64> = x
                    .iter()
                    .map(|&v| {
                        let exact: f64 = basis(v, PolynomialForm::Literal, truth.len())
                            .zip(&truth)
                            .map(|(b, c)| b * c)
                            .sum();
                        exact + noise(&mut rng, sd)
                    })
                    .collect();
                let fit = fit(element, &x, &f, &FitOptions::default()).expect("fits");
                assert!(
                    (fit.residual_sd - sd).abs() < 0.35 * sd,
                    "{element:?} {}",
                    fit.residual_sd
                );
                for (c, t) in fit.coefficients.iter().zip(&truth) {
                    total += 1;
                    // Within 3 standard errors always; within 2 about 95 % of the time.
                    assert!(
                        (c.value - t).abs() < 4.0 * c.standard_error,
                        "{element:?} {c:?} vs {t}"
                    );
                    if (c.value - t).abs() < 2.0 * c.standard_error {
                        within += 1;
                    }
                }
            }
        }
        let share = within as f64 / total as f64;
        assert!(share > 0.88, "{within} of {total} within 2 standard errors");
    }

    #[test]
    fn exact_data_give_exact_coefficients_and_zero_residuals() {
        let x: Vec<f64> = (0..9).map(|i| -1.0 + 0.25 * i as f64).collect();
        let f: Vec<f64> = x
            .iter()
            .map(|&v| 1500.0 * v + 300.0 * v * v.abs())
            .collect();
        let opts = FitOptions {
            form: PolynomialForm::SignPreserving,
            terms: Some(2),
            ..FitOptions::default()
        };
        let fit = fit(Element::Damper, &x, &f, &opts).expect("fits");
        assert!((fit.coefficients[0].value - 1500.0).abs() < 1e-9);
        assert!((fit.coefficients[1].value - 300.0).abs() < 1e-9);
        assert!(fit.residual_rms < 1e-9 && fit.coefficients[0].standard_error < 1e-9);
        let toml = fit.vehicle_toml("test", false);
        assert!(
            toml.contains("form = \"sign-preserving\"") && toml.contains("c3 = 0.0"),
            "{toml}"
        );
    }

    #[test]
    fn data_that_cannot_be_fitted_honestly_are_refused() {
        let d = FitOptions::default();
        let field = |r: Result<Fit, Error>| r.expect_err("refused").field().map(str::to_string);
        assert_eq!(
            field(fit(
                Element::Damper,
                &[0.1, 0.2, 0.3, 0.4],
                &[1.0, 2.0, 3.0, 4.0],
                &d
            )),
            Some("data".into())
        );
        let x = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6];
        let f = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        // One direction of motion: refused for the literal form, fine for the symmetric.
        assert_eq!(field(fit(Element::Damper, &x, &f, &d)), Some("data".into()));
        let sym = FitOptions {
            form: PolynomialForm::SignPreserving,
            ..d
        };
        assert!(fit(Element::Damper, &x, &f, &sym).is_ok());
        let mut bad = f;
        bad[2] = f64::NAN;
        assert_eq!(
            field(fit(Element::Damper, &x, &bad, &sym)),
            Some("data[2]".into())
        );
        let too_many = FitOptions {
            terms: Some(4),
            ..d
        };
        assert_eq!(
            field(fit(Element::Damper, &x, &f, &too_many)),
            Some("terms".into())
        );
    }

    #[test]
    fn a_cubic_fitted_to_a_digressive_curve_is_flagged_as_falling_inside_the_data() {
        let x: Vec<f64> = (0..41).map(|i| -1.0 + 0.05 * i as f64).collect();
        let dig = |w: f64| {
            if w.abs() < 0.1 {
                3000.0 * w
            } else {
                w.signum() * (300.0 + 300.0 * (w.abs() - 0.1))
            }
        };
        let f: Vec<f64> = x.iter().map(|&w| dig(w)).collect();
        let fit = fit(Element::Damper, &x, &f, &FitOptions::default()).expect("fits");
        assert!(!fit.rises_over_the_data(), "{:?}", fit.rising);
        assert!(fit.vehicle_toml("t", false).contains("Beware"));
        let lin: Vec<f64> = x.iter().map(|&w| 1500.0 * w + 200.0 * w * w).collect();
        let fit = fit_fn(&x, &lin);
        assert!(fit.rises_over_the_data(), "{:?}", fit.rising);
        assert_eq!(fit.rising.1, f64::INFINITY);
    }

    fn fit_fn(x: &[f64], f: &[f64]) -> Fit {
        fit(Element::Damper, x, f, &FitOptions::default()).expect("fits")
    }

    #[test]
    fn a_table_fitted_to_a_polynomials_samples_reproduces_it() {
        let poly = |w: f64| 1385.4 * w + 524.0 * w * w + 70.0 * w * w * w;
        let x: Vec<f64> = (0..401).map(|i| -1.0 + 0.005 * i as f64).collect();
        let f: Vec<f64> = x.iter().map(|&v| poly(v)).collect();
        let opts = FitOptions {
            table_points: 41,
            ..FitOptions::default()
        };
        let fit = fit(Element::Damper, &x, &f, &opts).expect("fits");
        let t = fit.table.expect("table");
        // Linear interpolation on knots 0.05 apart: within h^2 max|F''| / 8 of the curve.
        let bound = 0.05f64.powi(2) * (2.0 * 524.0 + 6.0 * 70.0) / 8.0;
        assert!(t.residual_rms < bound, "{} vs {bound}", t.residual_rms);
    }
}

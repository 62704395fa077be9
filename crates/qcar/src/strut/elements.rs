//! The element laws a strut is built from: curves (polynomial, table, digressive), end
//! stops and smoothed Coulomb friction. Each is a pure function of its parameters and
//! its argument.

use super::table::Table;

/// A force law of one argument (deflection, penetration or velocity): `F(x)`, N.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Curve {
    /// `x ((a1 + a2 s) + s^2 (a3 + a4 s))` with `s = x` (the study's literal form) or
    /// `s = |x|` (sign-preserving): the study's polynomial laws.
    Polynomial {
        /// Coefficients of `x`, `x^2`, `x^3`, `x^4`.
        coefficients: [f64; 4],
        /// Whether even powers keep the sign of `x` (`x|x|`, `x^3|x|`).
        sign_preserving: bool,
    },
    /// A table of points (see [`Table`]).
    Table(Table),
    /// Two straight lines in each direction (see [`Digressive`]).
    Digressive(Digressive),
}

/// `s(x)`: `|x|` for the sign-preserving form, `x` for the literal.
#[inline(always)]
fn even(x: f64, sign_preserving: bool) -> f64 {
    if sign_preserving {
        x.abs()
    } else {
        x
    }
}

/// Whether the polynomial `k` can skip its last coefficient: `k2 + s k3 = k2` for every
/// finite `s` when `k3` is +0 and `k2` is not -0 (`-0 + 0` is `+0`). A damper or a stop
/// of the study's form has no `x^4` term; skipping it takes two dependent operations off
/// the solvers' critical path, with the same bits.
#[inline(always)]
pub(crate) fn is_cubic(k: &[f64; 4]) -> bool {
    k[3].to_bits() == 0 && k[2].to_bits() != (-0.0f64).to_bits()
}

/// `x ((k0 + s k1) + s^2 (k2 + s k3))`, without the `k3` term when `cubic`
/// ([`is_cubic`]): one definition for single runs (`f64`) and lanes, so that both
/// perform the same operations.
#[inline(always)]
pub(crate) fn polynomial<T>(x: T, s: T, k: &[T; 4], cubic: bool) -> T
where
    T: Copy + std::ops::Add<Output = T> + std::ops::Mul<Output = T>,
{
    let low = k[0] + s * k[1];
    if cubic {
        x * (low + (s * s) * k[2])
    } else {
        x * (low + (s * s) * (k[2] + s * k[3]))
    }
}

impl Curve {
    /// The force at `x`.
    #[inline(always)]
    pub fn eval(&self, x: f64) -> f64 {
        match self {
            Curve::Polynomial {
                coefficients: k,
                sign_preserving,
            } => polynomial(x, even(x, *sign_preserving), k, is_cubic(k)),
            Curve::Table(t) => t.eval(x),
            Curve::Digressive(d) => d.eval(x),
        }
    }

    /// The derivative at `x`; where the slope jumps, the mean of the two one-sided
    /// slopes.
    pub fn slope(&self, x: f64) -> f64 {
        match self {
            Curve::Polynomial {
                coefficients: k,
                sign_preserving,
            } => {
                let s = even(x, *sign_preserving);
                k[0] + 2.0 * k[1] * s + 3.0 * k[2] * x * x + 4.0 * k[3] * s * x * x
            }
            Curve::Table(t) => t.mean_slope(x),
            Curve::Digressive(d) => d.mean_slope(x),
        }
    }

    /// Whether the slope jumps anywhere (a linear table, a digressive law).
    pub fn has_kinks(&self) -> bool {
        match self {
            Curve::Polynomial { .. } => false,
            Curve::Table(t) => t.has_kinks(),
            Curve::Digressive(_) => true,
        }
    }

    /// A continuous function of `x` whose sign changes exactly where the slope jumps;
    /// `1` for a smooth curve. Dimensionless.
    #[inline]
    pub fn kink_margin(&self, x: f64) -> f64 {
        match self {
            Curve::Polynomial { .. } => 1.0,
            Curve::Table(t) => t.kink_margin(x),
            Curve::Digressive(d) => d.kink_margin(x),
        }
    }

    /// `∫ F dx` from `a` to `b`, exact (closed form or a rule exact on each piece).
    pub fn integral(&self, a: f64, b: f64) -> f64 {
        match self {
            Curve::Polynomial {
                coefficients: k,
                sign_preserving,
            } => {
                let prim = |x: f64| {
                    let s = even(x, *sign_preserving);
                    x * x
                        * (k[0] / 2.0
                            + k[1] * s / 3.0
                            + k[2] * x * x / 4.0
                            + k[3] * s * x * x / 5.0)
                };
                prim(b) - prim(a)
            }
            Curve::Table(t) => t.integral(a, b),
            Curve::Digressive(d) => d.integral(a, b),
        }
    }

    /// The same curve with every force multiplied by `factor`.
    pub fn scaled(&self, factor: f64) -> Self {
        match self {
            Curve::Polynomial {
                coefficients: k,
                sign_preserving,
            } => Curve::Polynomial {
                coefficients: k.map(|v| v * factor),
                sign_preserving: *sign_preserving,
            },
            Curve::Table(t) => Curve::Table(t.scaled(factor)),
            Curve::Digressive(d) => Curve::Digressive(Digressive {
                bump_low: d.bump_low * factor,
                bump_high: d.bump_high * factor,
                rebound_low: d.rebound_low * factor,
                rebound_high: d.rebound_high * factor,
                ..*d
            }),
        }
    }

    /// One line for reports.
    pub fn describe(&self) -> String {
        match self {
            Curve::Polynomial { .. } => "polynomial".to_string(),
            Curve::Table(t) if t.scale() != 1.0 => format!(
                "table of {} points ({}), scaled by {}",
                t.x().len(),
                t.interpolation().name(),
                t.scale()
            ),
            Curve::Table(t) => format!(
                "table of {} points ({})",
                t.x().len(),
                t.interpolation().name()
            ),
            Curve::Digressive(d) => format!(
                "digressive (bump {}/{} N s/m, knee {} m/s; rebound {}/{} N s/m, knee {} m/s)",
                d.bump_low, d.bump_high, d.bump_knee, d.rebound_low, d.rebound_high, d.rebound_knee
            ),
        }
    }
}

/// A digressive damper by its parameters: in each direction a low-speed slope up to a
/// knee velocity, then a high-speed slope. Rebound is extension (`w > 0`), bump is
/// compression (`w < 0`); the force is continuous everywhere:
///
/// ```text
/// F(w) = c_r,lo w                               0 <= w <= v_r
///      = c_r,lo v_r + c_r,hi (w - v_r)          w > v_r
///      = c_b,lo w                               -v_b <= w < 0
///      = -c_b,lo v_b + c_b,hi (w + v_b)         w < -v_b
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Digressive {
    /// Bump (compression) damping below the knee, N s/m (> 0).
    pub bump_low: f64,
    /// Bump damping above the knee, N s/m (>= 0).
    pub bump_high: f64,
    /// Bump knee velocity, m/s (> 0).
    pub bump_knee: f64,
    /// Rebound (extension) damping below the knee, N s/m (> 0).
    pub rebound_low: f64,
    /// Rebound damping above the knee, N s/m (>= 0).
    pub rebound_high: f64,
    /// Rebound knee velocity, m/s (> 0).
    pub rebound_knee: f64,
}

impl Digressive {
    /// The force at relative velocity `w` (m/s), N.
    #[inline(always)]
    pub fn eval(&self, w: f64) -> f64 {
        if w >= 0.0 {
            let k = self.rebound_knee;
            if w <= k {
                self.rebound_low * w
            } else {
                self.rebound_low * k + self.rebound_high * (w - k)
            }
        } else {
            let k = self.bump_knee;
            if w >= -k {
                self.bump_low * w
            } else {
                -self.bump_low * k + self.bump_high * (w + k)
            }
        }
    }

    fn slope_right(&self, w: f64) -> f64 {
        if w >= 0.0 {
            if w < self.rebound_knee {
                self.rebound_low
            } else {
                self.rebound_high
            }
        } else if w < -self.bump_knee {
            self.bump_high
        } else {
            self.bump_low
        }
    }

    fn slope_left(&self, w: f64) -> f64 {
        if w > 0.0 {
            if w <= self.rebound_knee {
                self.rebound_low
            } else {
                self.rebound_high
            }
        } else if w <= -self.bump_knee {
            self.bump_high
        } else {
            self.bump_low
        }
    }

    /// The mean of the one-sided slopes at `w`.
    pub fn mean_slope(&self, w: f64) -> f64 {
        0.5 * (self.slope_left(w) + self.slope_right(w))
    }

    /// Changes sign at both knees, and at `w = 0` when the low-speed slopes differ.
    #[inline]
    pub fn kink_margin(&self, w: f64) -> f64 {
        let knees =
            (w - self.rebound_knee) / self.rebound_knee * ((w + self.bump_knee) / self.bump_knee);
        if self.bump_low == self.rebound_low {
            knees
        } else {
            knees * (w / self.rebound_knee.min(self.bump_knee))
        }
    }

    /// `∫ F dw` from `a` to `b`, exact (the law is piecewise linear).
    pub fn integral(&self, a: f64, b: f64) -> f64 {
        let mut cuts = vec![a];
        cuts.extend(
            [-self.bump_knee, 0.0, self.rebound_knee]
                .into_iter()
                .filter(|&v| v > a.min(b) && v < a.max(b)),
        );
        if b < a {
            cuts[1..].reverse();
        }
        cuts.push(b);
        cuts.windows(2)
            .map(|p| 0.5 * (self.eval(p[0]) + self.eval(p[1])) * (p[1] - p[0]))
            .sum()
    }
}

/// Which way a stop acts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum StopSide {
    /// Engages in compression, at `d <= -gap`, and pushes the masses apart.
    Bump,
    /// Engages in extension, at `d >= gap`, and pulls the masses together.
    Rebound,
}

impl StopSide {
    /// `bump` or `rebound`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Bump => "bump",
            Self::Rebound => "rebound",
        }
    }
}

/// An end stop: free over its gap, then a stiffness law of the penetration, with
/// optional damping.
///
/// With penetration `p` beyond the gap (`p = -gap - d` for a bump stop, `d - gap` for a
/// rebound stop, both measured from the static position) and its rate `p'`, the stop
/// pushes back with
///
/// ```text
/// N = max(0, K(p) + c p' p / (p + delta))     for p > 0,   0 otherwise
/// ```
///
/// `K(0) = 0`, so the force is continuous at engagement (the slope jumps from 0 to
/// `K'(0)`: a kink the solvers locate as an event). The damping blends in over the
/// first `delta` of penetration (so it too starts from zero) and the clamp keeps the
/// stop from pulling as it separates.
#[derive(Debug, Clone, PartialEq)]
pub struct Stop {
    /// Which way it acts.
    pub side: StopSide,
    /// Free travel from the static position to engagement, m (> 0).
    pub gap: f64,
    /// Force against penetration, N (`K(0) = 0`, non-decreasing).
    pub stiffness: Curve,
    /// Damping c, N s/m (>= 0).
    pub damping: f64,
    /// Penetration over which the damping blends in, delta, m (> 0).
    pub damping_depth: f64,
}

impl Stop {
    /// Penetration and its rate for deflection `d` and relative velocity `w`.
    #[inline(always)]
    pub fn penetration(&self, d: f64, w: f64) -> (f64, f64) {
        match self.side {
            StopSide::Bump => (-self.gap - d, -w),
            StopSide::Rebound => (d - self.gap, w),
        }
    }

    /// The magnitude `N` of the stop's force at penetration `p` and rate `p_rate`, N.
    #[inline(always)]
    pub fn push(&self, p: f64, p_rate: f64) -> f64 {
        if p <= 0.0 {
            return 0.0;
        }
        let k = self.stiffness.eval(p);
        if self.damping == 0.0 {
            return k.max(0.0);
        }
        (k + self.damping * p_rate * p / (p + self.damping_depth)).max(0.0)
    }

    /// Its contribution to the suspension force (positive pulling the masses together)
    /// at deflection `d` and relative velocity `w`, N.
    #[inline(always)]
    pub fn force(&self, d: f64, w: f64) -> f64 {
        let (p, rate) = self.penetration(d, w);
        let n = self.push(p, rate);
        match self.side {
            StopSide::Bump => -n,
            StopSide::Rebound => n,
        }
    }

    /// Changes sign at engagement (and at a linear stiffness table's points once
    /// engaged). Dimensionless.
    #[inline]
    pub fn kink_margin(&self, d: f64) -> f64 {
        let (p, _) = self.penetration(d, 0.0);
        let engage = -p / self.gap;
        if p > 0.0 && self.stiffness.has_kinks() {
            engage * self.stiffness.kink_margin(p)
        } else {
            engage
        }
    }
}

/// Coulomb friction in the strut, smoothed: `F = F0 tanh(w / v0)`.
///
/// `v0` is the velocity scale of the smoothing: the force reaches 76 % of `F0` at
/// `w = v0` and 99.5 % at `3 v0`. Below it the friction acts as viscous damping of
/// `F0 / v0`, which is what the strut linearised about rest sees. `tanh` is qcar's
/// ([`crate::simd::hyperbolic`], within 2.5 ulp), shared with the batch lanes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Friction {
    /// Breakaway force F0, N (> 0).
    pub force: f64,
    /// Smoothing velocity v0, m/s (> 0).
    pub velocity_scale: f64,
}

impl Friction {
    /// The friction force at relative velocity `w`, N (opposing the motion).
    #[inline(always)]
    pub fn eval(&self, w: f64) -> f64 {
        self.force * crate::simd::hyperbolic::tanh_one(w / self.velocity_scale)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn digressive(low: f64, high: f64) -> Digressive {
        Digressive {
            bump_low: low,
            bump_high: high,
            bump_knee: 0.08,
            rebound_low: low,
            rebound_high: high,
            rebound_knee: 0.12,
        }
    }

    #[test]
    fn a_digressive_damper_with_equal_slopes_is_linear() {
        let d = digressive(1385.4, 1385.4);
        for k in -300..=300 {
            let w = k as f64 * 0.01;
            assert!(
                (d.eval(w) - 1385.4 * w).abs() <= 1e-12 * (1.0 + (1385.4 * w).abs()),
                "{w}"
            );
            assert_eq!(d.mean_slope(w), 1385.4);
        }
    }

    #[test]
    fn a_digressive_damper_is_continuous_at_its_knees_and_flatter_beyond() {
        let d = Digressive {
            bump_low: 3000.0,
            bump_high: 800.0,
            bump_knee: 0.1,
            rebound_low: 7000.0,
            rebound_high: 2000.0,
            rebound_knee: 0.12,
        };
        let eps = 1e-10;
        for knee in [0.12, -0.1, 0.0] {
            assert!(
                (d.eval(knee + eps) - d.eval(knee - eps)).abs() < 1e-5,
                "{knee}"
            );
        }
        assert_eq!(d.eval(0.12), 840.0);
        assert!((d.eval(0.22) - (840.0 + 200.0)).abs() < 1e-9);
        assert!((d.eval(-0.3) - (-300.0 - 160.0)).abs() < 1e-9);
        // The margin changes sign at each knee and at 0 (the low slopes differ).
        let signs: Vec<bool> = [-0.2, -0.05, 0.05, 0.2]
            .iter()
            .map(|&w| d.kink_margin(w) > 0.0)
            .collect();
        assert!(signs.windows(2).all(|w| w[0] != w[1]), "{signs:?}");
        assert!(d.kink_margin(-0.2) * d.kink_margin(0.2) < 0.0);
        // Exact integral: over [0, 0.22], 0.5*7000*0.12^2 + 840*0.1 + 0.5*2000*0.01.
        assert!((d.integral(0.0, 0.22) - (50.4 + 84.0 + 10.0)).abs() < 1e-9);
        assert!((d.integral(0.22, -0.3) + d.integral(-0.3, 0.22)).abs() < 1e-12);
    }

    #[test]
    fn stops_are_free_over_the_gap_and_push_the_right_way_beyond() {
        let bump = Stop {
            side: StopSide::Bump,
            gap: 0.05,
            stiffness: Curve::Polynomial {
                coefficients: [1e5, 0.0, 1e8, 0.0],
                sign_preserving: false,
            },
            damping: 0.0,
            damping_depth: 0.002,
        };
        assert_eq!(bump.force(-0.049, -1.0), 0.0);
        assert_eq!(bump.force(0.3, 0.0), 0.0);
        let p = 0.01;
        assert!((bump.force(-0.05 - p, 0.0) + (1e5 * p + 1e8 * p * p * p)).abs() < 1e-9);
        let rebound = Stop {
            side: StopSide::Rebound,
            damping: 2000.0,
            ..bump.clone()
        };
        // Entering: the damping adds; leaving fast: the clamp keeps it from pulling.
        let k = 1e5 * p + 1e8 * p * p * p;
        let entering = rebound.force(0.05 + p, 0.5);
        assert!((entering - (k + 2000.0 * 0.5 * p / (p + 0.002))).abs() < 1e-9);
        assert_eq!(rebound.force(0.05 + p, -100.0), 0.0);
        assert!(bump.kink_margin(-0.04) > 0.0 && bump.kink_margin(-0.06) < 0.0);
        assert!(rebound.kink_margin(0.04) > 0.0 && rebound.kink_margin(0.06) < 0.0);
    }

    #[test]
    fn a_polynomial_without_its_last_term_gives_the_full_forms_bits() {
        let full = |k: [f64; 4], sp: bool, x: f64| {
            let s = if sp { x.abs() } else { x };
            x * ((k[0] + s * k[1]) + (s * s) * (k[2] + s * k[3]))
        };
        let xs = [
            -0.0,
            0.0,
            1e-300,
            -3.7e-3,
            0.25,
            -1.5,
            12.0,
            -1e150,
            f64::MIN_POSITIVE,
        ];
        for k2 in [0.0, 2.5e6, -4.0e3] {
            for sp in [false, true] {
                let k = [1385.4, -524.0, k2, 0.0];
                assert!(is_cubic(&k));
                let curve = Curve::Polynomial {
                    coefficients: k,
                    sign_preserving: sp,
                };
                for x in xs {
                    assert_eq!(
                        curve.eval(x).to_bits(),
                        full(k, sp, x).to_bits(),
                        "{k:?} {x}"
                    );
                }
            }
        }
        // Where skipping would change a bit (-0 + 0 is +0), or the term is there.
        assert!(!is_cubic(&[1.0, 0.0, -0.0, 0.0]));
        assert!(!is_cubic(&[1.0, 0.0, 1.0, -0.0]));
        assert!(!is_cubic(&[1.0, 0.0, 1.0, 1e-9]));
    }

    #[test]
    fn friction_is_smoothed_coulomb() {
        let f = Friction {
            force: 60.0,
            velocity_scale: 0.01,
        };
        assert_eq!(f.eval(0.0), 0.0);
        assert!((f.eval(1.0) - 60.0).abs() < 1e-9);
        assert!((f.eval(-0.01) + 60.0 * 1f64.tanh()).abs() < 1e-12);
    }
}

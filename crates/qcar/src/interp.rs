//! Cubic Hermite interpolation on one interval, shared by the measured profile, the
//! ISO 8608 road's tabulated profile and the strut's tables.

/// The cubic Hermite polynomial through values `y0`, `y1` with end slopes `m0`, `m1`
/// (per unit of `s`, i.e. already multiplied by the interval's length) at `s` in
/// `[0, 1]`: its value and its derivative with respect to `s`.
#[inline(always)]
pub(crate) fn hermite(y0: f64, y1: f64, m0: f64, m1: f64, s: f64) -> (f64, f64) {
    let s2 = s * s;
    let s3 = s2 * s;
    let v = (2.0 * s3 - 3.0 * s2 + 1.0) * y0
        + (s3 - 2.0 * s2 + s) * m0
        + (3.0 * s2 - 2.0 * s3) * y1
        + (s3 - s2) * m1;
    let dv = (6.0 * s2 - 6.0 * s) * (y0 - y1)
        + (3.0 * s2 - 4.0 * s + 1.0) * m0
        + (3.0 * s2 - 2.0 * s) * m1;
    (v, dv)
}

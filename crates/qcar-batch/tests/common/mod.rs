//! What the batch engine's tests share.

use qcar_batch::{Metric, Metrics};

/// Every metric within `rel` of the reference, relative to the metric's own size (with
/// a floor for metrics that are zero by symmetry). The smallest wheel load is the static
/// load less the largest tyre force, two nearly equal numbers when the tyre almost
/// lifts off, so it is judged against the static load.
pub fn assert_close(got: &Metrics, want: &Metrics, static_load: f64, rel: f64, what: &str) {
    for &m in Metric::ALL {
        let (g, w) = (got.get(m), want.get(m));
        if g.is_nan() && w.is_nan() {
            // a_w and VDV, not wanted.
            continue;
        }
        let scale = if m == Metric::MinWheelLoad {
            w.abs().max(static_load)
        } else {
            w.abs().max(1e-9)
        };
        assert!(
            (g - w).abs() <= rel * scale,
            "{what}: {} = {g:e}, scalar {w:e} (rel {:e})",
            m.name(),
            (g - w).abs() / scale
        );
    }
}

//! Tyre contact: a tyre that can pull the wheel down (the usual linear idealisation) or
//! one that cannot, so the wheel leaves the road.

use super::ForceLaw;
use serde::{Deserialize, Serialize};

/// Whether the tyre can carry tension.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum TyreContact {
    /// The tyre force law holds for any deflection, so the total tyre load can become
    /// negative (the tyre pulling the wheel down): the study's model.
    #[default]
    Bilateral,
    /// The tyre cannot pull: its force is clamped so the total load `static - Ft` stays
    /// `>= 0`, and the wheel flies when the law would ask for tension.
    Unilateral,
}

impl TyreContact {
    /// Name used in flags and files.
    pub fn name(self) -> &'static str {
        match self {
            Self::Bilateral => "bilateral",
            Self::Unilateral => "unilateral",
        }
    }
}

/// A force law whose tyre cannot carry tension: `Ft = min(F::tyre, static load)`.
///
/// Its switching function is the total load the unclamped law would give,
/// `static - F::tyre(e, e')`: contact is lost where it falls through zero and regained
/// where it rises through it. The force is continuous there (only its slope jumps), so
/// an adaptive solver can locate the instants and restart; see
/// [`crate::solver::OdeProblem::switch`].
///
/// With [`crate::solver::Rk4`] the clamp is applied at every stage and the contact
/// changes are not located: a step that contains one integrates a right-hand side whose
/// slope jumps inside it, so near lift-off RK4 converges at about second order (measured:
/// 2.1 on the car over the study's sine road) instead of fourth. Use DOPRI5 when the
/// flight phases matter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Unilateral<F: ForceLaw> {
    inner: F,
    static_load: f64,
}

impl<F: ForceLaw> Unilateral<F> {
    /// `inner` with its tyre force clamped at `static_load` (N), the static wheel load.
    pub fn new(inner: F, static_load: f64) -> Self {
        Self { inner, static_load }
    }
}

impl<F: ForceLaw> ForceLaw for Unilateral<F> {
    const USES_ROAD_RATE: bool = F::USES_ROAD_RATE;
    const CAN_LEAVE_ROAD: bool = true;
    const HAS_KINKS: bool = F::HAS_KINKS;

    #[inline(always)]
    fn suspension_parts(&self, d: f64, w: f64) -> (f64, f64) {
        self.inner.suspension_parts(d, w)
    }
    #[inline(always)]
    fn tyre(&self, e: f64, e_rate: f64) -> f64 {
        self.inner.tyre(e, e_rate).min(self.static_load)
    }
    #[inline(always)]
    fn kink_margin(&self, d: f64, w: f64) -> f64 {
        self.inner.kink_margin(d, w)
    }
    #[inline(always)]
    fn contact_margin(&self, e: f64, e_rate: f64) -> f64 {
        self.static_load - self.inner.tyre(e, e_rate)
    }
}

//! What a run reports about its strut's elements: plain data, computed by
//! [`crate::simulation::Setup::run`].

use super::Statics;
use serde::Serialize;

/// One end stop over a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StopSummary {
    /// `bump` or `rebound`.
    pub side: &'static str,
    /// Its gap from the static position, m.
    pub gap: f64,
    /// How many times it engaged (counted on the output samples; a run that starts
    /// engaged counts once).
    pub engagements: usize,
    /// Total time in contact, s (crossings interpolated between output samples).
    pub contact_time: f64,
    /// Largest penetration beyond the gap, m (0 when it never engaged).
    pub peak_penetration: f64,
    /// Largest force it carried, N.
    pub peak_force: f64,
    /// Time of the peak force, s.
    pub peak_force_time: f64,
}

/// A strut's elements and what they did over a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ElementsSummary {
    /// One line per element.
    pub description: Vec<String>,
    /// The static equilibrium qcar solved (a spring given about its free length).
    pub statics: Option<Statics>,
    /// Each stop present.
    pub stops: Vec<StopSummary>,
    /// Where the solver located a change of form of the strut's law (a stop engaging
    /// or leaving, a knee or table point passed), s, ascending. DOPRI5 locates them;
    /// RK4, which steps through them, leaves this empty unless the tyre can leave the
    /// road (then it locates every event, for the contact changes).
    pub law_changes: Vec<f64>,
}

//! The machine-readable end-of-run summary (`summary.json`). Its keys are a contract.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// The events of one kind: their number and the step at which each happened (a step appears
/// once per event, so `steps.len() == count`).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct EventRecord {
    /// Number of events.
    pub count: usize,
    /// The step of each event, in order.
    pub steps: Vec<usize>,
    /// The cells involved (dense index when recorded), where the recorder names them.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cells: Vec<usize>,
}

/// Events by kind, as `summary.json` lists them.
pub type Events = BTreeMap<String, EventRecord>;

/// Counts one event of `kind` at `step`.
pub fn record_event(events: &mut Events, kind: &str, step: usize) {
    let record = events.entry(kind.to_owned()).or_default();
    record.count += 1;
    record.steps.push(step);
}

/// Contents of `summary.json`.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Summary {
    /// The scene's name.
    pub scene: String,
    /// Number of cells.
    pub cells: usize,
    /// Number of vertices.
    pub vertices: usize,
    /// Total energy at the final state.
    pub energy: f64,
    /// Energy of each force, keyed by plugin name.
    pub energy_terms: BTreeMap<String, f64>,
    /// Largest vertex norm of the projected force at the final state.
    pub max_force: f64,
    /// Accepted steps.
    pub steps: usize,
    /// Simulated time (iterations for minimisers).
    pub time: f64,
    /// Whether the stopping rule's tolerance was met.
    pub converged: bool,
    /// Why the run stopped early, if it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub diagnosis: Option<String>,
    /// Wall-clock time of the run.
    pub wall_seconds: f64,
    /// The solver's name.
    pub solver: String,
    /// Energy-gradient evaluations (the solvers' cost measure; analyses included).
    pub gradient_evaluations: usize,
    /// The solver's inner iterations summed over all steps, by its own measure (see
    /// `StepReport::iterations`): ≥ `steps`, larger by the rejected or line-search trials.
    pub iterations: usize,
    /// Worker threads (results do not depend on them).
    pub threads: usize,
    /// The scene's seed.
    pub seed: u64,
    /// The epivm version that wrote it.
    pub epivm_version: String,
    /// Events of the run by kind (e.g. `t1`): how many, and the step of each.
    pub events: Events,
    /// Observables added by modifiers (e.g. `asphericity`).
    #[serde(flatten)]
    pub observables: BTreeMap<String, serde_json::Value>,
}

//! The machine-readable end-of-run summary (`summary.json`). Its keys are a contract.

use std::collections::BTreeMap;

use serde::Serialize;

/// The events of one kind: their number and the step at which each happened (a step appears
/// once per event, so `steps.len() == count`).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct EventRecord {
    /// Number of events.
    pub count: usize,
    /// The step of each event, in order.
    pub steps: Vec<usize>,
    /// The cells involved (dense index when recorded), where the recorder names them.
    #[serde(skip_serializing_if = "Vec::is_empty")]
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
    pub scene: String,
    pub cells: usize,
    pub vertices: usize,
    pub energy: f64,
    /// Energy of each force, keyed by plugin name.
    pub energy_terms: BTreeMap<String, f64>,
    /// Largest vertex norm of the projected force at the final state.
    pub max_force: f64,
    pub steps: usize,
    pub time: f64,
    pub converged: bool,
    /// Why the run stopped early, if it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub diagnosis: Option<String>,
    pub wall_seconds: f64,
    pub solver: String,
    pub gradient_evaluations: usize,
    /// The solver's inner iterations summed over all steps, by its own measure (see
    /// `StepReport::iterations`): ≥ `steps`, larger by the rejected or line-search trials.
    pub iterations: usize,
    pub threads: usize,
    pub seed: u64,
    pub epivm_version: String,
    /// Events of the run by kind (e.g. `t1`): how many, and the step of each.
    pub events: Events,
    /// Observables added by modifiers (e.g. `asphericity`).
    #[serde(flatten)]
    pub observables: BTreeMap<String, serde_json::Value>,
}

//! Checkpoints: everything a run needs to continue after a kill and end bitwise where the
//! uninterrupted run ends.
//!
//! A scene asks for them with `checkpoint: (every: N)`: after every N-th step (once the step's
//! population changes, frames and events are done) the run replaces `checkpoint.json` in its
//! output folder atomically (temporary file, `fsync`, rename). `epivm run --resume DIR` builds
//! the scene again, restores the checkpoint over it and continues with step N + 1.
//!
//! What is saved: the step, time and positions; the mesh exactly ([`crate::mesh::SavedMesh`]:
//! handles, free slots, adjacency order), per-cell properties, the lineage and its id counter;
//! the lifecycle (reference geometry, events, re-index count); the last step report and the
//! counters `summary.json` sums; and the state each solver, modifier and writer keeps between
//! steps, through their `save_state`/`restore_state` hooks (a serde value; numbers as bits, see
//! [`exact`]). Forces and constraints keep nothing between steps but what set-up derives from
//! the population and the reference geometry, so they are set up again on resume.
//!
//! A checkpoint records the scene it belongs to ([`fingerprint`]); resuming with another scene
//! is refused, naming the fields that differ.

pub mod exact;
mod file;
mod restore;
pub mod slots;

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;
use crate::lifecycle::SavedLifecycle;
use crate::lineage::SavedLineage;
use crate::mesh::SavedMesh;
use crate::scene::Scene;
use crate::solver::StepReport;

pub use file::{read_checkpoint, write_checkpoint, FILE_NAME};

/// The layout version of `checkpoint.json`; a checkpoint of another layout is refused.
pub const FORMAT: u32 = 1;

/// The scene's `checkpoint` field: how often a run saves a checkpoint.
#[derive(Clone, Debug, Deserialize, Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CheckpointSpec {
    /// Save after every `every`-th step (at least 1).
    pub every: usize,
}

/// One checkpoint (see the module documentation).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Checkpoint {
    /// [`FORMAT`].
    pub format: u32,
    /// The epivm version that wrote it.
    pub epivm_version: String,
    /// The scene it belongs to ([`fingerprint`]).
    pub scene: Vec<(String, String)>,
    /// Steps completed.
    pub step: usize,
    /// Simulated time.
    #[serde(with = "exact")]
    pub time: f64,
    /// The time's compensation carry ([`crate::solver::SolverState::advance_time`]).
    #[serde(default, with = "exact")]
    pub time_carry: f64,
    /// Positions in index order.
    #[serde(with = "exact::vectors")]
    pub positions: Vec<nalgebra::Vector3<f64>>,
    /// The mesh, exactly.
    pub mesh: SavedMesh,
    /// Per-cell properties: name → (cell key, value bits).
    pub properties: BTreeMap<String, Vec<(u64, u64)>>,
    /// Stable ids and the id counter.
    pub lineage: SavedLineage,
    /// Reference geometry, events, re-index count.
    pub lifecycle: SavedLifecycle,
    /// The report of the last step (the next step's convergence test compares with it).
    pub last: StepReport,
    /// `summary.json`'s `iterations` so far.
    pub iterations: usize,
    /// `summary.json`'s `gradient_evaluations` so far.
    pub gradient_evaluations: usize,
    /// The solver's state (`Solver::save_state`).
    pub solver: serde_json::Value,
    /// Each modifier's state, in scene order (`Modifier::save_state`).
    pub modifiers: Vec<serde_json::Value>,
    /// Each writer's state, in scene order (`Writer::save_state`).
    pub writers: Vec<serde_json::Value>,
    /// Relaxed stages so far (quasi-static dynamics: the processes' clock).
    #[serde(default)]
    pub stages: usize,
    /// The area-change stopping rule's open window (when the scene has the rule).
    #[serde(default)]
    pub area_watch: Option<crate::stopping::SavedAreaWatch>,
}

/// What identifies a scene for a checkpoint: each top-level field but `output` (a run may be
/// resumed in another folder) and `checkpoint` (the cadence changes no result), as text.
pub fn fingerprint(scene: &Scene) -> Vec<(String, String)> {
    let fields: [(&str, String); 13] = [
        ("name", format!("{:?}", scene.name)),
        ("seed", format!("{:?}", scene.seed)),
        ("generator", format!("{:?}", scene.generator)),
        ("forces", format!("{:?}", scene.forces)),
        ("constraints", format!("{:?}", scene.constraints)),
        (
            "boundary_conditions",
            format!("{:?}", scene.boundary_conditions),
        ),
        ("modifiers", format!("{:?}", scene.modifiers)),
        ("solver", format!("{:?}", scene.solver)),
        ("writers", format!("{:?}", scene.writers)),
        ("analyses", format!("{:?}", scene.analyses)),
        ("stability", format!("{:?}", scene.stability)),
        ("dynamics", format!("{:?}", scene.dynamics)),
        ("epivm_version", env!("CARGO_PKG_VERSION").to_owned()),
    ];
    fields.into_iter().map(|(k, v)| (k.to_owned(), v)).collect()
}

/// Refuses a checkpoint whose scene is not `scene`, naming the fields that differ.
pub fn check_scene(checkpoint: &Checkpoint, scene: &Scene, field: &str) -> Result<(), ConfigError> {
    let now = fingerprint(scene);
    let differ: Vec<&str> = now
        .iter()
        .filter(|entry| !checkpoint.scene.contains(entry))
        .map(|(k, _)| k.as_str())
        .collect();
    if differ.is_empty() && now.len() == checkpoint.scene.len() {
        return Ok(());
    }
    Err(ConfigError::new(
        field,
        format!(
            "the checkpoint was written for another scene (fingerprints differ in: {}); resume \
             with the scene that started the run, or start a new run",
            differ.join(", ")
        ),
    ))
}

/// A plugin's state as a checkpoint value (for `save_state` hooks); numbers inside should use
/// [`exact`] so that they come back bit for bit.
pub fn save_value<T: Serialize>(state: &T) -> serde_json::Value {
    serde_json::to_value(state).expect("plugin states serialize (exact numbers, string keys)")
}

/// Reads a value [`save_value`] made (for `restore_state` hooks).
pub fn load_value<T: serde::de::DeserializeOwned>(saved: serde_json::Value) -> Result<T, String> {
    serde_json::from_value(saved).map_err(|e| format!("saved state not understood: {e}"))
}

/// A handle (vertex, face, cell) as a number for a saved state: slot and version, exact.
pub fn handle_bits<K: slotmap::Key>(handle: &K) -> u64 {
    handle.data().as_ffi()
}

/// The handle [`handle_bits`] saved.
pub fn handle_from_bits<K: slotmap::Key>(bits: u64) -> K {
    K::from(slotmap::KeyData::from_ffi(bits))
}

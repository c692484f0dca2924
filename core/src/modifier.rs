//! Simulation modifiers: hooks at set-up, after each step, at output steps and at the end, and
//! the one hook that may change the population between steps ([`Modifier::update_population`]).

use nalgebra::Vector3;

use crate::compatibility::MeshShape;
use crate::error::{ConfigError, Diagnosis};
use crate::mesh::MeshIndex;
use crate::population::{CellProperties, Population};
use crate::register::Named;
use crate::summary::Summary;

/// Read-only view of the simulation handed to modifier hooks.
pub struct StepContext<'a> {
    /// Steps completed so far.
    pub step: usize,
    /// Simulated time (iterations for pure minimisers).
    pub time: f64,
    /// The population (its mesh positions are synced only at output steps and at the end).
    pub population: &'a Population,
    /// The dense index the solver runs on.
    pub index: &'a MeshIndex,
    /// Current positions in index order.
    pub positions: &'a [Vector3<f64>],
}

/// What [`Modifier::update_population`] may change, with the positions the solver left.
///
/// The population's mesh gets the current positions the first time [`Self::population`] or
/// [`Self::population_mut`] is called (a modifier that only looks at the step, or only changes
/// properties, costs nothing). [`Self::index`] and [`Self::positions`] describe the topology the
/// last step ran on: after a modifier changed the topology, the next modifier's context has a
/// rebuilt index.
pub struct PopulationContext<'a> {
    /// Steps completed so far (the hook runs after step `step`, before step `step + 1`).
    pub step: usize,
    /// Simulated time (iterations for pure minimisers).
    pub time: f64,
    population: &'a mut Population,
    index: &'a MeshIndex,
    positions: &'a [Vector3<f64>],
    synced: bool,
    seed: u64,
}

impl<'a> PopulationContext<'a> {
    /// A context at `step`/`time` for `population`, whose mesh positions are `positions`
    /// (index order) unless `synced` says the mesh already has them.
    pub fn new(
        step: usize,
        time: f64,
        population: &'a mut Population,
        index: &'a MeshIndex,
        positions: &'a [Vector3<f64>],
        synced: bool,
    ) -> Self {
        Self {
            step,
            time,
            population,
            index,
            positions,
            synced,
            seed: 0,
        }
    }

    /// The same context with the scene's seed (0 unless set): a modifier's randomness is a pure
    /// function of it, the step and stable cell ids (`SplitMix64::keyed`).
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// The scene's seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// The dense index of the topology the last step ran on.
    pub fn index(&self) -> &MeshIndex {
        self.index
    }

    /// The positions the solver left, in [`Self::index`] order.
    pub fn positions(&self) -> &[Vector3<f64>] {
        self.positions
    }

    /// The mesh, for its topology and handles; its positions are stale until [`Self::population`]
    /// or [`Self::population_mut`] synced them (see [`Self::is_synced`]).
    pub fn topology(&self) -> &crate::mesh::Mesh {
        &self.population.mesh
    }

    /// The per-cell properties (no position sync).
    pub fn properties(&self) -> &CellProperties {
        &self.population.properties
    }

    /// Stable cell ids, parents and generations (no position sync).
    pub fn lineage(&self) -> &crate::lineage::Lineage {
        &self.population.lineage
    }

    /// The per-cell properties, to change (report [`Changes::properties`]); no position sync.
    pub fn properties_mut(&mut self) -> &mut CellProperties {
        &mut self.population.properties
    }

    /// The population with the current positions in its mesh.
    pub fn population(&mut self) -> &Population {
        self.sync();
        self.population
    }

    /// The population with the current positions in its mesh, to change: topology through the
    /// mesh's mutators, positions through `Mesh::set_position` (report [`Changes::positions`]),
    /// properties, and the lineage of new cells.
    pub fn population_mut(&mut self) -> &mut Population {
        self.sync();
        self.population
    }

    /// Whether the mesh holds the current positions (it does once the population was asked for).
    pub fn is_synced(&self) -> bool {
        self.synced
    }

    fn sync(&mut self) {
        if !self.synced {
            self.index
                .scatter_positions(&mut self.population.mesh, self.positions);
            self.synced = true;
        }
    }
}

/// What a call of [`Modifier::update_population`] changed, and the events it records.
///
/// The run re-sets-up forces and constraints after any change, re-indexes after a topology
/// change (also when one was made and not reported: the mesh's topology version moved), gathers
/// positions from the mesh after a position or topology change, restores the constraints and
/// resets the solver. An empty `Changes` costs nothing.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Changes {
    /// Per-cell properties changed (forces and constraints re-read them).
    pub properties: bool,
    /// Vertex positions were moved in the mesh.
    pub positions: bool,
    /// The mesh topology changed (vertices, faces or cells added, removed or rewired).
    pub topology: bool,
    /// Events to count in `summary.json`'s `events` (one entry per event, by kind, e.g. `t1`).
    pub events: Vec<String>,
}

impl Changes {
    /// Nothing changed, no event.
    pub fn none() -> Self {
        Self::default()
    }

    /// Whether anything the forces, constraints or solver depend on changed.
    pub fn changed_anything(&self) -> bool {
        self.properties || self.positions || self.topology
    }

    /// Records one event of `kind` (e.g. `t1`, `t1_refused`).
    pub fn record(&mut self, kind: impl Into<String>) {
        self.events.push(kind.into());
    }

    /// Adds what `other` changed and recorded.
    pub fn merge(&mut self, other: Changes) {
        self.properties |= other.properties;
        self.positions |= other.positions;
        self.topology |= other.topology;
        self.events.extend(other.events);
    }
}

/// Values of one per-cell array, in index order.
#[derive(Clone, Debug)]
pub enum CellValues {
    /// One number per cell.
    Scalar(Vec<f64>),
    /// One 3-vector per cell.
    Vector(Vec<[f64; 3]>),
}

/// Extra per-cell arrays a modifier offers to writers.
pub type CellData = Vec<(String, CellValues)>;

/// A hook into the simulation loop (patterning, schedules, topology changes, observables, event
/// detection, ...).
pub trait Modifier: Named + Send {
    /// Before forces read their parameters: may change per-cell properties.
    fn setup(&mut self, _population: &mut Population) -> Result<(), ConfigError> {
        Ok(())
    }

    /// After every accepted step; an error stops the run with that diagnosis.
    fn after_step(&mut self, _context: &StepContext) -> Result<(), Diagnosis> {
        Ok(())
    }

    /// After every accepted step (and after every modifier's `after_step`), before the next one:
    /// may change the population (topology, positions, per-cell properties) and says what it
    /// changed. Default: changes nothing. An error stops the run with that diagnosis.
    fn update_population(
        &mut self,
        _context: &mut PopulationContext,
    ) -> Result<Changes, Diagnosis> {
        Ok(Changes::none())
    }

    /// Whether changes are still scheduled after `step` (time `time`): the run does not stop on
    /// convergence while a modifier has changes pending. Default: none.
    fn pending(&self, _step: usize, _time: f64) -> bool {
        false
    }

    /// Per-cell arrays for the writers at an output step.
    fn cell_data(&self, _context: &StepContext) -> CellData {
        Vec::new()
    }

    /// At the end: add observables to the summary.
    fn at_end(&mut self, _context: &StepContext, _summary: &mut Summary) {}

    /// The meshes this works on ([`MeshShape::ANY`] unless overridden); a scene pairing it
    /// with a generator of another shape is refused before anything runs.
    fn requires(&self) -> &'static [MeshShape] {
        MeshShape::ANY
    }

    /// The parameter (e.g. `"free_boundary"`) with which this modifier removes vertices of a
    /// plate's free boundary or takes them off it (free-boundary T1s, merges, boundary
    /// extrusions); `None` (the default) when it never does. A scene pairing it with a boundary
    /// condition that follows the free boundary by vertex
    /// ([`crate::force::Force::follows_free_boundary`]) is refused before anything runs.
    fn rearranges_free_boundary(&self) -> Option<&'static str> {
        None
    }

    /// What this modifier keeps between steps that its hooks read later (counters, schedules,
    /// pending refusals), for a checkpoint; numbers as bits ([`crate::checkpoint::exact`]).
    /// Default: nothing, right for a modifier whose randomness and decisions are a pure
    /// function of (seed, step, stable cell id, population) and whose `setup` state is
    /// rebuilt when the resumed run is built.
    fn save_state(&self) -> serde_json::Value {
        serde_json::Value::Null
    }

    /// Continues from a checkpoint with what [`Self::save_state`] returned (after `setup` ran
    /// on the generated population). Default: nothing to restore.
    fn restore_state(&mut self, _saved: serde_json::Value) -> Result<(), String> {
        Ok(())
    }
}

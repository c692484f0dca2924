//! The run lifecycle between solver steps: modifiers may change the population
//! ([`Modifier::update_population`]); the run then re-indexes, re-sets-up every force and
//! constraint, restores the constraints and resets the solver before the next step.
//!
//! Order after step k:
//! 1. each modifier's `update_population` in scene order, each seeing the changes of those
//!    before it (a rebuilt index after a topology change, the positions of the mesh after a
//!    position change);
//! 2. if anything changed: the dense index is rebuilt (after a topology change, detected from the
//!    mesh's topology version whether reported or not) and checked, positions are carried over
//!    through the vertex handles (scattered into the mesh before the hook, gathered after), new
//!    cells get stable ids, `System::setup` runs again on the reference geometry (below), the
//!    constraints are restored and the solver is reset ([`Solver::reset`]);
//! 3. the events are counted for `summary.json` at step k.
//!
//! A run whose modifiers change nothing pays one virtual call per modifier and step, no sync,
//! no re-index, no re-set-up: its results are bitwise those of a run without the hook.
//!
//! **Reference geometry.** Some forces and constraints read geometric targets at set-up (rest
//! lengths of springs, the support height of a simply supported plate, the centre of a
//! cylinder). A re-set-up must not move them to wherever the run has got to, so set-up always
//! sees the reference geometry: each vertex at its position when the run was built (the
//! generated mesh), vertices created since at their position when they appeared. During set-up
//! the mesh holds the reference positions and `positions` is the reference in index order;
//! afterwards the mesh gets the current positions back.

use nalgebra::Vector3;
use slotmap::SecondaryMap;

use crate::checkpoint::exact::{vector_bits, vector_from_bits};
use crate::checkpoint::slots::{restore_secondary, save_secondary};
use crate::error::{ConfigError, Diagnosis};
use crate::mesh::{validate, MeshIndex, VertexHandle};
use crate::modifier::{Changes, Modifier, PopulationContext};
use crate::population::Population;
use crate::solver::{Solver, SolverState, StepReport};
use crate::summary::{record_event, Events};
use crate::system::System;

type V3 = Vector3<f64>;

/// What the lifecycle keeps over a run: the reference geometry and the events so far.
#[derive(Clone, Debug, Default)]
pub struct Lifecycle {
    reference: SecondaryMap<VertexHandle, V3>,
    events: Events,
    reindexes: usize,
}

/// The parts of a run the lifecycle changes.
pub struct Run<'a> {
    /// The population (mesh, properties, lineage).
    pub population: &'a mut Population,
    /// Forces and constraints on the current index.
    pub system: &'a mut System,
    /// Positions, step and time.
    pub state: &'a mut SolverState,
    /// The solver, reset after a change.
    pub solver: &'a mut dyn Solver,
}

impl Lifecycle {
    /// Starts a lifecycle whose reference geometry is `positions` (index order), the geometry
    /// the forces and constraints were first set up on.
    pub fn new(index: &MeshIndex, positions: &[V3]) -> Self {
        let mut reference = SecondaryMap::new();
        for (&v, &x) in index.vertex_handles.iter().zip(positions) {
            reference.insert(v, x);
        }
        Self {
            reference,
            ..Default::default()
        }
    }

    /// The events so far, by kind.
    pub fn events(&self) -> &Events {
        &self.events
    }

    /// How many times the run was re-set-up after a change.
    pub fn reindexes(&self) -> usize {
        self.reindexes
    }

    /// Runs every modifier's population hook after the step `run.state.step`, then applies what
    /// they changed. Returns the solver's report at the new state when anything changed (the
    /// run's last report is then stale), `None` when nothing did.
    pub fn update_population(
        &mut self,
        modifiers: &mut [Box<dyn Modifier>],
        run: Run,
    ) -> Result<Option<StepReport>, Diagnosis> {
        let (step, time) = (run.state.step, run.state.time);
        let mut total = Changes::none();
        let mut changed_by: Vec<String> = Vec::new();
        let mut synced = false;
        let mut index: Option<MeshIndex> = None;
        let mut positions: Option<Vec<V3>> = None;
        for modifier in modifiers.iter_mut() {
            let current_index = index.as_ref().unwrap_or(&run.system.index);
            let current_positions = positions.as_deref().unwrap_or(&run.state.positions);
            let mut context = PopulationContext::new(
                step,
                time,
                run.population,
                current_index,
                current_positions,
                synced,
            );
            let changes = modifier.update_population(&mut context)?;
            synced = context.is_synced();
            let moved = run.population.mesh.topology_version() != current_index.topology_version;
            if changes.topology || moved {
                let rebuilt = MeshIndex::build(&run.population.mesh);
                positions = Some(rebuilt.gather_positions(&run.population.mesh));
                index = Some(rebuilt);
            } else if changes.positions {
                positions = Some(current_index.gather_positions(&run.population.mesh));
            }
            if changes.changed_anything() || moved {
                changed_by.push(modifier.name().to_owned());
            }
            total.topology |= moved;
            total.merge(changes);
        }
        for kind in &total.events {
            record_event(&mut self.events, kind, step);
        }
        if changed_by.is_empty() {
            return Ok(None);
        }
        let stopped = |reason: String| Diagnosis::Stopped {
            by: changed_by.join(", "),
            reason,
            step,
        };
        if let Some(index) = index {
            let x = positions.as_deref().expect("gathered with the index");
            validate(&index, x)
                .map_err(|e| stopped(format!("invalid mesh after the population changed: {e}")))?;
            run.population
                .lineage
                .register_missing(&run.population.mesh);
            run.system.set_index(index);
        }
        if let Some(x) = positions {
            run.state.positions = x;
        }
        self.apply(run, &total)
            .map_err(|e| match e {
                Reset::Setup(reason) => stopped(reason),
                Reset::Diverged(d) => d,
            })
            .map(Some)
    }

    /// The whole re-index of a topology event, as after a hook that changed the topology:
    /// positions into the mesh, index rebuilt and checked, positions gathered back through the
    /// handles, re-set-up, restore, solver reset. Public so `epivm bench` can time it.
    pub fn reindex(&mut self, run: Run) -> Result<StepReport, Diagnosis> {
        let step = run.state.step;
        let stopped = |reason: String| Diagnosis::Stopped {
            by: "re-index".into(),
            reason,
            step,
        };
        (run.system.index).scatter_positions(&mut run.population.mesh, &run.state.positions);
        let index = MeshIndex::build(&run.population.mesh);
        run.state.positions = index.gather_positions(&run.population.mesh);
        validate(&index, &run.state.positions)
            .map_err(|e| stopped(format!("invalid mesh: {e}")))?;
        run.population
            .lineage
            .register_missing(&run.population.mesh);
        run.system.set_index(index);
        let changes = Changes {
            topology: true,
            ..Changes::none()
        };
        self.apply(run, &changes).map_err(|e| match e {
            Reset::Setup(reason) => stopped(reason),
            Reset::Diverged(d) => d,
        })
    }

    /// Sets up every force and constraint of `system` on the reference geometry (see the module
    /// documentation); `current` are the positions in index order, back in the mesh afterwards.
    pub fn setup(
        &mut self,
        population: &mut Population,
        system: &mut System,
        current: &[V3],
    ) -> Result<(), ConfigError> {
        let index = &system.index;
        let reference: Vec<V3> = index
            .vertex_handles
            .iter()
            .zip(current)
            .map(|(&v, &x)| match self.reference.entry(v) {
                Some(entry) => *entry.or_insert(x),
                None => x,
            })
            .collect();
        index.scatter_positions(&mut population.mesh, &reference);
        let setup = system.setup(population, &reference);
        system
            .index
            .scatter_positions(&mut population.mesh, current);
        setup
    }

    fn apply(&mut self, run: Run, changes: &Changes) -> Result<StepReport, Reset> {
        self.reindexes += 1;
        self.setup(run.population, run.system, &run.state.positions)
            .map_err(|e| Reset::Setup(format!("set-up after the population changed: {e}")))?;
        run.system
            .restore(&mut run.state.positions, run.state.step)
            .map_err(Reset::Diverged)?;
        run.solver
            .reset(run.system, run.state, changes)
            .map_err(Reset::Diverged)
    }
}

/// A lifecycle as saved in a checkpoint.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct SavedLifecycle {
    reference: Vec<(u64, [u64; 3])>,
    events: Events,
    reindexes: usize,
}

impl Lifecycle {
    /// The saved form (checkpoints).
    pub fn save(&self) -> SavedLifecycle {
        SavedLifecycle {
            reference: save_secondary(&self.reference, vector_bits),
            events: self.events.clone(),
            reindexes: self.reindexes,
        }
    }

    /// The lifecycle `saved` describes.
    pub fn restore(saved: SavedLifecycle) -> Self {
        Self {
            reference: restore_secondary(saved.reference, vector_from_bits),
            events: saved.events,
            reindexes: saved.reindexes,
        }
    }
}

enum Reset {
    Setup(String),
    Diverged(Diagnosis),
}

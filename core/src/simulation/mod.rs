//! The simulation loop, in the order Chaste users know:
//! generate → modifiers' set-up → forces/constraints set-up → solve (step, modifiers, output) → end.

mod relax;

use std::path::Path;
use std::time::Instant;

use nalgebra::Vector3;

use crate::analysis::{Analysis, AnalysisContext};
use crate::boundary::BoundaryCondition;
use crate::compatibility::{check_free_boundary, check_pair, MeshShape};
use crate::constraint::Constraint;
use crate::error::{ConfigError, Diagnosis, EpivmError};
use crate::force::Force;
use crate::generator::Generator;
use crate::lifecycle::Lifecycle;
use crate::mesh::{validate, MeshIndex};
use crate::modifier::{CellData, Modifier, StepContext};
use crate::params::Params;
use crate::population::Population;
use crate::registry::{self, build_all, named};
use crate::scene::{ComponentSpec, Dynamics, Scene, StoppingRule};
use crate::solver::{Solver, SolverState, StepReport};
use crate::stability::StabilityAnalysis;
use crate::stopping::AreaWatch;
use crate::summary::Summary;
use crate::system::System;
use crate::writer::{check_output_files, Frame, Writer};

/// Progress of a running simulation, for progress bars.
#[derive(Clone, Debug)]
pub struct Progress {
    /// Steps taken so far.
    pub step: usize,
    /// The stopping rule's step limit.
    pub max_steps: usize,
    /// Total energy after the last step.
    pub energy: f64,
    /// Largest projected vertex force after the last step.
    pub max_force: f64,
    /// The time step (or step length) the solver took last.
    pub dt: f64,
    /// Events so far, by kind (empty until a modifier records one).
    pub events: Vec<(String, usize)>,
}

pub(crate) struct ScheduledWriter {
    pub(crate) writer: Box<dyn Writer>,
    pub(crate) every: usize,
}

/// A fully built run, ready to go (nothing written yet).
pub struct Simulation {
    /// The scene this run was built from.
    pub scene: Scene,
    /// The cells, their mesh and per-cell properties (positions synced at output steps).
    pub population: Population,
    /// The forces and constraints the scene named, on the population's index.
    pub system: System,
    /// Positions, time and step count the solver advances.
    pub state: SolverState,
    pub(crate) solver: Box<dyn Solver>,
    pub(crate) modifiers: Vec<Box<dyn Modifier>>,
    pub(crate) writers: Vec<ScheduledWriter>,
    pub(crate) analyses: Vec<Box<dyn Analysis>>,
    pub(crate) stop: StoppingRule,
    /// The face areas of the area-change rule's window (when the scene asks for it).
    pub(crate) area_watch: Option<AreaWatch>,
    /// Population changes between steps: re-index, re-set-up, solver reset, events.
    pub(crate) lifecycle: Lifecycle,
    /// Cell arrays for the final frame from the analyses (e.g. the stability modes).
    pub(crate) analysis_cell_data: CellData,
    /// The solver's inner iterations summed over the steps so far (`Summary::iterations`).
    pub(crate) iterations: usize,
    /// Relaxed stages so far (quasi-static dynamics; see [`Dynamics`]).
    pub(crate) stages: usize,
    /// Set by [`Self::resume`]: the run continues from a checkpoint.
    pub(crate) resumed: Option<Resumed>,
    /// Stop (as if killed) after this step: [`Self::halt_after`].
    pub(crate) halt_after: Option<usize>,
}

/// What a resumed run takes from its checkpoint when it starts.
pub(crate) struct Resumed {
    /// The last step's report.
    pub(crate) last: StepReport,
    /// Each writer's state, restored after its set-up.
    pub(crate) writers: Vec<serde_json::Value>,
}

/// How a run ended.
pub struct Outcome {
    /// What goes to `summary.json`.
    pub summary: Summary,
    /// Set when the run stopped on a divergence.
    pub diagnosis: Option<Diagnosis>,
}

impl Simulation {
    /// Builds every component the scene names and checks the generated mesh; writes nothing.
    pub fn build(scene: Scene) -> Result<Self, EpivmError> {
        let generator = registry::build::<dyn Generator>(
            &scene.generator.name,
            &scene.generator.params("generator"),
            "generator.name",
        )?;
        let mut population = generator.generate(scene.seed)?;

        let mut modifiers: Vec<Box<dyn Modifier>> =
            build_all("modifiers", named(&scene.modifiers))?;
        let mut forces: Vec<Box<dyn Force>> = build_all("forces", named(&scene.forces))?;
        let mut constraints: Vec<Box<dyn Constraint>> =
            build_all("constraints", named(&scene.constraints))?;
        let conditions: Vec<Box<BoundaryCondition>> =
            build_all("boundary_conditions", named(&scene.boundary_conditions))?;
        // Refuse a component that does not work on this mesh before any of them runs.
        let shape = MeshShape::of(&MeshIndex::build(&population.mesh));
        let check = |list: &str, specs: &[ComponentSpec], accepts: Vec<&[MeshShape]>| {
            let mut pairs = specs.iter().zip(accepts).enumerate();
            pairs.try_for_each(|(i, (spec, accepts))| {
                let field = format!("{list}[{i}].name");
                check_pair(&scene.generator.name, shape, &spec.name, &field, accepts)
            })
        };
        let accepts = modifiers.iter().map(|m| m.requires()).collect();
        check("modifiers", &scene.modifiers, accepts)?;
        let accepts = forces.iter().map(|f| f.requires()).collect();
        check("forces", &scene.forces, accepts)?;
        let accepts = constraints.iter().map(|c| c.requires()).collect();
        check("constraints", &scene.constraints, accepts)?;
        let accepts = conditions.iter().map(|c| c.requires()).collect();
        check("boundary_conditions", &scene.boundary_conditions, accepts)?;
        check_free_boundary(&scene, &modifiers, &conditions)?;
        for modifier in &mut modifiers {
            modifier.setup(&mut population)?;
        }
        // Where each constraint comes from in the scene, for errors.
        let mut constraint_fields: Vec<String> = (0..constraints.len())
            .map(|i| format!("constraints[{i}].name"))
            .collect();
        for (i, condition) in conditions.into_iter().enumerate() {
            match *condition {
                BoundaryCondition::Constraint(c) => {
                    constraints.push(c);
                    constraint_fields.push(format!("boundary_conditions[{i}].name"));
                }
                BoundaryCondition::Force(f) => forces.push(f),
            }
        }
        if forces.is_empty() {
            return Err(ConfigError::new("forces", "a scene needs at least one force").into());
        }

        let index = MeshIndex::build(&population.mesh);
        let mut positions = index.gather_positions(&population.mesh);
        validate(&index, &positions)?;
        let lifecycle = Lifecycle::new(&index, &positions).with_seed(scene.seed);
        let mut system = System::new(index, forces, constraints);
        system.setup(&population, &positions)?;
        system.initial_positions(&mut positions);
        system.check_independent(&positions, &constraint_fields)?;

        let solver = registry::build::<dyn Solver>(
            &scene.solver.name,
            &Params::new(scene.solver.params.clone(), "solver.params"),
            "solver.name",
        )?;
        let writer_specs = scene.writers.iter().map(|w| (w.name.as_str(), &w.params));
        let writers = build_all::<dyn Writer>("writers", writer_specs)?
            .into_iter()
            .zip(&scene.writers)
            .map(|(writer, spec)| ScheduledWriter {
                writer,
                every: spec.every,
            })
            .collect::<Vec<ScheduledWriter>>();
        check_output_files(writers.iter().map(|w| w.writer.as_ref()))?;
        // The scene's `stability` field is shorthand for the `stability` analysis, run first.
        let mut analyses: Vec<Box<dyn Analysis>> = Vec::new();
        if let Some(spec) = &scene.stability {
            analyses.push(Box::new(StabilityAnalysis::new(spec.clone())));
        }
        analyses.extend(build_all::<dyn Analysis>(
            "analyses",
            named(&scene.analyses),
        )?);
        let stop = scene.solver.stop.clone();
        Ok(Self {
            scene,
            population,
            system,
            state: SolverState {
                positions,
                time: 0.0,
                time_carry: 0.0,
                step: 0,
            },
            solver,
            modifiers,
            writers,
            analyses,
            area_watch: stop.area_change.clone().map(AreaWatch::new),
            stop,
            lifecycle,
            analysis_cell_data: Vec::new(),
            iterations: 0,
            stages: 0,
            resumed: None,
            halt_after: None,
        })
    }

    fn context(&self) -> StepContext<'_> {
        StepContext {
            step: self.state.step,
            time: self.state.time,
            population: &self.population,
            index: &self.system.index,
            positions: &self.state.positions,
        }
    }

    fn write_frame(&mut self, final_frame: bool) -> Result<(), EpivmError> {
        let due: Vec<usize> = (0..self.writers.len())
            .filter(|&i| {
                let every = self.writers[i].every;
                final_frame || self.state.step == 0 || (every > 0 && self.state.step % every == 0)
            })
            .collect();
        if due.is_empty() {
            return Ok(());
        }
        let context = self.context();
        let extra: CellData = self
            .modifiers
            .iter()
            .flat_map(|m| m.cell_data(&context))
            .chain(
                final_frame
                    .then(|| self.analysis_cell_data.clone())
                    .into_iter()
                    .flatten(),
            )
            .collect();
        let frame = Frame {
            step: self.state.step,
            time: self.state.time,
            population: &self.population,
            index: &self.system.index,
            positions: &self.state.positions,
            extra_cell_data: &extra,
        };
        for i in due {
            self.writers[i].writer.write_frame(&frame)?;
        }
        Ok(())
    }

    /// Runs to convergence, the step limit, or a divergence (reported, not returned as `Err`).
    /// I/O failures and invalid set-up are errors.
    pub fn run(
        &mut self,
        output_dir: &Path,
        progress: impl FnMut(&Progress),
    ) -> Result<Outcome, EpivmError> {
        let outcome = self.run_until(output_dir, progress)?;
        Ok(outcome.expect("no halt step was set"))
    }

    /// Stops the run after step `step` as a kill would (after that step's frames and
    /// checkpoint, before anything else): [`Self::run_until`] then returns `None`. For testing
    /// restarts (`epivm run --halt-after`).
    pub fn halt_after(&mut self, step: usize) {
        self.halt_after = Some(step);
    }

    /// [`Self::run`], or `None` when the run was halted ([`Self::halt_after`]): writers not
    /// finished, no summary, as after a kill.
    pub fn run_until(
        &mut self,
        output_dir: &Path,
        mut progress: impl FnMut(&Progress),
    ) -> Result<Option<Outcome>, EpivmError> {
        let start = Instant::now();
        std::fs::create_dir_all(output_dir).map_err(|e| EpivmError::io(output_dir, e))?;
        for w in &mut self.writers {
            w.writer.setup(output_dir)?;
        }
        // Not a number until the first state is measured: a run diverging there reports null.
        let mut last = StepReport {
            energy: f64::NAN,
            max_force: f64::NAN,
            ..StepReport::default()
        };
        if let Some(resumed) = &mut self.resumed {
            last = resumed.last.clone();
            let states = std::mem::take(&mut resumed.writers);
            for (w, state) in self.writers.iter_mut().zip(states) {
                w.writer.restore_state(state)?;
            }
        }
        let mut converged = false;
        let relaxed = self.relax(&mut last, &mut converged, output_dir, &mut progress);
        let diagnosis = match relaxed {
            Ok(()) => None,
            Err(RunError::Diverged(d)) => Some(d),
            Err(RunError::Halted) => return Ok(None),
            Err(RunError::Fatal(e)) => return Err(e),
        };
        let analysed = match diagnosis {
            None => self.analyse(),
            Some(_) => Vec::new(),
        };
        self.population_from_state();
        self.write_frame(true)?;
        for w in &mut self.writers {
            w.writer.finish()?;
        }
        let mut summary = self.summary(&last, converged, start.elapsed().as_secs_f64());
        summary.diagnosis = diagnosis.as_ref().map(|d| d.to_string());
        let observables = self.system.observables(&self.state.positions);
        summary.observables.extend(observables);
        if let Some(watch) = &self.area_watch {
            let o = &mut summary.observables;
            o.insert("area_windows".into(), watch.windows.into());
            if let Some(change) = watch.last_change {
                o.insert("max_area_change".into(), change.into());
            }
        }
        summary.observables.extend(analysed);
        if matches!(self.scene.dynamics, Dynamics::QuasiStatic { .. }) {
            (summary.observables).insert("quasi_static_stages".into(), self.stages.into());
        }
        let context = StepContext {
            step: self.state.step,
            time: self.state.time,
            population: &self.population,
            index: &self.system.index,
            positions: &self.state.positions,
        };
        for m in &mut self.modifiers {
            m.at_end(&context, &mut summary);
        }
        Ok(Some(Outcome { summary, diagnosis }))
    }

    /// Runs the scene's analyses on the current state: their summary entries, in order; their
    /// cell data is kept for the final frame.
    fn analyse(&mut self) -> Vec<(String, serde_json::Value)> {
        let mut entries = Vec::new();
        for analysis in &mut self.analyses {
            let report = analysis.analyse(AnalysisContext {
                system: &mut self.system,
                population: &self.population,
                positions: &self.state.positions,
                seed: self.scene.seed,
            });
            entries.extend(report.summary);
            self.analysis_cell_data.extend(report.cell_data);
        }
        entries
    }

    fn population_from_state(&mut self) {
        self.system
            .index
            .scatter_positions(&mut self.population.mesh, &self.state.positions);
    }

    fn summary(&self, last: &StepReport, converged: bool, wall_seconds: f64) -> Summary {
        Summary {
            scene: self.scene.name.clone(),
            cells: self.system.index.cell_count(),
            vertices: self.system.index.vertex_count(),
            energy: last.energy,
            energy_terms: last.energy_terms.iter().cloned().collect(),
            max_force: last.max_force,
            steps: self.state.step,
            time: self.state.time,
            converged,
            diagnosis: None,
            wall_seconds,
            solver: self.solver.name().to_owned(),
            gradient_evaluations: self.system.gradient_evaluations,
            iterations: self.iterations,
            threads: rayon::current_num_threads(),
            seed: self.scene.seed,
            epivm_version: env!("CARGO_PKG_VERSION").to_owned(),
            events: self.lifecycle.events().clone(),
            observables: Default::default(),
        }
    }

    /// Positions of the current state in index order.
    pub fn positions(&self) -> &[Vector3<f64>] {
        &self.state.positions
    }

    /// Adds a modifier built in code (not named in the scene) after the scene's, before the run.
    /// Its `setup` runs now and the forces and constraints are set up again, on the reference
    /// geometry, so they see what it set.
    pub fn add_modifier(&mut self, mut modifier: Box<dyn Modifier>) -> Result<(), EpivmError> {
        modifier.setup(&mut self.population)?;
        let (population, system) = (&mut self.population, &mut self.system);
        self.lifecycle
            .setup(population, system, &self.state.positions)?;
        self.modifiers.push(modifier);
        Ok(())
    }
}

enum RunError {
    Diverged(Diagnosis),
    /// Stopped at the halt step, as if killed.
    Halted,
    Fatal(EpivmError),
}

impl From<Diagnosis> for RunError {
    fn from(d: Diagnosis) -> Self {
        RunError::Diverged(d)
    }
}
impl From<EpivmError> for RunError {
    fn from(e: EpivmError) -> Self {
        RunError::Fatal(e)
    }
}

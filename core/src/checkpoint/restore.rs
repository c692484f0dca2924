//! Taking a checkpoint of a [`Simulation`] and resuming one from it.

use std::path::Path;

use super::{check_scene, fingerprint, read_checkpoint, write_checkpoint, Checkpoint, FORMAT};
use crate::error::{ConfigError, EpivmError};
use crate::lifecycle::Lifecycle;
use crate::lineage::Lineage;
use crate::mesh::{Mesh, MeshIndex};
use crate::population::CellProperties;
use crate::scene::Scene;
use crate::simulation::{Resumed, Simulation};
use crate::solver::StepReport;

impl Simulation {
    /// The checkpoint of the run as it stands after a step (`last` is that step's report).
    pub fn checkpoint(&self, last: &StepReport) -> Checkpoint {
        Checkpoint {
            format: FORMAT,
            epivm_version: env!("CARGO_PKG_VERSION").to_owned(),
            scene: fingerprint(&self.scene),
            step: self.state.step,
            time: self.state.time,
            time_carry: self.state.time_carry,
            positions: self.state.positions.clone(),
            mesh: self.population.mesh.save(),
            properties: self.population.properties.save(),
            lineage: self.population.lineage.save(),
            lifecycle: self.lifecycle.save(),
            last: last.clone(),
            iterations: self.iterations,
            gradient_evaluations: self.system.gradient_evaluations,
            solver: self.solver.save_state(),
            modifiers: self.modifiers.iter().map(|m| m.save_state()).collect(),
            writers: self.writers.iter().map(|w| w.writer.save_state()).collect(),
            stages: self.stages,
            area_watch: self.area_watch.as_ref().map(|w| w.save()),
        }
    }

    pub(crate) fn write_checkpoint(&self, dir: &Path, last: &StepReport) -> Result<(), EpivmError> {
        write_checkpoint(dir, &self.checkpoint(last))
    }

    /// Builds `scene` and restores the checkpoint in `dir` over it (`field` names the flag that
    /// gave the folder, for errors): running it continues the checkpointed run after its step
    /// and ends as the uninterrupted run would, bitwise. Refused: no checkpoint, another
    /// scene's checkpoint, a damaged one.
    pub fn resume(scene: Scene, dir: &Path, field: &str) -> Result<Self, EpivmError> {
        let checkpoint = read_checkpoint(dir, field)?;
        check_scene(&checkpoint, &scene, field)?;
        let mut simulation = Simulation::build(scene)?;
        simulation.restore(checkpoint).map_err(|why| {
            ConfigError::new(field, format!("cannot restore the checkpoint: {why}"))
        })?;
        Ok(simulation)
    }

    fn restore(&mut self, c: Checkpoint) -> Result<(), String> {
        let lengths = |what: &str, saved: usize, built: usize| {
            (saved == built).then_some(()).ok_or(format!(
                "it has {saved} {what}, the scene builds {built} (another version?)"
            ))
        };
        lengths("modifier states", c.modifiers.len(), self.modifiers.len())?;
        lengths("writer states", c.writers.len(), self.writers.len())?;
        let population = &mut self.population;
        population.mesh = Mesh::restore(c.mesh)?;
        population.properties = CellProperties::restore(c.properties);
        population.lineage = Lineage::restore(c.lineage);
        let index = MeshIndex::build(&population.mesh);
        lengths("positions", c.positions.len(), index.vertex_count())?;
        self.system.set_index(index);
        self.lifecycle = Lifecycle::restore(c.lifecycle).with_seed(self.scene.seed);
        self.state.positions = c.positions;
        self.state.step = c.step;
        self.state.time = c.time;
        self.state.time_carry = c.time_carry;
        (self.lifecycle)
            .setup(population, &mut self.system, &self.state.positions)
            .map_err(|e| format!("set-up on the restored population: {e}"))?;
        (self.solver)
            .restore_state(&mut self.system, &mut self.state, c.solver)
            .map_err(|e| format!("solver `{}`: {e}", self.solver.name()))?;
        // Measuring the state again is not an evaluation of the run being continued.
        self.system.gradient_evaluations = c.gradient_evaluations;
        for (m, state) in self.modifiers.iter_mut().zip(c.modifiers) {
            m.restore_state(state)
                .map_err(|e| format!("modifier `{}`: {e}", m.name()))?;
        }
        self.iterations = c.iterations;
        self.stages = c.stages;
        if let (Some(watch), Some(saved)) = (&mut self.area_watch, c.area_watch) {
            watch.restore(saved);
        }
        self.resumed = Some(Resumed {
            last: c.last,
            writers: c.writers,
        });
        Ok(())
    }
}

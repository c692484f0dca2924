//! The relaxation loop of a run: solver steps, the modifiers' hooks and population changes,
//! the stopping rule, frames and checkpoints.

use std::path::Path;

use super::{Progress, RunError, Simulation};
use crate::error::Diagnosis;
use crate::lifecycle::Run;
use crate::modifier::StepContext;
use crate::scene::Dynamics;
use crate::solver::StepReport;

impl Simulation {
    /// Steps until the stopping rule is met, `max_steps` or `max_time` is reached, the
    /// population reaches `max_cells`, or a halt is asked for; `last` and `converged` say where
    /// it ended.
    pub(super) fn relax(
        &mut self,
        last: &mut StepReport,
        converged: &mut bool,
        output_dir: &Path,
        progress: &mut impl FnMut(&Progress),
    ) -> Result<(), RunError> {
        // A resumed run starts where its checkpoint was taken: restored, measured, written.
        if self.resumed.take().is_none() {
            self.system.restore(&mut self.state.positions, 0)?;
            *last = self.solver.initialize(&mut self.system, &mut self.state)?;
            if let Some(watch) = &mut self.area_watch {
                // Opens the first window at the start when `start_time` is 0.
                let (index, x) = (&self.system.index, &self.state.positions);
                watch.converged(index, x, self.state.step, self.state.time);
            }
            self.write_frame(false)?;
        }
        let max_time = self.stop.max_time;
        let before_max_time = |time: f64| max_time.is_none_or(|t| time < t * (1.0 - 1e-12));
        while !*converged
            && self.state.step < self.stop.max_steps
            && before_max_time(self.state.time)
        {
            let previous_energy = last.energy;
            *last = self.solver.step(&mut self.system, &mut self.state)?;
            self.state.step += 1;
            self.iterations += last.iterations;
            if !last.energy.is_finite() || !last.max_force.is_finite() {
                return Err(Diagnosis::NonFinite {
                    what: "energy or force",
                    step: self.state.step,
                }
                .into());
            }
            let context = StepContext {
                step: self.state.step,
                time: self.state.time,
                population: &self.population,
                index: &self.system.index,
                positions: &self.state.positions,
            };
            for m in &mut self.modifiers {
                m.after_step(&context)?;
            }
            let relaxed = last.max_force < self.stop.max_force
                || (self.stop.energy_change)
                    .is_some_and(|de| (last.energy - previous_energy).abs() < de);
            let increment = match self.scene.dynamics {
                Dynamics::Overdamped => None,
                Dynamics::QuasiStatic { increment } => Some(increment),
            };
            let run = Run {
                population: &mut self.population,
                system: &mut self.system,
                state: &mut self.state,
                solver: self.solver.as_mut(),
            };
            let changed = match increment {
                None => self.lifecycle.update_population(&mut self.modifiers, run)?,
                Some(increment) if relaxed => {
                    self.stages += 1;
                    let clock = self.stages as f64 * increment;
                    (self.lifecycle).update_population_at(&mut self.modifiers, run, clock)?
                }
                Some(_) => None,
            };
            if let Some(report) = &changed {
                *last = report.clone();
            }
            progress(&Progress {
                step: self.state.step,
                max_steps: self.stop.max_steps,
                energy: last.energy,
                max_force: last.max_force,
                dt: last.dt,
                events: (self.lifecycle.events().iter())
                    .map(|(kind, record)| (kind.clone(), record.count))
                    .collect(),
            });
            let step = self.state.step;
            let clock = increment.map_or(self.state.time, |i| self.stages as f64 * i);
            let pending = self.modifiers.iter().any(|m| m.pending(step, clock));
            let time = self.state.time;
            let areas_settled = match &mut self.area_watch {
                Some(watch) if changed.is_some() => {
                    watch.restart();
                    false
                }
                Some(watch) => {
                    watch.converged(&self.system.index, &self.state.positions, step, time)
                }
                None => false,
            };
            *converged = !pending
                && (last.max_force < self.stop.max_force
                    || changed.is_none()
                        && self
                            .stop
                            .energy_change
                            .is_some_and(|de| (last.energy - previous_energy).abs() < de)
                    || areas_settled);
            let grown = (self.stop.max_cells).is_some_and(|n| self.population.cell_count() >= n);
            if grown {
                break;
            }
            if !*converged && self.writers.iter().any(|w| w.every > 0) {
                self.population_from_state();
                self.write_frame(false)?;
            }
            let every = self.scene.checkpoint.as_ref().map(|c| c.every);
            if !*converged && every.is_some_and(|n| self.state.step % n == 0) {
                self.write_checkpoint(output_dir, last)?;
            }
            if self.halt_after == Some(self.state.step) {
                return Err(RunError::Halted);
            }
        }
        Ok(())
    }
}

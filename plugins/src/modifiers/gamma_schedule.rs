//! `gamma_schedule`: a surface tension (Γa by default) of a patch of cells follows a piecewise
//! linear schedule in steps or in time, set between solver steps through the population hook.
//!
//! The schedule is a list of knots (at, value), `at` strictly increasing: between two knots the
//! tension is interpolated linearly, before the first and after the last it is constant, and two
//! knots with one value make a plateau. The value at the start (step 0, time 0) is set in
//! `setup`, before the forces read it; after each step k the value at k (or at the time reached)
//! is set when it differs from the one in force, and the run re-sets-up its forces and resets
//! its solver, so step k + 1 relaxes with the new tension. The run does not stop on convergence
//! before the last knot.
//!
//! The patch is fixed at set-up: the cells listed in `cells` (dense indices of the generated
//! mesh), or those whose vertex mean lies within `radius` of `centre`, or every cell when
//! neither is given. It is kept by cell handle, so it survives topology changes; cells created
//! later are not in it.

use epivm_core::checkpoint::{handle_bits, handle_from_bits, load_value, save_value};
use epivm_core::geometry::cell_vertex_mean;
use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::Deserialize;

use crate::vertex_model::properties::{GAMMA_APICAL, GAMMA_BASAL, GAMMA_LATERAL};

/// The parameters of `gamma_schedule`, as written in a scene.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ScheduleParams {
    /// The scheduled tension: gamma_apical, gamma_basal or gamma_lateral.
    #[serde(default = "apical")]
    pub property: String,
    /// Dense indices of the generated mesh's patch cells (empty: no list).
    #[serde(default)]
    pub cells: Vec<u64>,
    /// Centre of the disc patch.
    #[serde(default)]
    pub centre: [f64; 3],
    /// Radius of the disc patch (cells by vertex mean); 0: no disc.
    #[serde(default)]
    pub radius: f64,
    /// (at, value) knots of the piecewise linear schedule, `at` strictly increasing.
    #[schemars(example = vec![(0.0, 1.0), (100.0, 1.5)])]
    pub knots: Vec<(f64, f64)>,
    /// What `at` counts: "steps" or "time".
    #[serde(default = "steps")]
    pub clock: String,
}

fn apical() -> String {
    GAMMA_APICAL.to_owned()
}
fn steps() -> String {
    "steps".to_owned()
}

/// Which cells the schedule applies to.
#[derive(Debug, Clone, PartialEq)]
pub enum Patch {
    /// Every cell of the generated mesh.
    All,
    /// These dense indices of the generated mesh.
    Cells(Vec<usize>),
    /// The cells whose vertex mean lies within `radius` of `centre`.
    Disc {
        /// Centre of the disc (a ball, in 3D).
        centre: Vector3<f64>,
        /// Its radius.
        radius: f64,
    },
}

/// What the schedule's `at` counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clock {
    /// Completed steps.
    Steps,
    /// Simulated time (iterations for pure minimisers).
    Time,
}

/// A tension schedule on a patch of cells.
#[derive(Debug, Clone)]
pub struct GammaSchedule {
    property: &'static str,
    patch: Patch,
    knots: Vec<(f64, f64)>,
    clock: Clock,
    cells: Vec<CellHandle>,
    applied: f64,
}

impl GammaSchedule {
    /// A schedule of `property` (`gamma_apical`, `gamma_basal` or `gamma_lateral`) on `patch`;
    /// `knots` must be non-empty with strictly increasing `at` and positive finite values.
    pub fn new(property: &'static str, patch: Patch, knots: Vec<(f64, f64)>, clock: Clock) -> Self {
        Self {
            property,
            patch,
            knots,
            clock,
            cells: Vec::new(),
            applied: f64::NAN,
        }
    }

    /// The scheduled value at `at` (a step count or a time).
    pub fn value(&self, at: f64) -> f64 {
        let k = &self.knots;
        let after = k.partition_point(|&(t, _)| t <= at);
        match after {
            0 => k[0].1,
            n if n == k.len() => k[n - 1].1,
            n => {
                let ((t0, v0), (t1, v1)) = (k[n - 1], k[n]);
                v0 + (v1 - v0) * (at - t0) / (t1 - t0)
            }
        }
    }

    /// The cells of the patch (after set-up).
    pub fn cells(&self) -> &[CellHandle] {
        &self.cells
    }

    fn clock_at(&self, step: usize, time: f64) -> f64 {
        match self.clock {
            Clock::Steps => step as f64,
            Clock::Time => time,
        }
    }

    fn set(&mut self, properties: &mut CellProperties, value: f64) {
        for &c in &self.cells {
            properties.set(self.property, c, value);
        }
        self.applied = value;
    }
}

impl Modifier for GammaSchedule {
    fn setup(&mut self, population: &mut Population) -> Result<(), ConfigError> {
        let index = MeshIndex::build(&population.mesh);
        let x = index.gather_positions(&population.mesh);
        let field = "modifiers.gamma_schedule.params";
        self.cells = match &self.patch {
            Patch::All => index.cell_handles.clone(),
            Patch::Cells(list) => list
                .iter()
                .map(|&c| {
                    index.cell_handles.get(c).copied().ok_or_else(|| {
                        ConfigError::new(
                            format!("{field}.cells"),
                            format!("cell {c} does not exist ({} cells)", index.cell_count()),
                        )
                    })
                })
                .collect::<Result<_, _>>()?,
            Patch::Disc { centre, radius } => (0..index.cell_count())
                .filter(|&c| (cell_vertex_mean(&index, &x, c) - centre).norm() <= *radius)
                .map(|c| index.cell_handles[c])
                .collect(),
        };
        if self.cells.is_empty() {
            return Err(ConfigError::new(
                format!("{field}.radius"),
                "the disc contains no cell centre",
            ));
        }
        let start = self.value(0.0);
        self.set(&mut population.properties, start);
        Ok(())
    }

    fn update_population(&mut self, context: &mut PopulationContext) -> Result<Changes, Diagnosis> {
        let value = self.value(self.clock_at(context.step, context.time));
        if value.to_bits() == self.applied.to_bits() {
            return Ok(Changes::none());
        }
        self.cells.retain(|&c| context.topology().cell(c).is_some());
        self.set(context.properties_mut(), value);
        Ok(Changes {
            properties: true,
            ..Changes::none()
        })
    }

    fn pending(&self, step: usize, time: f64) -> bool {
        let last = self.knots.last().map_or(0.0, |k| k.0);
        self.clock_at(step, time) < last
    }

    fn save_state(&self) -> serde_json::Value {
        let cells = self.cells.iter().map(handle_bits).collect();
        save_value(&SavedSchedule {
            applied: self.applied,
            cells,
        })
    }

    fn restore_state(&mut self, saved: serde_json::Value) -> Result<(), String> {
        let saved: SavedSchedule = load_value(saved)?;
        self.applied = saved.applied;
        self.cells = saved.cells.into_iter().map(handle_from_bits).collect();
        Ok(())
    }
}

/// What the schedule keeps between steps (checkpoints): the value it applied last and its
/// cells (those removed since set-up are gone).
#[derive(serde::Serialize, serde::Deserialize)]
struct SavedSchedule {
    #[serde(with = "epivm_core::checkpoint::exact")]
    applied: f64,
    cells: Vec<u64>,
}

impl FromParams for GammaSchedule {
    type Params = ScheduleParams;
    fn from_params(p: ScheduleParams, at: &Params) -> Result<Self, ConfigError> {
        let property = match p.property.as_str() {
            GAMMA_APICAL => GAMMA_APICAL,
            GAMMA_BASAL => GAMMA_BASAL,
            GAMMA_LATERAL => GAMMA_LATERAL,
            other => {
                return Err(at.error(
                    "property",
                    format!("`{other}`: must be gamma_apical, gamma_basal or gamma_lateral"),
                ))
            }
        };
        let clock = match p.clock.as_str() {
            "steps" => Clock::Steps,
            "time" => Clock::Time,
            other => {
                return Err(at.error("clock", format!("`{other}`: must be \"steps\" or \"time\"")))
            }
        };
        if p.knots.is_empty() {
            return Err(at.error("knots", "needs at least one (at, value) knot"));
        }
        for (i, &(when, value)) in p.knots.iter().enumerate() {
            at.require_non_negative(&format!("knots[{i}].at"), when)?;
            at.require_positive(&format!("knots[{i}].value"), value)?;
            if i > 0 && when <= p.knots[i - 1].0 {
                return Err(at.error(
                    &format!("knots[{i}].at"),
                    "knots must be in strictly increasing order of `at`",
                ));
            }
        }
        let disc = p.radius != 0.0;
        let patch = match (p.cells.is_empty(), disc) {
            (true, false) => Patch::All,
            (true, true) => {
                let r = p.radius;
                at.require_positive("radius", r)?;
                if !p.centre.iter().all(|c| c.is_finite()) {
                    return Err(at.error("centre", "must be finite"));
                }
                Patch::Disc {
                    centre: Vector3::from(p.centre),
                    radius: r,
                }
            }
            (false, false) => Patch::Cells(p.cells.iter().map(|&c| c as usize).collect()),
            (false, true) => {
                return Err(at.error(
                    "cells",
                    "give `cells` or a disc (`centre`, `radius`), not both",
                ))
            }
        };
        Ok(GammaSchedule::new(property, patch, p.knots, clock))
    }
}

epivm_core::register!(Modifier, GammaSchedule, "gamma_schedule", "piecewise linear schedule (in steps or time) of gamma_apical (or gamma_basal / gamma_lateral) on a patch of cells: a list, a disc, or all");

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generators::hex_plate::HexPlate;

    fn schedule(knots: &[(f64, f64)], patch: Patch) -> GammaSchedule {
        GammaSchedule::new(GAMMA_APICAL, patch, knots.to_vec(), Clock::Steps)
    }

    #[test]
    fn the_schedule_is_piecewise_linear_and_constant_outside_its_knots() {
        let s = schedule(&[(10.0, 1.0), (20.0, 2.0), (30.0, 2.0)], Patch::All);
        for (at, expected) in [
            (0.0, 1.0),
            (10.0, 1.0),
            (15.0, 1.5),
            (20.0, 2.0),
            (25.0, 2.0),
            (99.0, 2.0),
        ] {
            assert_eq!(s.value(at), expected, "at {at}");
        }
        assert!(s.pending(29, 0.0) && !s.pending(30, 0.0));
    }

    #[test]
    fn setup_sets_the_start_value_on_the_disc_and_the_hook_reports_each_new_value_once() {
        let mut population = HexPlate::new(5, 5, 1.0).generate(0).unwrap();
        let index = MeshIndex::build(&population.mesh);
        let x = index.gather_positions(&population.mesh);
        let centre = cell_vertex_mean(&index, &x, 12);
        let patch = Patch::Disc {
            centre,
            radius: 0.5,
        };
        let mut s = schedule(&[(0.0, 1.2), (2.0, 1.6)], patch);
        s.setup(&mut population).unwrap();
        assert_eq!(
            s.cells(),
            &[index.cell_handles[12]],
            "the disc holds one cell centre"
        );
        let gamma =
            |p: &Population, c: usize| p.properties.get(GAMMA_APICAL, index.cell_handles[c]);
        assert_eq!(
            (gamma(&population, 12), gamma(&population, 11)),
            (Some(1.2), Some(1.0))
        );
        let mut at = |population: &mut Population, step: usize| {
            let mut context = PopulationContext::new(step, 0.0, population, &index, &x, false);
            let changes = s.update_population(&mut context).unwrap();
            assert!(
                !context.is_synced(),
                "a property schedule needs no positions"
            );
            changes
        };
        assert_eq!(
            at(&mut population, 0),
            Changes::none(),
            "the start value is in force"
        );
        let changed = at(&mut population, 1);
        assert!(changed.properties && !changed.positions && !changed.topology);
        assert_eq!(gamma(&population, 12), Some(1.4));
        assert!(at(&mut population, 2).properties);
        assert_eq!(
            at(&mut population, 3),
            Changes::none(),
            "plateau after the last knot"
        );
        assert_eq!(gamma(&population, 12), Some(1.6));
    }

    #[test]
    fn bad_schedules_are_refused_naming_the_field() {
        let error = |text: &str| {
            let value: ron::Value = ron::from_str(text).unwrap();
            let params = Params::new(value, "modifiers[0].params");
            epivm_core::registry::build::<dyn Modifier>("gamma_schedule", &params, "name")
                .err()
                .unwrap()
                .to_string()
        };
        assert!(error("(knots: [])").contains("modifiers[0].params.knots"));
        assert!(error("(knots: [(5, 1.0), (5, 2.0)])").contains("knots[1].at"));
        assert!(error("(knots: [(0, -1.0)])").contains("knots[0].value"));
        assert!(error("(knots: [(0, 1.0)], property: \"target_volume\")").contains("property"));
        assert!(error("(knots: [(0, 1.0)], clock: \"hours\")").contains("clock"));
        assert!(error("(knots: [(0, 1.0)], cells: [1], radius: 2.0)").contains("cells"));
    }
}

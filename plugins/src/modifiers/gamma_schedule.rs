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

use epivm_core::geometry::cell_vertex_mean;
use epivm_core::prelude::*;
use serde::Deserialize;

use crate::vertex_model::properties::{GAMMA_APICAL, GAMMA_BASAL, GAMMA_LATERAL};

/// The parameters as written in a scene.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScheduleParams {
    #[serde(default = "apical")]
    property: String,
    #[serde(default)]
    cells: Vec<usize>,
    #[serde(default)]
    centre: [f64; 3],
    #[serde(default)]
    radius: f64,
    knots: Vec<(f64, f64)>,
    #[serde(default = "steps")]
    clock: String,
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
    fn name(&self) -> &str {
        "gamma_schedule"
    }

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
}

fn build(params: &Params) -> Result<Box<dyn Modifier>, ConfigError> {
    let p: ScheduleParams = params.parse()?;
    let property = match p.property.as_str() {
        GAMMA_APICAL => GAMMA_APICAL,
        GAMMA_BASAL => GAMMA_BASAL,
        GAMMA_LATERAL => GAMMA_LATERAL,
        other => {
            return Err(params.error(
                "property",
                format!("`{other}`: must be gamma_apical, gamma_basal or gamma_lateral"),
            ))
        }
    };
    let clock = match p.clock.as_str() {
        "steps" => Clock::Steps,
        "time" => Clock::Time,
        other => {
            return Err(params.error("clock", format!("`{other}`: must be \"steps\" or \"time\"")))
        }
    };
    if p.knots.is_empty() {
        return Err(params.error("knots", "needs at least one (at, value) knot"));
    }
    for (i, &(at, value)) in p.knots.iter().enumerate() {
        params.require_non_negative(&format!("knots[{i}].at"), at)?;
        params.require_positive(&format!("knots[{i}].value"), value)?;
        if i > 0 && at <= p.knots[i - 1].0 {
            return Err(params.error(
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
            params.require_positive("radius", r)?;
            if !p.centre.iter().all(|c| c.is_finite()) {
                return Err(params.error("centre", "must be finite"));
            }
            Patch::Disc {
                centre: Vector3::from(p.centre),
                radius: r,
            }
        }
        (false, false) => Patch::Cells(p.cells),
        (false, true) => {
            return Err(params.error(
                "cells",
                "give `cells` or a disc (`centre`, `radius`), not both",
            ))
        }
    };
    Ok(Box::new(GammaSchedule::new(
        property, patch, p.knots, clock,
    )))
}

inventory::submit! {
    Plugin::<dyn Modifier> {
        name: "gamma_schedule",
        description: "piecewise linear schedule (in steps or time) of gamma_apical (or gamma_basal / gamma_lateral) on a patch of cells: a list, a disc, or all",
        params: &[
            ParamSpec { name: "property", kind: "string", default: Some("\"gamma_apical\""), description: "gamma_apical, gamma_basal or gamma_lateral" },
            ParamSpec { name: "cells", kind: "[u32]", default: Some("[]"), description: "dense indices of the generated mesh's patch cells" },
            ParamSpec { name: "centre", kind: "[f64; 3]", default: Some("(0, 0, 0)"), description: "centre of the disc patch" },
            ParamSpec { name: "radius", kind: "f64", default: Some("0"), description: "radius of the disc patch (cells by vertex mean); 0: no disc" },
            ParamSpec { name: "knots", kind: "[(f64, f64)]", default: None, description: "(at, value) knots of the piecewise linear schedule, at strictly increasing" },
            ParamSpec { name: "clock", kind: "string", default: Some("\"steps\""), description: "what `at` counts: \"steps\" or \"time\"" },
        ],
        build,
    }
}

use epivm_core::inventory;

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
            build(&Params::new(value, "modifiers[0].params"))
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

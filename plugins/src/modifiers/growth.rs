//! `growth`: target volumes that grow with time, linearly or exponentially, for every cell or a
//! selection, with seeded noise on each cell's rate.
//!
//! A cell's target volume is a closed form of its birth volume V_b and its age τ = t − t_b on
//! the processes' clock (solver time in overdamped dynamics, stages × increment in quasi-static
//! ones; growth stops at `end_time`):
//!
//! - linear: V0 = V_b + r_c τ,
//! - exponential: V0 = V_b · exp(r_c τ),
//!
//! with r_c = `rate` · (1 + `rate_noise` · u_c), u_c uniform in [−1, 1] drawn from
//! (seed, stable cell id) alone. Birth time and volume are cell properties (`birth_time`,
//! `birth_volume`: set here at set-up for generated cells, by `cell_division` for daughters), so
//! the modifier keeps no state: a checkpoint of the population is a checkpoint of the growth.
//! After each update the run re-sets-up the volume constraint and restores every cell to its new
//! target exactly (to the constraint's tolerance).
//!
//! Selection: `cells` lists stable ids of generated cells (empty: all cells); the selected cells
//! get the property `growing` = 1 at set-up, which daughters inherit.

use epivm_core::prelude::*;
use epivm_core::rng::SplitMix64;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::vertex_model::properties::{BIRTH_TIME, BIRTH_VOLUME, GROWING, TARGET_VOLUME};

/// How target volumes grow with age.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "lowercase")]
// Variants without doc comments: schemars then lists the names as a plain string enum.
pub enum GrowthLaw {
    // V0 = V_b + r τ.
    Linear,
    // V0 = V_b exp(r τ).
    Exponential,
}

/// The parameters of `growth`.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GrowthParams {
    /// "linear" (rate in volume per unit time) or "exponential" (rate per unit time).
    #[serde(deserialize_with = "epivm_core::params::named")]
    #[schemars(example = &"exponential")]
    pub law: GrowthLaw,
    /// The growth rate r (non-negative).
    #[schemars(example = 0.05)]
    pub rate: f64,
    /// Relative half-width of each cell's uniform rate noise, in [0, 1) (0: none).
    #[serde(default)]
    pub rate_noise: f64,
    /// Stable ids of the generated cells that grow, and their descendants (empty: all cells).
    #[serde(default)]
    pub cells: Vec<u32>,
    /// No growth after this time; the run does not stop on convergence before it (absent: growth
    /// never ends, and the run stops at the stopping rule's `max_cells` or `max_steps`).
    #[serde(default)]
    pub end_time: Option<f64>,
}

/// Target volumes growing with time (see the module documentation).
#[derive(Debug, Clone)]
pub struct Growth {
    law: GrowthLaw,
    rate: f64,
    rate_noise: f64,
    cells: Vec<u32>,
    end_time: Option<f64>,
}

impl Growth {
    /// Every cell grows by `law` at `rate`, no noise, no end.
    pub fn new(law: GrowthLaw, rate: f64) -> Self {
        Self {
            law,
            rate,
            rate_noise: 0.0,
            cells: Vec::new(),
            end_time: None,
        }
    }

    /// The rate of the cell with stable id `id` under `seed`.
    pub fn rate_of(&self, seed: u64, id: u32) -> f64 {
        if self.rate_noise == 0.0 {
            return self.rate;
        }
        // A stream of its own: keyed on a tag so it differs from division's draws.
        let u = SplitMix64::keyed(&[seed, 0x6772_6f77, u64::from(id)]).symmetric(1.0);
        self.rate * (1.0 + self.rate_noise * u)
    }

    /// The target volume of a cell born at `birth_time` with `birth_volume`, at `time`.
    pub fn target(&self, rate: f64, birth_volume: f64, birth_time: f64, time: f64) -> f64 {
        let time = self.end_time.map_or(time, |end| time.min(end));
        let age = (time - birth_time).max(0.0);
        match self.law {
            GrowthLaw::Linear => birth_volume + rate * age,
            GrowthLaw::Exponential => birth_volume * (rate * age).exp(),
        }
    }
}

impl Modifier for Growth {
    fn setup(&mut self, population: &mut Population) -> Result<(), ConfigError> {
        let cells: Vec<CellHandle> = population.mesh.cells().map(|(c, _)| c).collect();
        for c in cells {
            let properties = &mut population.properties;
            if properties.get(BIRTH_VOLUME, c).is_none() {
                let target = properties.get(TARGET_VOLUME, c).unwrap_or(1.0);
                properties.set(BIRTH_VOLUME, c, target);
            }
            if properties.get(BIRTH_TIME, c).is_none() {
                properties.set(BIRTH_TIME, c, 0.0);
            }
            let id = population.lineage.record(c).map(|r| r.id);
            if id.is_some_and(|id| self.cells.contains(&id)) {
                population.properties.set(GROWING, c, 1.0);
            }
        }
        Ok(())
    }

    fn update_population(&mut self, context: &mut PopulationContext) -> Result<Changes, Diagnosis> {
        let (time, seed) = (context.time, context.seed());
        let selected = !self.cells.is_empty();
        let mut updates = Vec::new();
        for &c in &context.index().cell_handles {
            let properties = context.properties();
            if selected && properties.get(GROWING, c) != Some(1.0) {
                continue;
            }
            let id = context.lineage().record(c).map_or(0, |r| r.id);
            let birth_volume = properties.get(BIRTH_VOLUME, c).unwrap_or(1.0);
            let birth_time = properties.get(BIRTH_TIME, c).unwrap_or(0.0);
            let target = self.target(self.rate_of(seed, id), birth_volume, birth_time, time);
            if properties.get(TARGET_VOLUME, c) != Some(target) {
                updates.push((c, target));
            }
        }
        let mut changes = Changes::none();
        changes.properties = !updates.is_empty();
        for (c, target) in updates {
            context.properties_mut().set(TARGET_VOLUME, c, target);
        }
        Ok(changes)
    }

    fn pending(&self, _step: usize, time: f64) -> bool {
        // A tissue that keeps growing never settles: the run ends at `max_cells` or `max_steps`.
        self.end_time.is_none_or(|end| time < end)
    }
}

impl FromParams for Growth {
    type Params = GrowthParams;
    fn from_params(p: GrowthParams, params: &Params) -> Result<Self, ConfigError> {
        params.require_non_negative("rate", p.rate)?;
        if !(0.0..1.0).contains(&p.rate_noise) {
            return Err(params.error("rate_noise", "must be in [0, 1)"));
        }
        if let Some(end) = p.end_time {
            params.require_non_negative("end_time", end)?;
        }
        Ok(Self {
            law: p.law,
            rate: p.rate,
            rate_noise: p.rate_noise,
            cells: p.cells,
            end_time: p.end_time,
        })
    }
}

epivm_core::register!(Modifier, Growth, "growth", "target volumes growing with time (linear or exponential, per cell or a selection, seeded rate noise); the volume constraint follows them exactly");

//! `cell_division`: between steps, every cell that meets the criterion divides
//! (`epivm_core::mesh::divide_cell`) by a plane through its centre that contains its local
//! apico-basal axis.
//!
//! Criterion: `volume` (its target volume has reached `volume`) or `age` (its age on the
//! processes' clock, t − `birth_time`, has reached `age`). Orientation of the daughters' axis
//! (the plane's normal; see `epivm_core::mesh::division_plane`): `random` (an angle about the
//! apico-basal axis drawn from (seed, step, stable cell id) alone, so the modifier keeps no
//! state), `long_axis` (across the long axis of the apical face, Hertwig's rule) or `direction`
//! (a given vector, its apico-basal part removed).
//!
//! Each daughter inherits every property of its mother, gets half her volume at the split as
//! target volume (the two targets add up to her volume exactly; the constraint holds it at her
//! target to its tolerance), `birth_volume` = that half and `birth_time` = now; both get
//! new stable ids whose parent is the mother's. Cells divide in stable-id order (never hash
//! order). Events: `division`, and `division_refused` for a cell whose plane does not cut its
//! apical face in two edges (it is tried again after the next step).

use epivm_core::mesh::division_plane::direction_at_angle;
use epivm_core::mesh::{
    apical_long_axis, apico_basal_axis, cell_sides, cell_volume_of, divide_cell, division_plane,
};
use epivm_core::prelude::*;
use epivm_core::rng::SplitMix64;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::vertex_model::properties::{BIRTH_TIME, BIRTH_VOLUME, TARGET_VOLUME};

/// When a cell divides.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
// Variants without doc comments: schemars then lists the names as a plain string enum.
pub enum Criterion {
    // Target volume at least `volume`.
    #[default]
    Volume,
    // Age at least `age`.
    Age,
}

/// How the division plane is oriented about the apico-basal axis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
// Variants without doc comments: schemars then lists the names as a plain string enum.
pub enum Orientation {
    // A seeded random angle.
    #[default]
    Random,
    // Across the apical face's long axis.
    LongAxis,
    // The daughters along `direction`.
    Direction,
}

/// The parameters of `cell_division`.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct DivisionParams {
    /// "volume" or "age".
    #[serde(deserialize_with = "epivm_core::params::named")]
    criterion: Criterion,
    /// Target volume at which a cell divides (criterion "volume").
    volume: f64,
    /// Age at which a cell divides (criterion "age"), on the processes' clock.
    age: f64,
    /// "random", "long_axis" or "direction".
    #[serde(deserialize_with = "epivm_core::params::named")]
    orientation: Orientation,
    /// The daughters' direction (orientation "direction").
    direction: [f64; 3],
    /// A cell with more lateral sides than this divides early, across its apical long axis,
    /// once its target volume reaches `min_volume` (0: off). A regularisation against
    /// many-sided cells on a free boundary, where T1s are refused and sides accumulate.
    max_sides: usize,
    /// The smallest target volume at which a cell with more than `max_sides` sides divides.
    min_volume: f64,
}

impl Default for DivisionParams {
    fn default() -> Self {
        Self {
            criterion: Criterion::Volume,
            volume: 2.0,
            age: 1.0,
            orientation: Orientation::Random,
            direction: [1.0, 0.0, 0.0],
            max_sides: 0,
            min_volume: 1.0,
        }
    }
}

/// Divides cells that meet the criterion between steps (see the module documentation).
#[derive(Debug, Clone)]
pub struct CellDivision {
    criterion: Criterion,
    threshold: f64,
    orientation: Orientation,
    direction: Vector3<f64>,
    max_sides: usize,
    min_volume: f64,
}

impl CellDivision {
    /// Cells whose target volume reaches `volume` divide with `orientation`.
    pub fn by_volume(volume: f64, orientation: Orientation) -> Self {
        Self {
            criterion: Criterion::Volume,
            threshold: volume,
            orientation,
            direction: Vector3::x(),
            max_sides: 0,
            min_volume: 1.0,
        }
    }

    /// The same with the given daughters' direction (orientation [`Orientation::Direction`]).
    pub fn with_direction(mut self, direction: Vector3<f64>) -> Self {
        self.orientation = Orientation::Direction;
        self.direction = direction;
        self
    }

    /// The random direction of the cell with stable id `id` at `step` under `seed`, normal to
    /// `axis`.
    pub fn random_direction(seed: u64, step: usize, id: u32, axis: &Vector3<f64>) -> Vector3<f64> {
        let mut rng = SplitMix64::keyed(&[seed, 0x6469_7669, step as u64, u64::from(id)]);
        direction_at_angle(axis, std::f64::consts::PI * rng.uniform())
    }

    /// Whether `cell` (with `sides` lateral faces) divides early by the many-sided rule.
    fn many_sided(&self, properties: &CellProperties, cell: CellHandle, sides: usize) -> bool {
        self.max_sides > 0
            && sides > self.max_sides
            && properties.get(TARGET_VOLUME, cell).unwrap_or(1.0) >= self.min_volume
    }

    fn due(&self, properties: &CellProperties, cell: CellHandle, time: f64) -> bool {
        match self.criterion {
            Criterion::Volume => {
                properties.get(TARGET_VOLUME, cell).unwrap_or(1.0) >= self.threshold
            }
            Criterion::Age => {
                time - properties.get(BIRTH_TIME, cell).unwrap_or(0.0) >= self.threshold
            }
        }
    }
}

impl Modifier for CellDivision {
    fn update_population(&mut self, context: &mut PopulationContext) -> Result<Changes, Diagnosis> {
        let (step, time, seed) = (context.step, context.time, context.seed());
        let sides = cell_sides(context.index());
        let mut due: Vec<(u32, CellHandle, bool)> = (context.index().cell_handles.iter())
            .zip(&sides)
            .filter_map(|(&c, &n)| {
                let many = self.many_sided(context.properties(), c, n);
                (many || self.due(context.properties(), c, time)).then_some((c, many))
            })
            .map(|(c, many)| {
                (
                    context.lineage().record(c).map_or(u32::MAX, |r| r.id),
                    c,
                    many,
                )
            })
            .collect();
        let mut changes = Changes::none();
        if due.is_empty() {
            return Ok(changes);
        }
        due.sort_unstable();
        let population = context.population_mut();
        for (id, cell, many) in due {
            let mesh = &population.mesh;
            let direction = match self.orientation {
                _ if many => apical_long_axis(mesh, cell),
                Orientation::Random => apico_basal_axis(mesh, cell)
                    .map(|axis| Self::random_direction(seed, step, id, &axis)),
                Orientation::LongAxis => apical_long_axis(mesh, cell),
                Orientation::Direction => Some(self.direction),
            };
            let volume = cell_volume_of(mesh, cell).unwrap_or(0.0);
            let divided = direction
                .ok_or(epivm_core::mesh::DivisionRefusal::Malformed(
                    "no apico-basal axis",
                ))
                .and_then(|d| division_plane(mesh, cell, &d))
                .and_then(|plane| divide_cell(&mut population.mesh, cell, &plane));
            let Ok(outcome) = divided else {
                changes.record("division_refused");
                continue;
            };
            let names: Vec<String> = population.properties.names().map(str::to_owned).collect();
            let half = 0.5 * volume;
            let inherited: Vec<(String, f64)> = (names.into_iter())
                .filter_map(|name| Some((name.clone(), population.properties.get(&name, cell)?)))
                .collect();
            for daughter in outcome.daughters {
                for (name, value) in &inherited {
                    population.properties.set(name, daughter, *value);
                }
                let properties = &mut population.properties;
                properties.set(TARGET_VOLUME, daughter, half);
                properties.set(BIRTH_VOLUME, daughter, half);
                properties.set(BIRTH_TIME, daughter, time);
                population.lineage.register(daughter, Some(cell));
            }
            changes.topology = true;
            changes.positions = true;
            changes.record(if many {
                "division_many_sided"
            } else {
                "division"
            });
        }
        Ok(changes)
    }
}

impl FromParams for CellDivision {
    type Params = DivisionParams;
    fn from_params(p: DivisionParams, params: &Params) -> Result<Self, ConfigError> {
        let threshold = match p.criterion {
            Criterion::Volume => {
                params.require_positive("volume", p.volume)?;
                p.volume
            }
            Criterion::Age => {
                params.require_positive("age", p.age)?;
                p.age
            }
        };
        if p.max_sides > 0 {
            params.require_positive("min_volume", p.min_volume)?;
        }
        let direction = Vector3::from(p.direction);
        if p.orientation == Orientation::Direction
            && !(direction.iter().all(|x| x.is_finite()) && direction.norm() > 0.0)
        {
            return Err(params.error("direction", "must be a finite, non-zero vector"));
        }
        Ok(Self {
            criterion: p.criterion,
            threshold,
            orientation: p.orientation,
            direction,
            max_sides: p.max_sides,
            min_volume: p.min_volume,
        })
    }
}

epivm_core::register!(Modifier, CellDivision, "cell_division", "cells divide at a target volume or an age, by a plane through the centre containing the apico-basal axis (random, long-axis or given orientation; optionally many-sided cells early across their long axis); events division and division_refused");

//! `tissue_observables`: what a growth study reports in `summary.json`: the apical polygon-side
//! distribution (final, and averaged over the last `late_fraction` of the samples), the cell
//! count, and for a closed shell its lumen volume and asphericity (the `vtk` writer already
//! writes each cell's `sides`).
//!
//! Samples are taken every `every` steps after a step, or with `every_time` each time the
//! processes' clock passes a multiple of it (kept in memory, and saved in checkpoints: a resumed
//! run averages over the part before the restart too). The clock is the simulated time of
//! overdamped dynamics and stages × increment of quasi-static ones, and a clock sample is taken
//! after the processes ran at that clock (this modifier listed after them), so both dynamics
//! sample the same process times. Sampling by steps weights a quasi-static run's stages by
//! their solver iterations (a stage that takes 200 iterations to relax gets 10 samples at
//! `every: 20`, a quick one none): use `every_time` to compare the two dynamics. Summary keys:
//! `side_fractions` and `side_fractions_late` (objects "3" … "9", "9" meaning 9 or more),
//! `mean_sides`, `final_cells`, `lumen_volume_apical`, `asphericity_final`, `side_samples`.
//!
//! The same distributions of the interior cells only (no lateral face on the free boundary):
//! `interior_side_fractions`, `interior_side_fractions_late`, `interior_cells`. A boundary
//! cell's side count includes its free edges, which the boundary rearrangements set rather than
//! the tissue's own dynamics; studies of proliferating epithelia (Gibson et al. 2006) count
//! interior cells. On a closed shell every cell is interior.

use epivm_core::geometry::enclosed::{asphericity, enclosed_volume, is_closed};
use epivm_core::mesh::neighbours::{on_free_boundary, side_fractions, side_fractions_of, SIDES};
use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::Deserialize;

/// The parameters of `tissue_observables`.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct TissueObservablesParams {
    /// Sample the side distribution every this many steps.
    every: usize,
    /// Instead of `every`: sample each time the processes' clock passes a multiple of this.
    every_time: Option<f64>,
    /// The late average takes the last this fraction of the samples, in (0, 1].
    late_fraction: f64,
}

impl Default for TissueObservablesParams {
    fn default() -> Self {
        Self {
            every: 10,
            every_time: None,
            late_fraction: 0.25,
        }
    }
}

/// When [`TissueObservables`] samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sampling {
    /// After every this many steps.
    Steps(usize),
    /// Each time the processes' clock passes a multiple of this.
    Clock(f64),
}

/// Side distributions over a run (see the module documentation).
#[derive(Debug, Clone)]
pub struct TissueObservables {
    sampling: Sampling,
    /// With [`Sampling::Clock`]: the multiple of the period the next sample waits for.
    next_tick: u64,
    late_fraction: f64,
    /// Each sample: the fractions of all cells, then those of the interior cells.
    samples: Vec<Vec<f64>>,
}

/// One sample: the side fractions of all cells, then of the interior cells (2 × [`SIDES`]).
fn sample(index: &MeshIndex) -> Vec<f64> {
    let boundary = on_free_boundary(index);
    let mut fractions = side_fractions(index).0;
    fractions.extend(side_fractions_of(index, |c| !boundary[c]).0);
    fractions
}

impl TissueObservables {
    /// Samples as `sampling` says, averages the last `late_fraction` of the samples.
    pub fn new(sampling: Sampling, late_fraction: f64) -> Self {
        Self {
            sampling,
            next_tick: 0,
            late_fraction,
            samples: Vec::new(),
        }
    }

    /// The mean side fractions of the last `late_fraction` of the samples: all cells, then the
    /// interior cells.
    pub fn late_average(&self) -> Vec<f64> {
        let n = self.samples.len();
        let late = ((n as f64 * self.late_fraction).ceil() as usize).clamp(1.min(n), n);
        let mut mean = vec![0.0; 2 * SIDES.count()];
        for sample in &self.samples[n - late..] {
            for (m, s) in mean.iter_mut().zip(sample) {
                *m += s / late as f64;
            }
        }
        mean
    }
}

/// What a checkpoint keeps of [`TissueObservables`].
#[derive(serde::Serialize, serde::Deserialize)]
struct SavedSamples {
    samples: Vec<Vec<u64>>,
    next_tick: u64,
}

fn fractions_json(fractions: &[f64]) -> serde_json::Value {
    let map: serde_json::Map<String, serde_json::Value> = SIDES
        .zip(fractions)
        .map(|(n, f)| (n.to_string(), (*f).into()))
        .collect();
    map.into()
}

impl Modifier for TissueObservables {
    fn after_step(&mut self, context: &StepContext) -> Result<(), Diagnosis> {
        if let Sampling::Steps(every) = self.sampling {
            if context.step % every == 0 {
                self.samples.push(sample(context.index));
            }
        }
        Ok(())
    }

    /// With clock sampling: one sample when the clock has passed the next multiple of the
    /// period (one only, however many multiples a quasi-static stage jumps).
    fn update_population(&mut self, context: &mut PopulationContext) -> Result<Changes, Diagnosis> {
        if let Sampling::Clock(period) = self.sampling {
            if context.time >= self.next_tick as f64 * period {
                self.samples.push(sample(context.index()));
                self.next_tick = (context.time / period).floor() as u64 + 1;
            }
        }
        Ok(Changes::none())
    }

    /// The samples so far (each fraction as its bits) and the next clock tick: a resumed run's
    /// late average is the uninterrupted run's.
    fn save_state(&self) -> serde_json::Value {
        let samples: Vec<Vec<u64>> = (self.samples.iter())
            .map(|s| s.iter().map(|f| f.to_bits()).collect())
            .collect();
        epivm_core::checkpoint::save_value(&SavedSamples {
            samples,
            next_tick: self.next_tick,
        })
    }

    fn restore_state(&mut self, saved: serde_json::Value) -> Result<(), String> {
        let saved: SavedSamples = epivm_core::checkpoint::load_value(saved)
            .map_err(|e| format!("{e} (a checkpoint of an older epivm?)"))?;
        self.next_tick = saved.next_tick;
        let bits = saved.samples;
        if let Some(s) = bits.iter().find(|s| s.len() != 2 * SIDES.count()) {
            return Err(format!(
                "a side sample of {} values, expected {} (all cells, then interior cells): a checkpoint of an older epivm",
                s.len(),
                2 * SIDES.count()
            ));
        }
        self.samples = (bits.into_iter())
            .map(|s| s.into_iter().map(f64::from_bits).collect())
            .collect();
        Ok(())
    }

    fn at_end(&mut self, context: &StepContext, summary: &mut Summary) {
        let (index, x) = (context.index, context.positions);
        let (fractions, mean) = side_fractions(index);
        let boundary = on_free_boundary(index);
        let interior = side_fractions_of(index, |c| !boundary[c]).0;
        let late = self.late_average();
        let (late_all, late_interior) = late.split_at(SIDES.count());
        let observables = &mut summary.observables;
        observables.insert("side_fractions".into(), fractions_json(&fractions));
        observables.insert("side_fractions_late".into(), fractions_json(late_all));
        observables.insert("interior_side_fractions".into(), fractions_json(&interior));
        observables.insert(
            "interior_side_fractions_late".into(),
            fractions_json(late_interior),
        );
        let interior_cells = boundary.iter().filter(|b| !**b).count();
        observables.insert("interior_cells".into(), interior_cells.into());
        observables.insert("side_samples".into(), self.samples.len().into());
        observables.insert("mean_sides".into(), mean.into());
        observables.insert("final_cells".into(), index.cell_count().into());
        if is_closed(index) {
            let lumen = enclosed_volume(index, x, FaceKind::Apical);
            observables.insert("lumen_volume_apical".into(), lumen.into());
            observables.insert("asphericity_final".into(), asphericity(index, x).into());
        }
    }
}

impl FromParams for TissueObservables {
    type Params = TissueObservablesParams;
    fn from_params(p: TissueObservablesParams, params: &Params) -> Result<Self, ConfigError> {
        if p.every == 0 {
            return Err(params.error("every", "must be at least 1"));
        }
        if !(p.late_fraction > 0.0 && p.late_fraction <= 1.0) {
            return Err(params.error("late_fraction", "must be in (0, 1]"));
        }
        let sampling = match p.every_time {
            Some(period) => {
                params.require_positive("every_time", period)?;
                Sampling::Clock(period)
            }
            None => Sampling::Steps(p.every),
        };
        Ok(Self::new(sampling, p.late_fraction))
    }
}

epivm_core::register!(Modifier, TissueObservables, "tissue_observables", "growth-study observables in summary.json: apical side distribution (final and late average), cell count, lumen volume and asphericity of shells; cell data sides");

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generators::hex_plate::HexPlate;

    /// On a regular 6 × 6 hexagonal plate the interior cells are the (6 − 2)² = 16 cells off the
    /// rim. Every cell is a hexagon, the 20 rim cells included: a free edge has its lateral face
    /// too, and counts as a side.
    #[test]
    fn the_interior_of_a_regular_plate_is_sixteen_hexagons() {
        let population = HexPlate::new(6, 6, 1.0).generate(0).unwrap();
        let index = MeshIndex::build(&population.mesh);
        let boundary = on_free_boundary(&index);
        assert_eq!(boundary.iter().filter(|b| !**b).count(), 16);
        let (interior, mean) = side_fractions_of(&index, |c| !boundary[c]);
        let hexagons = 6 - *SIDES.start();
        for (i, f) in interior.iter().enumerate() {
            assert_eq!(*f, if i == hexagons { 1.0 } else { 0.0 }, "{interior:?}");
        }
        assert_eq!(mean, 6.0);
        let all = sample(&index);
        assert_eq!(&all[SIDES.count()..], &interior[..]);
        assert_eq!(&all[..SIDES.count()], &interior[..]);
    }
}

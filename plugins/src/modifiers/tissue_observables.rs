//! `tissue_observables`: what a growth study reports in `summary.json`: the apical polygon-side
//! distribution (final, and averaged over the last `late_fraction` of the samples), the cell
//! count, and for a closed shell its lumen volume and asphericity (the `vtk` writer already
//! writes each cell's `sides`).
//!
//! Samples are taken every `every` steps after a step (kept in memory: a resumed run would need
//! them saved to average over a part of the run before the restart). Summary keys:
//! `side_fractions` and `side_fractions_late` (objects "3" … "9", "9" meaning 9 or more),
//! `mean_sides`, `final_cells`, `lumen_volume_apical`, `asphericity_final`, `side_samples`.

use epivm_core::geometry::enclosed::{asphericity, enclosed_volume, is_closed};
use epivm_core::mesh::neighbours::{side_fractions, SIDES};
use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::Deserialize;

/// The parameters of `tissue_observables`.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct TissueObservablesParams {
    /// Sample the side distribution every this many steps.
    every: usize,
    /// The late average takes the last this fraction of the samples, in (0, 1].
    late_fraction: f64,
}

impl Default for TissueObservablesParams {
    fn default() -> Self {
        Self {
            every: 10,
            late_fraction: 0.25,
        }
    }
}

/// Side distributions over a run (see the module documentation).
#[derive(Debug, Clone)]
pub struct TissueObservables {
    every: usize,
    late_fraction: f64,
    samples: Vec<Vec<f64>>,
}

impl TissueObservables {
    /// Samples every `every` steps, averages the last `late_fraction` of them.
    pub fn new(every: usize, late_fraction: f64) -> Self {
        Self {
            every,
            late_fraction,
            samples: Vec::new(),
        }
    }

    /// The mean side fractions of the last `late_fraction` of the samples.
    pub fn late_average(&self) -> Vec<f64> {
        let n = self.samples.len();
        let late = ((n as f64 * self.late_fraction).ceil() as usize).clamp(1.min(n), n);
        let mut mean = vec![0.0; SIDES.count()];
        for sample in &self.samples[n - late..] {
            for (m, s) in mean.iter_mut().zip(sample) {
                *m += s / late as f64;
            }
        }
        mean
    }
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
        if context.step % self.every == 0 {
            self.samples.push(side_fractions(context.index).0);
        }
        Ok(())
    }

    /// The samples so far (each fraction as its bits): a resumed run's late average is the
    /// uninterrupted run's.
    fn save_state(&self) -> serde_json::Value {
        let bits: Vec<Vec<u64>> = (self.samples.iter())
            .map(|s| s.iter().map(|f| f.to_bits()).collect())
            .collect();
        epivm_core::checkpoint::save_value(&bits)
    }

    fn restore_state(&mut self, saved: serde_json::Value) -> Result<(), String> {
        let bits: Vec<Vec<u64>> = epivm_core::checkpoint::load_value(saved)?;
        self.samples = (bits.into_iter())
            .map(|s| s.into_iter().map(f64::from_bits).collect())
            .collect();
        Ok(())
    }

    fn at_end(&mut self, context: &StepContext, summary: &mut Summary) {
        let (index, x) = (context.index, context.positions);
        let (fractions, mean) = side_fractions(index);
        let observables = &mut summary.observables;
        observables.insert("side_fractions".into(), fractions_json(&fractions));
        observables.insert(
            "side_fractions_late".into(),
            fractions_json(&self.late_average()),
        );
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
        Ok(Self::new(p.every, p.late_fraction))
    }
}

epivm_core::register!(Modifier, TissueObservables, "tissue_observables", "growth-study observables in summary.json: apical side distribution (final and late average), cell count, lumen volume and asphericity of shells; cell data sides");

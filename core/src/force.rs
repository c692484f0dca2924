//! Forces: an energy and its gradient, accumulated over all vertices.

use nalgebra::Vector3;

use crate::error::ConfigError;
use crate::mesh::MeshIndex;
use crate::population::Population;

/// The geometry a force or constraint is evaluated on.
#[derive(Clone, Copy)]
pub struct Configuration<'a> {
    pub index: &'a MeshIndex,
    pub positions: &'a [Vector3<f64>],
}

/// A force derived from an energy, F = −∇E (non-conservative loads may report their work potential).
pub trait Force: Send + Sync {
    /// The registered plugin name (also the key in `summary.json`'s `energy_terms`).
    fn name(&self) -> &str;

    /// Reads per-cell parameters from the population; called again after topology changes.
    fn setup(&mut self, _population: &Population, _index: &MeshIndex) -> Result<(), ConfigError> {
        Ok(())
    }

    /// Returns the energy and *adds* its gradient to `gradient` (index order).
    fn energy_and_gradient(&self, config: &Configuration, gradient: &mut [Vector3<f64>]) -> f64;

    /// The energy alone; override when it is much cheaper than the gradient.
    fn energy(&self, config: &Configuration) -> f64 {
        let mut scratch = vec![Vector3::zeros(); config.positions.len()];
        self.energy_and_gradient(config, &mut scratch)
    }

    /// `summary.json` entries at the final state (besides its `energy_terms` entry). Default:
    /// none.
    fn observables(&self, _config: &Configuration) -> Vec<(String, serde_json::Value)> {
        Vec::new()
    }
}

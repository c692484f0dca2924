//! Mesh generators build the initial population.

use crate::error::ConfigError;
use crate::population::Population;

/// Builds an initial population (mesh and per-cell properties).
pub trait Generator: Send + Sync {
    /// The registered plugin name.
    fn name(&self) -> &str;
    /// Builds the population; `seed` drives any random perturbation (same seed, same mesh).
    fn generate(&self, seed: u64) -> Result<Population, ConfigError>;
}

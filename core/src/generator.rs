//! Mesh generators build the initial population.

use crate::error::ConfigError;
use crate::population::Population;
use crate::register::Named;

/// Builds an initial population (mesh and per-cell properties).
pub trait Generator: Named + Send + Sync {
    /// The initial population; `seed` drives any randomness.
    fn generate(&self, seed: u64) -> Result<Population, ConfigError>;
}

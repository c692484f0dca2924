//! The three-dimensional vertex model: surface tensions and exact cell-volume conservation.

/// Tests of the core's constrained Hessian and stability analysis on this model.
mod constrained_hessian;
/// The lumen of a closed shell: a fixed lumen volume (constraint) or a lumen pressure (force).
pub mod lumen;
/// Names of the per-cell properties the model reads.
pub mod properties;
/// Tests of the core's restoration, projection cache and residual-only evaluation on this model.
#[cfg(test)]
mod restore_tests;
/// The Hamiltonian E = Σ_cells (Γa·Aa + Γb·Ab + ½ Σ_lateral Γl·Al).
pub mod surface_tension;
/// Exact per-cell volume conservation.
pub mod volume_constraint;

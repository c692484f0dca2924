//! The continuum reference model: a triangulated elastic shell with harmonic springs and
//! dihedral bending on the Caspar–Klug triangulation (Seung & Nelson, PRA 38, 1005 (1988);
//! Lidmar, Mirny & Nelson, PRE 68, 051910 (2003)), run through the same framework as the 3D
//! vertex model.
//!
//! The closed surface is one cell of the core mesh whose faces are all the triangles (kind
//! `Apical`, every vertex `Side::Apical`, no basal or lateral faces). Its per-cell properties
//! `stiffness` (spring constant ε), `rigidity` (dihedral constant κ̃) and `rest_length` (a) are
//! read by the forces and observables. Continuum limits (Seung & Nelson; Lidmar et al. use them
//! for the FvK number γ = Y R²/κ): Y = 2ε/√3 (checked on the flat lattice in `springs`) and
//! κ = √3κ̃/2 (checked on a cylinder in `bending`). A sphere's discrete bending energy tends to
//! 4πκ̃/√3, one third of 8πκ (an effective Gaussian rigidity −4κ/3; checked in `bending`).

/// Dihedral bending κ̃ Σ (1 − n_I·n_J) over pairs of triangles sharing an edge.
pub mod bending;
/// The `triangulated_shell` generator: the Caspar–Klug triangulation as one closed cell.
pub mod generator;
/// Asphericity, mean radius and FvK number of a triangulated shell.
pub mod observables;
/// RON scenes of the reference model at a given FvK number (γ sweeps, Fig. 5).
pub mod reference;
/// Harmonic springs on the edges with one rest length.
pub mod springs;
/// Edges and hinges of a triangulated surface.
pub mod topology;

pub use reference::reference_scene;

use epivm_core::prelude::*;

/// Per-cell spring constant ε.
pub const STIFFNESS: &str = "stiffness";
/// Per-cell dihedral bending constant κ̃.
pub const RIGIDITY: &str = "rigidity";
/// Per-cell spring rest length a (the generator's mean edge, 1).
pub const REST_LENGTH: &str = "rest_length";

/// Young's modulus of the triangular spring lattice, Y = 2ε/√3.
pub fn youngs_modulus(stiffness: f64) -> f64 {
    2.0 * stiffness / 3f64.sqrt()
}

/// Bending rigidity in Seung–Nelson/Lidmar's convention, κ = √3κ̃/2.
pub fn bending_rigidity(rigidity: f64) -> f64 {
    3f64.sqrt() * rigidity / 2.0
}

/// A per-cell property column; a cell without it is an error naming the force that needs it.
pub(crate) fn property(
    population: &Population,
    index: &MeshIndex,
    name: &str,
    force: &str,
) -> Result<Vec<f64>, ConfigError> {
    let column = population.property_column(name, index, f64::NAN);
    if column.iter().any(|v| !v.is_finite()) {
        return Err(ConfigError::new(
            "generator",
            format!("{force} needs the per-cell property `{name}` (set by `triangulated_shell`)"),
        ));
    }
    Ok(column)
}

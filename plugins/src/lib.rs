//! # epivm-plugins
//!
//! The three-dimensional vertex model of Drozdowski & Schwarz for epivm: the surface-tension
//! Hamiltonian, exact volume conservation, plate and shell generators, and solvers. Every
//! component registers itself with the core registry; a binary links them with
//! `use epivm_plugins as _;`.

/// Self-contact: interpenetrating faces, found through an R-tree of their fan triangles.
pub mod contact;
/// The continuum reference model: a triangulated elastic shell (springs + dihedral bending).
pub mod elastic_shell;
/// Mesh generators (hexagonal plate, ...).
pub mod generators;
/// Simulation modifiers: defect patterning, shell observables.
pub mod modifiers;
/// Solvers.
pub mod solvers;
/// Continuum theory of the paper: reference state, elastic and bending moduli, buckling, shells.
pub mod theory;
/// The 3D vertex model: surface tension and volume constraint.
pub mod vertex_model;

/// The names a user of the model needs.
pub mod prelude {
    pub use crate::generators::caspar_klug::generator::CasparKlug;
    pub use crate::generators::hex_plate::HexPlate;
    pub use crate::vertex_model::properties::*;
    pub use crate::vertex_model::surface_tension::SurfaceTension;
}

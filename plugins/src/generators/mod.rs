//! Mesh generators for the 3D vertex model.

/// Closed icosahedral shells from the Caspar–Klug (h, k) construction.
pub mod caspar_klug;
/// Flat (nx, ny) plates of regular hexagonal prisms.
pub mod hex_plate;
/// Topological defects (T1 quartets) of a generated plate.
pub mod plate_defects;
/// Shared construction of prism monolayers from a polygon network.
pub mod prism_layer;

//! Per-cell property names used by the 3D vertex model (set by generators and patterning).

/// Apical surface tension Γa.
pub const GAMMA_APICAL: &str = "gamma_apical";
/// Basal surface tension Γb.
pub const GAMMA_BASAL: &str = "gamma_basal";
/// Lateral surface tension Γl (1 in reduced units).
pub const GAMMA_LATERAL: &str = "gamma_lateral";
/// Target volume (1 in reduced units), kept exactly by `volume_constraint`.
pub const TARGET_VOLUME: &str = "target_volume";

/// Sides of a regular cell of the hexagonal tissues the vertex model builds (plates and
/// Caspar–Klug shells): cells with another number are its topological defects.
pub const HEXAGONAL_SIDES: usize = 6;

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
/// When a cell was born (the processes' clock; 0 for generated cells), set by `cell_division`.
pub const BIRTH_TIME: &str = "birth_time";
/// A cell's target volume at birth (the generated target for original cells), from which
/// `growth` grows it.
pub const BIRTH_VOLUME: &str = "birth_volume";
/// 1 for the cells `growth` grows when it is given a selection (inherited by daughters).
pub const GROWING: &str = "growing";

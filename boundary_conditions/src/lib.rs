//! # epivm-boundary-conditions
//!
//! Boundary conditions for epivm monolayers. Each is a registered plugin that contributes an
//! exact constraint (enforced by projection together with the volume constraint) or a load.

/// The x-edges of a plate clamped at a prescribed stretch (displacement control).
pub mod clamped_stretch;
/// Edge stresses σxx, σyy on the rectangular plate, shared by opposing edge-node pairs.
pub mod edge_stress;
/// Every lateral-edge centre held on a cylinder of curvature c (axis along y).
pub mod midplane_cylinder;
/// Every lateral-edge centre held on a sphere of curvature c.
pub mod midplane_sphere;
/// The cylinder/sphere surface constraint shared by the two bending conditions.
pub mod midplane_surface;
/// Lateral edges on the free boundary kept parallel to the apico-basal axis.
pub mod orthogonal_boundary;
/// The edges, edge nodes, outermost nodes and opposing pairs of a rectangular hexagonal plate.
pub mod plate_edges;
/// Outermost lateral-edge centres of the loaded edges held on the initial mid-plane.
pub mod simply_supported;
/// Outermost lateral-edge centres of each edge kept in a common plane (a movable rigid frame).
pub mod straight_edges;
/// The plate's edges found once and followed through topology changes by vertex handle.
pub mod tracked_plate_edges;

#[cfg(test)]
mod tests;

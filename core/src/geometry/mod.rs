//! Geometry kernels on the centroid-fan triangulation: face centroid, area, normal, cell volume.

/// The volume a closed sheet encloses (the lumen) and the asphericity of a closed monolayer.
pub mod enclosed;
/// Face kernels: centroid, vector area, area, unit normal and their gradients.
pub mod face;
/// Second derivatives of the face kernels (area and volume term), for assembled Hessians.
pub mod face_hessian;
/// Per-face centroids, vector areas and neighbour differences, shared by the cells of a face.
pub mod face_terms;
/// Inverted-face detection.
pub mod quality;
/// Apical and basal areas, centroids and cell heights.
pub mod sheets;
/// Cell volume, its gradient and cell centres.
pub mod volume;

pub use face::{area, area_with_gradient, centroid, unit_normal, vector_area};
pub use face_terms::FaceTerms;
pub use sheets::{cell_heights, sheet_measure, SheetMeasure};
pub use volume::{
    cell_centre_of_mass, cell_vertex_mean, cell_volume, cell_volume_with_gradient,
    cell_volume_with_gradient_from, cell_volumes,
};

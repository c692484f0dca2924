//! Mesh quality checks used to reject bad steps: inverted faces.

use nalgebra::Vector3;
use rayon::prelude::*;

use super::face;
use super::volume::cell_vertex_mean;
use crate::mesh::MeshIndex;

/// The first (cell, face) whose outward vector area points back into the cell, i.e.
/// (p_f − c_cell)·S_f ≤ 0 with c_cell the vertex mean. Correct cells of the monolayer are
/// star-shaped about their vertex mean, so this flags faces that have folded over.
pub fn first_inverted_face(
    index: &MeshIndex,
    positions: &[Vector3<f64>],
) -> Option<(usize, usize)> {
    let cells = index.cell_count();
    if cells < crate::parallel::CHUNK {
        let mut points = Vec::with_capacity(8);
        return (0..cells).find_map(|c| {
            first_inverted_face_of(index, positions, c, &mut points).map(|f| (c, f))
        });
    }
    // Cells are checked in parallel chunks; `find_first` returns the first inverted cell in
    // cell order whatever the thread count (the same answer as the serial scan).
    (0..cells)
        .into_par_iter()
        .with_min_len(crate::parallel::CHUNK)
        .map_init(
            || Vec::with_capacity(8),
            |points, c| first_inverted_face_of(index, positions, c, points).map(|f| (c, f)),
        )
        .find_first(Option::is_some)
        .flatten()
}

/// Cell `c`'s first inverted face (see [`first_inverted_face`]).
fn first_inverted_face_of(
    index: &MeshIndex,
    positions: &[Vector3<f64>],
    c: usize,
    points: &mut Vec<Vector3<f64>>,
) -> Option<usize> {
    let centre = cell_vertex_mean(index, positions, c);
    for (f, reversed) in index.cell_faces(c) {
        index.face_points(f, positions, points);
        let s = face::vector_area(points);
        let outward = if reversed { -s } else { s };
        if (face::centroid(points) - centre).dot(&outward) <= 0.0 {
            return Some(f);
        }
    }
    None
}

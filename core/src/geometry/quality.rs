//! Mesh quality checks used to reject bad steps: inverted faces.

use nalgebra::Vector3;
use rayon::prelude::*;

use super::face_terms::FaceTerms;
use super::volume::cell_vertex_mean;
use crate::mesh::MeshIndex;

/// The first (cell, face) whose outward vector area points back into the cell, i.e.
/// (p_f − c_cell)·S_f ≤ 0 with c_cell the vertex mean. Correct cells of the monolayer are
/// star-shaped about their vertex mean, so this flags faces that have folded over.
/// Each face's p_f and S_f are computed once ([`FaceTerms`]), not once per cell that shares it.
pub fn first_inverted_face(
    index: &MeshIndex,
    positions: &[Vector3<f64>],
) -> Option<(usize, usize)> {
    let terms = FaceTerms::new(index, positions);
    let cells = index.cell_count();
    let inverted = |c: usize| first_inverted_face_of(index, positions, &terms, c).map(|f| (c, f));
    if cells < crate::parallel::CHUNK {
        return (0..cells).find_map(inverted);
    }
    // Cells are checked in parallel chunks; `find_first` returns the first inverted cell in
    // cell order whatever the thread count (the same answer as the serial scan).
    (0..cells)
        .into_par_iter()
        .with_min_len(crate::parallel::CHUNK)
        .map(inverted)
        .find_first(Option::is_some)
        .flatten()
}

/// Cell `c`'s first inverted face (see [`first_inverted_face`]).
fn first_inverted_face_of(
    index: &MeshIndex,
    positions: &[Vector3<f64>],
    terms: &FaceTerms,
    c: usize,
) -> Option<usize> {
    let centre = cell_vertex_mean(index, positions, c);
    index.cell_faces(c).find_map(|(f, reversed)| {
        let s = terms.area[f];
        let outward = if reversed { -s } else { s };
        ((terms.centroid[f] - centre).dot(&outward) <= 0.0).then_some(f)
    })
}

//! Shape of a closed monolayer as a whole: the volume enclosed by one of its sheets (the lumen,
//! on the apical side), with its exact gradient, and the asphericity of its cell centres.
//!
//! The enclosed volume is the divergence-theorem sum over the sheet's faces of their
//! centroid-fan volume terms (the same triangulation as the cell volumes), taken with the sign
//! that makes it positive for a sheet whose faces, seen from their cells, point into the
//! enclosed region: the apical sheet of a shell whose lumen is on the apical side.

use nalgebra::Vector3;

use super::face::{volume_term, volume_term_with_gradient};
use super::volume::cell_centre_of_mass;
use crate::mesh::{FaceKind, MeshIndex};

type V3 = Vector3<f64>;

/// Whether the monolayer is closed: every lateral face is shared by two cells (no free edge).
pub fn is_closed(index: &MeshIndex) -> bool {
    index.cell_count() > 0
        && (0..index.face_count())
            .filter(|&f| index.face_kind[f] == FaceKind::Lateral)
            .all(|f| index.face_cell_count(f) == 2)
}

/// The faces of `sheet` with the sign of each as its cell sees it (−1 when reversed).
fn sheet_faces(index: &MeshIndex, sheet: FaceKind) -> impl Iterator<Item = (usize, f64)> + '_ {
    (0..index.cell_count()).filter_map(move |c| {
        let (f, reversed) = index.cell_face_of_kind(c, sheet)?;
        Some((f, if reversed { -1.0 } else { 1.0 }))
    })
}

/// A fixed origin near the sheet (its first vertex) keeps the arms short.
fn origin(index: &MeshIndex, positions: &[V3], sheet: FaceKind) -> V3 {
    sheet_faces(index, sheet)
        .next()
        .map(|(f, _)| positions[index.face_vertices(f)[0] as usize])
        .unwrap_or_default()
}

/// The volume enclosed by the faces of `sheet` (apical or basal), positive when the faces seen
/// from their cells point into it (see the module documentation). Meaningful on a closed mesh.
pub fn enclosed_volume(index: &MeshIndex, positions: &[V3], sheet: FaceKind) -> f64 {
    let o = origin(index, positions, sheet);
    let mut points = Vec::with_capacity(8);
    sheet_faces(index, sheet)
        .map(|(f, sign)| {
            index.face_points(f, positions, &mut points);
            -sign * volume_term(&points, &o)
        })
        .sum()
}

/// [`enclosed_volume`] and its gradient, added to `gradient` (one entry per vertex) times
/// `scale`.
pub fn enclosed_volume_with_gradient(
    index: &MeshIndex,
    positions: &[V3],
    sheet: FaceKind,
    scale: f64,
    gradient: &mut [V3],
) -> f64 {
    let o = origin(index, positions, sheet);
    let mut points = Vec::with_capacity(8);
    let mut local = Vec::with_capacity(8);
    let mut volume = 0.0;
    for (f, sign) in sheet_faces(index, sheet) {
        index.face_points(f, positions, &mut points);
        local.resize(points.len(), V3::zeros());
        volume -= sign * volume_term_with_gradient(&points, &o, &mut local);
        for (&v, g) in index.face_vertices(f).iter().zip(&local) {
            gradient[v as usize] -= g * (sign * scale);
        }
    }
    volume
}

/// Asphericity α = ⟨(R − ⟨R⟩)²⟩ / ⟨R²⟩ of the distances R of the cells' centres of mass from
/// their mean (0 for a sphere; the definition of `shell_observables`, paper Fig. 5).
pub fn asphericity(index: &MeshIndex, positions: &[V3]) -> f64 {
    let n = index.cell_count();
    if n == 0 {
        return 0.0;
    }
    let centres: Vec<V3> = (0..n)
        .map(|c| cell_centre_of_mass(index, positions, c))
        .collect();
    let centre = centres.iter().sum::<V3>() / n as f64;
    let radii: Vec<f64> = centres.iter().map(|x| (x - centre).norm()).collect();
    let mean = radii.iter().sum::<f64>() / n as f64;
    let square = radii.iter().map(|r| r * r).sum::<f64>() / n as f64;
    radii.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / n as f64 / square
}

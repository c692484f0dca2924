//! Per-cell measures of the apical and basal sheets: total area, area-weighted centroid and the
//! cell height (the distance between the apical and basal centroids). One place for what the
//! VTK frame (`height`, `apical_area`, `basal_area`) and modifiers (`cell_height`) report.

use nalgebra::Vector3;

use super::face::{area, centroid};
use crate::mesh::{FaceKind, MeshIndex};

type V3 = Vector3<f64>;

/// Total area and area-weighted centroid of the faces of one kind of a cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SheetMeasure {
    /// Summed area of the cell's faces of that kind.
    pub area: f64,
    /// Their area-weighted centroid.
    pub centroid: V3,
}

/// The cell's faces of `kind` measured together (a monolayer cell has one apical and one basal
/// face; a closed surface stored as one cell has many apical ones); `None` without any of
/// positive area. `points` is scratch space.
pub fn sheet_measure(
    index: &MeshIndex,
    positions: &[V3],
    cell: usize,
    kind: FaceKind,
    points: &mut Vec<V3>,
) -> Option<SheetMeasure> {
    let mut total = 0.0;
    let mut weighted = V3::zeros();
    let faces = index
        .cell_faces(cell)
        .filter(|&(f, _)| index.face_kind[f] == kind);
    for (f, _) in faces {
        index.face_points(f, positions, points);
        let a = area(points);
        total += a;
        weighted += centroid(points) * a;
    }
    (total > 0.0).then(|| SheetMeasure {
        area: total,
        centroid: weighted / total,
    })
}

/// Distance between the apical and basal centroids of each cell; 0 for a cell without both
/// (e.g. the single cell of a triangulated shell).
pub fn cell_heights(index: &MeshIndex, positions: &[V3]) -> Vec<f64> {
    let mut points = Vec::with_capacity(8);
    (0..index.cell_count())
        .map(|c| {
            let apical = sheet_measure(index, positions, c, FaceKind::Apical, &mut points);
            let basal = sheet_measure(index, positions, c, FaceKind::Basal, &mut points);
            match (apical, basal) {
                (Some(a), Some(b)) => (a.centroid - b.centroid).norm(),
                _ => 0.0,
            }
        })
        .collect()
}

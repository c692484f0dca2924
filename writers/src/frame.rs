//! Converts a simulation frame into a model-independent polyhedral frame with cell data:
//! `cell_id` (the stable id of the population's lineage: a cell keeps it across topology changes),
//! `parent_id` (the id of the cell it was created from, −1 for original cells), `generation`
//! (0 for original cells), `sides` (lateral faces), `volume`, `apical_area`, `basal_area` (summed over the
//! cell's faces of that kind), `height` (distance between the apical and basal centroids, 0 for a
//! cell without both), every per-cell property of the
//! population (e.g. `gamma_apical`, `gamma_basal`) and the arrays modifiers offer.

use epivm_core::geometry::{area, cell_volume, centroid};
use epivm_core::prelude::*;

use crate::polyhedra::{CellArray, PolyhedralFrame};

/// Builds the polyhedral frame; faces are listed with outward orientation.
pub fn polyhedral_frame(frame: &Frame) -> PolyhedralFrame {
    let index = frame.index;
    let x = frame.positions;
    let cells = (0..index.cell_count())
        .map(|c| {
            index
                .cell_faces(c)
                .map(|(f, reversed)| {
                    let mut face = index.face_vertices(f).to_vec();
                    if reversed {
                        face.reverse();
                    }
                    face
                })
                .collect()
        })
        .collect();
    // Total area and area-weighted centroid of a cell's faces of one kind (a monolayer cell has
    // one apical and one basal face; a closed surface stored as one cell has many apical ones).
    let mut points = Vec::with_capacity(8);
    let mut face_measure = |c: usize, kind: FaceKind| -> Option<(f64, Vector3<f64>)> {
        let mut total = 0.0;
        let mut weighted = Vector3::zeros();
        for (f, _) in index
            .cell_faces(c)
            .filter(|&(f, _)| index.face_kind[f] == kind)
        {
            index.face_points(f, x, &mut points);
            let a = area(&points);
            total += a;
            weighted += centroid(&points) * a;
        }
        (total > 0.0).then(|| (total, weighted / total))
    };
    let n = index.cell_count();
    let (mut apical, mut basal, mut height) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    for c in 0..n {
        let a = face_measure(c, FaceKind::Apical);
        let b = face_measure(c, FaceKind::Basal);
        apical.push(a.map_or(0.0, |(area, _)| area));
        basal.push(b.map_or(0.0, |(area, _)| area));
        // Height needs both sides; 0 for a cell without a basal (or apical) face.
        height.push(match (a, b) {
            (Some((_, ca)), Some((_, cb))) => (ca - cb).norm(),
            _ => 0.0,
        });
    }
    let sides = (0..n)
        .map(|c| {
            index
                .cell_faces(c)
                .filter(|&(f, _)| index.face_kind[f] == FaceKind::Lateral)
                .count() as i32
        })
        .collect();
    // Stable ids from the lineage (−1 for a cell the population never registered).
    let lineage = &frame.population.lineage;
    let record = |c: usize| lineage.record(index.cell_handles[c]);
    let int = |v: Option<u32>| v.and_then(|v| i32::try_from(v).ok()).unwrap_or(-1);
    let mut cell_data = vec![
        (
            "cell_id".to_owned(),
            CellArray::Int((0..n).map(|c| int(record(c).map(|r| r.id))).collect()),
        ),
        (
            "parent_id".to_owned(),
            CellArray::Int(
                (0..n)
                    .map(|c| int(record(c).and_then(|r| r.parent)))
                    .collect(),
            ),
        ),
        (
            "generation".to_owned(),
            CellArray::Int(
                (0..n)
                    .map(|c| int(record(c).map(|r| r.generation)))
                    .collect(),
            ),
        ),
        ("sides".to_owned(), CellArray::Int(sides)),
        (
            "volume".to_owned(),
            CellArray::Scalar((0..n).map(|c| cell_volume(index, x, c)).collect()),
        ),
        ("apical_area".to_owned(), CellArray::Scalar(apical)),
        ("basal_area".to_owned(), CellArray::Scalar(basal)),
        ("height".to_owned(), CellArray::Scalar(height)),
    ];
    for name in frame.population.properties.names() {
        let column = frame.population.property_column(name, index, f64::NAN);
        cell_data.push((name.to_owned(), CellArray::Scalar(column)));
    }
    for (name, values) in frame.extra_cell_data {
        let array = match values {
            CellValues::Scalar(v) => CellArray::Scalar(v.clone()),
            CellValues::Vector(v) => CellArray::Vector(v.clone()),
        };
        cell_data.push((name.clone(), array));
    }
    PolyhedralFrame {
        points: x.iter().map(|p| [p.x, p.y, p.z]).collect(),
        cells,
        cell_data,
        point_data: Vec::new(),
    }
}

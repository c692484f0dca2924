//! Converts a simulation frame into a model-independent polyhedral frame with cell data:
//! `cell_id` (the stable id of the population's lineage: a cell keeps it across topology changes),
//! `parent_id` (the id of the cell it was created from, −1 for original cells), `generation`
//! (0 for original cells), `sides` (lateral faces), `volume`, `apical_area`, `basal_area` (summed over the
//! cell's faces of that kind), `height` (distance between the apical and basal centroids, 0 for a
//! cell without both), every per-cell property of the
//! population (e.g. `gamma_apical`, `gamma_basal`) and the arrays modifiers offer.

use epivm_core::geometry::{cell_heights, cell_volume, sheet_measure};
use epivm_core::mesh::cell_sides;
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
    let n = index.cell_count();
    let mut points = Vec::with_capacity(8);
    let mut sheet_area = |kind| -> Vec<f64> {
        (0..n)
            .map(|c| sheet_measure(index, x, c, kind, &mut points).map_or(0.0, |m| m.area))
            .collect()
    };
    let (apical, basal) = (sheet_area(FaceKind::Apical), sheet_area(FaceKind::Basal));
    let height = cell_heights(index, x);
    let sides = cell_sides(index).into_iter().map(|s| s as i32).collect();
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

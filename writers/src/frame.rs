//! Converts a simulation frame into a model-independent polyhedral frame with cell data:
//! `cell_id` (the stable id of the population's lineage: a cell keeps it across topology changes),
//! `parent_id` (the id of the cell it was created from, −1 for original cells), `generation`
//! (0 for original cells), `sides` (lateral faces), `volume`, `apical_area`, `basal_area` (summed over the
//! cell's faces of that kind), `height` (distance between the apical and basal centroids, 0 for a
//! cell without both), every per-cell property of the
//! population (e.g. `gamma_apical`, `gamma_basal`) and the arrays modifiers offer.
//!
//! Faces are written as the model's centroid fans by default ([`FaceMode::Fan`]): every face's
//! passive centroid (the mean of its vertices, `epivm_core::geometry::centroid`) is a point
//! after the mesh vertices, and every n-gon becomes the n triangles (centroid, r_i, r_{i+1}) the
//! model's areas and volumes are sums over, so any divergence-theorem volume of the written
//! polyhedra is the model's. [`FaceMode::Polygon`] writes the mesh's polygons as they are (for
//! rendering: no fan edges), whose non-planar faces VTK triangulates its own way.

use epivm_core::geometry::{cell_heights, cell_volume, centroid, sheet_measure};
use epivm_core::mesh::cell_sides;
use epivm_core::prelude::*;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::polyhedra::{CellArray, PolyhedralFrame};

/// How each face of the mesh is written: `fan`, the model's triangulation (the face centroid
/// as an extra point, one triangle per edge), or `polygon`, the mesh's polygon as it is. Written
/// as a string in scenes (`faces: "polygon"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, JsonSchema)]
// The names in scenes, in the schema and in `Serialize` (the shown default).
#[serde(rename_all = "lowercase")]
pub enum FaceMode {
    Fan,
    Polygon,
}

/// The face `f` of the index as vertex indices, counter-clockwise from outside its cell.
fn oriented_face(index: &MeshIndex, f: usize, reversed: bool) -> Vec<u32> {
    let mut face = index.face_vertices(f).to_vec();
    if reversed {
        face.reverse();
    }
    face
}

/// The points and the cells' faces: the mesh's vertices and polygons, or (fan) the vertices,
/// then one centroid per face of the index (point `vertices + f`), and the fan triangles.
fn geometry(frame: &Frame, mode: FaceMode) -> (Vec<[f64; 3]>, Vec<Vec<Vec<u32>>>) {
    let index = frame.index;
    let x = frame.positions;
    let mut points: Vec<[f64; 3]> = x.iter().map(|p| [p.x, p.y, p.z]).collect();
    let vertices = u32::try_from(points.len()).expect("vertex count fits u32");
    let mut scratch = Vec::with_capacity(8);
    if mode == FaceMode::Fan {
        for f in 0..index.face_count() {
            index.face_points(f, x, &mut scratch);
            let c = centroid(&scratch);
            points.push([c.x, c.y, c.z]);
        }
    }
    let cells = (0..index.cell_count())
        .map(|c| {
            let mut faces = Vec::new();
            for (f, reversed) in index.cell_faces(c) {
                let face = oriented_face(index, f, reversed);
                match mode {
                    FaceMode::Polygon => faces.push(face),
                    FaceMode::Fan => {
                        let centre = vertices + u32::try_from(f).expect("face count fits u32");
                        let n = face.len();
                        faces.extend((0..n).map(|i| vec![centre, face[i], face[(i + 1) % n]]));
                    }
                }
            }
            faces
        })
        .collect();
    (points, cells)
}

/// Builds the polyhedral frame; faces are listed with outward orientation.
pub fn polyhedral_frame(frame: &Frame, mode: FaceMode) -> PolyhedralFrame {
    let index = frame.index;
    let x = frame.positions;
    let (points, cells) = geometry(frame, mode);
    let n = index.cell_count();
    let mut scratch = Vec::with_capacity(8);
    let mut sheet_area = |kind| -> Vec<f64> {
        (0..n)
            .map(|c| sheet_measure(index, x, c, kind, &mut scratch).map_or(0.0, |m| m.area))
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
        points,
        cells,
        cell_data,
        point_data: Vec::new(),
    }
}

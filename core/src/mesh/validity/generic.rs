//! Rules every mesh of closed cells obeys, whatever the model: cells closed and outward, faces of
//! at least 3 distinct vertices shared by one or two cells, no dangling vertex.

use nalgebra::Vector3;

use super::{euler_of_faces, TopologyRules, ValidityError};
use crate::geometry::cell_volume;
use crate::mesh::index::MeshIndex;

/// The generic rules; the Euler characteristic is that of all faces together.
#[derive(Clone, Copy, Debug, Default)]
pub struct GenericRules;

impl TopologyRules for GenericRules {
    fn check(&self, index: &MeshIndex, positions: &[Vector3<f64>]) -> Result<(), ValidityError> {
        check_faces(index)?;
        check_sharing(index)?;
        check_cells_closed(index)?;
        check_outward(index, positions)?;
        check_no_dangling_vertex(index)
    }

    fn euler_characteristic(&self, index: &MeshIndex) -> i64 {
        euler_of_faces(index, |_| true)
    }
}

/// At least 3 vertices per face, none repeated.
pub fn check_faces(index: &MeshIndex) -> Result<(), ValidityError> {
    for f in 0..index.face_count() {
        let vertices = index.face_vertices(f);
        if vertices.len() < 3 {
            return Err(ValidityError::TooFewSides {
                face: f,
                sides: vertices.len(),
            });
        }
        if (1..vertices.len()).any(|i| vertices[..i].contains(&vertices[i])) {
            return Err(ValidityError::RepeatedVertex { face: f });
        }
    }
    Ok(())
}

/// Every face bounds one or two cells (counted from the cells, not from the two-slot index).
pub fn check_sharing(index: &MeshIndex) -> Result<(), ValidityError> {
    let mut users = vec![0u8; index.face_count()];
    for c in 0..index.cell_count() {
        for (f, _) in index.cell_faces(c) {
            users[f] = users[f].saturating_add(1);
        }
    }
    match users.iter().position(|&u| u == 0 || u > 2) {
        Some(face) => Err(ValidityError::BadSharing { face }),
        None => Ok(()),
    }
}

/// Every directed edge of a cell's (oriented) faces is matched exactly once by its reverse.
pub fn check_cells_closed(index: &MeshIndex) -> Result<(), ValidityError> {
    let mut edges: Vec<(u32, u32)> = Vec::new();
    for c in 0..index.cell_count() {
        edges.clear();
        for (f, reversed) in index.cell_faces(c) {
            let vertices = index.face_vertices(f);
            let n = vertices.len();
            edges.extend((0..n).map(|i| {
                let (a, b) = (vertices[i], vertices[(i + 1) % n]);
                if reversed {
                    (b, a)
                } else {
                    (a, b)
                }
            }));
        }
        edges.sort_unstable();
        let count = |edge: (u32, u32)| {
            let start = edges.partition_point(|&e| e < edge);
            edges[start..].iter().take_while(|&&e| e == edge).count() as i32
        };
        for (i, &(a, b)) in edges.iter().enumerate() {
            let repeated = i + 1 < edges.len() && edges[i + 1] == (a, b);
            if repeated || count((b, a)) != 1 {
                return Err(ValidityError::NotClosed {
                    cell: c,
                    from: a,
                    to: b,
                    count: count((a, b)),
                });
            }
        }
    }
    Ok(())
}

/// Every cell's signed volume is positive (outward orientation).
pub fn check_outward(index: &MeshIndex, positions: &[Vector3<f64>]) -> Result<(), ValidityError> {
    for c in 0..index.cell_count() {
        let volume = cell_volume(index, positions, c);
        if volume.is_nan() || volume <= 0.0 {
            return Err(ValidityError::Inward { cell: c, volume });
        }
    }
    Ok(())
}

/// Every vertex belongs to some cell.
pub fn check_no_dangling_vertex(index: &MeshIndex) -> Result<(), ValidityError> {
    let mut used = vec![false; index.vertex_count()];
    for c in 0..index.cell_count() {
        for &v in index.cell_vertices(c) {
            used[v as usize] = true;
        }
    }
    match used.iter().position(|u| !u) {
        Some(vertex) => Err(ValidityError::Dangling { vertex }),
        None => Ok(()),
    }
}

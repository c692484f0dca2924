//! A topology edit described as data before it is applied, and the test every local operation
//! (T1, free-boundary T1, boundary edge merge) runs on it first: would it leave a cell inside out?
//!
//! Operations build their edit (new vertex loops of the faces they change, faces they remove,
//! faces they add and to which cells, new positions), ask [`inverted_cell`] about the cells they
//! touch, and only then change the mesh, so a refusal leaves the mesh untouched.

use nalgebra::Vector3;

use super::handles::{CellHandle, FaceHandle, VertexHandle};
use super::storage::Mesh;
use crate::geometry::face::volume_term;
use crate::geometry::{centroid, vector_area};

type V3 = Vector3<f64>;

/// A face a pending edit adds, and the cell that gets it with its orientation.
pub(crate) struct AddedFace<'a> {
    /// The new face's vertex loop.
    pub loop_: &'a [VertexHandle],
    /// The cell it bounds.
    pub cell: CellHandle,
    /// Whether the cell's outward normal is opposite to the loop's.
    pub reversed: bool,
}

/// A topology edit that has not been applied yet.
pub(crate) struct PendingEdit<'a> {
    /// Faces whose vertex loop changes, with their new loops.
    pub loops: &'a [(FaceHandle, Vec<VertexHandle>)],
    /// Faces removed from every cell that has them.
    pub removed: &'a [FaceHandle],
    /// Faces added to cells.
    pub added: &'a [AddedFace<'a>],
    /// Vertices that move, with their new positions.
    pub positions: &'a [(VertexHandle, V3)],
}

impl PendingEdit<'_> {
    fn position(&self, mesh: &Mesh, v: VertexHandle) -> V3 {
        self.positions.iter().find(|(u, _)| *u == v).map_or_else(
            || mesh.vertex(v).expect("live vertex").position,
            |(_, x)| *x,
        )
    }

    /// Each face of `cell` after the edit, as the cell sees it (outward), as points.
    fn faces_after(&self, mesh: &Mesh, cell: CellHandle) -> Vec<Vec<V3>> {
        let mut faces: Vec<Vec<V3>> = Vec::with_capacity(10);
        for o in &mesh.cell(cell).expect("live cell").faces {
            if self.removed.contains(&o.face) {
                continue;
            }
            let loop_ = self.loops.iter().find(|(f, _)| *f == o.face).map_or_else(
                || &mesh.face(o.face).expect("live face").vertices,
                |(_, l)| l,
            );
            let mut points: Vec<V3> = loop_.iter().map(|&v| self.position(mesh, v)).collect();
            if o.reversed {
                points.reverse();
            }
            faces.push(points);
        }
        for added in self.added.iter().filter(|a| a.cell == cell) {
            let mut points: Vec<V3> = (added.loop_.iter())
                .map(|&v| self.position(mesh, v))
                .collect();
            if added.reversed {
                points.reverse();
            }
            faces.push(points);
        }
        faces
    }
}

/// The first of `cells` the edit would leave inside out: a non-positive volume, or a face whose
/// outward normal points back at the cell's centre (the solvers' inverted-face test).
pub(crate) fn inverted_cell(
    mesh: &Mesh,
    cells: &[CellHandle],
    edit: &PendingEdit,
) -> Option<CellHandle> {
    cells.iter().copied().find(|&cell| {
        let faces = edit.faces_after(mesh, cell);
        let count: usize = faces.iter().map(Vec::len).sum();
        let mean = faces.iter().flatten().sum::<V3>() / count as f64;
        let volume: f64 = faces.iter().map(|f| volume_term(f, &mean)).sum();
        // The vertex mean counts shared vertices once; this mean counts them per face, which is
        // as good a centre for a star-shaped cell and needs no de-duplication.
        let folded = faces
            .iter()
            .any(|f| (centroid(f) - mean).dot(&vector_area(f)) <= 0.0);
        volume <= 0.0 || folded
    })
}

//! A region of a mesh (some cells with their faces and vertices) copied into a mesh of its own,
//! so the validity rules can check what a topology operation touched in O(region) work.

use std::collections::BTreeMap;

use super::handles::{CellHandle, FaceHandle, VertexHandle};
use super::storage::{Mesh, OrientedFace};

impl Mesh {
    /// A new mesh (same kind) holding copies of `cells`, their faces and their vertices, with
    /// twin links kept where both vertices are copied. Missing cells are skipped.
    pub fn region(&self, cells: &[CellHandle]) -> Mesh {
        self.region_with_handles(cells).0
    }

    /// [`Mesh::region`] with the copies' handles: `vertices[original] = copy`, and the copy of
    /// `cells[i]` is `copies[i]` (`None` for a missing cell).
    pub fn region_with_handles(
        &self,
        cells: &[CellHandle],
    ) -> (
        Mesh,
        BTreeMap<VertexHandle, VertexHandle>,
        Vec<Option<CellHandle>>,
    ) {
        let mut region = Mesh::with_kind(self.kind);
        let mut copies = Vec::with_capacity(cells.len());
        let mut vertices: BTreeMap<VertexHandle, VertexHandle> = BTreeMap::new();
        let mut faces: BTreeMap<FaceHandle, FaceHandle> = BTreeMap::new();
        for &c in cells {
            let Some(cell) = self.cell(c) else {
                copies.push(None);
                continue;
            };
            let mut oriented = Vec::with_capacity(cell.faces.len());
            for o in &cell.faces {
                let Some(face) = self.face(o.face) else {
                    continue;
                };
                let copy = match faces.get(&o.face) {
                    Some(&copy) => copy,
                    None => {
                        let loop_ = face
                            .vertices
                            .iter()
                            .filter_map(|&v| {
                                let vertex = self.vertex(v)?;
                                Some(*vertices.entry(v).or_insert_with(|| {
                                    region.add_vertex(vertex.position, vertex.side)
                                }))
                            })
                            .collect();
                        let copy = region.add_face(face.kind, loop_);
                        faces.insert(o.face, copy);
                        copy
                    }
                };
                oriented.push(OrientedFace {
                    face: copy,
                    reversed: o.reversed,
                });
            }
            copies.push(Some(region.add_cell(oriented)));
        }
        for (&original, &copy) in &vertices {
            let twin = self.vertices[original].twin;
            region.vertices[copy].twin = twin.and_then(|t| vertices.get(&t).copied());
        }
        (region, vertices, copies)
    }
}

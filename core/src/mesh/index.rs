//! A dense, index-based snapshot of the mesh topology.
//!
//! Kernels run on contiguous arrays (compressed rows of `u32`), which keeps them cache friendly and
//! trivially parallel. The index is rebuilt whenever `Mesh::topology_version` changes; positions
//! live in a separate `Vec<Vector3<f64>>` ordered like `vertex_handles`.

use nalgebra::Vector3;
use slotmap::SecondaryMap;

use super::handles::{CellHandle, FaceHandle, VertexHandle};
use super::storage::{FaceKind, Mesh, Side};
use super::validity::MeshKind;

/// Marker for "no cell" in [`MeshIndex::face_cells`].
pub const NO_CELL: u32 = u32::MAX;
/// Marker for "no twin" in [`MeshIndex::vertex_twin`] (a vertex of a surface, not a monolayer).
pub const NO_TWIN: u32 = u32::MAX;

/// Dense topology of a [`Mesh`].
#[derive(Clone, Debug, Default)]
pub struct MeshIndex {
    /// The mesh's `topology_version` this index was built from.
    pub topology_version: u64,
    /// The rules the mesh obeys (copied from [`Mesh::kind`]).
    pub kind: MeshKind,
    /// Handle of each dense vertex.
    pub vertex_handles: Vec<VertexHandle>,
    /// Sheet (apical or basal) of each vertex.
    pub vertex_side: Vec<Side>,
    /// Dense index of the apical/basal twin of each vertex ([`NO_TWIN`] if unpaired).
    pub vertex_twin: Vec<u32>,
    /// Handle of each dense face.
    pub face_handles: Vec<FaceHandle>,
    /// Kind (apical, basal, lateral) of each face.
    pub face_kind: Vec<FaceKind>,
    face_offsets: Vec<u32>,
    face_vertex_ids: Vec<u32>,
    /// The (up to two) cells sharing each face, `NO_CELL` where absent; entry 0 is always a cell.
    pub face_cells: Vec<[u32; 2]>,
    /// Handle of each dense cell.
    pub cell_handles: Vec<CellHandle>,
    cell_offsets: Vec<u32>,
    cell_face_ids: Vec<u32>,
    cell_face_reversed: Vec<bool>,
    cell_vertex_offsets: Vec<u32>,
    cell_vertex_ids: Vec<u32>,
    /// For each cell, its faces' vertices (faces in `cell_faces` order) as positions in
    /// `cell_vertices(c)`: the gradient kernels accumulate by these instead of searching.
    cell_face_local_offsets: Vec<u32>,
    cell_face_local_ids: Vec<u32>,
    vertex_of: SecondaryMap<VertexHandle, u32>,
    cell_of: SecondaryMap<CellHandle, u32>,
}

impl MeshIndex {
    /// Builds the index; faces that reference a missing vertex are skipped (validity reports them).
    pub fn build(mesh: &Mesh) -> Self {
        let mut index = MeshIndex {
            topology_version: mesh.topology_version(),
            kind: mesh.kind(),
            ..Default::default()
        };
        for (handle, vertex) in mesh.vertices() {
            index
                .vertex_of
                .insert(handle, index.vertex_handles.len() as u32);
            index.vertex_handles.push(handle);
            index.vertex_side.push(vertex.side);
        }
        index.vertex_twin = mesh
            .vertices()
            .map(|(_, v)| {
                v.twin
                    .and_then(|t| index.vertex_of.get(t).copied())
                    .unwrap_or(NO_TWIN)
            })
            .collect();

        let mut face_of = SecondaryMap::new();
        index.face_offsets.push(0);
        for (handle, face) in mesh.faces() {
            face_of.insert(handle, index.face_handles.len() as u32);
            index.face_handles.push(handle);
            index.face_kind.push(face.kind);
            index.face_vertex_ids.extend(
                face.vertices
                    .iter()
                    .filter_map(|v| index.vertex_of.get(*v).copied()),
            );
            index.face_offsets.push(index.face_vertex_ids.len() as u32);
        }
        index.face_cells = vec![[NO_CELL, NO_CELL]; index.face_handles.len()];

        index.cell_offsets.push(0);
        index.cell_vertex_offsets.push(0);
        index.cell_face_local_offsets.push(0);
        for (handle, cell) in mesh.cells() {
            let c = index.cell_handles.len() as u32;
            index.cell_of.insert(handle, c);
            index.cell_handles.push(handle);
            let first_vertex = index.cell_vertex_ids.len();
            for oriented in &cell.faces {
                let Some(&f) = face_of.get(oriented.face) else {
                    continue;
                };
                index.cell_face_ids.push(f);
                index.cell_face_reversed.push(oriented.reversed);
                let slot = &mut index.face_cells[f as usize];
                if slot[0] == NO_CELL {
                    slot[0] = c;
                } else {
                    slot[1] = c;
                }
                let (start, end) = (
                    index.face_offsets[f as usize] as usize,
                    index.face_offsets[f as usize + 1] as usize,
                );
                index
                    .cell_vertex_ids
                    .extend_from_slice(&index.face_vertex_ids[start..end]);
            }
            let vertices = &mut index.cell_vertex_ids[first_vertex..];
            vertices.sort_unstable();
            let unique = dedup_sorted(vertices);
            index.cell_vertex_ids.truncate(first_vertex + unique);
            let first_face = *index.cell_offsets.last().expect("starts with 0") as usize;
            for &f in &index.cell_face_ids[first_face..] {
                let (start, end) = (
                    index.face_offsets[f as usize] as usize,
                    index.face_offsets[f as usize + 1] as usize,
                );
                let unique_vertices = &index.cell_vertex_ids[first_vertex..];
                for v in &index.face_vertex_ids[start..end] {
                    let k = unique_vertices.binary_search(v).expect("collected above");
                    index.cell_face_local_ids.push(k as u32);
                }
            }
            index
                .cell_face_local_offsets
                .push(index.cell_face_local_ids.len() as u32);
            index.cell_offsets.push(index.cell_face_ids.len() as u32);
            index
                .cell_vertex_offsets
                .push(index.cell_vertex_ids.len() as u32);
        }
        index
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.vertex_handles.len()
    }
    /// Number of faces.
    pub fn face_count(&self) -> usize {
        self.face_handles.len()
    }
    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        self.cell_handles.len()
    }

    /// Dense vertex ids of face `f`, in its orientation.
    pub fn face_vertices(&self, f: usize) -> &[u32] {
        &self.face_vertex_ids[self.face_offsets[f] as usize..self.face_offsets[f + 1] as usize]
    }

    /// Where face `f`'s vertices lie among all faces' vertices listed face after face: `f`'s
    /// vertex slots, for per-face-vertex buffers. For `f` = [`Self::face_count`] the range is
    /// empty and starts at the total number of slots.
    pub fn face_vertex_range(&self, f: usize) -> std::ops::Range<usize> {
        let start = self.face_offsets[f] as usize;
        let end = self.face_offsets.get(f + 1).map_or(start, |&e| e as usize);
        start..end
    }

    /// The faces of cell `c` with their `reversed` flags.
    pub fn cell_faces(&self, c: usize) -> impl Iterator<Item = (usize, bool)> + '_ {
        let range = self.cell_offsets[c] as usize..self.cell_offsets[c + 1] as usize;
        self.cell_face_ids[range.clone()]
            .iter()
            .zip(&self.cell_face_reversed[range])
            .map(|(&f, &r)| (f as usize, r))
    }

    /// Sorted, unique dense vertex ids of cell `c`.
    pub fn cell_vertices(&self, c: usize) -> &[u32] {
        &self.cell_vertex_ids
            [self.cell_vertex_offsets[c] as usize..self.cell_vertex_offsets[c + 1] as usize]
    }

    /// The vertices of cell `c`'s faces, face after face in [`Self::cell_faces`] order and each
    /// in its own order, as positions in [`Self::cell_vertices`]`(c)`.
    pub fn cell_face_local_vertices(&self, c: usize) -> &[u32] {
        let range =
            self.cell_face_local_offsets[c] as usize..self.cell_face_local_offsets[c + 1] as usize;
        &self.cell_face_local_ids[range]
    }

    /// Number of cells sharing face `f` (1 on the free boundary, 2 inside).
    pub fn face_cell_count(&self, f: usize) -> usize {
        self.face_cells[f].iter().filter(|&&c| c != NO_CELL).count()
    }

    /// The face of cell `c` of the given kind (first one found).
    pub fn cell_face_of_kind(&self, c: usize, kind: FaceKind) -> Option<(usize, bool)> {
        self.cell_faces(c).find(|&(f, _)| self.face_kind[f] == kind)
    }

    /// Dense index of a vertex handle (`None` if it is not in this index).
    pub fn vertex_id(&self, v: VertexHandle) -> Option<usize> {
        self.vertex_of.get(v).map(|&i| i as usize)
    }
    /// Dense index of a cell handle (`None` if it is not in this index).
    pub fn cell_id(&self, c: CellHandle) -> Option<usize> {
        self.cell_of.get(c).map(|&i| i as usize)
    }

    /// Positions in index order.
    pub fn gather_positions(&self, mesh: &Mesh) -> Vec<Vector3<f64>> {
        self.vertex_handles
            .iter()
            .map(|&v| mesh.vertex(v).map(|v| v.position).unwrap_or_default())
            .collect()
    }

    /// Writes positions (index order) back into the mesh.
    pub fn scatter_positions(&self, mesh: &mut Mesh, positions: &[Vector3<f64>]) {
        for (&v, p) in self.vertex_handles.iter().zip(positions) {
            mesh.set_position(v, *p);
        }
    }

    /// Points of face `f` gathered into `out` (cleared first).
    pub fn face_points(&self, f: usize, positions: &[Vector3<f64>], out: &mut Vec<Vector3<f64>>) {
        out.clear();
        out.extend(self.face_vertices(f).iter().map(|&v| positions[v as usize]));
    }
}

fn dedup_sorted(values: &mut [u32]) -> usize {
    if values.is_empty() {
        return 0;
    }
    let mut write = 1;
    for read in 1..values.len() {
        if values[read] != values[write - 1] {
            values[write] = values[read];
            write += 1;
        }
    }
    write
}

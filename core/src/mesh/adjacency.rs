//! Incremental adjacency of a [`Mesh`]: face → cells and vertex → faces, with edge → faces and
//! vertex → cells derived from them.
//!
//! Every `Mesh` mutator updates these lists in O(local) work, so a topology operation asks "which
//! cells share this face" or "which faces meet at this vertex" without rebuilding anything. The
//! lists keep insertion order (never hash order), so they are deterministic for a given history
//! of edits. [`Adjacency::matches`] checks them against the faces and cells; the validity check
//! runs it after every topology operation in debug builds and with the `invariant-checks` feature.

use slotmap::{SecondaryMap, SlotMap};

use super::handles::{CellHandle, FaceHandle, VertexHandle};
use super::storage::{Mesh, Vertex};

/// Face → cells and vertex → faces of a mesh, kept current by the mesh's mutators.
#[derive(Clone, Debug, Default)]
pub struct Adjacency {
    pub(super) face_cells: SecondaryMap<FaceHandle, Vec<CellHandle>>,
    pub(super) vertex_faces: SecondaryMap<VertexHandle, Vec<FaceHandle>>,
}

impl Adjacency {
    /// The cells bounded by face `f` (two inside a tissue, one on its free boundary).
    pub fn face_cells(&self, f: FaceHandle) -> &[CellHandle] {
        self.face_cells.get(f).map_or(&[], Vec::as_slice)
    }

    /// The faces that contain vertex `v`.
    pub fn vertex_faces(&self, v: VertexHandle) -> &[FaceHandle] {
        self.vertex_faces.get(v).map_or(&[], Vec::as_slice)
    }

    pub(super) fn add_vertex(&mut self, v: VertexHandle) {
        self.vertex_faces.insert(v, Vec::new());
    }

    pub(super) fn remove_vertex(&mut self, v: VertexHandle) {
        self.vertex_faces.remove(v);
    }

    /// Registers `face` with each (live) vertex of its loop, once per distinct vertex.
    pub(super) fn add_face(
        &mut self,
        face: FaceHandle,
        loop_: &[VertexHandle],
        vertices: &SlotMap<VertexHandle, Vertex>,
    ) {
        self.face_cells.insert(face, Vec::new());
        for &v in loop_ {
            self.add_vertex_face(v, face, vertices);
        }
    }

    pub(super) fn remove_face(&mut self, face: FaceHandle, loop_: &[VertexHandle]) {
        self.face_cells.remove(face);
        for &v in loop_ {
            self.remove_vertex_face(v, face);
        }
    }

    pub(super) fn add_vertex_face(
        &mut self,
        v: VertexHandle,
        face: FaceHandle,
        vertices: &SlotMap<VertexHandle, Vertex>,
    ) {
        if !vertices.contains_key(v) {
            return; // validity reports faces that reference missing vertices
        }
        let list = self
            .vertex_faces
            .entry(v)
            .expect("live vertex")
            .or_default();
        if !list.contains(&face) {
            list.push(face);
        }
    }

    pub(super) fn remove_vertex_face(&mut self, v: VertexHandle, face: FaceHandle) {
        if let Some(list) = self.vertex_faces.get_mut(v) {
            list.retain(|&f| f != face);
        }
    }

    pub(super) fn add_face_cell(&mut self, face: FaceHandle, cell: CellHandle) {
        if let Some(list) = self.face_cells.get_mut(face) {
            if !list.contains(&cell) {
                list.push(cell);
            }
        }
    }

    pub(super) fn remove_face_cell(&mut self, face: FaceHandle, cell: CellHandle) {
        if let Some(list) = self.face_cells.get_mut(face) {
            list.retain(|&c| c != cell);
        }
    }

    /// Whether the lists hold exactly what `mesh`'s faces and cells say (no allocation: every
    /// face–vertex and cell–face incidence is found in the lists, and the list sizes add up).
    pub fn matches(&self, mesh: &Mesh) -> bool {
        let mut vertex_incidences = 0;
        for (f, face) in mesh.faces() {
            for (i, v) in face.vertices.iter().enumerate() {
                if face.vertices[..i].contains(v) || !mesh.vertices.contains_key(*v) {
                    continue;
                }
                vertex_incidences += 1;
                if !self.vertex_faces(*v).contains(&f) {
                    return false;
                }
            }
        }
        let mut cell_incidences = 0;
        for (c, cell) in mesh.cells() {
            for oriented in &cell.faces {
                if mesh.face(oriented.face).is_some() {
                    cell_incidences += 1;
                    if !self.face_cells(oriented.face).contains(&c) {
                        return false;
                    }
                }
            }
        }
        self.vertex_faces.len() == mesh.vertex_count()
            && self.face_cells.len() == mesh.face_count()
            && self.vertex_faces.values().map(Vec::len).sum::<usize>() == vertex_incidences
            && self.face_cells.values().map(Vec::len).sum::<usize>() == cell_incidences
    }
}

impl Adjacency {
    /// Whether the lists are right around `cells`: for each of their faces, its cell list is
    /// exactly the live cells that have it, and for each of its vertices, the vertex's face list
    /// holds exactly live faces that contain it, this face among them. O(region).
    pub fn matches_around(&self, mesh: &Mesh, cells: &[CellHandle]) -> bool {
        for &c in cells {
            let Some(cell) = mesh.cell(c) else {
                return false;
            };
            for oriented in &cell.faces {
                let f = oriented.face;
                let Some(face) = mesh.face(f) else {
                    return false;
                };
                let listed = self.face_cells(f);
                let has_face = |d: &CellHandle| {
                    mesh.cell(*d)
                        .is_some_and(|d| d.faces.iter().any(|o| o.face == f))
                };
                if !listed.contains(&c) || !listed.iter().all(has_face) {
                    return false;
                }
                for &v in &face.vertices {
                    let faces = self.vertex_faces(v);
                    let contains_v =
                        |g: &FaceHandle| mesh.face(*g).is_some_and(|g| g.vertices.contains(&v));
                    if !faces.contains(&f) || !faces.iter().all(contains_v) {
                        return false;
                    }
                }
            }
        }
        true
    }
}

impl Mesh {
    /// The cells bounded by face `f` (two inside a tissue, one on its free boundary).
    pub fn face_cells(&self, f: FaceHandle) -> &[CellHandle] {
        self.adjacency.face_cells(f)
    }

    /// The faces that contain vertex `v`.
    pub fn vertex_faces(&self, v: VertexHandle) -> &[FaceHandle] {
        self.adjacency.vertex_faces(v)
    }

    /// The faces in which `a` and `b` are consecutive (in either order): the faces of edge a–b.
    pub fn edge_faces(&self, a: VertexHandle, b: VertexHandle) -> Vec<FaceHandle> {
        self.vertex_faces(a)
            .iter()
            .copied()
            .filter(|&f| {
                self.face(f)
                    .is_some_and(|face| loop_has_edge(&face.vertices, a, b))
            })
            .collect()
    }

    /// The cells that contain vertex `v`, sorted by handle, without repeats.
    pub fn vertex_cells(&self, v: VertexHandle) -> Vec<CellHandle> {
        let mut cells: Vec<CellHandle> = self
            .vertex_faces(v)
            .iter()
            .flat_map(|&f| self.face_cells(f).iter().copied())
            .collect();
        cells.sort_unstable();
        cells.dedup();
        cells
    }
}

/// Whether `a` and `b` are consecutive in the cyclic `loop_` (in either order).
pub fn loop_has_edge(loop_: &[VertexHandle], a: VertexHandle, b: VertexHandle) -> bool {
    let n = loop_.len();
    (0..n).any(|i| {
        let (u, v) = (loop_[i], loop_[(i + 1) % n]);
        (u == a && v == b) || (u == b && v == a)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{FaceKind, OrientedFace, Side};
    use nalgebra::Vector3;

    /// A square split into two triangles sharing the diagonal 0–2, one cell per triangle.
    fn two_triangles() -> (Mesh, Vec<VertexHandle>, [FaceHandle; 2], [CellHandle; 2]) {
        let mut mesh = Mesh::new();
        let v: Vec<VertexHandle> = [(0., 0.), (1., 0.), (1., 1.), (0., 1.)]
            .iter()
            .map(|&(x, y)| mesh.add_vertex(Vector3::new(x, y, 0.0), Side::Apical))
            .collect();
        let f0 = mesh.add_face(FaceKind::Apical, vec![v[0], v[1], v[2]]);
        let f1 = mesh.add_face(FaceKind::Apical, vec![v[0], v[2], v[3]]);
        let face = |face| OrientedFace {
            face,
            reversed: false,
        };
        let c0 = mesh.add_cell(vec![face(f0)]);
        let c1 = mesh.add_cell(vec![face(f1), face(f0)]);
        (mesh, v, [f0, f1], [c0, c1])
    }

    #[test]
    fn adjacency_follows_additions_and_removals() {
        let (mut mesh, v, [f0, f1], [c0, c1]) = two_triangles();
        assert_eq!(mesh.vertex_faces(v[0]), &[f0, f1]);
        assert_eq!(mesh.vertex_faces(v[1]), &[f0]);
        assert_eq!(mesh.face_cells(f0), &[c0, c1]);
        let mut diagonal = mesh.edge_faces(v[2], v[0]);
        diagonal.sort_unstable();
        let mut expected = vec![f0, f1];
        expected.sort_unstable();
        assert_eq!(diagonal, expected);
        assert_eq!(mesh.edge_faces(v[1], v[3]), vec![]);
        let mut both = vec![c0, c1];
        both.sort_unstable();
        assert_eq!(mesh.vertex_cells(v[2]), both);
        assert!(mesh.adjacency().matches(&mesh));

        mesh.remove_cell(c0).unwrap();
        assert_eq!(mesh.face_cells(f0), &[c1]);
        assert!(mesh.adjacency().matches(&mesh));
    }

    #[test]
    fn matches_detects_a_missing_or_extra_entry() {
        let (mesh, v, [f0, f1], [c0, _]) = two_triangles();
        let mut stale = mesh.adjacency().clone();
        stale.remove_vertex_face(v[1], f0);
        assert!(!stale.matches(&mesh));
        let mut extra = mesh.adjacency().clone();
        extra.add_face_cell(f1, c0);
        assert!(!extra.matches(&mesh));
    }
}

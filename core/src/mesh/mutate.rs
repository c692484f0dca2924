//! Mesh mutators beyond adding: removing vertices, faces and cells, editing a face's vertex loop
//! and a cell's face set, splitting and merging edges.
//!
//! Each mutator checks its preconditions first and changes nothing when it refuses, keeps the
//! [adjacency](super::Adjacency) current and bumps the topology version. They are the building
//! blocks of topology operations (T1, division, extrusion); an operation is responsible for
//! leaving a valid mesh, which `validity` checks after it in debug builds (and with `invariant-checks`).

use nalgebra::Vector3;

use super::adjacency::loop_has_edge;
use super::handles::{CellHandle, FaceHandle, VertexHandle};
use super::storage::{Face, Mesh, OrientedFace, Vertex};

/// Why a mesh edit was refused (the mesh is unchanged).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum MeshEditError {
    /// A handle that is not (or no longer) in the mesh.
    #[error("{what} handle is not in the mesh")]
    Missing {
        /// "vertex", "face" or "cell".
        what: &'static str,
    },
    /// A vertex that faces still use cannot be removed.
    #[error("vertex is still used by {faces} face(s)")]
    VertexInUse {
        /// How many faces use it.
        faces: usize,
    },
    /// A face that cells still use cannot be removed.
    #[error("face is still used by {cells} cell(s)")]
    FaceInUse {
        /// How many cells use it.
        cells: usize,
    },
    /// A face loop needs at least three distinct vertices.
    #[error("a face needs at least 3 vertices, got {count}")]
    TooFewVertices {
        /// The number of vertices the edit would leave.
        count: usize,
    },
    /// A vertex appears twice in one face loop.
    #[error("a face loop repeats a vertex")]
    RepeatedVertex,
    /// The two vertices are not consecutive in any face.
    #[error("the two vertices do not form an edge of any face")]
    NotAnEdge,
    /// Merging edges needs a vertex with exactly two neighbours in every face that uses it.
    #[error("the vertex joins {neighbours} distinct neighbours, not the 2 of a split edge")]
    NotMergeable {
        /// How many distinct neighbours it has across its faces.
        neighbours: usize,
    },
    /// The cell already has (or does not have) that face.
    #[error("the cell {problem}")]
    CellFace {
        /// "already has the face" or "does not have the face".
        problem: &'static str,
    },
}

impl Mesh {
    /// Removes a vertex that no face uses; a twin left behind loses its `twin` link.
    pub fn remove_vertex(&mut self, v: VertexHandle) -> Result<Vertex, MeshEditError> {
        self.require_vertex(v)?;
        let faces = self.vertex_faces(v).len();
        if faces > 0 {
            return Err(MeshEditError::VertexInUse { faces });
        }
        let vertex = self.vertices.remove(v).expect("checked above");
        if let Some(twin) = vertex.twin.and_then(|t| self.vertices.get_mut(t)) {
            if twin.twin == Some(v) {
                twin.twin = None;
            }
        }
        self.adjacency.remove_vertex(v);
        self.touch_topology();
        Ok(vertex)
    }

    /// Removes a face that no cell uses.
    pub fn remove_face(&mut self, f: FaceHandle) -> Result<Face, MeshEditError> {
        let cells = self.require_face(f)?.len();
        if cells > 0 {
            return Err(MeshEditError::FaceInUse { cells });
        }
        let face = self.faces.remove(f).expect("checked above");
        self.adjacency.remove_face(f, &face.vertices);
        self.touch_topology();
        Ok(face)
    }

    /// Replaces a face's vertex loop (≥ 3 distinct live vertices); returns the old loop.
    pub fn replace_face_vertices(
        &mut self,
        f: FaceHandle,
        vertices: Vec<VertexHandle>,
    ) -> Result<Vec<VertexHandle>, MeshEditError> {
        self.require_face(f)?;
        self.check_loop(&vertices)?;
        let old = std::mem::replace(&mut self.faces[f].vertices, vertices);
        for &v in &old {
            self.adjacency.remove_vertex_face(v, f);
        }
        for &v in &self.faces[f].vertices {
            self.adjacency.add_vertex_face(v, f, &self.vertices);
        }
        self.touch_topology();
        Ok(old)
    }

    /// Adds an oriented face to a cell's boundary.
    pub fn add_cell_face(
        &mut self,
        c: CellHandle,
        oriented: OrientedFace,
    ) -> Result<(), MeshEditError> {
        self.require_face(oriented.face)?;
        let cell = self
            .cells
            .get_mut(c)
            .ok_or(MeshEditError::Missing { what: "cell" })?;
        if cell.faces.iter().any(|o| o.face == oriented.face) {
            return Err(MeshEditError::CellFace {
                problem: "already has the face",
            });
        }
        cell.faces.push(oriented);
        self.adjacency.add_face_cell(oriented.face, c);
        self.touch_topology();
        Ok(())
    }

    /// Removes a face from a cell's boundary (the face itself stays); returns its orientation.
    pub fn remove_cell_face(
        &mut self,
        c: CellHandle,
        f: FaceHandle,
    ) -> Result<OrientedFace, MeshEditError> {
        let cell = self
            .cells
            .get_mut(c)
            .ok_or(MeshEditError::Missing { what: "cell" })?;
        let position =
            cell.faces
                .iter()
                .position(|o| o.face == f)
                .ok_or(MeshEditError::CellFace {
                    problem: "does not have the face",
                })?;
        let oriented = cell.faces.remove(position);
        self.adjacency.remove_face_cell(f, c);
        self.touch_topology();
        Ok(oriented)
    }

    /// Splits edge a–b at `position`: a new vertex (on `a`'s side, no twin) is inserted between
    /// `a` and `b` in every face that has the edge. Returns the new vertex.
    pub fn split_edge(
        &mut self,
        a: VertexHandle,
        b: VertexHandle,
        position: Vector3<f64>,
    ) -> Result<VertexHandle, MeshEditError> {
        let side = self.require_vertex(a)?.side;
        self.require_vertex(b)?;
        let faces = self.edge_faces(a, b);
        if faces.is_empty() {
            return Err(MeshEditError::NotAnEdge);
        }
        let w = self.add_vertex(position, side);
        for f in faces {
            let loop_ = &mut self.faces[f].vertices;
            let n = loop_.len();
            let i = (0..n)
                .find(|&i| {
                    let (u, v) = (loop_[i], loop_[(i + 1) % n]);
                    (u == a && v == b) || (u == b && v == a)
                })
                .expect("edge_faces returned a face with the edge");
            loop_.insert(i + 1, w);
            self.adjacency.add_vertex_face(w, f, &self.vertices);
        }
        Ok(w)
    }

    /// Merges the two edges u–w and w–v meeting at `w` into one edge u–v and removes `w` (the
    /// inverse of [`Mesh::split_edge`]). Refused when `w` does not join exactly two vertices or
    /// a face would be left with fewer than 3 vertices.
    pub fn merge_edges(&mut self, w: VertexHandle) -> Result<Vertex, MeshEditError> {
        self.require_vertex(w)?;
        let faces = self.vertex_faces(w).to_vec();
        let mut neighbours: Vec<VertexHandle> = Vec::new();
        for &f in &faces {
            let loop_ = &self.faces[f].vertices;
            if loop_.len() <= 3 {
                return Err(MeshEditError::TooFewVertices {
                    count: loop_.len() - 1,
                });
            }
            let n = loop_.len();
            let i = loop_.iter().position(|&x| x == w).expect("w is in face");
            for x in [loop_[(i + n - 1) % n], loop_[(i + 1) % n]] {
                if !neighbours.contains(&x) {
                    neighbours.push(x);
                }
            }
        }
        if neighbours.len() != 2 || loop_has_any_edge(self, &faces, neighbours[0], neighbours[1]) {
            return Err(MeshEditError::NotMergeable {
                neighbours: neighbours.len(),
            });
        }
        for &f in &faces {
            self.faces[f].vertices.retain(|&x| x != w);
            self.adjacency.remove_vertex_face(w, f);
        }
        self.touch_topology();
        self.remove_vertex(w)
    }

    fn require_vertex(&self, v: VertexHandle) -> Result<&Vertex, MeshEditError> {
        self.vertices
            .get(v)
            .ok_or(MeshEditError::Missing { what: "vertex" })
    }

    fn require_face(&self, f: FaceHandle) -> Result<&[CellHandle], MeshEditError> {
        if !self.faces.contains_key(f) {
            return Err(MeshEditError::Missing { what: "face" });
        }
        Ok(self.face_cells(f))
    }

    fn check_loop(&self, vertices: &[VertexHandle]) -> Result<(), MeshEditError> {
        if vertices.len() < 3 {
            return Err(MeshEditError::TooFewVertices {
                count: vertices.len(),
            });
        }
        for (i, &v) in vertices.iter().enumerate() {
            self.require_vertex(v)?;
            if vertices[..i].contains(&v) {
                return Err(MeshEditError::RepeatedVertex);
            }
        }
        Ok(())
    }
}

/// Whether u–v is already an edge of a face of `faces` (merging would then repeat it).
fn loop_has_any_edge(mesh: &Mesh, faces: &[FaceHandle], u: VertexHandle, v: VertexHandle) -> bool {
    faces
        .iter()
        .any(|&f| loop_has_edge(&mesh.faces[f].vertices, u, v))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{FaceKind, Side};

    fn consistent(mesh: &Mesh) -> bool {
        mesh.adjacency().matches(mesh)
    }

    /// Two quads sharing the edge 1–2: 0 1 2 3 and 1 4 5 2.
    fn two_quads() -> (Mesh, Vec<VertexHandle>, [FaceHandle; 2], [CellHandle; 2]) {
        let mut mesh = Mesh::new();
        let v: Vec<VertexHandle> = (0..6)
            .map(|i| mesh.add_vertex(Vector3::new(i as f64, 0.0, 0.0), Side::Apical))
            .collect();
        let f0 = mesh.add_face(FaceKind::Apical, vec![v[0], v[1], v[2], v[3]]);
        let f1 = mesh.add_face(FaceKind::Apical, vec![v[1], v[4], v[5], v[2]]);
        let oriented = |face| OrientedFace {
            face,
            reversed: false,
        };
        let c0 = mesh.add_cell(vec![oriented(f0)]);
        let c1 = mesh.add_cell(vec![oriented(f1)]);
        (mesh, v, [f0, f1], [c0, c1])
    }

    #[test]
    fn split_then_merge_restores_both_loops() {
        let (mut mesh, v, [f0, f1], _) = two_quads();
        let version = mesh.topology_version();
        let w = mesh.split_edge(v[2], v[1], Vector3::zeros()).unwrap();
        assert_eq!(mesh.face(f0).unwrap().vertices, [v[0], v[1], w, v[2], v[3]]);
        assert_eq!(mesh.face(f1).unwrap().vertices, [v[1], v[4], v[5], v[2], w]);
        assert_eq!(mesh.vertex_faces(w).len(), 2);
        assert!(consistent(&mesh));
        assert!(mesh.topology_version() > version);

        mesh.merge_edges(w).unwrap();
        assert_eq!(mesh.face(f0).unwrap().vertices, [v[0], v[1], v[2], v[3]]);
        assert_eq!(mesh.face(f1).unwrap().vertices, [v[1], v[4], v[5], v[2]]);
        assert!(mesh.vertex(w).is_none());
        assert!(consistent(&mesh));
    }

    #[test]
    fn refusals_change_nothing() {
        let (mut mesh, v, [f0, f1], [c0, _]) = two_quads();
        let version = mesh.topology_version();
        assert_eq!(
            mesh.split_edge(v[0], v[5], Vector3::zeros()),
            Err(MeshEditError::NotAnEdge)
        );
        assert_eq!(
            mesh.remove_vertex(v[1]).err(),
            Some(MeshEditError::VertexInUse { faces: 2 })
        );
        assert_eq!(
            mesh.remove_face(f0).err(),
            Some(MeshEditError::FaceInUse { cells: 1 })
        );
        assert_eq!(
            mesh.replace_face_vertices(f1, vec![v[1], v[4]]),
            Err(MeshEditError::TooFewVertices { count: 2 })
        );
        assert_eq!(
            mesh.replace_face_vertices(f1, vec![v[1], v[4], v[1]]),
            Err(MeshEditError::RepeatedVertex)
        );
        // v1 joins 0, 2 and 4: not the middle of a split edge.
        assert_eq!(
            mesh.merge_edges(v[1]).err(),
            Some(MeshEditError::NotMergeable { neighbours: 3 })
        );
        assert_eq!(
            mesh.add_cell_face(
                c0,
                OrientedFace {
                    face: f0,
                    reversed: true
                }
            ),
            Err(MeshEditError::CellFace {
                problem: "already has the face"
            })
        );
        assert_eq!(mesh.topology_version(), version);
        assert!(consistent(&mesh));
    }

    #[test]
    fn removing_a_cell_then_its_face_then_its_vertices() {
        let (mut mesh, v, [f0, f1], [c0, c1]) = two_quads();
        mesh.remove_cell(c1).unwrap();
        mesh.remove_face(f1).unwrap();
        assert_eq!(mesh.vertex_faces(v[2]), &[f0]);
        mesh.remove_vertex(v[4]).unwrap();
        mesh.remove_vertex(v[5]).unwrap();
        assert_eq!(mesh.vertex_count(), 4);
        assert!(consistent(&mesh));

        // Moving a face from one cell to another keeps face → cells current.
        let c2 = mesh.add_cell(vec![]);
        let oriented = mesh.remove_cell_face(c0, f0).unwrap();
        mesh.add_cell_face(c2, oriented).unwrap();
        assert_eq!(mesh.face_cells(f0), &[c2]);
        let old = mesh
            .replace_face_vertices(f0, vec![v[3], v[2], v[1], v[0]])
            .unwrap();
        assert_eq!(old, [v[0], v[1], v[2], v[3]]);
        assert!(consistent(&mesh));
    }
}

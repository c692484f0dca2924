//! The exact saved form of a [`Mesh`] for checkpoints.
//!
//! Everything a later edit or the dense index could depend on is kept: every handle (slot and
//! version), the order in which free slots will be reused, the adjacency lists in their order,
//! the vertex positions bit for bit and the mesh kind. Only the topology version is not (it is
//! process-wide and never enters a result): a restored mesh draws a fresh one.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use slotmap::{Key, KeyData};

use super::adjacency::Adjacency;
use super::handles::{CellHandle, FaceHandle, VertexHandle};
use super::storage::{Cell, Face, FaceKind, Mesh, OrientedFace, Side, Vertex};
use super::validity::MeshKind;
use crate::checkpoint::exact;
use crate::checkpoint::slots::{
    restore_secondary, restore_slots, save_secondary, save_slots, SavedSlots,
};

/// A vertex as saved: position bits, sheet, twin key.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SavedVertex {
    #[serde(with = "exact::vector")]
    position: Vector3<f64>,
    side: Side,
    twin: Option<u64>,
}

/// A mesh as saved (see the module documentation).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SavedMesh {
    kind: MeshKind,
    vertices: SavedSlots<SavedVertex>,
    faces: SavedSlots<(FaceKind, Vec<u64>)>,
    cells: SavedSlots<Vec<(u64, bool)>>,
    face_cells: Vec<(u64, Vec<u64>)>,
    vertex_faces: Vec<(u64, Vec<u64>)>,
}

fn ffi<K: Key>(key: &K) -> u64 {
    key.data().as_ffi()
}

fn key<K: Key>(ffi: u64) -> K {
    K::from(KeyData::from_ffi(ffi))
}

fn keys<K: Key>(list: &[K]) -> Vec<u64> {
    list.iter().map(ffi).collect()
}

fn from_keys<K: Key>(list: Vec<u64>) -> Vec<K> {
    list.into_iter().map(key).collect()
}

fn vertex_placeholder() -> Vertex {
    Vertex {
        position: Vector3::zeros(),
        side: Side::Apical,
        twin: None,
    }
}

fn face_placeholder() -> Face {
    Face {
        kind: FaceKind::Lateral,
        vertices: Vec::new(),
    }
}

impl Mesh {
    /// The exact saved form of this mesh.
    pub fn save(&self) -> SavedMesh {
        SavedMesh {
            kind: self.kind,
            vertices: save_slots(&self.vertices, vertex_placeholder(), |v| SavedVertex {
                position: v.position,
                side: v.side,
                twin: v.twin.as_ref().map(ffi),
            }),
            faces: save_slots(&self.faces, face_placeholder(), |f| {
                (f.kind, keys(&f.vertices))
            }),
            cells: save_slots(&self.cells, Cell::default(), |c| {
                let faces = c.faces.iter().map(|o| (ffi(&o.face), o.reversed));
                faces.collect()
            }),
            face_cells: save_secondary(&self.adjacency.face_cells, |l| keys(l)),
            vertex_faces: save_secondary(&self.adjacency.vertex_faces, |l| keys(l)),
        }
    }

    /// The mesh `saved` describes: same handles, same free slots, same adjacency order.
    pub fn restore(saved: SavedMesh) -> Result<Mesh, String> {
        let vertices =
            restore_slots::<VertexHandle, _, _>(saved.vertices, vertex_placeholder(), |v| {
                Vertex {
                    position: v.position,
                    side: v.side,
                    twin: v.twin.map(key),
                }
            })?;
        let faces =
            restore_slots::<FaceHandle, _, _>(saved.faces, face_placeholder(), |(kind, l)| Face {
                kind,
                vertices: from_keys(l),
            })?;
        let cells = restore_slots::<CellHandle, _, _>(saved.cells, Cell::default(), |l| Cell {
            faces: (l.into_iter())
                .map(|(face, reversed)| OrientedFace {
                    face: key(face),
                    reversed,
                })
                .collect(),
        })?;
        let adjacency = Adjacency {
            face_cells: restore_secondary(saved.face_cells, from_keys),
            vertex_faces: restore_secondary(saved.vertex_faces, from_keys),
        };
        let mut mesh = Mesh {
            vertices,
            faces,
            cells,
            adjacency,
            kind: saved.kind,
            topology_version: 0,
        };
        if !mesh.adjacency.matches(&mesh) {
            return Err("the saved adjacency does not match the saved faces and cells".into());
        }
        mesh.touch_topology();
        Ok(mesh)
    }
}

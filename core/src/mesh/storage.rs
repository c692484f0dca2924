//! Slot-map storage of the monolayer: vertices, faces and cells addressed by generational handles.
//!
//! Handles survive removals (T1 transitions, division and extrusion remove and add elements), so
//! per-cell data kept in `SecondaryMap`s stays attached to the right cell. Numeric kernels never
//! walk the slot maps: they use the dense [`MeshIndex`](super::MeshIndex) built from them.

use std::sync::atomic::{AtomicU64, Ordering};

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use slotmap::SlotMap;

use super::handles::{CellHandle, FaceHandle, VertexHandle};

/// Which sheet of the monolayer a vertex lies on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Side {
    Apical,
    Basal,
}

/// The three kinds of cell faces of a monolayer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum FaceKind {
    Apical,
    Basal,
    Lateral,
}

impl FaceKind {
    /// Lower-case name used in output files and scene files.
    pub fn as_str(self) -> &'static str {
        match self {
            FaceKind::Apical => "apical",
            FaceKind::Basal => "basal",
            FaceKind::Lateral => "lateral",
        }
    }
}

/// A mesh vertex; apical and basal vertices are paired through a lateral edge (`twin`).
#[derive(Clone, Debug)]
pub struct Vertex {
    pub position: Vector3<f64>,
    pub side: Side,
    pub twin: Option<VertexHandle>,
}

/// A polygonal face; its vertex order defines its normal (right-hand rule).
#[derive(Clone, Debug)]
pub struct Face {
    pub kind: FaceKind,
    pub vertices: Vec<VertexHandle>,
}

/// A face as seen by one cell: `reversed` means the cell's outward normal is opposite to the face's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OrientedFace {
    pub face: FaceHandle,
    pub reversed: bool,
}

/// A cell: a closed polyhedron given by its oriented faces.
#[derive(Clone, Debug, Default)]
pub struct Cell {
    pub faces: Vec<OrientedFace>,
}

/// A fresh, process-wide unique topology version (0 is the empty mesh's).
fn next_topology_version() -> u64 {
    static NEXT: AtomicU64 = AtomicU64::new(1);
    NEXT.fetch_add(1, Ordering::Relaxed)
}

/// The monolayer mesh ("Set + Handle" storage).
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    vertices: SlotMap<VertexHandle, Vertex>,
    faces: SlotMap<FaceHandle, Face>,
    cells: SlotMap<CellHandle, Cell>,
    topology_version: u64,
}

impl Mesh {
    pub fn new() -> Self {
        Self::default()
    }

    /// Changed on every topological change; caches compare it to know when to rebuild.
    ///
    /// Each change draws a fresh value from one process-wide counter, so two meshes (or two
    /// clones of one mesh changed differently) never share a version unless they have the same
    /// topology, and a cache keyed on it cannot be fooled by equal counts. The values depend on
    /// what else the process built and must never enter a result.
    pub fn topology_version(&self) -> u64 {
        self.topology_version
    }

    /// Marks a topological change: every mutator that changes vertices, faces, cells or how they
    /// connect calls it.
    pub fn touch_topology(&mut self) {
        self.topology_version = next_topology_version();
    }

    /// Adds an apical vertex and its basal twin, joined by a lateral edge.
    pub fn add_vertex_pair(
        &mut self,
        apical: Vector3<f64>,
        basal: Vector3<f64>,
    ) -> (VertexHandle, VertexHandle) {
        let a = self.vertices.insert(Vertex {
            position: apical,
            side: Side::Apical,
            twin: None,
        });
        let b = self.vertices.insert(Vertex {
            position: basal,
            side: Side::Basal,
            twin: Some(a),
        });
        self.vertices[a].twin = Some(b);
        self.touch_topology();
        (a, b)
    }

    /// Adds a vertex with no twin (closed surfaces that are not monolayers, e.g. elastic shells).
    pub fn add_vertex(&mut self, position: Vector3<f64>, side: Side) -> VertexHandle {
        self.touch_topology();
        self.vertices.insert(Vertex {
            position,
            side,
            twin: None,
        })
    }

    pub fn add_face(&mut self, kind: FaceKind, vertices: Vec<VertexHandle>) -> FaceHandle {
        self.touch_topology();
        self.faces.insert(Face { kind, vertices })
    }

    pub fn add_cell(&mut self, faces: Vec<OrientedFace>) -> CellHandle {
        self.touch_topology();
        self.cells.insert(Cell { faces })
    }

    /// Removes a cell (its faces stay: neighbours may share them).
    pub fn remove_cell(&mut self, cell: CellHandle) -> Option<Cell> {
        self.touch_topology();
        self.cells.remove(cell)
    }

    pub fn vertex(&self, v: VertexHandle) -> Option<&Vertex> {
        self.vertices.get(v)
    }
    pub fn face(&self, f: FaceHandle) -> Option<&Face> {
        self.faces.get(f)
    }
    pub fn cell(&self, c: CellHandle) -> Option<&Cell> {
        self.cells.get(c)
    }
    pub fn vertices(&self) -> impl Iterator<Item = (VertexHandle, &Vertex)> {
        self.vertices.iter()
    }
    pub fn faces(&self) -> impl Iterator<Item = (FaceHandle, &Face)> {
        self.faces.iter()
    }
    pub fn cells(&self) -> impl Iterator<Item = (CellHandle, &Cell)> {
        self.cells.iter()
    }
    pub fn vertex_count(&self) -> usize {
        self.vertices.len()
    }
    pub fn face_count(&self) -> usize {
        self.faces.len()
    }
    pub fn cell_count(&self) -> usize {
        self.cells.len()
    }

    /// Moves a vertex; geometry only, the topology version is unchanged.
    pub fn set_position(&mut self, v: VertexHandle, position: Vector3<f64>) {
        if let Some(vertex) = self.vertices.get_mut(v) {
            vertex.position = position;
        }
    }
}

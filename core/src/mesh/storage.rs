//! Slot-map storage of the monolayer: vertices, faces and cells addressed by generational handles.
//!
//! Handles survive removals (T1 transitions, division and extrusion remove and add elements), so
//! per-cell data kept in `SecondaryMap`s stays attached to the right cell. Numeric kernels never
//! walk the slot maps: they use the dense [`MeshIndex`](super::MeshIndex) built from them.
//!
//! # Positions
//! Each vertex stores its position. During a solve the dense state array (index order) is the
//! authoritative copy and the mesh's copy goes stale; the run writes the state back into the mesh
//! (`MeshIndex::scatter_positions`) before every output frame and before every hook that may
//! change the topology, and gathers it again afterwards. Topology operations (T1, ...) therefore
//! read and write the mesh's positions: they are the only ones a mesh edit can keep meaningful,
//! since the dense array's order dies with the old index.
//!
//! # Adjacency
//! The mesh keeps face → cells and vertex → faces (edge → faces derived from it) up to date in
//! every mutator (see [`Adjacency`]); nothing outside this module can edit a face or a cell
//! except through `Mesh`'s methods, so the adjacency cannot go stale.

use std::sync::atomic::{AtomicU64, Ordering};

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use slotmap::SlotMap;

use super::adjacency::Adjacency;
use super::handles::{CellHandle, FaceHandle, VertexHandle};
use super::validity::MeshKind;

/// Which sheet of the monolayer a vertex lies on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Side {
    /// The apical sheet (the lumen side of a shell).
    Apical,
    /// The basal sheet.
    Basal,
}

/// The three kinds of cell faces of a monolayer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum FaceKind {
    /// The apical face of a cell.
    Apical,
    /// The basal face of a cell.
    Basal,
    /// A lateral face: a quad between two cells (or one, on a free edge).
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
    /// Where the vertex is (kept in step with the run's positions when topology changes).
    pub position: Vector3<f64>,
    /// The sheet it lies on.
    pub side: Side,
    /// Its partner on the other sheet, joined by a lateral edge (`None` on plain surfaces).
    pub twin: Option<VertexHandle>,
}

/// A polygonal face; its vertex order defines its normal (right-hand rule).
#[derive(Clone, Debug)]
pub struct Face {
    /// Apical, basal or lateral.
    pub kind: FaceKind,
    /// The vertex loop; its order gives the normal by the right-hand rule.
    pub vertices: Vec<VertexHandle>,
}

/// A face as seen by one cell: `reversed` means the cell's outward normal is opposite to the face's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OrientedFace {
    /// The face.
    pub face: FaceHandle,
    /// Whether the cell's outward normal is opposite to the face's own.
    pub reversed: bool,
}

/// A cell: a closed polyhedron given by its oriented faces.
#[derive(Clone, Debug, Default)]
pub struct Cell {
    /// The cell's faces, each with its orientation as seen from the cell.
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
    pub(super) vertices: SlotMap<VertexHandle, Vertex>,
    pub(super) faces: SlotMap<FaceHandle, Face>,
    pub(super) cells: SlotMap<CellHandle, Cell>,
    pub(super) adjacency: Adjacency,
    pub(super) kind: MeshKind,
    pub(super) topology_version: u64,
}

impl Mesh {
    /// An empty monolayer mesh.
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty mesh whose validity follows the rules of `kind` (a generator's choice).
    pub fn with_kind(kind: MeshKind) -> Self {
        Self {
            kind,
            ..Self::default()
        }
    }

    /// Which topology rules this mesh obeys (monolayer or plain closed surface).
    pub fn kind(&self) -> MeshKind {
        self.kind
    }

    /// The incremental adjacency (face → cells, vertex → faces).
    pub fn adjacency(&self) -> &Adjacency {
        &self.adjacency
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
        self.adjacency.add_vertex(a);
        self.adjacency.add_vertex(b);
        self.touch_topology();
        (a, b)
    }

    /// Adds a vertex with no twin (closed surfaces that are not monolayers, e.g. elastic shells).
    pub fn add_vertex(&mut self, position: Vector3<f64>, side: Side) -> VertexHandle {
        self.touch_topology();
        let v = self.vertices.insert(Vertex {
            position,
            side,
            twin: None,
        });
        self.adjacency.add_vertex(v);
        v
    }

    /// Adds a face with the given vertex loop (its order defines the normal).
    pub fn add_face(&mut self, kind: FaceKind, vertices: Vec<VertexHandle>) -> FaceHandle {
        self.touch_topology();
        let face = self.faces.insert(Face { kind, vertices });
        self.adjacency
            .add_face(face, &self.faces[face].vertices, &self.vertices);
        face
    }

    /// Adds a cell bounded by the given oriented faces.
    pub fn add_cell(&mut self, faces: Vec<OrientedFace>) -> CellHandle {
        self.touch_topology();
        let cell = self.cells.insert(Cell { faces });
        for oriented in &self.cells[cell].faces {
            self.adjacency.add_face_cell(oriented.face, cell);
        }
        cell
    }

    /// Removes a cell (its faces stay: neighbours may share them; remove them with
    /// [`Mesh::remove_face`] once no cell uses them).
    pub fn remove_cell(&mut self, cell: CellHandle) -> Option<Cell> {
        self.touch_topology();
        let removed = self.cells.remove(cell)?;
        for oriented in &removed.faces {
            self.adjacency.remove_face_cell(oriented.face, cell);
        }
        Some(removed)
    }

    /// The vertex behind a handle (`None` once removed).
    pub fn vertex(&self, v: VertexHandle) -> Option<&Vertex> {
        self.vertices.get(v)
    }
    /// The face behind a handle (`None` once removed).
    pub fn face(&self, f: FaceHandle) -> Option<&Face> {
        self.faces.get(f)
    }
    /// The cell behind a handle (`None` once removed).
    pub fn cell(&self, c: CellHandle) -> Option<&Cell> {
        self.cells.get(c)
    }
    /// The one face of `kind` (apical or basal) of monolayer cell `c`, as the cell sees it;
    /// `None` when the cell is gone or has no such face or several.
    pub fn sheet_face(&self, c: CellHandle, kind: FaceKind) -> Option<OrientedFace> {
        let faces = &self.cell(c)?.faces;
        let mut found = faces
            .iter()
            .filter(|o| self.face(o.face).is_some_and(|f| f.kind == kind));
        match (found.next(), found.next()) {
            (Some(&o), None) => Some(o),
            _ => None,
        }
    }
    /// All vertices in slot order (deterministic for a given history of edits).
    pub fn vertices(&self) -> impl Iterator<Item = (VertexHandle, &Vertex)> {
        self.vertices.iter()
    }
    /// All faces in slot order.
    pub fn faces(&self) -> impl Iterator<Item = (FaceHandle, &Face)> {
        self.faces.iter()
    }
    /// All cells in slot order.
    pub fn cells(&self) -> impl Iterator<Item = (CellHandle, &Cell)> {
        self.cells.iter()
    }
    /// Number of live vertices.
    pub fn vertex_count(&self) -> usize {
        self.vertices.len()
    }
    /// Number of live faces.
    pub fn face_count(&self) -> usize {
        self.faces.len()
    }
    /// Number of live cells.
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

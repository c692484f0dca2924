//! The monolayer vertex mesh: storage with stable handles, a dense index for kernels, and validity checks.

/// Generational handles for vertices, faces and cells.
pub mod handles;
/// Dense, index-based snapshot of the topology used by the numeric kernels.
pub mod index;
/// The cell-neighbour graph (petgraph), rings and topological defects.
pub mod neighbours;
/// Slot-map storage of vertices, faces and cells ("Set + Handle").
// The mutable-mesh branch rewrites and documents storage and validity: allowed here until the
// merge (then remove these two `allow`s).
#[allow(missing_docs)]
pub mod storage;
/// Structural validity checks (closed, outward, quads, pairing, no dangling vertex).
#[allow(missing_docs)]
pub mod validity;

pub use handles::{CellHandle, FaceHandle, VertexHandle};
pub use index::{MeshIndex, NO_CELL, NO_TWIN};
pub use neighbours::{cell_sides, defect_cells, NeighbourGraph};
pub use storage::{Cell, Face, FaceKind, Mesh, OrientedFace, Side, Vertex};
pub use validity::{validate, ValidityError};

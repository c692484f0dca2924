//! The monolayer vertex mesh: storage with stable handles, incremental adjacency, mutators, a
//! dense index for kernels, validity checks and the topology operations (T1 inside the tissue
//! and at its free boundary, boundary edge merge, division, extrusion).

/// Incremental face → cells and vertex → faces adjacency.
pub mod adjacency;
/// Extrusion of a cell on the free boundary: removed, the boundary retracts around the gap.
pub mod boundary_extrusion;
/// A short edge of the free boundary merged into one vertex (Chaste's boundary node merge).
pub mod boundary_merge;
/// Cell division: a cell split by a plane into two daughters, in both sheets at once.
pub mod division;
/// Where a cell divides: centre, apico-basal axis, long axis, the division plane.
pub mod division_plane;
/// Extrusion: a cell removed from the layer and the gap closed (a T2-like collapse).
pub mod extrusion;
/// Generational handles for vertices, faces and cells.
pub mod handles;
/// Dense, index-based snapshot of the topology used by the numeric kernels.
pub mod index;
/// Small operations on cyclic vertex loops.
pub mod loops;
/// Mesh mutators: remove, edit loops and face sets, split and merge edges.
pub mod mutate;
/// The cell-neighbour graph (petgraph), rings and topological defects.
pub mod neighbours;
/// A topology edit as data, checked for inverted cells before it is applied.
mod pending;
/// A region of cells copied into a mesh of its own (local validity checks).
pub mod region;
/// The exact saved form of a mesh (checkpoints): handles, free slots and adjacency order.
pub mod saved;
/// Slot-map storage of vertices, faces and cells ("Set + Handle").
pub mod storage;
/// The T1 transition (neighbour exchange) of a monolayer, in both sheets at once, inside the
/// tissue and at its free boundary.
pub mod t1;
/// Structural validity checks: generic rules and the rules of a mesh kind.
pub mod validity;

pub use adjacency::Adjacency;
pub use boundary_extrusion::{extrude_boundary_cell, BoundaryExtrusion, BoundaryExtrusionRefusal};
pub use boundary_merge::{merge_boundary_edge, BoundaryMerge, MergeRefusal};
pub use division::{divide_cell, DivisionOutcome, DivisionPlane, DivisionRefusal};
pub use division_plane::{
    apical_long_axis, apico_basal_axis, cell_centre, cell_volume_of, division_plane,
};
pub use extrusion::{extrude_cell, Extrusion, ExtrusionRefusal};
pub use handles::{CellHandle, FaceHandle, VertexHandle};
pub use index::{MeshIndex, NO_CELL, NO_TWIN};
pub use mutate::MeshEditError;
pub use neighbours::{cell_sides, defect_cells, NeighbourGraph};
pub use saved::SavedMesh;
pub use storage::{Cell, Face, FaceKind, Mesh, OrientedFace, Side, Vertex};
pub use t1::{
    free_boundary_t1, t1_transition, BoundaryT1Kind, BoundaryT1Outcome, T1Lengths, T1Outcome,
    T1Refusal,
};
pub use validity::{
    check_after_operation, check_region, euler_characteristic, region_euler_characteristic,
    validate, MeshKind, TopologyRules, ValidityError,
};

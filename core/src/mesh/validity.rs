//! Structural validity of a mesh, split into generic rules and the rules of one kind of mesh.
//!
//! Generic rules hold for every mesh of closed cells ([`generic`]): every cell a closed,
//! consistently and outward oriented polyhedron; every face with at least 3 distinct vertices,
//! shared by one or two cells; every vertex used by some cell. A monolayer adds its own
//! ([`monolayer`]): apical faces made of apical vertices and basal faces of basal ones, every
//! vertex paired with a twin on the other sheet, every lateral face a quad joining an apical edge
//! to its basal twin, and the apical and basal networks of one topology. Which rules apply is the
//! generator's choice ([`MeshKind`], stored in the mesh), so a model that is not a monolayer (a
//! triangulated elastic shell) is not held to monolayer rules.
//!
//! Topology operations call [`check_region`] in debug builds (and with the `invariant-checks`
//! feature, on in the workspace's tests) on the cells they touched: the
//! rules on a copy of that region, the adjacency around it, and the Euler characteristic of the
//! region's surface unchanged (the region's boundary is not changed by the operation, so the
//! whole surface's χ is unchanged exactly when the region's is). [`check_after_operation`] is the
//! same check on the whole mesh, O(mesh) instead of O(region).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::handles::CellHandle;
use super::index::MeshIndex;
use super::storage::Mesh;

/// Rules every mesh of closed cells obeys.
pub mod generic;
/// Rules of a monolayer (apical and basal sheets joined by lateral quads).
pub mod monolayer;

pub use generic::GenericRules;
pub use monolayer::MonolayerRules;

/// Which topology rules a mesh obeys; the generator that builds the mesh chooses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum MeshKind {
    /// Cells are prisms with one apical face, one basal face and lateral quads (the 3D vertex
    /// model's monolayer); the generic rules plus [`MonolayerRules`].
    #[default]
    Monolayer,
    /// Closed cells bounded by plain faces whose kinds and vertex sides carry no meaning (e.g. a
    /// triangulated elastic shell); the generic rules only.
    Surface,
}

impl MeshKind {
    /// The rules of this kind of mesh.
    pub fn rules(self) -> &'static dyn TopologyRules {
        match self {
            MeshKind::Monolayer => &MonolayerRules,
            MeshKind::Surface => &GenericRules,
        }
    }
}

/// A set of structural rules a mesh must obey.
pub trait TopologyRules: Sync {
    /// Checks the mesh; returns the first problem found.
    fn check(&self, index: &MeshIndex, positions: &[Vector3<f64>]) -> Result<(), ValidityError>;

    /// The Euler characteristic V − E + F of the surface topology operations must preserve
    /// (1 for a plate, 2 for a closed shell).
    fn euler_characteristic(&self, index: &MeshIndex) -> i64;
}

/// Why a mesh is invalid (the first problem found).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ValidityError {
    /// A directed edge of a cell's faces is not matched exactly once by its reverse.
    #[error("cell {cell} is not closed: directed edge ({from}, {to}) is used {count} time(s) instead of once with its reverse")]
    NotClosed {
        /// Dense cell index.
        cell: usize,
        /// Dense vertex index where the edge starts.
        from: u32,
        /// Dense vertex index where it ends.
        to: u32,
        /// How often the edge occurs.
        count: i32,
    },
    /// A cell's signed volume is not positive.
    #[error("cell {cell} is oriented inwards (signed volume {volume:.3e})")]
    Inward {
        /// Dense cell index.
        cell: usize,
        /// Its signed volume.
        volume: f64,
    },
    /// An apical (basal) face with a basal (apical) vertex.
    #[error("{kind} face {face} contains a vertex of the wrong side")]
    WrongSide {
        /// Dense face index.
        face: usize,
        /// "apical" or "basal".
        kind: &'static str,
    },
    /// A lateral face that is not a quad a1 a2 b2 b1 with twin(a1) = b1, twin(a2) = b2.
    #[error("lateral face {face} is not a quad joining an apical edge to its basal twin")]
    BadLateral {
        /// Dense face index.
        face: usize,
    },
    /// A vertex no cell uses.
    #[error("vertex {vertex} belongs to no cell")]
    Dangling {
        /// Dense vertex index.
        vertex: usize,
    },
    /// A face used by no cell or by more than two.
    #[error("face {face} is shared by more than two cells or by none")]
    BadSharing {
        /// Dense face index.
        face: usize,
    },
    /// A face with fewer than 3 vertices.
    #[error("face {face} has {sides} side(s); a face needs at least 3")]
    TooFewSides {
        /// Dense face index.
        face: usize,
        /// Its number of vertices.
        sides: usize,
    },
    /// A face that lists a vertex twice.
    #[error("face {face} lists a vertex twice")]
    RepeatedVertex {
        /// Dense face index.
        face: usize,
    },
    /// A monolayer vertex without a twin on the other sheet (or with a one-way link).
    #[error("vertex {vertex} has no twin on the other sheet")]
    Unpaired {
        /// Dense vertex index.
        vertex: usize,
    },
    /// A cell whose apical and basal networks disagree, or not one apical and one basal face.
    #[error("cell {cell}: {reason}")]
    TopologyMismatch {
        /// Dense cell index.
        cell: usize,
        /// What disagrees.
        reason: &'static str,
    },
    /// A topology operation changed the Euler characteristic of the surface.
    #[error("the Euler characteristic changed from {before} to {after}")]
    EulerChanged {
        /// Before the operation.
        before: i64,
        /// After it.
        after: i64,
    },
    /// The incremental adjacency differs from a rebuild (a mutator forgot to update it).
    #[error("the mesh's adjacency is stale (differs from a rebuild)")]
    StaleAdjacency,
}

/// Checks the mesh with the rules of its kind ([`MeshIndex::kind`]); returns the first problem.
pub fn validate(index: &MeshIndex, positions: &[Vector3<f64>]) -> Result<(), ValidityError> {
    index.kind.rules().check(index, positions)
}

/// The Euler characteristic of a mesh's preserved surface, by the rules of its kind.
pub fn euler_characteristic(mesh: &Mesh) -> i64 {
    let index = MeshIndex::build(mesh);
    index.kind.rules().euler_characteristic(&index)
}

/// The check after a topology operation: the rules of the mesh's kind on the mesh's positions,
/// the incremental adjacency equal to a rebuild, and the Euler characteristic still `before`.
pub fn check_after_operation(mesh: &Mesh, euler_before: i64) -> Result<(), ValidityError> {
    let index = MeshIndex::build(mesh);
    let positions = index.gather_positions(mesh);
    let rules = index.kind.rules();
    rules.check(&index, &positions)?;
    if !mesh.adjacency().matches(mesh) {
        return Err(ValidityError::StaleAdjacency);
    }
    let after = rules.euler_characteristic(&index);
    if after != euler_before {
        return Err(ValidityError::EulerChanged {
            before: euler_before,
            after,
        });
    }
    Ok(())
}

/// The Euler characteristic of the preserved surface of a region of cells (see [`Mesh::region`]).
pub fn region_euler_characteristic(mesh: &Mesh, cells: &[CellHandle]) -> i64 {
    euler_characteristic(&mesh.region(cells))
}

/// The check after a topology operation that changed only `cells`: the rules of the mesh's kind
/// on a copy of the region, the adjacency around the region, and the region's Euler
/// characteristic still `euler_before` ([`region_euler_characteristic`] before the operation).
pub fn check_region(
    mesh: &Mesh,
    cells: &[CellHandle],
    euler_before: i64,
) -> Result<(), ValidityError> {
    if !mesh.adjacency().matches_around(mesh, cells) {
        return Err(ValidityError::StaleAdjacency);
    }
    let region = mesh.region(cells);
    let index = MeshIndex::build(&region);
    let positions = index.gather_positions(&region);
    let rules = index.kind.rules();
    rules.check(&index, &positions)?;
    let after = rules.euler_characteristic(&index);
    if after != euler_before {
        return Err(ValidityError::EulerChanged {
            before: euler_before,
            after,
        });
    }
    Ok(())
}

/// V − E + F of the faces `f` for which `include(f)` holds.
pub(crate) fn euler_of_faces(index: &MeshIndex, include: impl Fn(usize) -> bool) -> i64 {
    let mut vertices = vec![false; index.vertex_count()];
    let mut edges: Vec<(u32, u32)> = Vec::new();
    let mut faces = 0i64;
    for f in (0..index.face_count()).filter(|&f| include(f)) {
        faces += 1;
        let loop_ = index.face_vertices(f);
        for (i, &a) in loop_.iter().enumerate() {
            vertices[a as usize] = true;
            let b = loop_[(i + 1) % loop_.len()];
            edges.push((a.min(b), a.max(b)));
        }
    }
    edges.sort_unstable();
    edges.dedup();
    let v = vertices.iter().filter(|&&u| u).count() as i64;
    v - edges.len() as i64 + faces
}

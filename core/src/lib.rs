//! # epivm-core
//!
//! The model-independent core of epivm: a monolayer vertex mesh with stable handles, geometry
//! kernels on the centroid-fan triangulation (with exact gradients), the traits every plugin
//! implements (forces, constraints, boundary conditions, generators, solvers, modifiers,
//! writers), the `inventory` plugin registry, RON scenes and the simulation loop.
//!
//! Core knows no physics of a particular model; the 3D vertex model lives in `epivm-plugins`.
#![deny(missing_docs)]

/// End-of-run analyses of the final state (e.g. stability).
pub mod analysis;
/// Boundary conditions as constraints or loads.
pub mod boundary;
/// Checkpoints of a run and their exact restore (`epivm run --resume`).
pub mod checkpoint;
/// Which meshes a component works on, and the check of a scene's pairs.
pub mod compatibility;
/// Exact constraints given as sparse residual rows.
pub mod constraint;
/// Errors and divergence diagnoses.
pub mod error;
/// Forces: energies and gradients.
pub mod force;
/// Mesh generators.
pub mod generator;
/// Geometry kernels with exact gradients.
pub mod geometry;
/// Jacobi-preconditioned conjugate gradients on assembled Gram systems.
pub mod gram_cg;
/// The constrained Hessian as a matrix-free operator (finite differences of exact gradients).
pub mod hessian;
/// The Newton (KKT) system with an assembled Hessian, by sparse LDLᵀ.
pub mod kkt;
/// Lowest eigenpairs by Lanczos iteration with full reorthogonalisation.
pub mod lanczos;
/// The run lifecycle: population changes between steps, re-indexing, re-set-up, solver reset.
pub mod lifecycle;
/// Stable cell ids, parents and generations.
pub mod lineage;
/// The monolayer mesh.
pub mod mesh;
/// Simulation modifiers (hooks).
pub mod modifier;
/// Deterministic parallel map-reduce helpers.
pub mod parallel;
/// Plugin parameters and their schema.
pub mod params;
/// Cell populations: mesh plus per-cell properties.
pub mod population;
/// Instrumented timers of the system's operations (per-iteration cost breakdown).
pub mod profile;
/// Sparse Gram systems for exact projection onto constraints.
pub mod projection;
/// One-line plugin registration.
pub mod register;
/// The plugin registry.
pub mod registry;
/// Seeded deterministic random numbers.
pub mod rng;
mod rows_cache;
/// Scene files.
pub mod scene;
/// The simulation loop.
pub mod simulation;
/// The solver trait.
pub mod solver;
/// Where a scene field is written (line and column), for errors.
pub mod source_location;
/// Assembled sparse Hessians over vertex positions (3 × 3 blocks).
pub mod sparse_hessian;
/// The numeric sparse Cholesky factorisation, sequential.
pub mod sparse_llt;
/// Stability of equilibria: lowest eigenvalues of the constrained Hessian.
pub mod stability;
/// The paper's stopping rule: the largest face-area change over a window.
pub mod stopping;
/// `summary.json`.
pub mod summary;
/// Forces and constraints assembled on one mesh.
pub mod system;
/// Test helpers: deterministic RNG and finite-difference checks.
pub mod testing;
/// The writer trait.
pub mod writer;

pub use inventory;
pub use schemars;

/// The names a plugin author needs.
pub mod prelude {
    pub use crate::analysis::{Analysis, AnalysisContext, AnalysisReport};
    pub use crate::boundary::BoundaryCondition;
    pub use crate::compatibility::MeshShape;
    pub use crate::constraint::{Constraint, ConstraintRows};
    pub use crate::error::{ConfigError, Diagnosis, EpivmError};
    pub use crate::force::{Configuration, Force};
    pub use crate::generator::Generator;
    pub use crate::lineage::{CellRecord, Lineage};
    pub use crate::mesh::{
        CellHandle, FaceHandle, FaceKind, Mesh, MeshIndex, NeighbourGraph, OrientedFace, Side,
        VertexHandle, NO_CELL, NO_TWIN,
    };
    pub use crate::modifier::{
        CellData, CellValues, Changes, Modifier, PopulationContext, StepContext,
    };
    pub use crate::params::{ParamSpec, Params};
    pub use crate::population::{CellProperties, Population};
    pub use crate::register::{FromParams, Named, NoParams};
    pub use crate::registry::Plugin;
    pub use crate::solver::{Solver, SolverState, StepReport};
    pub use crate::sparse_hessian::SparseHessian;
    pub use crate::summary::Summary;
    pub use crate::system::{max_norm, Evaluation, System};
    pub use crate::writer::{Frame, Writer};
    pub use nalgebra::Vector3;
}

//! Solvers that keep every exact constraint satisfied.

/// Overdamped Euler with an embedded Heun error estimate and step-size control.
pub mod adaptive_euler;
/// FIRE 2.0: inertial minimisation with projected velocities and step rejection.
pub mod fire;
/// A graph-Laplacian preconditioner (P = L + c·I, factorised once per topology).
pub mod laplacian_preconditioner;
/// Limited-memory BFGS on the constraint manifold with an Armijo search along retractions.
pub mod lbfgs;
/// The accepted state the minimisers keep, and vector-field dot products.
pub mod measure;
/// Trust-region Newton–Krylov on the constraint manifold (Steihaug CG on Hessian products).
pub mod newton;
/// Forward Euler on dx/dt = projected force (the paper's method), with step rejection.
pub mod overdamped_euler;
/// Newton with an assembled analytic Hessian and a sparse LDLᵀ of the KKT system.
pub mod sparse_newton;
#[cfg(test)]
mod sparse_newton_tests;
/// Steihaug–Toint truncated CG for the trust-region subproblem.
pub mod steihaug;
/// Checks shared by solvers (is a trial state acceptable?) and their step-rejection loop.
pub mod step_check;
/// Test scenes and a volume-checking relaxation loop shared by the solver tests.
#[cfg(test)]
mod test_scenes;
/// The L-BFGS two-loop recursion, its passes over the fields fused.
mod two_loop;
/// A sparse Cholesky factor applied to fields of 3-vectors (the preconditioner's solves).
pub mod v3_cholesky;

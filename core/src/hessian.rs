//! The Hessian of the constrained energy on the tangent space, as a matrix-free operator.
//!
//! At a configuration x on the constraint manifold g(x) = 0 the second-order behaviour of E along
//! the manifold is that of the Lagrangian L = E − λᵀg with the multipliers λ = G⁻¹J∇E (the normal
//! part of the gradient), restricted to the tangent space: H = P ∇²L P. At an equilibrium its
//! eigenvalues decide stability (all ≥ 0: a local minimum; one < 0: a saddle). Products H·v are
//! central differences of ∇L along v, ∇L(y) = ∇E(y) − J(y)ᵀλ with λ frozen at x, so any force
//! and constraint with an exact gradient works, whatever it couples. The step moves the farthest
//! vertex by `FD_STEP` (relative error ≈ 1e-10 for the smooth surface energies here).

use nalgebra::Vector3;

use crate::error::Diagnosis;
use crate::projection::TangentProjector;
use crate::system::{max_norm, System};

type V3 = Vector3<f64>;

/// Largest vertex displacement of the finite-difference probe x ± h·v.
pub const FD_STEP: f64 = 1e-5;

/// P ∇²L P at one configuration.
pub struct TangentHessian {
    x: Vec<V3>,
    projector: TangentProjector,
    lambda: Vec<f64>,
    /// P∇E at x.
    gradient: Vec<V3>,
    energy: f64,
    terms: Vec<(String, f64)>,
    /// Hessian-vector products so far (each costs two gradient evaluations).
    pub products: usize,
}

impl TangentHessian {
    /// Sets up the operator at `x` (which should satisfy the constraints).
    pub fn at(system: &mut System, x: &[V3]) -> Result<Self, Diagnosis> {
        let eval = system.evaluate(x);
        let projector = system.projector(x)?;
        let lambda = projector.multipliers(&eval.gradient);
        let mut gradient = eval.gradient;
        projector.project(&mut gradient);
        Ok(Self {
            x: x.to_vec(),
            projector,
            lambda,
            gradient,
            energy: eval.energy,
            terms: eval.terms,
            products: 0,
        })
    }

    /// The configuration x the operator is taken at.
    pub fn position(&self) -> &[V3] {
        &self.x
    }
    /// The projected gradient P∇E at x.
    pub fn gradient(&self) -> &[V3] {
        &self.gradient
    }
    /// E at x.
    pub fn energy(&self) -> f64 {
        self.energy
    }
    /// The energy of each force at x.
    pub fn energy_terms(&self) -> &[(String, f64)] {
        &self.terms
    }
    /// The constraint multipliers λ at x.
    pub fn multipliers(&self) -> &[f64] {
        &self.lambda
    }

    /// field ← P field at x.
    pub fn project(&self, field: &mut [V3]) {
        self.projector.project(field);
    }

    /// ∇L(y) = ∇E(y) − J(y)ᵀλ.
    fn lagrangian_gradient(&self, system: &mut System, y: &[V3]) -> Vec<V3> {
        let mut gradient = system.evaluate(y).gradient;
        let (rows, _) = system.constraint_rows(y);
        rows.add_transpose(&self.lambda, -1.0, &mut gradient);
        gradient
    }

    /// H v = P ∇²L P v (v need not be tangent).
    pub fn apply(&mut self, system: &mut System, v: &[V3]) -> Vec<V3> {
        let mut direction = v.to_vec();
        self.project(&mut direction);
        let size = max_norm(&direction);
        if size == 0.0 {
            return vec![V3::zeros(); v.len()];
        }
        let h = FD_STEP / size;
        let shifted = |sign: f64| -> Vec<V3> {
            self.x
                .iter()
                .zip(&direction)
                .map(|(x, d)| x + d * (sign * h))
                .collect()
        };
        let plus = self.lagrangian_gradient(system, &shifted(1.0));
        let minus = self.lagrangian_gradient(system, &shifted(-1.0));
        let mut product: Vec<V3> = plus
            .iter()
            .zip(&minus)
            .map(|(p, m)| (p - m) / (2.0 * h))
            .collect();
        self.project(&mut product);
        self.products += 1;
        product
    }
}

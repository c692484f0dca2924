//! Second derivatives of `orthogonal_boundary`'s rows, for assembled Hessians.
//!
//! Row k of an edge is the gradient of φ_k = t_k·(u − (u·N̂)N̂) for the basis t_k frozen at the
//! configuration; its Hessian involves second derivatives of the faces' unit normals. It is
//! taken here by central differences of the exact gradient of φ_k for that frozen basis
//! (`frozen_basis_gradient`: the `rows` kernel is that gradient only at the configuration itself,
//! where t_k ⊥ N̂ drops the (t_k·N̂) terms, so differencing `rows` would miss them), one vertex
//! coordinate at a time over the edge's own few vertices (its two ends and the apical and basal
//! faces of its cells), then symmetrised. With a step of 1e-5 on coordinates of order 1 the
//! error is ≈ h²·|∇⁴φ| + ε·|∇φ|/h ≈ 1e-10 relative: it only perturbs the Newton model, never
//! the gradient or the constraint itself. Assembled Hessians of the other rows are closed forms;
//! this one is local and cheap (a few hundred edges on a large plate).

use epivm_core::geometry::face::unit_normal_directional_gradient;
use epivm_core::prelude::*;
use nalgebra::Matrix3;
use rayon::prelude::*;

use super::{perpendicular_basis, BoundaryEdge, OrthogonalBoundary, V3};

/// Finite-difference step on vertex coordinates.
const STEP: f64 = 1e-5;

impl OrthogonalBoundary {
    /// ∇φ_k of φ_k = t_k·(u − (u·N̂)N̂) for the basis frozen, at any configuration (not only
    /// where t_k ⊥ N̂): with P = I − N̂N̂ᵀ and |a| the unnormalised axis,
    /// ∂φ/∂u = t − (t·N̂)N̂ and, through N̂, Σ_f sign_f ∇(w·n̂_f) with
    /// w = −((t·N̂)Pu + (u·N̂)Pt)/|a|. Written into `scratch.gradients` (no allocation: this
    /// runs 6 times per vertex of every edge).
    fn frozen_basis_gradient(
        &self,
        config: &Configuration,
        edge: &BoundaryEdge,
        basis: &[V3; 2],
        scratch: &mut Scratch,
    ) {
        let x = config.positions;
        let u = x[edge.apical as usize] - x[edge.basal as usize];
        let axis = self.axis_with(config, edge, &mut scratch.points);
        let norm = axis.norm();
        let normal = axis / norm;
        let perpendicular = |a: V3| a - normal * a.dot(&normal);
        for (t, gradient) in basis.iter().zip(&mut scratch.gradients) {
            let along_u = t - normal * t.dot(&normal);
            gradient.clear();
            gradient.extend([(edge.apical, along_u), (edge.basal, -along_u)]);
            let w =
                -(perpendicular(u) * t.dot(&normal) + perpendicular(*t) * u.dot(&normal)) / norm;
            for &(f, sign) in &edge.faces {
                config.index.face_points(f, x, &mut scratch.points);
                scratch.local.resize(scratch.points.len(), V3::zeros());
                unit_normal_directional_gradient(&scratch.points, &w, &mut scratch.local);
                gradient.extend(
                    config
                        .index
                        .face_vertices(f)
                        .iter()
                        .zip(&scratch.local)
                        .map(|(&v, g)| (v, g * sign)),
                );
            }
        }
    }

    /// Adds Σ weights[r]·∇²φ_r over all rows (two per edge, in `evaluate`'s order). The edges'
    /// tables are differenced in parallel and added in edge order, so the assembled Hessian is
    /// bitwise the same for any thread count.
    pub(super) fn add_row_hessians(
        &self,
        config: &Configuration,
        weights: &[f64],
        hessian: &mut SparseHessian,
    ) {
        let tables: Vec<(Vec<u32>, Vec<Matrix3<f64>>)> = self
            .edges
            .par_iter()
            .enumerate()
            .map_init(
                || Scratch::new(config.positions),
                |scratch, (e, edge)| {
                    let weights = (weights[2 * e], weights[2 * e + 1]);
                    self.edge_hessian(config, edge, weights, scratch)
                },
            )
            .collect();
        for (local, table) in &tables {
            hessian.add_dense(local, table, 1.0);
        }
    }

    /// One edge's w0·∇²φ_0 + w1·∇²φ_1 over its own vertices (sorted), as an n × n table of
    /// symmetrised 3 × 3 blocks: central differences of the frozen-basis gradients, one vertex
    /// coordinate at a time.
    fn edge_hessian(
        &self,
        config: &Configuration,
        edge: &BoundaryEdge,
        (w0, w1): (f64, f64),
        scratch: &mut Scratch,
    ) -> (Vec<u32>, Vec<Matrix3<f64>>) {
        let index = config.index;
        let basis = perpendicular_basis(&self.axis(config, edge).normalize());
        let mut local: Vec<u32> = vec![edge.apical, edge.basal];
        for &(f, _) in &edge.faces {
            local.extend_from_slice(index.face_vertices(f));
        }
        local.sort_unstable();
        local.dedup();
        let n = local.len();
        // Column (b, k) of the 3n × 3n table: d/dy_bk of Σ_r w_r ∇φ_r.
        let mut columns = vec![0.0; 9 * n * n];
        let mut difference = vec![V3::zeros(); n];
        let mut y = std::mem::take(&mut scratch.positions);
        for (b, &vb) in local.iter().enumerate() {
            for k in 0..3 {
                difference.fill(V3::zeros());
                for sign in [1.0, -1.0] {
                    y[vb as usize][k] = config.positions[vb as usize][k] + sign * STEP;
                    let shifted = Configuration {
                        index,
                        positions: &y,
                    };
                    self.frozen_basis_gradient(&shifted, edge, &basis, scratch);
                    for (gradient, w) in scratch.gradients.iter().zip([w0, w1]) {
                        for (v, g) in gradient {
                            let a = local.binary_search(v).expect("edge vertex");
                            difference[a] += g * (sign * w / (2.0 * STEP));
                        }
                    }
                }
                y[vb as usize][k] = config.positions[vb as usize][k];
                for (a, d) in difference.iter().enumerate() {
                    for r in 0..3 {
                        columns[(3 * a + r) * 3 * n + 3 * b + k] = d[r];
                    }
                }
            }
        }
        scratch.positions = y;
        let at = |i: usize, j: usize| columns[i * 3 * n + j];
        let table = (0..n * n)
            .map(|ab| {
                let (a, b) = (ab / n, ab % n);
                Matrix3::from_fn(|r, c| 0.5 * (at(3 * a + r, 3 * b + c) + at(3 * b + c, 3 * a + r)))
            })
            .collect();
        (local, table)
    }
}

/// One worker's buffers for [`OrthogonalBoundary::edge_hessian`]: a copy of the positions to
/// shift one coordinate at a time (always put back) and the gradient buffers.
struct Scratch {
    positions: Vec<V3>,
    points: Vec<V3>,
    local: Vec<V3>,
    gradients: [Vec<(u32, V3)>; 2],
}

impl Scratch {
    fn new(positions: &[V3]) -> Self {
        Self {
            positions: positions.to_vec(),
            points: Vec::with_capacity(8),
            local: vec![V3::zeros(); 8],
            gradients: [Vec::with_capacity(64), Vec::with_capacity(64)],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use epivm_core::hessian::TangentHessian;
    use epivm_core::testing::SplitMix64;
    use epivm_plugins::prelude::{HexPlate, SurfaceTension};
    use epivm_plugins::vertex_model::volume_constraint::VolumeConstraint;

    fn dot(a: &[V3], b: &[V3]) -> f64 {
        a.iter().zip(b).map(|(p, q)| p.dot(q)).sum()
    }

    /// A perturbed 3 × 3 plate with the three constraints and forces of the bench plate,
    /// restored onto the manifold.
    fn plate() -> (
        System,
        Vec<V3>,
        OrthogonalBoundary,
        epivm_core::mesh::MeshIndex,
    ) {
        let population = HexPlate {
            noise: 0.05,
            ..HexPlate::new(3, 3, 0.7)
        }
        .generate(2)
        .unwrap();
        let index = MeshIndex::build(&population.mesh);
        let mut x = index.gather_positions(&population.mesh);
        let mut bc = OrthogonalBoundary {
            edges: Vec::new(),
            tolerance: 1e-12,
        };
        bc.setup(&population, &index, &x).unwrap();
        let mut second = OrthogonalBoundary {
            edges: Vec::new(),
            tolerance: 1e-12,
        };
        second.setup(&population, &index, &x).unwrap();
        let mut system = System::new(
            index.clone(),
            vec![Box::new(SurfaceTension::default())],
            vec![
                Box::new(VolumeConstraint::with_default_tolerance()),
                Box::new(second),
            ],
        );
        system.setup(&population, &x).unwrap();
        system.restore(&mut x, 0).unwrap();
        (system, x, bc, index)
    }

    /// dᵀ(Σ w_r ∇²φ_r)d against the second difference of Σ w_r φ_r (basis frozen at x) along
    /// d: an independent check of the differenced gradients. Step 1e-4: truncation
    /// ≈ s²|∇⁴φ| ≈ 1e-8 and round-off ≈ ε|Φ|/s² ≈ 1e-8; tolerance 1e-5 relative.
    #[test]
    fn row_hessians_match_second_differences_of_the_rows() {
        let (_, x, bc, index) = plate();
        let config = Configuration {
            index: &index,
            positions: &x,
        };
        let mut rng = SplitMix64::new(4);
        let weights: Vec<f64> = (0..2 * bc.edges.len())
            .map(|_| rng.symmetric(1.0))
            .collect();
        let mut hessian = SparseHessian::new();
        bc.add_row_hessians(&config, &weights, &mut hessian);
        let bases: Vec<[V3; 2]> = bc
            .edges
            .iter()
            .map(|e| perpendicular_basis(&bc.axis(&config, e).normalize()))
            .collect();
        let phi = |p: &[V3]| -> f64 {
            let config = Configuration {
                index: &index,
                positions: p,
            };
            let mut total = 0.0;
            for (e, edge) in bc.edges.iter().enumerate() {
                let axis = bc.axis(&config, edge).normalize();
                let u = p[edge.apical as usize] - p[edge.basal as usize];
                for k in 0..2 {
                    total += weights[2 * e + k] * bases[e][k].dot(&(u - axis * u.dot(&axis)));
                }
            }
            total
        };
        for _ in 0..3 {
            let d: Vec<V3> = x.iter().map(|_| rng.vector(1.0)).collect();
            let s = 1e-4;
            let at = |t: f64| phi(&x.iter().zip(&d).map(|(p, q)| p + q * t).collect::<Vec<_>>());
            let second = (at(s) - 2.0 * at(0.0) + at(-s)) / (s * s);
            let analytic = dot(&d, &hessian.apply(&d));
            assert!(analytic.abs() > 1e-2, "no curvature: {analytic}");
            assert!(
                (analytic - second).abs() < 1e-5 * analytic.abs(),
                "dᵀHd = {analytic}, second difference {second}"
            );
        }
    }

    /// The whole assembled Lagrangian Hessian of the bench plate's system (surface tension,
    /// volumes, orthogonal boundary), projected, equals the matrix-free TangentHessian (central
    /// differences of ∇L with the rows' basis re-taken at each point: the tangent restriction
    /// does not depend on how the manifold's equations are written). 1e-6 relative: the
    /// finite-difference errors of both (≈ 1e-10) with a margin.
    #[test]
    fn assembled_products_with_the_boundary_rows_equal_the_tangent_hessian() {
        let (mut system, x, _, _) = plate();
        let mut matrix_free = TangentHessian::at(&mut system, &x).unwrap();
        let (_, ranges) = system.constraint_rows(&x);
        let mut hessian = SparseHessian::new();
        system
            .lagrangian_hessian(&x, matrix_free.multipliers(), &ranges, &mut hessian)
            .unwrap();
        let mut rng = SplitMix64::new(8);
        for _ in 0..3 {
            let mut v: Vec<V3> = x.iter().map(|_| rng.vector(1.0)).collect();
            matrix_free.project(&mut v);
            let expected = matrix_free.apply(&mut system, &v);
            let mut product = hessian.apply(&v);
            matrix_free.project(&mut product);
            let error: Vec<V3> = product.iter().zip(&expected).map(|(a, b)| a - b).collect();
            let (error, scale) = (dot(&error, &error).sqrt(), dot(&expected, &expected).sqrt());
            assert!(error < 1e-6 * scale, "{error:.3e} of {scale:.3e}");
        }
    }
}

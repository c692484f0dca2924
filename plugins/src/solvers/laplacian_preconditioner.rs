//! A graph-Laplacian preconditioner for first-order minimisers: P = L + c·I, with L the
//! Laplacian of the mesh's edge graph (every pair of consecutive vertices of a face loop: weight
//! 1 within a sheet, `lateral_weight` between a vertex and its apical/basal twin), applied to
//! each Cartesian component alike.
//!
//! Why: the vertex model's stiffness couples neighbouring vertices like a membrane under tension
//! (its Hessian has the Laplacian's structure, Γ times it roughly), so long-wavelength modes are
//! soft by the square of their wavelength, and a first-order method needs more iterations the
//! larger the tissue. P⁻¹ rescales those modes; the shift c (relative to the mean degree) keeps
//! P positive definite and sets the wavelength beyond which modes are treated alike. The lateral
//! weight is measured, not derived: 0.25 took 59 steps on the (23,0) shell against 90 at 1 and
//! 115 at 0 (two uncoupled sheets), and 729 against 919 on the (27,31) plate. P depends
//! on the topology only: its sparse Cholesky factor is computed once per topology, and each
//! application is two sparse triangular solves, sequential (the same bits for any thread
//! count).

use epivm_core::prelude::*;
use epivm_core::sparse_llt::factorize_numeric_llt;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholeskyRaw,
};
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::SymbolicSparseColMat;
use faer::Side;

type V3 = Vector3<f64>;

/// The Cholesky factor L of P = L Lᵀ (in a fill-reducing order) for one topology.
pub struct LaplacianPreconditioner {
    /// L by columns, each column's diagonal entry first.
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
    /// The order: row i of the permuted system is vertex `order[i]`.
    order: Vec<usize>,
    topology_version: u64,
}

fn failed(e: impl std::fmt::Debug) -> Diagnosis {
    Diagnosis::SingularConstraints(format!("Laplacian preconditioner: {e:?}"))
}

impl LaplacianPreconditioner {
    /// Factorises L + shift·d̄·I for the edge graph of `index` (d̄: the mean weighted vertex
    /// degree); the lateral edges (a vertex and its apical/basal twin) weigh `lateral_weight`,
    /// the others 1.
    pub fn new(index: &MeshIndex, shift: f64, lateral_weight: f64) -> Result<Self, Diagnosis> {
        let n = index.vertex_count();
        let mut edges: Vec<(u32, u32)> = Vec::new();
        for f in 0..index.face_count() {
            let loop_ = index.face_vertices(f);
            for (k, &a) in loop_.iter().enumerate() {
                let b = loop_[(k + 1) % loop_.len()];
                edges.push((a.max(b), a.min(b)));
            }
        }
        edges.sort_unstable();
        edges.dedup();
        let weight = |a: u32, b: u32| {
            if index.vertex_twin[a as usize] == b {
                lateral_weight
            } else {
                1.0
            }
        };
        let mut degree = vec![0.0f64; n];
        for &(a, b) in &edges {
            degree[a as usize] += weight(a, b);
            degree[b as usize] += weight(a, b);
        }
        let mean_degree = degree.iter().sum::<f64>() / n.max(1) as f64;
        // Lower triangle by columns: the diagonal, then each edge (row a > column b).
        let mut columns: Vec<Vec<(usize, f64)>> = (0..n)
            .map(|v| vec![(v, degree[v] + shift * mean_degree)])
            .collect();
        for &(a, b) in &edges {
            columns[b as usize].push((a as usize, -weight(a, b)));
        }
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut row_idx = Vec::new();
        let mut values = Vec::new();
        col_ptr.push(0);
        for mut column in columns {
            column.sort_unstable_by_key(|e| e.0);
            row_idx.extend(column.iter().map(|e| e.0));
            values.extend(column.iter().map(|e| e.1));
            col_ptr.push(row_idx.len());
        }
        let pattern = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
        // Simplicial: the factor's columns are then plain compressed columns, which the solves
        // below run through with all three components at once (faer's solves take one
        // component per right-hand-side column).
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SIMPLICIAL,
            ..Default::default()
        };
        let symbolic =
            factorize_symbolic_cholesky(pattern.as_ref(), Side::Lower, Default::default(), params)
                .map_err(failed)?;
        let matrix = faer::sparse::SparseColMatRef::new(pattern.as_ref(), &values);
        let factor = factorize_numeric_llt(&symbolic, matrix).map_err(failed)?;
        let SymbolicCholeskyRaw::Simplicial(simplicial) = symbolic.raw() else {
            return Err(failed("not a simplicial factor"));
        };
        let l = simplicial.factor();
        let col_ptr: Vec<usize> = l.col_ptr().to_vec();
        let row_idx: Vec<usize> = l.row_idx().to_vec();
        if (0..n).any(|j| row_idx.get(col_ptr[j]) != Some(&j)) {
            return Err(failed(
                "a column of the factor does not start at its diagonal",
            ));
        }
        let order = match symbolic.perm() {
            Some(perm) => perm.arrays().0.to_vec(),
            None => (0..n).collect(),
        };
        Ok(Self {
            col_ptr,
            row_idx,
            values: factor,
            order,
            topology_version: index.topology_version,
        })
    }

    /// Whether this factor was built for `index`'s topology.
    pub fn fits(&self, index: &MeshIndex) -> bool {
        self.topology_version == index.topology_version && self.order.len() == index.vertex_count()
    }

    /// field ← P⁻¹ field: the forward solve L z = b and the backward solve Lᵀ x = z in the
    /// factor's order, all three components together, sequentially.
    pub fn apply(&self, field: &mut [V3]) {
        let mut z: Vec<V3> = self.order.iter().map(|&v| field[v]).collect();
        for j in 0..z.len() {
            let range = self.col_ptr[j]..self.col_ptr[j + 1];
            let zj = z[j] / self.values[range.start];
            z[j] = zj;
            for k in range.start + 1..range.end {
                z[self.row_idx[k]] -= zj * self.values[k];
            }
        }
        for j in (0..z.len()).rev() {
            let range = self.col_ptr[j]..self.col_ptr[j + 1];
            let mut zj = z[j];
            for k in range.start + 1..range.end {
                zj -= z[self.row_idx[k]] * self.values[k];
            }
            z[j] = zj / self.values[range.start];
        }
        for (&v, value) in self.order.iter().zip(z) {
            field[v] = value;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solvers::test_scenes::{build, Scene};

    /// P x from the definition (degree + shift·d̄ on the diagonal, −1 per edge), independent of
    /// the factorisation: the edges are collected here from the face loops again.
    fn p_times(index: &MeshIndex, shift: f64, lateral: f64, x: &[V3]) -> Vec<V3> {
        let mut neighbours = vec![std::collections::BTreeSet::new(); index.vertex_count()];
        for f in 0..index.face_count() {
            let loop_ = index.face_vertices(f);
            for (k, &a) in loop_.iter().enumerate() {
                let b = loop_[(k + 1) % loop_.len()];
                neighbours[a as usize].insert(b as usize);
                neighbours[b as usize].insert(a as usize);
            }
        }
        let weight = |v: usize, u: usize| {
            if index.vertex_twin[v] as usize == u {
                lateral
            } else {
                1.0
            }
        };
        let degree: Vec<f64> = (0..x.len())
            .map(|v| neighbours[v].iter().map(|&u| weight(v, u)).sum())
            .collect();
        let mean_degree = degree.iter().sum::<f64>() / x.len() as f64;
        (0..x.len())
            .map(|v| {
                let diagonal = degree[v] + shift * mean_degree;
                neighbours[v]
                    .iter()
                    .fold(x[v] * diagonal, |acc, &u| acc - x[u] * weight(v, u))
            })
            .collect()
    }

    /// apply() is P⁻¹: P (P⁻¹ r) = r to round-off, for a field with every wavelength in it, on
    /// a shell (closed) and a plate (with boundary vertices of lower degree).
    #[test]
    fn apply_inverts_the_shifted_graph_laplacian_of_the_face_loops() {
        for scene in [Scene::Shell, Scene::Plate] {
            let (system, x) = build(scene);
            let (shift, lateral) = (0.01, 0.25);
            let p = LaplacianPreconditioner::new(&system.index, shift, lateral).unwrap();
            assert!(p.fits(&system.index));
            let r: Vec<V3> = x
                .iter()
                .enumerate()
                .map(|(v, y)| y + V3::new((v as f64).sin(), 1.0, (0.37 * v as f64).cos()))
                .collect();
            let mut z = r.clone();
            p.apply(&mut z);
            let back = p_times(&system.index, shift, lateral, &z);
            let scale = max_norm(&r);
            for (a, b) in back.iter().zip(&r) {
                assert!((a - b).norm() < 1e-11 * scale, "{a} vs {b}");
            }
        }
    }
}

//! An assembled, symmetric, sparse Hessian over vertex positions, stored as 3 × 3 blocks.
//!
//! Forces and constraints that know their second derivatives add them here
//! ([`crate::force::Force::add_hessian`], [`crate::constraint::Constraint::add_hessian`]); a
//! solver then factorises the matrix ([`crate::kkt`]). Only the lower block triangle is kept
//! (row vertex ≥ column vertex); of a diagonal block only its lower triangle is used. Blocks
//! are kept in the order they were added and never merged here, so the sum each entry receives
//! (in [`crate::kkt`]) is taken in a fixed order: the same for any thread count.

use nalgebra::{Matrix3, Vector3};

type V3 = Vector3<f64>;
type M3 = Matrix3<f64>;

/// Σ of 3 × 3 blocks H_ij (i ≥ j) added by the contributors, with H_ji = H_ijᵀ implied.
#[derive(Clone, Debug, Default)]
pub struct SparseHessian {
    blocks: Vec<(u32, u32, M3)>,
}

impl SparseHessian {
    /// An empty matrix.
    pub fn new() -> Self {
        Self::default()
    }

    /// Removes every block, keeping the allocation.
    pub fn clear(&mut self) {
        self.blocks.clear();
    }

    /// H_ij += m (and H_ji += mᵀ); for i = j, m should be symmetric.
    pub fn add(&mut self, i: u32, j: u32, m: M3) {
        if i >= j {
            self.blocks.push((i, j, m));
        } else {
            self.blocks.push((j, i, m.transpose()));
        }
    }

    /// Adds `scale` × a symmetric dense table over `vertices` (`table[a * n + b]` = ∂²/∂r_a∂r_b,
    /// n = `vertices.len()`), e.g. one face's kernel Hessian. Only pairs whose row vertex is not
    /// below the column vertex are stored (the others are their transposes).
    pub fn add_dense(&mut self, vertices: &[u32], table: &[M3], scale: f64) {
        let n = vertices.len();
        debug_assert_eq!(table.len(), n * n);
        for (a, &va) in vertices.iter().enumerate() {
            for (b, &vb) in vertices.iter().enumerate() {
                if va >= vb {
                    self.blocks.push((va, vb, table[a * n + b] * scale));
                }
            }
        }
    }

    /// The blocks (row vertex ≥ column vertex) in the order they were added.
    pub fn blocks(&self) -> &[(u32, u32, M3)] {
        &self.blocks
    }

    /// Number of blocks added (with repeats).
    pub fn len(&self) -> usize {
        self.blocks.len()
    }

    /// Whether nothing was added.
    pub fn is_empty(&self) -> bool {
        self.blocks.is_empty()
    }

    /// H·v, with the lower triangle of each diagonal block mirrored.
    pub fn apply(&self, v: &[V3]) -> Vec<V3> {
        let mut out = vec![V3::zeros(); v.len()];
        for &(i, j, m) in &self.blocks {
            let (i, j) = (i as usize, j as usize);
            if i == j {
                out[i] += lower_symmetric(&m) * v[i];
            } else {
                out[i] += m * v[j];
                out[j] += m.transpose() * v[i];
            }
        }
        out
    }
}

/// The symmetric matrix with `m`'s lower triangle.
pub fn lower_symmetric(m: &M3) -> M3 {
    let mut s = *m;
    for r in 0..3 {
        for c in r + 1..3 {
            s[(r, c)] = m[(c, r)];
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn products_use_both_triangles_of_the_stored_blocks() {
        let mut h = SparseHessian::new();
        let m = M3::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0);
        // Added above the diagonal: stored transposed below it.
        h.add(0, 2, m);
        h.add(1, 1, M3::new(2.0, 9.0, 9.0, 1.0, 3.0, 9.0, 0.0, 4.0, 5.0));
        let v = vec![V3::new(1.0, 0.0, 0.0), V3::new(0.0, 1.0, 0.0), V3::x()];
        let out = h.apply(&v);
        // Row block 0: m · v2 = first column of m; row block 2: mᵀ · v0 = first row of m.
        assert_eq!(out[0], V3::new(1.0, 4.0, 7.0));
        assert_eq!(out[2], V3::new(1.0, 2.0, 3.0));
        // Diagonal block: lower triangle mirrored, second column = (1, 3, 4).
        assert_eq!(out[1], V3::new(1.0, 3.0, 4.0));
        assert_eq!(h.blocks()[0].0, 2);
    }
}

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
//! count). In a monolayer the apical and basal sheets have the same edge graph, and P splits
//! exactly into a problem for the sum and one for the difference of each twin pair, each of
//! half the size: the two factors hold 2.05–2.13× fewer values than P's (89 214 against
//! 183 319 on the (12,0) shell, 944 238 against 2 014 485 on (32,0)), and they are solved side
//! by side.

use epivm_core::mesh::NO_TWIN;
use epivm_core::prelude::*;

use super::v3_cholesky::V3Cholesky;

type V3 = Vector3<f64>;

/// P⁻¹ for one topology: one factor of P, or two of half the size for a monolayer.
pub struct LaplacianPreconditioner {
    factors: Factors,
    vertex_count: usize,
    topology_version: u64,
}

/// How P is factorised.
enum Factors {
    /// P itself (a surface, or sheets whose edge graphs differ).
    Whole(V3Cholesky),
    /// A monolayer whose apical and basal edge graphs are the same under the twin map: P
    /// commutes with swapping every vertex with its twin, so it keeps the sum x_a + x_b and the
    /// difference x_a − x_b of each pair apart, acting on them as Q + σI and Q + (σ + 2w)I,
    /// with Q the Laplacian of one sheet's graph, σ the shift and w the lateral weight. Two
    /// factors of half the size, with less fill than P's (a sheet's separators are half as
    /// large), solved side by side.
    Split {
        /// The apical and the basal vertex of each pair.
        apical: Vec<u32>,
        basal: Vec<u32>,
        sum: V3Cholesky,
        difference: V3Cholesky,
    },
}

/// The mesh's edges (every pair of consecutive vertices of a face loop), each once as
/// (larger, smaller) dense index, sorted.
fn edges_of(index: &MeshIndex) -> Vec<(u32, u32)> {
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
    edges
}

/// The lower triangle of (graph Laplacian + diagonal) by columns: `diagonal[v]` on the
/// diagonal (the degree included by the caller), −weight per edge (row a > column b).
fn lower_columns(diagonal: &[f64], edges: &[(u32, u32, f64)]) -> Vec<Vec<(usize, f64)>> {
    let mut columns: Vec<Vec<(usize, f64)>> = diagonal
        .iter()
        .enumerate()
        .map(|(v, &d)| vec![(v, d)])
        .collect();
    for &(a, b, weight) in edges {
        columns[b as usize].push((a as usize, -weight));
    }
    columns
}

impl LaplacianPreconditioner {
    /// Factorises P = L + shift·d̄·I for the edge graph of `index` (d̄: the mean weighted vertex
    /// degree); the lateral edges (a vertex and its apical/basal twin) weigh `lateral_weight`,
    /// the others 1. A monolayer whose two sheets have the same edge graph is factorised as a
    /// sum and a difference problem (the same P, see [`Factors::Split`]).
    pub fn new(index: &MeshIndex, shift: f64, lateral_weight: f64) -> Result<Self, Diagnosis> {
        Self::build(index, shift, lateral_weight, true)
    }

    /// [`Self::new`], with the split into sum and difference problems allowed or not.
    pub(crate) fn build(
        index: &MeshIndex,
        shift: f64,
        lateral_weight: f64,
        allow_split: bool,
    ) -> Result<Self, Diagnosis> {
        let n = index.vertex_count();
        let edges = edges_of(index);
        let weight = |a: u32, b: u32| {
            let lateral = index.vertex_twin[a as usize] == b;
            if lateral {
                lateral_weight
            } else {
                1.0
            }
        };
        let weighted: Vec<(u32, u32, f64)> =
            edges.iter().map(|&(a, b)| (a, b, weight(a, b))).collect();
        let mut degree = vec![0.0f64; n];
        for &(a, b, weight) in &weighted {
            degree[a as usize] += weight;
            degree[b as usize] += weight;
        }
        let mean_degree = degree.iter().sum::<f64>() / n.max(1) as f64;
        let sigma = shift * mean_degree;
        let split = if allow_split {
            Self::split(index, &edges, sigma, lateral_weight)?
        } else {
            None
        };
        let factors = match split {
            Some(split) => split,
            None => {
                let diagonal: Vec<f64> = degree.iter().map(|d| d + sigma).collect();
                Factors::Whole(V3Cholesky::new(lower_columns(&diagonal, &weighted))?)
            }
        };
        Ok(Self {
            factors,
            vertex_count: n,
            topology_version: index.topology_version,
        })
    }

    /// The sum and difference factors where every vertex has a twin on the other sheet, each
    /// pair is joined by a lateral edge, no other edge joins the sheets, and the twin map takes
    /// the apical edges onto the basal ones; `None` otherwise.
    fn split(
        index: &MeshIndex,
        edges: &[(u32, u32)],
        sigma: f64,
        lateral_weight: f64,
    ) -> Result<Option<Factors>, Diagnosis> {
        let n = index.vertex_count();
        let twin = &index.vertex_twin;
        let paired = (0..n).all(|v| {
            let t = twin[v];
            t != NO_TWIN
                && twin[t as usize] as usize == v
                && index.vertex_side[v] != index.vertex_side[t as usize]
        });
        if n == 0 || !paired {
            return Ok(None);
        }
        let apical: Vec<u32> = (0..n as u32)
            .filter(|&v| index.vertex_side[v as usize] == Side::Apical)
            .collect();
        let basal: Vec<u32> = apical.iter().map(|&a| twin[a as usize]).collect();
        let mut pair_of = vec![0u32; n];
        for (p, (&a, &b)) in apical.iter().zip(&basal).enumerate() {
            pair_of[a as usize] = p as u32;
            pair_of[b as usize] = p as u32;
        }
        let (mut apical_edges, mut basal_edges, mut lateral) = (Vec::new(), Vec::new(), 0);
        for &(a, b) in edges {
            let (side_a, side_b) = (index.vertex_side[a as usize], index.vertex_side[b as usize]);
            if twin[a as usize] == b {
                lateral += 1;
                continue;
            }
            if side_a != side_b {
                return Ok(None);
            }
            let (p, q) = (pair_of[a as usize], pair_of[b as usize]);
            let edge = (p.max(q), p.min(q), 1.0);
            match side_a {
                Side::Apical => apical_edges.push(edge),
                Side::Basal => basal_edges.push(edge),
            }
        }
        let key = |e: &(u32, u32, f64)| (e.0, e.1);
        apical_edges.sort_unstable_by_key(key);
        basal_edges.sort_unstable_by_key(key);
        let same = apical_edges.iter().map(key).eq(basal_edges.iter().map(key));
        if lateral != apical.len() || !same {
            return Ok(None);
        }
        let mut sheet_degree = vec![0.0f64; apical.len()];
        for &(p, q, _) in &apical_edges {
            sheet_degree[p as usize] += 1.0;
            sheet_degree[q as usize] += 1.0;
        }
        let factor = |diagonal_shift: f64| {
            let diagonal: Vec<f64> = sheet_degree.iter().map(|d| d + diagonal_shift).collect();
            V3Cholesky::new(lower_columns(&diagonal, &apical_edges))
        };
        Ok(Some(Factors::Split {
            sum: factor(sigma)?,
            difference: factor(sigma + 2.0 * lateral_weight)?,
            apical,
            basal,
        }))
    }

    /// Whether this factor was built for `index`'s topology.
    pub fn fits(&self, index: &MeshIndex) -> bool {
        self.topology_version == index.topology_version && self.vertex_count == index.vertex_count()
    }

    /// Whether P was split into sum and difference problems (see [`Factors::Split`]).
    pub fn is_split(&self) -> bool {
        matches!(self.factors, Factors::Split { .. })
    }

    /// The values stored in the factor(s): the fill that each application runs through.
    pub fn stored_values(&self) -> usize {
        match &self.factors {
            Factors::Whole(p) => p.stored_values(),
            Factors::Split {
                sum, difference, ..
            } => sum.stored_values() + difference.stored_values(),
        }
    }

    /// field ← P⁻¹ field. Split: the sum and difference solves run side by side (each
    /// sequential, so the bits do not depend on the thread count).
    pub fn apply(&self, field: &mut [V3]) {
        match &self.factors {
            Factors::Whole(p) => p.solve(field),
            Factors::Split {
                apical,
                basal,
                sum,
                difference,
            } => {
                let pairs = apical.iter().zip(basal);
                let (mut s, mut t): (Vec<V3>, Vec<V3>) = pairs
                    .map(|(&a, &b)| {
                        let (xa, xb) = (field[a as usize], field[b as usize]);
                        (xa + xb, xa - xb)
                    })
                    .unzip();
                rayon::join(|| sum.solve(&mut s), || difference.solve(&mut t));
                for (p, (&a, &b)) in apical.iter().zip(basal).enumerate() {
                    field[a as usize] = (s[p] + t[p]) * 0.5;
                    field[b as usize] = (s[p] - t[p]) * 0.5;
                }
            }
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
    /// a shell (closed) and a plate (with boundary vertices of lower degree), by the split into
    /// sum and difference problems (chosen on both monolayers) and by the whole factor.
    #[test]
    fn apply_inverts_the_shifted_graph_laplacian_of_the_face_loops() {
        for scene in [Scene::Shell, Scene::Plate] {
            let (system, x) = build(scene);
            let (shift, lateral) = (0.01, 0.25);
            let r: Vec<V3> = x
                .iter()
                .enumerate()
                .map(|(v, y)| y + V3::new((v as f64).sin(), 1.0, (0.37 * v as f64).cos()))
                .collect();
            let scale = max_norm(&r);
            for allow_split in [true, false] {
                let p = LaplacianPreconditioner::build(&system.index, shift, lateral, allow_split)
                    .unwrap();
                assert!(p.fits(&system.index));
                assert_eq!(p.is_split(), allow_split, "{scene:?}");
                let mut z = r.clone();
                p.apply(&mut z);
                let back = p_times(&system.index, shift, lateral, &z);
                for (a, b) in back.iter().zip(&r) {
                    assert!((a - b).norm() < 1e-11 * scale, "{a} vs {b}");
                }
            }
        }
    }

    /// The split's two half-size factors hold fewer values than P's own factor (the reason to
    /// split), on both monolayers.
    #[test]
    fn the_split_factors_of_a_monolayer_have_less_fill_than_the_whole_one() {
        for scene in [Scene::Shell, Scene::Plate] {
            let (system, _) = build(scene);
            let fill = |split| {
                LaplacianPreconditioner::build(&system.index, 0.01, 0.25, split)
                    .unwrap()
                    .stored_values()
            };
            let (split, whole) = (fill(true), fill(false));
            assert!(split < whole, "{scene:?}: {split} vs {whole}");
        }
    }
}

//! The L-BFGS two-loop recursion d = −H g, with its passes over the fields fused.
//!
//! The textbook recursion makes five passes over a field per stored pair (a dot product, then
//! an update of q, in each loop, and one more update with P⁻¹y when preconditioned). On large
//! meshes the pairs do not fit in cache (ten pairs of a 10 242-cell shell are 30 MB), so the
//! recursion is bound by memory traffic: 4.6–5.2 ms of a 44 ms iteration on the (32,0) shell.
//! Here one pass updates q with one pair and takes the next pair's dot product with the updated
//! q; the preconditioned loop applies every P⁻¹y in one pass, together with the scale γ and the
//! first dot product of the second loop; and the last update of the first loop, whose q a
//! preconditioned recursion replaces by P⁻¹g, is skipped. Every entry and every dot product is
//! computed by the same operations in the same order as in the textbook loops, so the
//! direction is bitwise the same (tested against them).

use std::collections::VecDeque;

use epivm_core::prelude::*;

use super::measure::{axpy, dot};

type V3 = Vector3<f64>;

/// One stored curvature pair with ρ = 1/(sᵀy), and P⁻¹y when preconditioned (else empty).
pub(super) struct Pair {
    pub(super) s: Vec<V3>,
    pub(super) y: Vec<V3>,
    pub(super) rho: f64,
    pub(super) hy: Vec<V3>,
}

/// The start of a dot product: `Sum for f64` folds from −0.0 (so that a sum of −0.0 terms
/// stays −0.0); the fused loops accumulate from the same value to keep the same bits.
const SUM_START: f64 = -0.0;

/// d = −H g for the pairs (oldest first) and the scale γ of H₀ = γ·P⁻¹; `hg` is P⁻¹g when
/// preconditioned (the pairs then hold P⁻¹y), else H₀ = γ·I.
pub(super) fn direction(
    pairs: &VecDeque<Pair>,
    gamma: f64,
    g: &[V3],
    hg: Option<&[V3]>,
) -> Vec<V3> {
    let newest_first: Vec<&Pair> = pairs.iter().rev().collect();
    let mut q = g.to_vec();
    // First loop, newest pair first: aᵢ = ρᵢ sᵢᵀq, then q ← q − aᵢ yᵢ; the update with pair i
    // and the dot product of pair i + 1 share one pass.
    let mut a = Vec::with_capacity(newest_first.len());
    if let Some(first) = newest_first.first() {
        let mut s_dot_q = dot(&first.s, &q);
        for (k, pair) in newest_first.iter().enumerate() {
            let ai = pair.rho * s_dot_q;
            a.push(ai);
            match newest_first.get(k + 1) {
                Some(next) => s_dot_q = axpy_then_dot(&mut q, -ai, &pair.y, &next.s),
                // P⁻¹q is formed from P⁻¹g below: this q is not used again.
                None if hg.is_some() => {}
                None => axpy(&mut q, -ai, &pair.y),
            }
        }
    }
    // q ← −γ·P⁻¹q (P⁻¹q = P⁻¹g − Σ aᵢ P⁻¹yᵢ by linearity) in one pass, which also takes the
    // second loop's first dot product y₀ᵀq.
    let oldest = newest_first.last();
    let mut y_dot_q = SUM_START;
    match hg {
        Some(hg) => {
            for (v, out) in q.iter_mut().enumerate() {
                let mut entry = hg[v];
                for (pair, ai) in newest_first.iter().zip(&a) {
                    entry += pair.hy[v] * -ai;
                }
                entry *= -gamma;
                *out = entry;
                if let Some(oldest) = oldest {
                    y_dot_q += oldest.y[v].dot(out);
                }
            }
        }
        None => {
            for (v, out) in q.iter_mut().enumerate() {
                *out *= -gamma;
                if let Some(oldest) = oldest {
                    y_dot_q += oldest.y[v].dot(out);
                }
            }
        }
    }
    // Second loop, oldest pair first: bᵢ = ρᵢ yᵢᵀq, then q ← q + (−aᵢ − bᵢ) sᵢ; the update
    // with pair i and the dot product of pair i + 1 share one pass.
    let oldest_first: Vec<&Pair> = pairs.iter().collect();
    for (k, (pair, ai)) in oldest_first.iter().zip(a.iter().rev()).enumerate() {
        let b = pair.rho * y_dot_q;
        let c = -ai - b;
        match oldest_first.get(k + 1) {
            Some(next) => y_dot_q = axpy_then_dot(&mut q, c, &pair.s, &next.y),
            None => axpy(&mut q, c, &pair.s),
        }
    }
    q
}

/// q ← q + c·b, returning nextᵀq for the updated q, in one pass: bitwise `axpy(q, c, b)`
/// followed by `dot(next, q)`.
fn axpy_then_dot(q: &mut [V3], c: f64, b: &[V3], next: &[V3]) -> f64 {
    let mut sum = SUM_START;
    for ((q, b), n) in q.iter_mut().zip(b).zip(next) {
        *q += b * c;
        sum += n.dot(q);
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use epivm_core::testing::SplitMix64;

    /// The textbook two-loop recursion (Nocedal & Wright, Algorithm 7.4), with H₀ = γ·P⁻¹
    /// applied through the stored P⁻¹y.
    fn textbook(pairs: &VecDeque<Pair>, gamma: f64, g: &[V3], hg: Option<&[V3]>) -> Vec<V3> {
        let mut q = g.to_vec();
        let mut a = Vec::new();
        for pair in pairs.iter().rev() {
            let ai = pair.rho * dot(&pair.s, &q);
            axpy(&mut q, -ai, &pair.y);
            a.push(ai);
        }
        if let Some(hg) = hg {
            q = hg.to_vec();
            for (pair, ai) in pairs.iter().rev().zip(&a) {
                axpy(&mut q, -ai, &pair.hy);
            }
        }
        q.iter_mut().for_each(|v| *v *= -gamma);
        for (pair, ai) in pairs.iter().zip(a.into_iter().rev()) {
            let b = pair.rho * dot(&pair.y, &q);
            axpy(&mut q, -ai - b, &pair.s);
        }
        q
    }

    fn field(rng: &mut SplitMix64, n: usize) -> Vec<V3> {
        (0..n).map(|_| rng.vector(1.0)).collect()
    }

    #[test]
    fn the_fused_recursion_gives_the_textbook_direction_bit_for_bit() {
        let mut rng = SplitMix64::new(11);
        let n = 257;
        for preconditioned in [false, true] {
            for memory in [0, 1, 2, 7] {
                let pairs: VecDeque<Pair> = (0..memory)
                    .map(|_| {
                        let (s, y) = (field(&mut rng, n), field(&mut rng, n));
                        let rho = 1.0 / (1.0 + rng.symmetric(0.5));
                        let hy = if preconditioned {
                            field(&mut rng, n)
                        } else {
                            Vec::new()
                        };
                        Pair { s, y, rho, hy }
                    })
                    .collect();
                let g = field(&mut rng, n);
                let hg = preconditioned.then(|| field(&mut rng, n));
                let gamma = 0.37;
                let fused = direction(&pairs, gamma, &g, hg.as_deref());
                let expected = textbook(&pairs, gamma, &g, hg.as_deref());
                let bits = |f: &[V3]| -> Vec<u64> {
                    f.iter()
                        .flat_map(|v| v.iter().map(|c| c.to_bits()))
                        .collect()
                };
                assert_eq!(
                    bits(&fused),
                    bits(&expected),
                    "memory {memory}, preconditioned {preconditioned}"
                );
            }
        }
    }
}

//! Second derivatives of the face kernels in [`super::face`]: the centroid-fan area and the
//! volume term, as dense n × n tables of 3 × 3 blocks (`out[a * n + b]` = ∂²/∂r_a∂r_b).
//!
//! A fan triangle's doubled area vector is t = U × V with U = r_i − p, V = r_j − p and the
//! passive centroid p = (1/n) Σ r_k. With n̂ = t/|t| and the projector Q = (I − n̂n̂ᵀ)/|t|,
//! ½|t| has the Hessian in (U, V)
//!   ½ Jᵀ Q J + ½ [[0, −[n̂]×], [[n̂]×, 0]],   J = [−[V]×, [U]×] (= ∂t/∂(U, V)),
//! the first term from the norm, the second from the bilinear cross product. It is gathered
//! onto the slots (r_i, r_j, p) and the centroid slot is spread over the vertices with weight
//! 1/n (p is linear in them), so the blocks are exact, not approximations.

use nalgebra::{Matrix3, Vector3};

use super::face::centroid;

type V3 = Vector3<f64>;
type M3 = Matrix3<f64>;

/// Hessian of [`super::face::area`]; `out` (resized to n², overwritten) holds the blocks.
/// A degenerate fan triangle (zero area) contributes nothing, as in the gradient.
pub fn area_hessian(points: &[V3], out: &mut Vec<M3>) {
    let n = points.len();
    let c = centroid(points);
    // Local table over n + 1 slots: the vertices and the centroid (slot n).
    let m = n + 1;
    let mut local = vec![M3::zeros(); m * m];
    for i in 0..n {
        let j = (i + 1) % n;
        let (u, v) = (points[i] - c, points[j] - c);
        let t = u.cross(&v);
        let norm = t.norm();
        if norm == 0.0 {
            continue;
        }
        let normal = t / norm;
        let q = (M3::identity() - normal * normal.transpose()) / norm;
        let (ju, jv) = (-v.cross_matrix(), u.cross_matrix());
        let huu = 0.5 * ju.transpose() * q * ju;
        let hvv = 0.5 * jv.transpose() * q * jv;
        let huv = 0.5 * ju.transpose() * q * jv - 0.5 * normal.cross_matrix();
        let hvu = huv.transpose();
        // U = r_i − p and V = r_j − p: coefficients +1 on their vertex, −1 on the centroid.
        let p = n;
        local[i * m + i] += huu;
        local[i * m + j] += huv;
        local[j * m + i] += hvu;
        local[j * m + j] += hvv;
        local[i * m + p] -= huu + huv;
        local[p * m + i] -= huu + hvu;
        local[j * m + p] -= hvu + hvv;
        local[p * m + j] -= huv + hvv;
        local[p * m + p] += huu + huv + hvu + hvv;
    }
    spread_centroid(&local, n, out);
}

/// out_ab = L_ab + (L_ap + L_pb)/n + L_pp/n² for the (n + 1)-slot table L (p = slot n).
fn spread_centroid(local: &[M3], n: usize, out: &mut Vec<M3>) {
    let m = n + 1;
    let w = 1.0 / n as f64;
    out.clear();
    out.resize(n * n, M3::zeros());
    let pp = local[n * m + n] * (w * w);
    for a in 0..n {
        for b in 0..n {
            out[a * n + b] = local[a * m + b] + (local[a * m + n] + local[n * m + b]) * w + pp;
        }
    }
}

/// Hessian of [`super::face::volume_term`] for a fixed `origin` o; `out` as in
/// [`area_hessian`]. With q = p − o, S = ½ Σ r_i × r_{i+1} and D_b = ½(r_{b−1} − r_{b+1})
/// (so dS = Σ_b D_b × δr_b), (1/3) q·S has the blocks
///   (1/3n)([D_b]× − [D_a]×)  for every (a, b),  plus ±(1/6)[q]× at (i, i ∓ 1).
pub fn volume_term_hessian(points: &[V3], origin: &V3, out: &mut Vec<M3>) {
    let n = points.len();
    let q = centroid(points) - origin;
    let d: Vec<M3> = (0..n)
        .map(|b| (0.5 * (points[(b + n - 1) % n] - points[(b + 1) % n])).cross_matrix())
        .collect();
    out.clear();
    out.resize(n * n, M3::zeros());
    let w = 1.0 / (3.0 * n as f64);
    for a in 0..n {
        for b in 0..n {
            out[a * n + b] = (d[b] - d[a]) * w;
        }
    }
    let qx = q.cross_matrix() / 6.0;
    for i in 0..n {
        out[i * n + (i + n - 1) % n] += qx;
        out[i * n + (i + 1) % n] -= qx;
    }
}

#[cfg(test)]
mod tests {
    use super::super::face::{area_with_gradient, volume_term_gradient};
    use super::*;
    use crate::testing::{random_polygon, SplitMix64};

    /// Central differences of an analytic gradient, column by column, against the blocks.
    /// Step 1e-6 on coordinates of order 1: truncation O(h²·|∇³|) ≈ 1e-12 and round-off
    /// ε·|∇|/h ≈ 1e-10, so 1e-7 relative to the largest entry leaves a 1000× margin while any
    /// wrong sign or missing term (entries of order 0.1–1) fails by orders of magnitude.
    fn check_hessian(
        points: &[V3],
        hessian: impl Fn(&[V3], &mut Vec<M3>),
        gradient: impl Fn(&[V3], &mut [V3]),
    ) {
        let n = points.len();
        let mut analytic = Vec::new();
        hessian(points, &mut analytic);
        let scale = analytic.iter().map(|m| m.amax()).fold(0.0, f64::max);
        assert!(scale > 1e-3, "a test without curvature proves nothing");
        let h = 1e-6;
        let (mut plus, mut minus) = (vec![V3::zeros(); n], vec![V3::zeros(); n]);
        for b in 0..n {
            for k in 0..3 {
                let mut probe = points.to_vec();
                probe[b][k] += h;
                gradient(&probe, &mut plus);
                probe[b][k] -= 2.0 * h;
                gradient(&probe, &mut minus);
                for a in 0..n {
                    let column = (plus[a] - minus[a]) / (2.0 * h);
                    let exact = analytic[a * n + b].column(k);
                    let error = (column - exact).amax();
                    assert!(
                        error < 1e-7 * scale,
                        "block ({a}, {b}) column {k}: {exact:?} vs {column:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn area_hessian_matches_differences_of_the_area_gradient() {
        for (n, seed, noise) in [
            (3, 1, 0.2),
            (4, 2, 0.3),
            (5, 3, 0.3),
            (6, 4, 0.4),
            (7, 5, 0.2),
        ] {
            let points = random_polygon(n, seed, noise);
            check_hessian(&points, area_hessian, |p, g| {
                area_with_gradient(p, g);
            });
        }
    }

    #[test]
    fn volume_term_hessian_matches_differences_of_its_gradient() {
        let mut rng = SplitMix64::new(11);
        for (n, seed) in [(3, 1), (4, 2), (6, 3), (7, 4)] {
            let points = random_polygon(n, seed, 0.3);
            let origin = rng.vector(0.8);
            check_hessian(
                &points,
                |p, out| volume_term_hessian(p, &origin, out),
                |p, g| volume_term_gradient(p, &origin, g),
            );
        }
    }
}

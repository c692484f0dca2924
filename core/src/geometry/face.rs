//! Face kernels: a face is triangulated around its passive centroid p = (1/n) Σ r_i
//! (supplement IV of the paper), so area and volume are defined for non-planar faces.
//! Every gradient includes the centroid's dependence on all face vertices (chain rule).

use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// Passive centroid: the plain average of the face's vertices.
pub fn centroid(points: &[V3]) -> V3 {
    points.iter().sum::<V3>() / points.len() as f64
}

/// Vector area S = ½ Σ r_i × r_{i+1}; equals the sum of the fan triangles' area vectors around
/// any point, in particular the centroid. Its direction is the face's mean normal.
pub fn vector_area(points: &[V3]) -> V3 {
    let n = points.len();
    (0..n)
        .map(|i| points[i].cross(&points[(i + 1) % n]))
        .sum::<V3>()
        * 0.5
}

/// Unit normal from the vector area (zero for a degenerate face).
pub fn unit_normal(points: &[V3]) -> V3 {
    let s = vector_area(points);
    let norm = s.norm();
    if norm > 0.0 {
        s / norm
    } else {
        V3::zeros()
    }
}

/// Area of the centroid fan: Σ_i ½ |(r_i − p) × (r_{i+1} − p)|.
pub fn area(points: &[V3]) -> f64 {
    let c = centroid(points);
    let n = points.len();
    (0..n)
        .map(|i| 0.5 * (points[i] - c).cross(&(points[(i + 1) % n] - c)).norm())
        .sum()
}

/// Area and its gradient; `gradient[i]` (overwritten) is ∂A/∂r_i.
pub fn area_with_gradient(points: &[V3], gradient: &mut [V3]) -> f64 {
    let n = points.len();
    let c = centroid(points);
    let mut total = 0.0;
    let mut d_centroid = V3::zeros();
    gradient[..n].fill(V3::zeros());
    for i in 0..n {
        let j = (i + 1) % n;
        let (u, v) = (points[i] - c, points[j] - c);
        let twice = u.cross(&v);
        let norm = twice.norm();
        if norm == 0.0 {
            continue; // a degenerate triangle has zero area and a zero subgradient
        }
        total += 0.5 * norm;
        let normal = twice / norm;
        let du = 0.5 * v.cross(&normal);
        let dv = 0.5 * normal.cross(&u);
        gradient[i] += du;
        gradient[j] += dv;
        d_centroid -= du + dv;
    }
    let share = d_centroid / n as f64;
    for g in &mut gradient[..n] {
        *g += share;
    }
    total
}

/// Gradient of w·S with respect to each vertex, for a fixed vector w: ½ (r_{i+1} − r_{i−1}) × w.
pub fn vector_area_directional_gradient(points: &[V3], w: &V3, gradient: &mut [V3]) {
    let n = points.len();
    for i in 0..n {
        let next = points[(i + 1) % n];
        let prev = points[(i + n - 1) % n];
        gradient[i] = 0.5 * (next - prev).cross(w);
    }
}

/// Gradient of w·n̂ with respect to each vertex, n̂ = S/|S| (zero for a degenerate face).
pub fn unit_normal_directional_gradient(points: &[V3], w: &V3, gradient: &mut [V3]) {
    let s = vector_area(points);
    let norm = s.norm();
    if norm == 0.0 {
        gradient[..points.len()].fill(V3::zeros());
        return;
    }
    let normal = s / norm;
    // d(w·n̂) = (w − (w·n̂) n̂)·dS / |S|
    let projected = (w - normal * w.dot(&normal)) / norm;
    vector_area_directional_gradient(points, &projected, gradient);
}

/// Signed volume contribution of the face's fan relative to `origin`: (1/3)(p − o)·S.
/// Summed over a closed, outward-oriented cell it gives the cell volume.
pub fn volume_term(points: &[V3], origin: &V3) -> f64 {
    (centroid(points) - origin).dot(&vector_area(points)) / 3.0
}

/// Gradient of [`volume_term`] for a fixed origin: (1/3)[S/n + ½ (r_{i+1} − r_{i−1}) × (p − o)].
pub fn volume_term_gradient(points: &[V3], origin: &V3, gradient: &mut [V3]) {
    volume_term_with_gradient(points, origin, gradient);
}

/// [`volume_term`] and its gradient ([`volume_term_gradient`]) from one centroid and one vector
/// area: the same operations in the same order as the two apart, so the same bits.
pub fn volume_term_with_gradient(points: &[V3], origin: &V3, gradient: &mut [V3]) -> f64 {
    let n = points.len();
    let area = vector_area(points);
    let arm = centroid(points) - origin;
    let term = arm.dot(&area) / 3.0;
    let s = area / n as f64;
    vector_area_directional_gradient(points, &arm, gradient);
    for g in &mut gradient[..n] {
        *g = (*g + s) / 3.0;
    }
    term
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{check_gradient, random_polygon};

    #[test]
    fn planar_square_has_unit_area_and_normal_z() {
        let square = [
            V3::new(0.0, 0.0, 0.0),
            V3::new(1.0, 0.0, 0.0),
            V3::new(1.0, 1.0, 0.0),
            V3::new(0.0, 1.0, 0.0),
        ];
        assert!((area(&square) - 1.0).abs() < 1e-15);
        assert!((unit_normal(&square) - V3::z()).norm() < 1e-15);
        assert!((centroid(&square) - V3::new(0.5, 0.5, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn regular_hexagon_area_is_zeta_s_squared() {
        let s = 0.7;
        let hexagon: Vec<V3> = (0..6)
            .map(|i| {
                let t = std::f64::consts::PI / 3.0 * i as f64;
                V3::new(s * t.cos(), s * t.sin(), 0.3)
            })
            .collect();
        let zeta = 1.5 * 3f64.sqrt();
        assert!((area(&hexagon) - zeta * s * s).abs() < 1e-14);
    }

    #[test]
    fn area_gradient_matches_finite_differences_on_nonplanar_faces() {
        for seed in 0..20 {
            let points = random_polygon(3 + seed % 6, seed as u64, 0.4);
            check_gradient(&points, area, |p, g| {
                area_with_gradient(p, g);
            });
        }
    }

    #[test]
    fn normal_and_volume_gradients_match_finite_differences() {
        let w = V3::new(0.3, -0.8, 0.5);
        let origin = V3::new(0.1, 0.2, -0.4);
        for seed in 0..20 {
            let points = random_polygon(3 + seed % 6, 100 + seed as u64, 0.4);
            check_gradient(
                &points,
                |p| w.dot(&unit_normal(p)),
                |p, g| unit_normal_directional_gradient(p, &w, g),
            );
            check_gradient(
                &points,
                |p| volume_term(p, &origin),
                |p, g| volume_term_gradient(p, &origin, g),
            );
        }
    }
}

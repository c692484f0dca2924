//! Whether two triangles in space interpenetrate, by the separating-axis theorem.
//!
//! Two convex sets are disjoint iff some axis separates their projections. For two triangles
//! the candidates are the two normals, the nine cross products of an edge of one with an edge of
//! the other, and, for coplanar triangles where those degenerate, the six in-plane edge normals.
//! Only strictly disjoint projections separate: triangles that touch count as in contact (a
//! triangle's projection on its own normal is a single point, so "touching" cannot be told from
//! "piercing" there). Triangles that share a vertex meet by construction; the broad phase skips
//! them.

use nalgebra::Vector3;

type V3 = Vector3<f64>;

fn interval(triangle: &[V3; 3], axis: &V3) -> (f64, f64) {
    let d = triangle.map(|p| p.dot(axis));
    (d[0].min(d[1]).min(d[2]), d[0].max(d[1]).max(d[2]))
}

/// Whether `axis` separates the triangles: their projections are disjoint.
fn separates(a: &[V3; 3], b: &[V3; 3], axis: &V3) -> bool {
    if axis.norm_squared() < 1e-300 {
        return false; // degenerate axis (parallel edges): no information
    }
    let (a_lo, a_hi) = interval(a, axis);
    let (b_lo, b_hi) = interval(b, axis);
    a_hi < b_lo || b_hi < a_lo
}

/// True when the triangles `a` and `b` have a point in common.
pub fn triangles_intersect(a: &[V3; 3], b: &[V3; 3]) -> bool {
    let edges = |t: &[V3; 3]| [t[1] - t[0], t[2] - t[1], t[0] - t[2]];
    let (ea, eb) = (edges(a), edges(b));
    let (na, nb) = (ea[0].cross(&ea[1]), eb[0].cross(&eb[1]));
    if separates(a, b, &na) || separates(a, b, &nb) {
        return false;
    }
    let crossed = ea.iter().flat_map(|u| eb.iter().map(move |v| u.cross(v)));
    let in_plane = ea
        .iter()
        .map(|e| na.cross(e))
        .chain(eb.iter().map(|e| nb.cross(e)));
    !crossed.chain(in_plane).any(|axis| separates(a, b, &axis))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri(points: [[f64; 3]; 3]) -> [V3; 3] {
        points.map(V3::from)
    }

    #[test]
    fn a_triangle_piercing_another_intersects_it() {
        let flat = tri([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]]);
        let piercing = tri([[0.5, 0.5, -1.0], [0.5, 0.5, 1.0], [1.5, 0.2, 0.0]]);
        assert!(triangles_intersect(&flat, &piercing));
        assert!(triangles_intersect(&piercing, &flat));
    }

    #[test]
    fn parallel_and_distant_triangles_do_not() {
        let flat = tri([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]]);
        let above = flat.map(|p| p + V3::new(0.0, 0.0, 1e-3));
        assert!(!triangles_intersect(&flat, &above));
        // Crosses the plane of `flat`, but outside it (x + y > 2 there).
        let beside = tri([[1.5, 1.5, -1.0], [1.5, 1.5, 1.0], [3.0, 3.0, 0.0]]);
        assert!(!triangles_intersect(&flat, &beside));
    }

    #[test]
    fn triangles_that_only_touch_count_as_in_contact() {
        // Disjoint projections are the only proof of separation; a shared corner is contact.
        let a = tri([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        let corner = tri([[1.0, 0.0, 0.0], [2.0, 0.0, 0.5], [2.0, 1.0, -0.5]]);
        assert!(triangles_intersect(&a, &corner));
        let apart = corner.map(|p| p + V3::new(1e-9, 0.0, 0.0));
        assert!(!triangles_intersect(&a, &apart));
    }

    #[test]
    fn overlapping_coplanar_triangles_intersect() {
        let a = tri([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        let b = tri([[0.2, 0.2, 0.0], [1.2, 0.2, 0.0], [0.2, 1.2, 0.0]]);
        assert!(triangles_intersect(&a, &b));
        let far = b.map(|p| p + V3::new(5.0, 0.0, 0.0));
        assert!(!triangles_intersect(&a, &far));
    }

    #[test]
    fn agrees_with_a_sampling_test_on_random_pairs() {
        // Independent check: a segment of one triangle crossing the other, found by the exact
        // segment-triangle test (Möller–Trumbore), implies intersection, and vice versa for
        // generic (non-coplanar) random triangles, where intersection means some edge of one
        // crosses the other.
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut hits = 0;
        for _ in 0..20_000 {
            let a = [(); 3].map(|_| V3::new(next(), next(), next()));
            let b = [(); 3].map(|_| V3::new(next(), next(), next()));
            let crossing =
                |t: &[V3; 3], s: &[V3; 3]| (0..3).any(|i| segment_hits(&t[i], &t[(i + 1) % 3], s));
            let expected = crossing(&a, &b) || crossing(&b, &a);
            assert_eq!(triangles_intersect(&a, &b), expected, "{a:?} {b:?}");
            hits += usize::from(expected);
        }
        assert!(hits > 1000, "the sample exercises both outcomes: {hits}");
    }

    /// Möller–Trumbore: does the segment p→q cross the triangle's interior?
    fn segment_hits(p: &V3, q: &V3, t: &[V3; 3]) -> bool {
        let (e1, e2, d) = (t[1] - t[0], t[2] - t[0], q - p);
        let h = d.cross(&e2);
        let det = e1.dot(&h);
        if det.abs() < 1e-14 {
            return false;
        }
        let s = p - t[0];
        let u = s.dot(&h) / det;
        let qv = s.cross(&e1);
        let v = d.dot(&qv) / det;
        let w = e2.dot(&qv) / det;
        u > 0.0 && v > 0.0 && u + v < 1.0 && w > 0.0 && w < 1.0
    }
}

//! Points of the Caspar–Klug (h, k) icosadeltahedral triangulation, projected onto the unit sphere.
//!
//! Every icosahedron face is the image of one equilateral triangle of the hexagonal lattice with
//! corners `0`, `A = h·a1 + k·a2` and `B = rot60(A)` (lattice vectors `a1`, `a2` at 60°). A lattice
//! point `P` in that triangle has barycentric coordinates `n / T` with integer numerators `n`
//! (`T = h² + hk + k²`), so points shared by two faces (on icosahedron edges) or by five faces
//! (the icosahedron vertices) are recognised exactly by integer keys; no floating-point
//! deduplication is needed.

use nalgebra::Vector3;

/// The regular icosahedron inscribed in the unit sphere.
#[derive(Clone, Debug, PartialEq)]
pub struct Icosahedron {
    /// The 12 unit vertices, starting with `(0, 1, φ)/|…|`.
    pub vertices: Vec<Vector3<f64>>,
    /// The 20 faces, counter-clockwise seen from outside, in lexicographic order of vertex triples.
    pub faces: Vec<[u32; 3]>,
}

/// Builds the icosahedron from the cyclic permutations of `(0, ±1, ±φ)`.
pub fn icosahedron() -> Icosahedron {
    let phi = (1.0 + 5f64.sqrt()) / 2.0;
    let mut raw = Vec::with_capacity(12);
    for (s1, s2) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
        raw.push(Vector3::new(0.0, s1, s2 * phi));
        raw.push(Vector3::new(s1, s2 * phi, 0.0));
        raw.push(Vector3::new(s2 * phi, 0.0, s1));
    }
    // Unnormalised edge length is exactly 2; the next distance is 2φ, so |d² − 4| < 0.5 is safe.
    let is_edge = |a: usize, b: usize| ((raw[a] - raw[b]).norm_squared() - 4.0).abs() < 0.5;
    let mut faces = Vec::with_capacity(20);
    for a in 0..12 {
        for b in a + 1..12 {
            for c in b + 1..12 {
                if is_edge(a, b) && is_edge(b, c) && is_edge(a, c) {
                    let normal = (raw[b] - raw[a]).cross(&(raw[c] - raw[a]));
                    if normal.dot(&(raw[a] + raw[b] + raw[c])) > 0.0 {
                        faces.push([a as u32, b as u32, c as u32]);
                    } else {
                        faces.push([a as u32, c as u32, b as u32]);
                    }
                }
            }
        }
    }
    let vertices = raw.iter().map(|v| v.normalize()).collect();
    Icosahedron { vertices, faces }
}

/// The Caspar–Klug triangulation number `T = h² + hk + k²`.
pub fn triangulation_number(h: u32, k: u32) -> u64 {
    // In u128: for indices near u32::MAX the sum exceeds u64; such T saturate (far above any
    // size limit) instead of wrapping below it.
    let (h, k) = (u128::from(h), u128::from(k));
    u64::try_from(h * h + h * k + k * k).unwrap_or(u64::MAX)
}

/// Barycentric numerators `[n0, n1, n2]` (summing to `T`) of all lattice points inside or on the
/// template triangle `0, A, B`, row by row (rows of constant second lattice coordinate).
pub fn face_template(h: u32, k: u32) -> Vec<[i64; 3]> {
    let (h, k) = (i64::from(h), i64::from(k));
    let t = h * h + h * k + k * k;
    // Lattice coordinates: A = (h, k), B = rot60(A) = (-k, h + k); det[A B] = T.
    let mut out = Vec::new();
    for j in 0..=h + k {
        for i in -k..=h {
            let n1 = i * (h + k) + j * k; // det[P B]
            let n2 = h * j - k * i; // det[A P]
            let n0 = t - n1 - n2;
            if n0 >= 0 && n1 >= 0 && n2 >= 0 {
                out.push([n0, n1, n2]);
            }
        }
    }
    out
}

/// Planar barycentric combination of unit vectors, projected radially onto the unit sphere.
fn project(terms: &[(Vector3<f64>, i64)]) -> Vector3<f64> {
    let mut sum = Vector3::zeros();
    for (v, n) in terms {
        sum += v * (*n as f64);
    }
    sum.normalize()
}

/// The `10T + 2` icosadeltahedral points on the unit sphere, deterministically ordered:
/// first the 12 icosahedron vertices (the future pentagons), then the points on the 30 edges
/// (sorted by edge and position), then the face-interior points face by face, row by row.
///
/// Requires `(h, k) != (0, 0)` and `T` small enough for `i64`/`f64`-exact numerators.
pub fn icosadeltahedral_points(h: u32, k: u32) -> Vec<Vector3<f64>> {
    let ico = icosahedron();
    let template = face_template(h, k);
    let t = triangulation_number(h, k) as i64;
    // Edge points keyed by (lower vertex id, higher vertex id, numerator of the lower vertex).
    let mut edge_keys: Vec<(u32, u32, i64)> = Vec::new();
    let mut interior = Vec::new();
    for face in &ico.faces {
        for n in &template {
            let zeros = n.iter().filter(|&&x| x == 0).count();
            match zeros {
                2 => {} // an icosahedron vertex, emitted once below
                1 => {
                    let z = n.iter().position(|&x| x == 0).unwrap_or(0);
                    let (a, b) = ((z + 1) % 3, (z + 2) % 3);
                    let (ua, ub) = (face[a], face[b]);
                    edge_keys.push(if ua < ub {
                        (ua, ub, n[a])
                    } else {
                        (ub, ua, n[b])
                    });
                }
                _ => {
                    let v = &ico.vertices;
                    interior.push(project(&[
                        (v[face[0] as usize], n[0]),
                        (v[face[1] as usize], n[1]),
                        (v[face[2] as usize], n[2]),
                    ]));
                }
            }
        }
    }
    edge_keys.sort_unstable();
    edge_keys.dedup();
    let mut points = ico.vertices.clone();
    points.reserve(edge_keys.len() + interior.len());
    for (u, w, nu) in edge_keys {
        let (vu, vw) = (ico.vertices[u as usize], ico.vertices[w as usize]);
        points.push(project(&[(vu, nu), (vw, t - nu)]));
    }
    points.extend(interior);
    points
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn icosahedron_is_regular_and_oriented() {
        let ico = icosahedron();
        assert_eq!(ico.vertices.len(), 12);
        assert_eq!(ico.faces.len(), 20);
        let v = &ico.vertices;
        let edge = (v[ico.faces[0][0] as usize] - v[ico.faces[0][1] as usize]).norm();
        for f in &ico.faces {
            let [a, b, c] = f.map(|i| v[i as usize]);
            // Exact construction: only rounding (~1e-16) separates the 30 edge lengths.
            for (p, q) in [(a, b), (b, c), (c, a)] {
                assert!(((p - q).norm() - edge).abs() < 1e-14);
            }
            assert!((b - a).cross(&(c - a)).dot(&(a + b + c)) > 0.0);
        }
        // Each vertex is in exactly 5 faces.
        for i in 0..12u32 {
            assert_eq!(ico.faces.iter().filter(|f| f.contains(&i)).count(), 5);
        }
    }

    #[test]
    fn triangulation_numbers() {
        assert_eq!(triangulation_number(1, 0), 1);
        assert_eq!(triangulation_number(1, 1), 3);
        assert_eq!(triangulation_number(2, 1), 7);
        assert_eq!(triangulation_number(19, 12), 361 + 228 + 144);
    }

    #[test]
    fn template_counts() {
        // Points in or on the face triangle: Pick's theorem with area T/2 (in triangle units),
        // boundary 3·gcd(h,k) points: interior I = (T - 3g)/2 + 1, total I + 3g.
        for (h, k) in [
            (1, 0),
            (2, 0),
            (1, 1),
            (3, 1),
            (2, 1),
            (5, 3),
            (19, 12),
            (4, 2),
        ] {
            let t = triangulation_number(h, k) as i64;
            let g = gcd(h, k) as i64;
            let total = (t - 3 * g) / 2 + 1 + 3 * g;
            assert_eq!(face_template(h, k).len() as i64, total, "({h},{k})");
        }
    }

    fn gcd(a: u32, b: u32) -> u32 {
        if b == 0 {
            a
        } else {
            gcd(b, a % b)
        }
    }

    #[test]
    fn swapped_indices_give_the_mirror_image() {
        // x → −x maps the icosahedron (vertices (0,±1,±φ) and cyclic) onto itself and reverses
        // orientation, so it maps the (h, k) lattice onto the (k, h) one. Rounding only: 1e-14.
        for (h, k) in [(2, 1), (3, 1), (4, 3)] {
            let a = icosadeltahedral_points(h, k);
            let b = icosadeltahedral_points(k, h);
            for p in &a {
                let m = Vector3::new(-p.x, p.y, p.z);
                assert!(b.iter().any(|q| (q - m).norm() < 1e-14), "({h},{k})");
            }
            // …and a chiral lattice is not its own mirror image (a face point has no mirror partner).
            let last = a[a.len() - 1];
            let m = Vector3::new(-last.x, last.y, last.z);
            assert!(!a.iter().any(|q| (q - m).norm() < 1e-6), "({h},{k})");
        }
    }

    #[test]
    fn point_count_and_separation() {
        for (h, k) in [(1, 0), (1, 1), (2, 1), (1, 2), (3, 3), (6, 2), (7, 0)] {
            let pts = icosadeltahedral_points(h, k);
            let t = triangulation_number(h, k) as usize;
            assert_eq!(pts.len(), 10 * t + 2, "({h},{k})");
            // All distinct: minimum separation is a sizeable fraction of the lattice spacing
            // (~1.1/h), far above rounding, so 0.3/sqrt(T) is a conservative bound.
            let min_sep = 0.3 / (t as f64).sqrt();
            for i in 0..pts.len() {
                assert!((pts[i].norm() - 1.0).abs() < 1e-15);
                for j in 0..i {
                    assert!((pts[i] - pts[j]).norm() > min_sep, "({h},{k}) {i} {j}");
                }
            }
        }
    }
}

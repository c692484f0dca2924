//! Spherical Voronoi diagram dual to a spherical Delaunay triangulation.
//!
//! Voronoi vertices are the triangles' circumcentres on the sphere, i.e. their normalised outward
//! normals. Two triangles across an edge whose four points are co-circular (coplanar, up to
//! [`DEGENERACY_TOL`]) have the same circumcentre: such triangles are merged into one Voronoi
//! vertex (of degree ≥ 4), so every cell polygon has distinct corners.
//!
//! [`DEGENERACY_TOL`]: predicates::DEGENERACY_TOL

use super::hull::Triangulation;
use super::predicates::{orient_rel, DEGENERACY_TOL};
use nalgebra::Vector3;

use super::NONE;

/// Voronoi cells of points on the unit sphere.
#[derive(Clone, Debug, PartialEq)]
pub struct SphericalVoronoi {
    /// Unit Voronoi vertices, numbered in order of their first triangle.
    pub vertices: Vec<Vector3<f64>>,
    /// Per input point, its cell's vertex indices CCW from outside, starting at the smallest.
    pub cells: Vec<Vec<u32>>,
    /// Number of Delaunay edges with co-circular endpoints whose circumcentres were merged.
    pub merged_edges: usize,
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let up = parent[parent[x as usize] as usize];
        parent[x as usize] = up;
        x = up;
    }
    x
}

/// Voronoi diagram of `points` from their spherical Delaunay triangulation `tri`.
pub fn spherical_voronoi(points: &[Vector3<f64>], tri: &Triangulation) -> SphericalVoronoi {
    let p = |i: u32| &points[i as usize];
    let m = tri.triangles.len();
    let centres: Vec<Vector3<f64>> = tri
        .triangles
        .iter()
        .map(|&[a, b, c]| (p(b) - p(a)).cross(&(p(c) - p(a))).normalize())
        .collect();
    let mut parent: Vec<u32> = (0..m as u32).collect();
    let mut merged_edges = 0;
    for (t, (&[a, b, c], nb)) in tri.triangles.iter().zip(&tri.neighbours).enumerate() {
        for &n in nb {
            if (n as usize) <= t {
                continue;
            }
            let q = tri.triangles[n as usize]
                .into_iter()
                .find(|v| ![a, b, c].contains(v));
            let Some(q) = q else { continue };
            // Delaunay: q is below the plane of t; within tolerance of it means co-circular.
            if orient_rel(p(a), p(b), p(c), p(q)) > -DEGENERACY_TOL {
                let (ra, rb) = (find(&mut parent, t as u32), find(&mut parent, n));
                if ra != rb {
                    parent[ra.max(rb) as usize] = ra.min(rb);
                }
                merged_edges += 1;
            }
        }
    }
    let mut vid = vec![NONE; m];
    let mut sums: Vec<Vector3<f64>> = Vec::new();
    for t in 0..m {
        let r = find(&mut parent, t as u32) as usize;
        if vid[r] == NONE {
            vid[r] = sums.len() as u32;
            sums.push(Vector3::zeros());
        }
        vid[t] = vid[r];
        sums[vid[r] as usize] += centres[t];
    }
    let vertices = sums.iter().map(|s| s.normalize()).collect();
    let mut first = vec![NONE; points.len()];
    for (t, tr) in tri.triangles.iter().enumerate() {
        for &v in tr {
            if first[v as usize] == NONE {
                first[v as usize] = t as u32;
            }
        }
    }
    let cells = (0..points.len() as u32)
        .map(|v| cell_ring(tri, &vid, first[v as usize], v))
        .collect();
    SphericalVoronoi {
        vertices,
        cells,
        merged_edges,
    }
}

/// Vertex ids of the triangles around point `v`, CCW from outside, deduplicated, min first.
fn cell_ring(tri: &Triangulation, vid: &[u32], start: u32, v: u32) -> Vec<u32> {
    let mut ring = Vec::with_capacity(6);
    let mut t = start;
    for _ in 0..tri.triangles.len() {
        if t == NONE {
            break;
        }
        let Some(i) = tri.triangles[t as usize].iter().position(|&x| x == v) else {
            break;
        };
        let id = vid[t as usize];
        if ring.last() != Some(&id) {
            ring.push(id);
        }
        // The next triangle CCW around v lies across the edge (v, v_{i+2}), opposite v_{i+1}.
        t = tri.neighbours[t as usize][(i + 1) % 3];
        if t == start {
            break;
        }
    }
    if ring.len() > 1 && ring.first() == ring.last() {
        ring.pop();
    }
    if let Some(k) = (0..ring.len()).min_by_key(|&k| ring[k]) {
        ring.rotate_left(k);
    }
    ring
}

#[cfg(test)]
mod tests {
    use super::super::hull::spherical_delaunay;
    use super::super::lattice::icosahedron;
    use super::*;

    fn cube() -> Vec<Vector3<f64>> {
        let mut v = Vec::new();
        for x in [1.0, -1.0] {
            for y in [1.0, -1.0] {
                for z in [1.0, -1.0] {
                    v.push(Vector3::new(x, y, z).normalize());
                }
            }
        }
        v
    }

    #[test]
    fn icosahedron_gives_dodecahedron() {
        let pts = icosahedron().vertices;
        let vor = spherical_voronoi(&pts, &spherical_delaunay(&pts).unwrap());
        assert_eq!(vor.merged_edges, 0);
        assert_eq!(vor.vertices.len(), 20);
        assert!(vor.cells.iter().all(|c| c.len() == 5));
        // Each vertex is equidistant from the three cells around it (rounding only: 1e-14).
        for (v, x) in vor.vertices.iter().enumerate() {
            let d: Vec<f64> = (0..12)
                .filter(|&c| vor.cells[c].contains(&(v as u32)))
                .map(|c| (pts[c] - x).norm())
                .collect();
            assert_eq!(d.len(), 3);
            assert!(d.iter().all(|di| (di - d[0]).abs() < 1e-14));
        }
    }

    #[test]
    fn cube_cocircular_faces_are_merged() {
        // Each cube face has 4 co-circular corners: its two triangles share one circumcentre.
        let pts = cube();
        let tri = spherical_delaunay(&pts).unwrap();
        assert_eq!(tri.triangles.len(), 12);
        let vor = spherical_voronoi(&pts, &tri);
        assert_eq!(vor.merged_edges, 6);
        assert_eq!(vor.vertices.len(), 6); // the octahedron directions ±x, ±y, ±z
        for v in &vor.vertices {
            let max = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            assert!((max - 1.0).abs() < 1e-15);
        }
        for (c, cell) in vor.cells.iter().enumerate() {
            assert_eq!(cell.len(), 3, "cell {c}: {cell:?}");
            let [a, b, d] = [0, 1, 2].map(|i| vor.vertices[cell[i] as usize]);
            assert!(a.cross(&b).dot(&d) > 0.0, "CCW from outside");
        }
    }

    #[test]
    fn latitude_longitude_grid_is_massively_cocircular() {
        // Any 4 grid points on two adjacent latitudes and two adjacent meridians form an
        // isosceles trapezoid, hence are co-circular: every such quad must merge to one vertex.
        for (rings, m) in [(7, 12), (45, 90)] {
            check_grid(rings, m);
        }
    }

    /// Points on `rings` latitudes with `m` meridians, plus both poles.
    fn grid(rings: usize, m: usize) -> Vec<Vector3<f64>> {
        let mut pts = vec![Vector3::z(), -Vector3::z()];
        for r in 1..=rings {
            let theta = std::f64::consts::PI * r as f64 / (rings + 1) as f64;
            for j in 0..m {
                let phi = std::f64::consts::TAU * j as f64 / m as f64;
                let (st, ct) = theta.sin_cos();
                pts.push(Vector3::new(st * phi.cos(), st * phi.sin(), ct));
            }
        }
        pts
    }

    fn check_grid(rings: usize, m: usize) {
        let pts = grid(rings, m);
        let tri = spherical_delaunay(&pts).unwrap();
        assert_eq!(tri.triangles.len(), 2 * pts.len() - 4);
        let vor = spherical_voronoi(&pts, &tri);
        assert_eq!(vor.merged_edges, (rings - 1) * m);
        assert_eq!(vor.vertices.len(), (rings + 1) * m);
        assert_eq!(vor.cells[0].len(), m);
        assert_eq!(vor.cells[1].len(), m);
        assert!(vor.cells[2..].iter().all(|c| c.len() == 4));
        let mut around = vec![Vec::new(); vor.vertices.len()];
        for (c, cell) in vor.cells.iter().enumerate() {
            for (i, &v) in cell.iter().enumerate() {
                around[v as usize].push(c);
                let next = vor.vertices[cell[(i + 1) % cell.len()] as usize];
                assert!(vor.vertices[v as usize].cross(&next).dot(&pts[c]) > 0.0);
            }
        }
        // Merged vertices are still circumcentres of all their cells: equidistant to 1e-12
        // (the ~1e-16 co-circularity defect of the rounded grid, amplified by 1/spacing ≈ 3).
        for (v, cs) in around.iter().enumerate() {
            let d: Vec<f64> = cs
                .iter()
                .map(|&c| (vor.vertices[v] - pts[c]).norm())
                .collect();
            assert!(d.iter().all(|x| (x - d[0]).abs() < 1e-12));
        }
        let degree: Vec<usize> = around.iter().map(Vec::len).collect();
        assert_eq!(degree.iter().filter(|&&d| d == 4).count(), (rings - 1) * m);
        assert_eq!(degree.iter().filter(|&&d| d == 3).count(), 2 * m);
    }

    #[test]
    fn octahedron_gives_cube() {
        let pts: Vec<_> = [Vector3::x(), Vector3::y(), Vector3::z()]
            .into_iter()
            .flat_map(|v| [v, -v])
            .collect();
        let vor = spherical_voronoi(&pts, &spherical_delaunay(&pts).unwrap());
        assert_eq!(vor.merged_edges, 0);
        assert_eq!(vor.vertices.len(), 8);
        assert!(vor.cells.iter().all(|c| c.len() == 4));
    }
}

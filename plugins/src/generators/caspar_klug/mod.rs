//! Spherical Voronoi cell networks of Caspar–Klug (h, k) icosadeltahedra.
//!
//! Following the paper's supplement ("Icosahedral sphere generation"): the `10T + 2` points of
//! the (h, k) icosadeltahedral triangulation (`T = h² + hk + k²`) are projected onto the unit
//! sphere; their convex hull is the spherical Delaunay triangulation; the triangles'
//! circumcentres on the sphere are the Voronoi vertices, and each point becomes one cell whose
//! corners are the circumcentres of its triangles. The result has 12 pentagons (at the
//! icosahedron's vertices), `10T − 10` hexagons, `20T` vertices and `30T` edges.
//!
//! ```
//! use epivm_plugins::generators::caspar_klug::caspar_klug_network;
//! let net = caspar_klug_network(2, 1).unwrap();
//! assert_eq!(net.num_cells(), 72);
//! assert_eq!(net.pentagons().len(), 12);
//! assert!(net.validate().is_ok());
//! ```

/// The `caspar_klug` generator plugin: the network lifted to a closed shell of prisms.
pub mod generator;
/// Spherical Delaunay triangulation (convex hull) by incremental insertion.
pub mod hull;
/// Incremental insertion of points into the hull.
pub mod insert;
/// Icosahedron and the icosadeltahedral lattice points.
pub mod lattice;
/// The cell network type, its accessors and its validator.
pub mod network;
/// Orientation predicates and the degeneracy tolerance.
pub mod predicates;
/// Initial tetrahedron for the incremental hull.
pub mod seed;
/// Voronoi dual of the spherical Delaunay triangulation.
pub mod voronoi;

pub use hull::{spherical_delaunay, HullError, Triangulation};
pub use lattice::{icosadeltahedral_points, triangulation_number};
pub use network::{SphericalCellNetwork, ValidationError};
pub use voronoi::{spherical_voronoi, SphericalVoronoi};

/// "No triangle" / "no vertex" in the hull's and the Voronoi dual's index arrays.
const NONE: u32 = u32::MAX;

/// Largest supported triangulation number: keeps `20T` vertex ids well inside `u32` and all
/// barycentric numerators exact in `f64`, at about 10⁸ cells (memory is the practical limit).
pub const MAX_TRIANGULATION_NUMBER: u64 = 10_000_000;

/// Why no network was built for `(h, k)`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum CasparKlugError {
    /// `(0, 0)` has no cells.
    ZeroIndices,
    /// `T` exceeds [`MAX_TRIANGULATION_NUMBER`] (the value of `T`).
    TooLarge(u64),
    /// The hull construction failed (not expected for valid indices).
    Hull(HullError),
    /// Co-circular points gave Voronoi vertices of degree > 3 (number of merged Delaunay edges).
    Degenerate(usize),
}

impl std::fmt::Display for CasparKlugError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::ZeroIndices => write!(f, "Caspar-Klug indices (0, 0) give no shell"),
            Self::TooLarge(t) => write!(f, "T = {t} exceeds {MAX_TRIANGULATION_NUMBER}"),
            Self::Hull(e) => write!(f, "convex hull failed: {e}"),
            Self::Degenerate(n) => write!(f, "{n} co-circular Delaunay edges"),
        }
    }
}

impl std::error::Error for CasparKlugError {}

impl From<HullError> for CasparKlugError {
    fn from(e: HullError) -> Self {
        Self::Hull(e)
    }
}

/// Spherical Voronoi cell network of the Caspar–Klug `(h, k)` icosadeltahedron on the unit
/// sphere. Cells `0..12` are the pentagons at the icosahedron's vertices; the output is a
/// deterministic function of `(h, k)`. `(h, k)` and `(k, h)` are mirror images.
pub fn caspar_klug_network(h: u32, k: u32) -> Result<SphericalCellNetwork, CasparKlugError> {
    let t = triangulation_number(h, k);
    if t == 0 {
        return Err(CasparKlugError::ZeroIndices);
    }
    if t > MAX_TRIANGULATION_NUMBER {
        return Err(CasparKlugError::TooLarge(t));
    }
    let points = icosadeltahedral_points(h, k);
    let tri = spherical_delaunay(&points)?;
    let vor = spherical_voronoi(&points, &tri);
    if vor.merged_edges > 0 {
        return Err(CasparKlugError::Degenerate(vor.merged_edges));
    }
    Ok(SphericalCellNetwork {
        cell_centres: points,
        vertices: vor.vertices,
        cells: vor.cells,
    })
}

#[cfg(test)]
mod tests {
    use super::predicates::orient_rel;
    use super::*;
    use std::time::Instant;

    const SIZES: [(u32, u32); 8] = [
        (1, 0),
        (2, 0),
        (1, 1),
        (3, 1),
        (5, 0),
        (12, 0),
        (19, 12),
        (23, 0),
    ];
    /// Extra chiral and mirrored shells, including k > h.
    const CHIRAL: [(u32, u32); 6] = [(2, 1), (1, 2), (4, 3), (3, 4), (7, 2), (9, 5)];

    #[test]
    fn counts_pentagons_hexagons_euler() {
        for (h, k) in SIZES.into_iter().chain(CHIRAL) {
            let net = caspar_klug_network(h, k).unwrap();
            let t = triangulation_number(h, k) as usize;
            assert_eq!(net.num_cells(), 10 * t + 2, "({h},{k})");
            assert_eq!(net.pentagons(), (0..12).collect::<Vec<_>>(), "({h},{k})");
            assert_eq!(net.hexagons().len(), 10 * t - 10, "({h},{k})");
            assert_eq!(net.num_vertices(), 20 * t, "({h},{k})");
            assert_eq!(net.edges().len(), 30 * t, "({h},{k})");
            assert_eq!(net.euler_characteristic(), 2, "({h},{k})");
        }
    }

    #[test]
    fn pentagons_form_regular_icosahedron() {
        for (h, k) in SIZES.into_iter().chain(CHIRAL) {
            let net = caspar_klug_network(h, k).unwrap();
            let pent: Vec<_> = net
                .pentagons()
                .iter()
                .map(|&c| net.cell_centres[c])
                .collect();
            assert_eq!(pent.len(), 12);
            let dist = |i: usize| -> Vec<f64> {
                (0..12)
                    .filter(|&j| j != i)
                    .map(|j| (pent[i] - pent[j]).norm())
                    .collect()
            };
            let d0 = dist(0).into_iter().fold(f64::INFINITY, f64::min);
            for i in 0..12 {
                let d = dist(i);
                let dmin = d.iter().copied().fold(f64::INFINITY, f64::min);
                // 1e-9 relative: positions are exact up to ~1e-16 rounding; the next-nearest
                // pentagon distance is larger by the factor φ, so the count is unambiguous.
                assert!((dmin - d0).abs() <= 1e-9 * d0, "({h},{k})");
                let near = d.iter().filter(|&&x| x <= dmin * (1.0 + 1e-9)).count();
                assert_eq!(near, 5, "({h},{k}) pentagon {i}");
            }
        }
    }

    #[test]
    fn validator_passes_and_cells_are_voronoi() {
        for (h, k) in SIZES.into_iter().chain(CHIRAL) {
            let net = caspar_klug_network(h, k).unwrap();
            assert_eq!(net.validate(), Ok(()), "({h},{k})");
            // Each vertex is equidistant from its 3 cell centres: circumcentre of unit vectors,
            // rounding ~1e-16 amplified by at most ~1/spacing (< 100): 1e-12 is safe.
            let mut around = vec![Vec::new(); net.num_vertices()];
            for (c, cell) in net.cells.iter().enumerate() {
                for &v in cell {
                    around[v as usize].push(c);
                }
            }
            for (v, cs) in around.iter().enumerate() {
                let d: Vec<f64> = cs
                    .iter()
                    .map(|&c| (net.vertices[v] - net.cell_centres[c]).norm())
                    .collect();
                assert!(d.iter().all(|x| (x - d[0]).abs() < 1e-12), "({h},{k}) v{v}");
            }
        }
    }

    #[test]
    fn delaunay_margin_far_from_cocircular() {
        // For every Delaunay edge, how far the opposite point lies below the triangle's plane
        // (sine of elevation). Degenerate (co-circular) would be ~0; we require > 1000× tolerance.
        for (h, k) in SIZES.into_iter().chain(CHIRAL).chain([(40, 0), (30, 17)]) {
            let pts = icosadeltahedral_points(h, k);
            let tri = spherical_delaunay(&pts).unwrap();
            let p = |i: u32| &pts[i as usize];
            let mut worst = f64::NEG_INFINITY;
            for (&[a, b, c], nb) in tri.triangles.iter().zip(&tri.neighbours) {
                for &n in nb {
                    let q = tri.triangles[n as usize]
                        .into_iter()
                        .find(|v| ![a, b, c].contains(v));
                    worst = worst.max(orient_rel(p(a), p(b), p(c), p(q.unwrap())));
                }
            }
            let spacing = 1.0 / (triangulation_number(h, k) as f64).sqrt();
            eprintln!(
                "({h},{k}) worst orient {worst:.3e}, ratio to spacing {:.3}",
                -worst / spacing
            );
            assert!(
                worst < -1e3 * predicates::DEGENERACY_TOL,
                "({h},{k}) {worst}"
            );
        }
    }

    #[test]
    fn cells_convex_and_contain_centre() {
        for (h, k) in SIZES.into_iter().chain(CHIRAL) {
            let net = caspar_klug_network(h, k).unwrap();
            for (c, cell) in net.cells.iter().enumerate() {
                let n = cell.len();
                let v = |i: usize| net.vertices[cell[i % n] as usize];
                for i in 0..n {
                    // Left turn at every corner (great-circle convexity) and the centre strictly
                    // left of every edge. Values are O(spacing²) ≥ 1e-5 here, so > 0 is robust.
                    assert!(
                        v(i).cross(&v(i + 1)).dot(&v(i + 2)) > 0.0,
                        "({h},{k}) cell {c}"
                    );
                    assert!(v(i).cross(&v(i + 1)).dot(&net.cell_centres[c]) > 0.0);
                }
            }
        }
    }

    type Bits = (Vec<[u64; 3]>, Vec<[u64; 3]>, Vec<Vec<u32>>);

    fn bits(net: &SphericalCellNetwork) -> Bits {
        let b = |vs: &[nalgebra::Vector3<f64>]| -> Vec<[u64; 3]> {
            vs.iter()
                .map(|v| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()])
                .collect()
        };
        (b(&net.cell_centres), b(&net.vertices), net.cells.clone())
    }

    #[test]
    fn deterministic_bitwise() {
        for (h, k) in [(19, 12), (5, 0)] {
            let a = caspar_klug_network(h, k).unwrap();
            let b = caspar_klug_network(h, k).unwrap();
            assert_eq!(bits(&a), bits(&b));
        }
    }

    #[test]
    fn errors() {
        assert_eq!(caspar_klug_network(0, 0), Err(CasparKlugError::ZeroIndices));
        assert_eq!(
            caspar_klug_network(4000, 0),
            Err(CasparKlugError::TooLarge(16_000_000))
        );
        assert!(caspar_klug_network(0, 3).is_ok());
    }

    /// Run with `cargo test --release -- --ignored --nocapture timing`.
    #[test]
    #[ignore]
    fn timing() {
        for (h, k) in [(23, 0), (40, 0)] {
            let start = Instant::now();
            let net = caspar_klug_network(h, k).unwrap();
            let secs = start.elapsed().as_secs_f64();
            eprintln!(
                "({h},{k}): {} cells in {:.1} ms",
                net.num_cells(),
                secs * 1e3
            );
            if !cfg!(debug_assertions) && (h, k) == (23, 0) {
                assert!(secs < 0.5);
            }
        }
    }
}

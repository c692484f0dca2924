//! Cell volume from the centroid-fan triangulation of its faces, and its exact gradient.

use nalgebra::Vector3;
use rayon::prelude::*;

use super::face;
use super::face_terms::FaceTerms;
use crate::mesh::MeshIndex;
use crate::parallel::CHUNK;

type V3 = Vector3<f64>;

/// Reference point for a cell's volume sum: its first vertex keeps the arms short (round-off).
fn origin(index: &MeshIndex, positions: &[V3], cell: usize) -> V3 {
    index
        .cell_vertices(cell)
        .first()
        .map(|&v| positions[v as usize])
        .unwrap_or_default()
}

/// Volume of `cell` (positive for an outward-oriented closed cell).
pub fn cell_volume(index: &MeshIndex, positions: &[V3], cell: usize) -> f64 {
    let o = origin(index, positions, cell);
    let mut points = Vec::with_capacity(8);
    index
        .cell_faces(cell)
        .map(|(f, reversed)| {
            index.face_points(f, positions, &mut points);
            let term = face::volume_term(&points, &o);
            if reversed {
                -term
            } else {
                term
            }
        })
        .sum()
}

/// Every cell's volume, bitwise [`cell_volume`]'s: each face's centroid and vector area are
/// computed once, not once for each of the (up to two) cells that share it, and each cell then
/// sums ±(c_f − o)·S_f / 3 over its faces in the same order. Faces, then cells, run in parallel
/// chunks of [`CHUNK`] from that many on (each item by the same sequential code: the same bits
/// for any thread count).
pub fn cell_volumes(index: &MeshIndex, positions: &[V3]) -> Vec<f64> {
    let terms = FaceTerms::new(index, positions);
    let volume = |c: usize| -> f64 {
        let o = origin(index, positions, c);
        index
            .cell_faces(c)
            .map(|(f, reversed)| {
                let term = (terms.centroid[f] - o).dot(&terms.area[f]) / 3.0;
                if reversed {
                    -term
                } else {
                    term
                }
            })
            .sum()
    };
    let cells = index.cell_count();
    if cells < CHUNK {
        (0..cells).map(volume).collect()
    } else {
        (0..cells)
            .into_par_iter()
            .with_min_len(CHUNK)
            .map(volume)
            .collect()
    }
}

/// Volume of `cell` and its gradient, `gradient[k]` being ∂V/∂r for vertex `index.cell_vertices(cell)[k]`.
///
/// The origin is held fixed while differentiating: a closed surface has Σ_f S_f = 0, so moving
/// the origin does not change the volume and its dependence contributes nothing.
pub fn cell_volume_with_gradient(
    index: &MeshIndex,
    positions: &[V3],
    cell: usize,
    gradient: &mut Vec<V3>,
) -> f64 {
    let vertices = index.cell_vertices(cell);
    gradient.clear();
    gradient.resize(vertices.len(), V3::zeros());
    let o = origin(index, positions, cell);
    let mut points = Vec::with_capacity(8);
    let mut local = Vec::with_capacity(8);
    let mut volume = 0.0;
    let (slots, mut next) = (index.cell_face_local_vertices(cell), 0);
    for (f, reversed) in index.cell_faces(cell) {
        index.face_points(f, positions, &mut points);
        local.resize(points.len(), V3::zeros());
        let sign = if reversed { -1.0 } else { 1.0 };
        volume += sign * face::volume_term_with_gradient(&points, &o, &mut local);
        for (&k, g) in slots[next..next + local.len()].iter().zip(&local) {
            gradient[k as usize] += sign * g;
        }
        next += local.len();
    }
    volume
}

/// [`cell_volume_with_gradient`] from faces' shared terms (`terms` built
/// [`with_differences`](FaceTerms::with_differences) at the same positions): bitwise the same
/// volume and gradient, without recomputing a face for each cell that shares it. Panics if
/// `terms` lack the differences (a gradient without them would be silently wrong).
pub fn cell_volume_with_gradient_from(
    terms: &FaceTerms,
    index: &MeshIndex,
    positions: &[V3],
    cell: usize,
    gradient: &mut Vec<V3>,
) -> f64 {
    assert!(
        terms.has_differences(),
        "cell_volume_with_gradient_from needs FaceTerms::with_differences"
    );
    gradient.clear();
    gradient.resize(index.cell_vertices(cell).len(), V3::zeros());
    let o = origin(index, positions, cell);
    let mut volume = 0.0;
    let (slots, mut next) = (index.cell_face_local_vertices(cell), 0);
    for (f, reversed) in index.cell_faces(cell) {
        let differences = terms.differences(index, f);
        let n = differences.len();
        let sign = if reversed { -1.0 } else { 1.0 };
        // face::volume_term_with_gradient's operations, in its order, on the shared terms.
        let area = terms.area[f];
        let arm = terms.centroid[f] - o;
        volume += sign * (arm.dot(&area) / 3.0);
        let share = area / n as f64;
        for (&k, d) in slots[next..next + n].iter().zip(differences) {
            let g = (0.5 * d.cross(&arm) + share) / 3.0;
            gradient[k as usize] += sign * g;
        }
        next += n;
    }
    volume
}

/// Mean of a cell's vertices (not the centre of mass; see `cell_centre_of_mass`).
pub fn cell_vertex_mean(index: &MeshIndex, positions: &[V3], cell: usize) -> V3 {
    let vertices = index.cell_vertices(cell);
    vertices.iter().map(|&v| positions[v as usize]).sum::<V3>() / vertices.len() as f64
}

/// Centre of mass of the solid polyhedron, from the tetrahedra of the centroid fans.
pub fn cell_centre_of_mass(index: &MeshIndex, positions: &[V3], cell: usize) -> V3 {
    let o = cell_vertex_mean(index, positions, cell);
    let mut points = Vec::with_capacity(8);
    let (mut moment, mut volume) = (V3::zeros(), 0.0);
    for (f, reversed) in index.cell_faces(cell) {
        index.face_points(f, positions, &mut points);
        let c = face::centroid(&points);
        let sign = if reversed { -1.0 } else { 1.0 };
        let n = points.len();
        for i in 0..n {
            let (a, b) = (points[i], points[(i + 1) % n]);
            let v = sign * (c - o).dot(&(a - o).cross(&(b - o))) / 6.0;
            moment += v * (o + c + a + b) / 4.0;
            volume += v;
        }
    }
    moment / volume
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::mesh::{FaceKind, Mesh, OrientedFace};
    use crate::testing::{check_gradient, SplitMix64};

    /// A single prism over an n-gon of circumradius r, height h, built through the public mesh API.
    pub(crate) fn prism(n: usize, r: f64, h: f64) -> (Mesh, MeshIndex) {
        let mut mesh = Mesh::new();
        let pairs: Vec<_> = (0..n)
            .map(|i| {
                let t = std::f64::consts::TAU * i as f64 / n as f64;
                let base = V3::new(r * t.cos(), r * t.sin(), 0.0);
                mesh.add_vertex_pair(base + V3::new(0.0, 0.0, h), base)
            })
            .collect();
        let top = mesh.add_face(FaceKind::Apical, pairs.iter().map(|p| p.0).collect());
        let bottom = mesh.add_face(FaceKind::Basal, pairs.iter().rev().map(|p| p.1).collect());
        let mut faces = vec![
            OrientedFace {
                face: top,
                reversed: false,
            },
            OrientedFace {
                face: bottom,
                reversed: false,
            },
        ];
        for i in 0..n {
            let (a0, b0) = pairs[i];
            let (a1, b1) = pairs[(i + 1) % n];
            let side = mesh.add_face(FaceKind::Lateral, vec![b0, b1, a1, a0]);
            faces.push(OrientedFace {
                face: side,
                reversed: false,
            });
        }
        mesh.add_cell(faces);
        let index = MeshIndex::build(&mesh);
        (mesh, index)
    }

    #[test]
    fn hexagonal_prism_volume_is_exact() {
        let (mesh, index) = prism(6, 0.8, 1.3);
        let x = index.gather_positions(&mesh);
        let zeta = 1.5 * 3f64.sqrt();
        let exact = zeta * 0.8 * 0.8 * 1.3;
        assert!((cell_volume(&index, &x, 0) - exact).abs() < 1e-14);
        let com = cell_centre_of_mass(&index, &x, 0);
        assert!((com - V3::new(0.0, 0.0, 0.65)).norm() < 1e-14);
        assert!(crate::mesh::validate(&index, &x).is_ok());
    }

    #[test]
    fn volume_gradient_matches_finite_differences_on_irregular_polyhedra() {
        for (seed, n) in [(1u64, 5usize), (2, 6), (3, 7), (4, 4)] {
            let (mesh, index) = prism(n, 1.0, 0.9);
            let mut rng = SplitMix64::new(seed);
            let x: Vec<V3> = index
                .gather_positions(&mesh)
                .iter()
                .map(|p| p + rng.vector(0.25))
                .collect();
            check_gradient(
                &x,
                |p| cell_volume(&index, p, 0),
                |p, g| {
                    let mut local = Vec::new();
                    cell_volume_with_gradient(&index, p, 0, &mut local);
                    for (&v, l) in index.cell_vertices(0).iter().zip(&local) {
                        g[v as usize] = *l;
                    }
                },
            );
        }
    }

    #[test]
    fn volume_is_translation_invariant() {
        let (mesh, index) = prism(6, 1.0, 1.0);
        let x = index.gather_positions(&mesh);
        let shifted: Vec<V3> = x.iter().map(|p| p + V3::new(40.0, -30.0, 25.0)).collect();
        let (v0, v1) = (cell_volume(&index, &x, 0), cell_volume(&index, &shifted, 0));
        assert!((v0 - v1).abs() < 1e-13 * v0);
    }
}

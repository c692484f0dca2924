//! Per-face quantities that several cells' kernels share: each face's centroid and vector area
//! and, for volume gradients, its vertices' neighbour differences r_{i+1} − r_{i−1}.
//!
//! Why: a lateral face belongs to two cells, so a per-cell loop computes these twice, with the
//! gather of the face's points. Computing them once per face and letting each cell combine its
//! faces' terms gives the same operations in the same order per cell, so the same bits, for
//! about five face computations per hexagonal cell instead of eight.

use nalgebra::Vector3;
use rayon::prelude::*;

use super::face;
use crate::mesh::MeshIndex;
use crate::parallel::CHUNK;

type V3 = Vector3<f64>;

/// Centroid p_f = (1/n) Σ r_i and vector area S_f = ½ Σ r_i × r_{i+1} of every face, and, when
/// built [`with_differences`](Self::with_differences), r_{i+1} − r_{i−1} for each of a face's
/// vertices, face after face in [`MeshIndex::face_vertices`] order.
#[derive(Clone, Debug, Default)]
pub struct FaceTerms {
    /// p_f of face f.
    pub centroid: Vec<V3>,
    /// S_f of face f.
    pub area: Vec<V3>,
    /// r_{i+1} − r_{i−1} of each face's vertices (empty unless asked for).
    differences: Vec<V3>,
}

impl FaceTerms {
    /// Every face's centroid and vector area (by [`face::centroid`] and [`face::vector_area`]:
    /// the same bits), in parallel chunks of faces from [`CHUNK`] faces on.
    pub fn new(index: &MeshIndex, positions: &[V3]) -> Self {
        Self::build(index, positions, false)
    }

    /// [`Self::new`] and each face vertex's neighbour difference r_{i+1} − r_{i−1}.
    pub fn with_differences(index: &MeshIndex, positions: &[V3]) -> Self {
        Self::build(index, positions, true)
    }

    /// Whether these terms hold the neighbour differences ([`Self::with_differences`]).
    pub fn has_differences(&self) -> bool {
        !self.differences.is_empty() || self.centroid.is_empty()
    }

    /// Face `f`'s neighbour differences (empty unless built with them).
    pub fn differences(&self, index: &MeshIndex, f: usize) -> &[V3] {
        if self.differences.is_empty() {
            return &[];
        }
        &self.differences[index.face_vertex_range(f)]
    }

    fn build(index: &MeshIndex, positions: &[V3], differences: bool) -> Self {
        let faces = index.face_count();
        let mut terms = FaceTerms {
            centroid: vec![V3::zeros(); faces],
            area: vec![V3::zeros(); faces],
            differences: Vec::new(),
        };
        if differences {
            terms.differences = vec![V3::zeros(); index.face_vertex_range(faces).start];
        }
        // Chunks of CHUNK consecutive faces, each with its own slices of the three buffers.
        let mut tasks = Vec::with_capacity(faces.div_ceil(CHUNK));
        let (mut centroids, mut areas) = (&mut terms.centroid[..], &mut terms.area[..]);
        let mut rest = &mut terms.differences[..];
        for start in (0..faces).step_by(CHUNK) {
            let end = (start + CHUNK).min(faces);
            let (c, cr) = centroids.split_at_mut(end - start);
            let (a, ar) = areas.split_at_mut(end - start);
            let span = if differences {
                index.face_vertex_range(end).start - index.face_vertex_range(start).start
            } else {
                0
            };
            let (d, dr) = rest.split_at_mut(span);
            tasks.push((start, c, a, d));
            (centroids, areas, rest) = (cr, ar, dr);
        }
        let task = |(start, c, a, d): (usize, &mut [V3], &mut [V3], &mut [V3])| {
            let mut points = Vec::with_capacity(8);
            let base = index.face_vertex_range(start).start;
            for (k, (centroid, area)) in c.iter_mut().zip(a.iter_mut()).enumerate() {
                let f = start + k;
                index.face_points(f, positions, &mut points);
                *centroid = face::centroid(&points);
                *area = face::vector_area(&points);
                if !d.is_empty() {
                    let range = index.face_vertex_range(f);
                    let out = &mut d[range.start - base..range.end - base];
                    let n = points.len();
                    for (i, difference) in out.iter_mut().enumerate() {
                        *difference = points[(i + 1) % n] - points[(i + n - 1) % n];
                    }
                }
            }
        };
        if faces >= CHUNK {
            tasks.into_par_iter().for_each(task);
        } else {
            tasks.into_iter().for_each(task);
        }
        terms
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::volume::tests::prism;
    use crate::testing::SplitMix64;

    /// The serial path on one jittered prism (the parallel path, over many chunks, is
    /// `volume_constraint`'s rows test on a plate of 288 cells).
    #[test]
    fn face_terms_are_bitwise_the_face_kernels() {
        let (mesh, index) = prism(7, 1.0, 0.9);
        let mut rng = SplitMix64::new(5);
        let positions: Vec<V3> = index
            .gather_positions(&mesh)
            .iter()
            .map(|p| p + rng.vector(0.2))
            .collect();
        let terms = FaceTerms::with_differences(&index, &positions);
        let plain = FaceTerms::new(&index, &positions);
        let mut points = Vec::new();
        for f in 0..index.face_count() {
            index.face_points(f, &positions, &mut points);
            let m = points.len();
            assert_eq!(terms.centroid[f], face::centroid(&points), "face {f}");
            assert_eq!(terms.area[f], face::vector_area(&points), "face {f}");
            assert_eq!(
                (plain.centroid[f], plain.area[f]),
                (terms.centroid[f], terms.area[f])
            );
            assert!(plain.differences(&index, f).is_empty() && !plain.has_differences());
            assert!(terms.has_differences());
            let expected: Vec<V3> = (0..m)
                .map(|i| points[(i + 1) % m] - points[(i + m - 1) % m])
                .collect();
            assert_eq!(terms.differences(&index, f), &expected[..], "face {f}");
        }
    }
}

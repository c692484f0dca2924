//! Candidate pairs of fan triangles from an R-tree of their bounding boxes.

use epivm_core::geometry::centroid;
use epivm_core::mesh::MeshIndex;
use nalgebra::Vector3;
use rayon::prelude::*;
use rstar::{RTree, RTreeObject, AABB};

use super::triangles::triangles_intersect;

type V3 = Vector3<f64>;

/// One triangle of a face's centroid fan.
#[derive(Clone, Debug)]
pub struct FanTriangle {
    /// Its position in the list (pairs are reported by it).
    pub id: usize,
    /// The face (dense index) it belongs to.
    pub face: usize,
    /// The two mesh vertices it uses (the third corner is the face's centroid).
    pub vertices: [u32; 2],
    /// Its corners: the two vertices and the centroid.
    pub corners: [V3; 3],
}

impl RTreeObject for FanTriangle {
    type Envelope = AABB<[f64; 3]>;
    fn envelope(&self) -> Self::Envelope {
        let lo = self.corners[0].inf(&self.corners[1]).inf(&self.corners[2]);
        let hi = self.corners[0].sup(&self.corners[1]).sup(&self.corners[2]);
        AABB::from_corners(lo.into(), hi.into())
    }
}

/// The fan triangles of every face, in face order.
pub fn fan_triangles(index: &MeshIndex, positions: &[V3]) -> Vec<FanTriangle> {
    let mut triangles = Vec::new();
    let mut points = Vec::new();
    for f in 0..index.face_count() {
        let ids = index.face_vertices(f);
        index.face_points(f, positions, &mut points);
        let c = centroid(&points);
        for k in 0..ids.len() {
            let next = (k + 1) % ids.len();
            triangles.push(FanTriangle {
                id: triangles.len(),
                face: f,
                vertices: [ids[k], ids[next]],
                corners: [points[k], points[next], c],
            });
        }
    }
    triangles
}

fn share_a_vertex(a: &FanTriangle, b: &FanTriangle, index: &MeshIndex) -> bool {
    // Same face: they share its centroid. Otherwise a common mesh vertex, or faces that share a
    // vertex elsewhere (a face's centroid lies inside the region its neighbours border).
    a.face == b.face
        || a.vertices.iter().any(|v| b.vertices.contains(v))
        || index
            .face_vertices(a.face)
            .iter()
            .any(|v| index.face_vertices(b.face).contains(v))
}

/// Every pair (i, j), i < j, of interpenetrating triangles of faces that share no vertex,
/// sorted: the same list whatever the thread count or the tree's internal order. The queries
/// run in parallel (each triangle's are independent; the sort makes the order the same).
pub fn intersecting_pairs(index: &MeshIndex, triangles: &[FanTriangle]) -> Vec<(usize, usize)> {
    let tree = RTree::bulk_load(triangles.to_vec());
    let mut pairs: Vec<(usize, usize)> = triangles
        .par_iter()
        .flat_map_iter(|a| {
            (tree.locate_in_envelope_intersecting(&a.envelope()))
                .filter(|b| {
                    b.id > a.id
                        && !share_a_vertex(a, b, index)
                        && triangles_intersect(&a.corners, &b.corners)
                })
                .map(|b| (a.id, b.id))
        })
        .collect();
    pairs.sort_unstable();
    pairs
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generators::hex_plate::HexPlate;
    use epivm_core::generator::Generator;

    fn plate(nx: i64, ny: i64) -> (MeshIndex, Vec<V3>) {
        let population = HexPlate::new(nx, ny, 1.0).generate(0).unwrap();
        let index = MeshIndex::build(&population.mesh);
        let x = index.gather_positions(&population.mesh);
        (index, x)
    }

    /// Every pair by brute force: the reference for the R-tree's candidates.
    fn all_pairs(index: &MeshIndex, triangles: &[FanTriangle]) -> Vec<(usize, usize)> {
        let mut pairs = Vec::new();
        for a in triangles {
            for b in &triangles[a.id + 1..] {
                if !share_a_vertex(a, b, index) && triangles_intersect(&a.corners, &b.corners) {
                    pairs.push((a.id, b.id));
                }
            }
        }
        pairs
    }

    /// Folds the part x > `x0` back over the rest, `lift` above it (in units of z).
    fn fold(x: &mut [V3], x0: f64, lift: f64) {
        for p in x.iter_mut().filter(|p| p.x > x0) {
            *p = V3::new(2.0 * x0 - p.x, p.y, p.z + lift);
        }
    }

    #[test]
    fn a_flat_plate_has_no_contacts() {
        let (index, x) = plate(6, 5);
        let triangles = fan_triangles(&index, &x);
        assert_eq!(intersecting_pairs(&index, &triangles), vec![]);
    }

    #[test]
    fn a_plate_folded_into_itself_has_contacts_and_the_tree_finds_every_pair() {
        let (index, mut x) = plate(6, 3);
        let height = x.iter().map(|p| p.z).fold(f64::MIN, f64::max);
        fold(&mut x, 0.3, 0.4 * height); // the folded half sinks into the other half's cells
        let triangles = fan_triangles(&index, &x);
        let pairs = intersecting_pairs(&index, &triangles);
        assert!(pairs.len() > 10, "{} pairs", pairs.len());
        assert_eq!(pairs, all_pairs(&index, &triangles));
        // Lifted clear of it, the folded half touches nothing (the seam's cells are stretched,
        // not crossed).
        let (index, mut x) = plate(6, 3);
        fold(&mut x, 0.3, 3.0 * height);
        let triangles = fan_triangles(&index, &x);
        let seam_free: Vec<_> = intersecting_pairs(&index, &triangles);
        assert_eq!(seam_free, all_pairs(&index, &triangles));
    }
}

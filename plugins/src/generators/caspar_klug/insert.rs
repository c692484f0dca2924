//! Incremental (Bowyer–Watson) insertion of unit vectors into a convex hull.
//!
//! Inserting `p` deletes the facets it sees strictly (above their plane by more than
//! [`DEGENERACY_TOL`]); for points on the sphere those form a disk whose corners all stay on the
//! hull, so `c` deleted facets are replaced by exactly `c + 2` new ones reusing their slots.
//!
//! [`DEGENERACY_TOL`]: predicates::DEGENERACY_TOL

use super::hull::{HullError, Triangulation};
use super::predicates::{orient_rel, side, DEGENERACY_TOL};
use super::seed::tet_faces;
use nalgebra::Vector3;

use super::NONE;

/// Convex hull of a growing subset of unit vectors, starting from a seed tetrahedron.
pub struct IncrementalHull<'a> {
    pts: &'a [Vector3<f64>],
    tris: Vec<[u32; 3]>,
    nbrs: Vec<[u32; 3]>,
    stamp: Vec<u32>,
    epoch: u32,
    start_tri: Vec<u32>,
    cavity: Vec<u32>,
    boundary: Vec<(u32, u32, u32)>,
    last: u32,
}

impl<'a> IncrementalHull<'a> {
    /// The tetrahedron `seed` (4 non-coplanar point indices) as a hull of 4 outward facets.
    pub fn new(pts: &'a [Vector3<f64>], seed: [u32; 4]) -> Self {
        let cap = 2 * pts.len();
        let mut b = IncrementalHull {
            pts,
            tris: Vec::with_capacity(cap),
            nbrs: Vec::with_capacity(cap),
            stamp: Vec::with_capacity(cap),
            epoch: 0,
            start_tri: vec![NONE; pts.len()],
            cavity: Vec::new(),
            boundary: Vec::new(),
            last: 0,
        };
        // Face f omits vertex x; the face across its edge opposite vertex v omits v.
        let faces = tet_faces(pts, seed);
        for (tri, _) in &faces {
            let nb = tri.map(|v| faces.iter().position(|(_, x)| *x == v).unwrap_or(0) as u32);
            b.tris.push(*tri);
            b.nbrs.push(nb);
            b.stamp.push(0);
        }
        b
    }

    fn p(&self, i: u32) -> &Vector3<f64> {
        &self.pts[i as usize]
    }

    fn visible(&self, t: u32, p: &Vector3<f64>) -> bool {
        let [a, b, c] = self.tris[t as usize];
        orient_rel(self.p(a), self.p(b), self.p(c), p) > DEGENERACY_TOL
    }

    /// A triangle whose spherical cone contains point `pi` (walk), or the most visible one.
    fn locate(&self, pi: u32) -> Result<u32, HullError> {
        let p = self.p(pi);
        let mut t = self.last;
        let limit = self.tris.len() + 16;
        let mut found = false;
        for _ in 0..limit {
            let tri = self.tris[t as usize];
            let exit =
                (0..3).find(|&e| side(self.p(tri[(e + 1) % 3]), self.p(tri[(e + 2) % 3]), p) < 0.0);
            match exit {
                Some(e) => t = self.nbrs[t as usize][e],
                None => {
                    found = true;
                    break;
                }
            }
        }
        if found {
            // Walk ended in a triangle whose cone contains p: any duplicate is one of its corners.
            for v in self.tris[t as usize] {
                if (self.p(v) - p).norm() < 1e-12 {
                    return Err(HullError::DuplicatePoint(pi as usize));
                }
            }
            if self.visible(t, p) {
                return Ok(t);
            }
        }
        // Fallback (not reached for well-spread input): the most visible triangle.
        let mut best = (f64::NEG_INFINITY, 0u32);
        for (i, [a, b, c]) in self.tris.iter().enumerate() {
            let o = orient_rel(self.p(*a), self.p(*b), self.p(*c), p);
            if o > best.0 {
                best = (o, i as u32);
            }
        }
        if best.0 > DEGENERACY_TOL {
            return Ok(best.1);
        }
        let duplicate = self
            .tris
            .iter()
            .flatten()
            .any(|&v| (self.p(v) - p).norm() < 1e-12);
        Err(if duplicate {
            HullError::DuplicatePoint(pi as usize)
        } else {
            HullError::Inconsistent(pi as usize)
        })
    }

    /// Adds point `pi` (on the unit sphere, not yet inserted): removes the facets it sees and
    /// connects their horizon to it. On error the hull may be left inconsistent.
    pub fn insert(&mut self, pi: u32) -> Result<(), HullError> {
        let err = HullError::Inconsistent(pi as usize);
        let t0 = self.locate(pi)?;
        let p = *self.p(pi);
        self.epoch += 1;
        let epoch = self.epoch;
        self.cavity.clear();
        self.cavity.push(t0);
        self.stamp[t0 as usize] = epoch;
        let mut i = 0;
        while i < self.cavity.len() {
            let t = self.cavity[i];
            i += 1;
            for n in self.nbrs[t as usize] {
                if self.stamp[n as usize] != epoch && self.visible(n, &p) {
                    self.stamp[n as usize] = epoch;
                    self.cavity.push(n);
                }
            }
        }
        self.boundary.clear();
        for &t in &self.cavity {
            let (tri, nb) = (self.tris[t as usize], self.nbrs[t as usize]);
            for e in 0..3 {
                if self.stamp[nb[e] as usize] != epoch {
                    self.boundary
                        .push((tri[(e + 1) % 3], tri[(e + 2) % 3], nb[e]));
                }
            }
        }
        // A disk of c triangles with all vertices on its boundary has c + 2 boundary edges.
        if self.boundary.len() != self.cavity.len() + 2 {
            return Err(err);
        }
        let mut new_ids = std::mem::take(&mut self.cavity);
        new_ids.push(self.tris.len() as u32);
        new_ids.push(self.tris.len() as u32 + 1);
        for _ in 0..2 {
            self.tris.push([0; 3]);
            self.nbrs.push([NONE; 3]);
            self.stamp.push(0);
        }
        let mut result = Ok(());
        for (&(u, w, outer), &s) in self.boundary.iter().zip(&new_ids) {
            let o = self.tris[outer as usize];
            let j = (0..3).find(|&j| o[(j + 1) % 3] == w && o[(j + 2) % 3] == u);
            // Each horizon vertex must start one edge only, and the hull must stay convex
            // across the horizon: the outer triangle's far corner is not above the new one.
            let convex = j.is_some_and(|j| {
                orient_rel(self.p(u), self.p(w), &p, self.p(o[j])) <= DEGENERACY_TOL
            });
            if !convex || self.start_tri[u as usize] != NONE {
                result = Err(err.clone());
                break;
            }
            self.tris[s as usize] = [u, w, pi];
            self.nbrs[s as usize] = [NONE, NONE, outer];
            self.start_tri[u as usize] = s;
            self.nbrs[outer as usize][j.unwrap_or(0)] = s;
        }
        if result.is_ok() {
            for &s in &new_ids {
                let w = self.tris[s as usize][1];
                let q = self.start_tri[w as usize];
                if q == NONE {
                    result = Err(err.clone());
                    break;
                }
                self.nbrs[s as usize][0] = q;
                self.nbrs[q as usize][1] = s;
            }
        }
        for &(u, _, _) in &self.boundary {
            self.start_tri[u as usize] = NONE;
        }
        self.last = new_ids[0];
        new_ids.clear();
        self.cavity = new_ids;
        result
    }

    /// The current triangles and their neighbours.
    pub fn into_triangulation(self) -> Triangulation {
        Triangulation {
            triangles: self.tris,
            neighbours: self.nbrs,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_insertion_into_a_tetrahedron() {
        let s = 1.0 / 3f64.sqrt();
        let pts = [
            Vector3::new(s, s, s),
            Vector3::new(s, -s, -s),
            Vector3::new(-s, s, -s),
            Vector3::new(-s, -s, s),
            Vector3::new(-s, -s, -s), // antipode of point 0
        ];
        let mut hull = IncrementalHull::new(&pts, [0, 1, 2, 3]);
        hull.insert(4).unwrap();
        let tri = hull.into_triangulation();
        // The new point is opposite (s,s,s): it sees exactly the face (1,2,3), so 1 facet is
        // replaced by 3 and the hull has 6 = 2·5 − 4 triangles, 3 of them at the new point.
        assert_eq!(tri.triangles.len(), 6);
        assert_eq!(tri.triangles.iter().filter(|t| t.contains(&4)).count(), 3);
        for (t, nb) in tri.neighbours.iter().enumerate() {
            for &n in nb {
                assert!(tri.neighbours[n as usize].contains(&(t as u32)));
            }
        }
    }

    #[test]
    fn duplicate_is_reported() {
        let pts = [
            Vector3::x(),
            Vector3::y(),
            Vector3::z(),
            -Vector3::x(),
            Vector3::y(),
        ];
        let mut hull = IncrementalHull::new(&pts, [0, 1, 2, 3]);
        assert_eq!(hull.insert(4), Err(HullError::DuplicatePoint(4)));
    }
}

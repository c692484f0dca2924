//! Rules of a monolayer: two sheets of one topology joined by lateral quads.
//!
//! On top of the generic rules: every vertex has a twin on the other sheet (a lateral edge);
//! apical faces hold apical vertices and basal faces basal ones; every lateral face is a quad
//! a1 a2 b2 b1 with b = twin(a); every cell has one apical and one basal face, the basal loop is
//! the twin of the apical loop traversed backwards, and the cell's lateral faces stand exactly on
//! the edges of its apical face. The preserved surface is the apical sheet.

use nalgebra::Vector3;

use super::generic::{
    check_cells_closed, check_faces, check_no_dangling_vertex, check_outward, check_sharing,
};
use super::{euler_of_faces, TopologyRules, ValidityError};
use crate::mesh::index::MeshIndex;
use crate::mesh::storage::{FaceKind, Side};

/// The monolayer rules (generic rules included).
#[derive(Clone, Copy, Debug, Default)]
pub struct MonolayerRules;

impl TopologyRules for MonolayerRules {
    fn check(&self, index: &MeshIndex, positions: &[Vector3<f64>]) -> Result<(), ValidityError> {
        check_faces(index)?;
        check_pairing(index)?;
        check_face_sides(index)?;
        check_sharing(index)?;
        check_cell_prisms(index)?;
        check_cells_closed(index)?;
        check_outward(index, positions)?;
        check_no_dangling_vertex(index)
    }

    fn euler_characteristic(&self, index: &MeshIndex) -> i64 {
        euler_of_faces(index, |f| index.face_kind[f] == FaceKind::Apical)
    }
}

/// Every vertex has a twin on the other sheet whose twin it is.
fn check_pairing(index: &MeshIndex) -> Result<(), ValidityError> {
    for v in 0..index.vertex_count() {
        let t = index.vertex_twin[v];
        let paired = t != u32::MAX
            && index.vertex_twin[t as usize] as usize == v
            && index.vertex_side[t as usize] != index.vertex_side[v];
        if !paired {
            return Err(ValidityError::Unpaired { vertex: v });
        }
    }
    Ok(())
}

fn check_face_sides(index: &MeshIndex) -> Result<(), ValidityError> {
    for f in 0..index.face_count() {
        let vertices = index.face_vertices(f);
        let side = |v: u32| index.vertex_side[v as usize];
        let kind = index.face_kind[f];
        let ok = match kind {
            FaceKind::Apical => vertices.iter().all(|&v| side(v) == Side::Apical),
            FaceKind::Basal => vertices.iter().all(|&v| side(v) == Side::Basal),
            FaceKind::Lateral => lateral_is_twin_quad(index, vertices),
        };
        if !ok {
            return Err(match kind {
                FaceKind::Lateral => ValidityError::BadLateral { face: f },
                _ => ValidityError::WrongSide {
                    face: f,
                    kind: kind.as_str(),
                },
            });
        }
    }
    Ok(())
}

/// A lateral quad, cyclically a1 a2 b2 b1 (in either direction), with twin(a1)=b1, twin(a2)=b2.
fn lateral_is_twin_quad(index: &MeshIndex, v: &[u32]) -> bool {
    if v.len() != 4 {
        return false;
    }
    let twin = |x: u32| index.vertex_twin[x as usize];
    (0..4).any(|shift| {
        let q = [
            v[shift],
            v[(shift + 1) % 4],
            v[(shift + 2) % 4],
            v[(shift + 3) % 4],
        ];
        index.vertex_side[q[0] as usize] == Side::Apical
            && index.vertex_side[q[1] as usize] == Side::Apical
            && twin(q[0]) == q[3]
            && twin(q[1]) == q[2]
    })
}

/// A face's loop as its cell sees it (reversed where the cell's normal is opposite).
fn seen_loop(index: &MeshIndex, f: usize, reversed: bool) -> Vec<u32> {
    let mut loop_ = index.face_vertices(f).to_vec();
    if reversed {
        loop_.reverse();
    }
    loop_
}

/// Whether `b` is a cyclic rotation of `a`.
fn same_cycle(a: &[u32], b: &[u32]) -> bool {
    a.len() == b.len()
        && (a.is_empty()
            || (0..a.len()).any(|s| (0..a.len()).all(|i| a[(i + s) % a.len()] == b[i])))
}

fn undirected_edges(loop_: &[u32]) -> Vec<(u32, u32)> {
    let mut edges: Vec<(u32, u32)> = (0..loop_.len())
        .map(|i| {
            let (a, b) = (loop_[i], loop_[(i + 1) % loop_.len()]);
            (a.min(b), a.max(b))
        })
        .collect();
    edges.sort_unstable();
    edges
}

/// One apical and one basal face per cell, basal = twin(apical) backwards, laterals on the
/// apical edges.
fn check_cell_prisms(index: &MeshIndex) -> Result<(), ValidityError> {
    let mismatch = |cell, reason| Err(ValidityError::TopologyMismatch { cell, reason });
    for c in 0..index.cell_count() {
        let (mut apical, mut basal) = (Vec::new(), Vec::new());
        let mut lateral_edges = Vec::new();
        for (f, reversed) in index.cell_faces(c) {
            match index.face_kind[f] {
                FaceKind::Apical => apical.push(seen_loop(index, f, reversed)),
                FaceKind::Basal => basal.push(seen_loop(index, f, reversed)),
                FaceKind::Lateral => {
                    let ends: Vec<u32> = index
                        .face_vertices(f)
                        .iter()
                        .copied()
                        .filter(|&v| index.vertex_side[v as usize] == Side::Apical)
                        .collect();
                    if let [a, b] = ends[..] {
                        lateral_edges.push((a.min(b), a.max(b)));
                    }
                }
            }
        }
        let ([apical], [basal]) = (&apical[..], &basal[..]) else {
            return mismatch(c, "not exactly one apical and one basal face");
        };
        let twin_backwards: Vec<u32> = apical
            .iter()
            .rev()
            .map(|&v| index.vertex_twin[v as usize])
            .collect();
        if !same_cycle(&twin_backwards, basal) {
            return mismatch(c, "the basal face is not the twin of the apical face");
        }
        lateral_edges.sort_unstable();
        if lateral_edges != undirected_edges(apical) {
            return mismatch(c, "the lateral faces do not stand on the apical edges");
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cycles_match_under_rotation_only() {
        assert!(same_cycle(&[1, 2, 3], &[2, 3, 1]));
        assert!(!same_cycle(&[1, 2, 3], &[3, 2, 1]));
        assert!(!same_cycle(&[1, 2, 3], &[1, 2]));
    }
}

//! A planned T1 as data (new loops, the new lateral face, new positions), its geometric check and
//! its commit to the mesh.

use nalgebra::Vector3;

use super::plan::{Plan, SheetFace};
use super::{T1Lengths, T1Refusal};
use crate::geometry::{centroid, vector_area};
use crate::mesh::handles::{FaceHandle, VertexHandle};
use crate::mesh::loops::insert_between;
use crate::mesh::pending::{inverted_cell, AddedFace, PendingEdit};
use crate::mesh::storage::{FaceKind, Mesh, OrientedFace};

type V3 = Vector3<f64>;

/// The transition as data: new loops of the faces it edits, the new lateral face's loop and the
/// new positions of p, q, p', q'.
pub(super) struct Edits {
    pub loops: Vec<(FaceHandle, Vec<VertexHandle>)>,
    pub new_face: Vec<VertexHandle>,
    pub positions: [(VertexHandle, V3); 4],
}

/// Refuses the transition if it would leave one of A, B, C, D inside out: a non-positive
/// volume, or a face whose outward normal points back at the cell's vertex mean (the solvers'
/// inverted-face test). Evaluated on the edits, before anything changes.
pub(super) fn check_geometry(mesh: &Mesh, plan: &Plan, edits: &Edits) -> Result<(), T1Refusal> {
    let [_, _, c, d] = plan.cells;
    let added: Vec<AddedFace> = [(c, false), (d, true)]
        .into_iter()
        .filter_map(|(cell, reversed)| {
            cell.map(|cell| AddedFace {
                loop_: &edits.new_face,
                cell,
                reversed,
            })
        })
        .collect();
    let edit = PendingEdit {
        loops: &edits.loops,
        removed: &[plan.lateral],
        added: &added,
        positions: &edits.positions,
    };
    match inverted_cell(mesh, &plan.present(), &edit) {
        Some(cell) => Err(T1Refusal::WouldInvert { cell }),
        None => Ok(()),
    }
}

pub(super) fn edits(mesh: &Mesh, plan: &Plan, lengths: T1Lengths) -> Edits {
    let [p_twin, q_twin] = plan.twin;
    let twin = |v: VertexHandle| mesh.vertex(v).and_then(|x| x.twin).expect("paired");
    let (p_b, q_a) = (plan.p_b, plan.q_a);
    let [p_apical, q_apical] = new_ends(mesh, &plan.sheets[0], plan.p, plan.q, lengths.apical);
    let [p_basal, q_basal] = new_ends(mesh, &plan.sheets[1], p_twin, q_twin, lengths.basal);
    let lateral_on = |u, v| {
        mesh.edge_faces(u, v)
            .into_iter()
            .find(|&f| mesh.face(f).is_some_and(|f| f.kind == FaceKind::Lateral))
            .expect("every apical edge of a valid monolayer has a lateral face")
    };
    let edited = |face: FaceHandle, edit: &dyn Fn(&mut Vec<VertexHandle>)| {
        let mut loop_ = mesh.face(face).expect("live face").vertices.clone();
        edit(&mut loop_);
        (face, loop_)
    };
    let mut loops = Vec::with_capacity(10);
    for (sheet, (p, q), (p_b, q_a)) in [
        (0, (plan.p, plan.q), (p_b, q_a)),
        (1, (p_twin, q_twin), (twin(p_b), twin(q_a))),
    ] {
        let [face_a, face_b, face_c, face_d] = &plan.sheets[sheet];
        let face = |f: &Option<SheetFace>| f.as_ref().map(|f| f.face);
        if let Some(f) = face(face_a) {
            loops.push(edited(f, &|l| l.retain(|&v| v != q)));
        }
        if let Some(f) = face(face_b) {
            loops.push(edited(f, &|l| l.retain(|&v| v != p)));
        }
        if let Some(f) = face(face_c) {
            loops.push(edited(f, &|l| insert_between(l, p_b, p, q)));
        }
        if let Some(f) = face(face_d) {
            loops.push(edited(f, &|l| insert_between(l, q_a, q, p)));
        }
    }
    let swap = |from: [VertexHandle; 2], to: [VertexHandle; 2]| {
        move |l: &mut Vec<VertexHandle>| {
            for v in l.iter_mut() {
                if *v == from[0] {
                    *v = to[0];
                } else if *v == from[1] {
                    *v = to[1];
                }
            }
        }
    };
    let (face_ad, face_bc) = (lateral_on(plan.q, q_a), lateral_on(plan.p, p_b));
    loops.push(edited(face_ad, &swap([plan.q, q_twin], [plan.p, p_twin])));
    loops.push(edited(face_bc, &swap([plan.p, p_twin], [plan.q, q_twin])));
    Edits {
        loops,
        // C walks q → p on its apical loop, so q' p' p q is outward for C (as in the generators).
        new_face: vec![q_twin, p_twin, plan.p, plan.q],
        positions: [
            (plan.p, p_apical),
            (plan.q, q_apical),
            (p_twin, p_basal),
            (q_twin, q_basal),
        ],
    }
}

/// Applies the edits; returns the new lateral face (C|D, or D's alone where C is missing).
pub(super) fn commit(mesh: &mut Mesh, plan: &Plan, edits: Edits) -> FaceHandle {
    let [a, b, c, d] = plan.cells;
    for (face, loop_) in edits.loops {
        mesh.replace_face_vertices(face, loop_)
            .expect("a planned edit keeps at least 3 distinct vertices");
    }
    for cell in [a, b].into_iter().flatten() {
        mesh.remove_cell_face(cell, plan.lateral)
            .expect("A and B bound the old lateral face");
    }
    mesh.remove_face(plan.lateral)
        .expect("no cell uses the old lateral face");
    let new_face = mesh.add_face(FaceKind::Lateral, edits.new_face);
    for (cell, reversed) in [(c, false), (d, true)] {
        if let Some(cell) = cell {
            mesh.add_cell_face(
                cell,
                OrientedFace {
                    face: new_face,
                    reversed,
                },
            )
            .expect("C and D do not have the new face yet");
        }
    }
    for (v, x) in edits.positions {
        mesh.set_position(v, x);
    }
    new_face
}

/// New positions of (p, q) on one sheet: centred at the old midpoint, along n × t with p on A's
/// side, `length` apart. Where B is missing (the edge on the free boundary), n is A's normal and
/// A's side is seen from the old midpoint (OrganoidChaste's choice for a boundary swap).
fn new_ends(
    mesh: &Mesh,
    faces: &[Option<SheetFace>; 4],
    p: VertexHandle,
    q: VertexHandle,
    length: f64,
) -> [V3; 2] {
    let position = |v| mesh.vertex(v).expect("live vertex").position;
    let points = |f: &SheetFace| f.seen.iter().map(|&v| position(v)).collect::<Vec<V3>>();
    let points_a = points(faces[0].as_ref().expect("A is present"));
    let (xp, xq) = (position(p), position(q));
    let midpoint = 0.5 * (xp + xq);
    let (normal, towards_a) = match &faces[1] {
        Some(b) => {
            let points_b = points(b);
            (
                vector_area(&points_a) + vector_area(&points_b),
                centroid(&points_a) - centroid(&points_b),
            )
        }
        None => (vector_area(&points_a), centroid(&points_a) - midpoint),
    };
    let mut direction = normal.cross(&(xq - xp));
    if direction.norm() <= 1e-14 * normal.norm() * towards_a.norm() {
        // Coincident ends: the in-plane direction from B's centroid (or the midpoint) to A's.
        let n = normal.normalize();
        direction = towards_a - towards_a.dot(&n) * n;
    }
    let mut direction = direction.normalize();
    if direction.dot(&towards_a) < 0.0 {
        direction = -direction;
    }
    let half = 0.5 * length * direction;
    [midpoint + half, midpoint - half]
}

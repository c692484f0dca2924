//! The T1 transition (neighbour exchange) of a monolayer, performed in both sheets at once.
//!
//! An apical edge p–q and its basal twin p'–q' are shared by cells A and B; its ends are shared
//! with one more cell each, C at p and D at q. The transition makes A and B lose contact and C
//! and D gain it:
//!
//! ```text
//!     \  C  /                 \   C   /
//!      \   /                   \     /
//!   A   p   B        →      A   p---q   B      (p stays with A, q with B)
//!       |                      /     \
//!   A   q   B                 /   D   \
//!      /   \
//!     /  D  \
//! ```
//!
//! Topologically (both sheets alike): A's faces drop q, B's drop p, C's gain q beside p and D's
//! gain p beside q; the lateral face A|D on q's other edge now stands on p, the lateral face B|C
//! on p's other edge on q, and the lateral face A|B is removed and replaced by a new one C|D on
//! the edge p–q. Vertex, edge and face counts are unchanged, hence the Euler characteristic.
//!
//! Geometrically the new edge is centred at the old edge's midpoint, perpendicular to the old
//! edge and to the sheet's local normal (the area-weighted normal of A's and B's faces on that
//! sheet): it lies in the local tangent plane, with p on A's side. Its length on each sheet is
//! the caller's ([`T1Lengths`]; Chaste's precedent is 1.5 × the rearrangement threshold). Only
//! p, q, p', q' move, so cell volumes change: the caller restores the volume constraint
//! afterwards (`System::restore`).
//!
//! Refused (an error, the mesh untouched): an edge on the free boundary (its lateral face
//! bounds one cell), an edge with an end on the free boundary (no cell C or D: the exchange
//! would have to change the boundary's shape, which a plain T1 does not define), an end shared
//! by more than three cells, A or B with only 3 sides (it would be left with 2), C = D, and C and
//! D already in contact (the exchange would give them two shared faces), and a new edge that
//! would leave one of A, B, C, D inside out (tried first on a copy of the four cells: a
//! non-positive volume or a face folded back into its cell). Positions are read
//! from and written to the mesh: the run syncs them into the mesh before topology changes.

use nalgebra::Vector3;

use super::handles::{CellHandle, FaceHandle, VertexHandle};
use super::loops::{after, follows, insert_between};
use super::storage::{FaceKind, Mesh, OrientedFace, Side};
use super::validity::MeshKind;
use crate::geometry::face::volume_term;
use crate::geometry::{centroid, vector_area};

type V3 = Vector3<f64>;

/// Lengths of the new edge on the apical and the basal sheet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct T1Lengths {
    /// Length of the new apical edge p–q.
    pub apical: f64,
    /// Length of the new basal edge p'–q'.
    pub basal: f64,
}

impl T1Lengths {
    /// The same length on both sheets.
    pub fn both(length: f64) -> Self {
        Self {
            apical: length,
            basal: length,
        }
    }
}

/// What a performed T1 changed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct T1Outcome {
    /// The apical ends (p, q) of the swapped edge; after the transition p–q joins C and D.
    pub edge: (VertexHandle, VertexHandle),
    /// The cells that lost contact (A keeps p, B keeps q).
    pub lost: [CellHandle; 2],
    /// The cells that gained contact (C at p, D at q).
    pub gained: [CellHandle; 2],
    /// The removed lateral face A|B.
    pub removed_face: FaceHandle,
    /// The new lateral face C|D.
    pub new_face: FaceHandle,
}

/// Why a T1 was refused; the mesh is unchanged.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum T1Refusal {
    /// T1 transitions are defined on monolayers only.
    #[error("the mesh is not a monolayer")]
    NotMonolayer,
    /// The vertices are not the ends of an apical edge with one lateral face.
    #[error("the two vertices are not the ends of an apical edge with a lateral face")]
    NotAnApicalEdge,
    /// The edge lies on the free boundary (its lateral face bounds one cell).
    #[error("the edge lies on the free boundary (its lateral face bounds one cell)")]
    BoundaryEdge,
    /// An end of the edge lies on the free boundary (no fourth cell to gain contact).
    #[error("an end of the edge lies on the free boundary (shared by {cells} cells, not 3)")]
    BoundaryVertex {
        /// How many cells share that end.
        cells: usize,
    },
    /// An end of the edge is shared by more than three cells (a rosette).
    #[error("an end of the edge is shared by {cells} cells, not 3")]
    NotTrivalent {
        /// How many cells share that end.
        cells: usize,
    },
    /// A cell losing contact would be left with fewer than 3 sides.
    #[error("a cell losing contact has {sides} sides and would be left with {}", sides - 1)]
    TooFewSides {
        /// The cell.
        cell: CellHandle,
        /// Its number of sides now.
        sides: usize,
    },
    /// The cells that would gain contact are one and the same.
    #[error("the cells at the two ends of the edge are the same cell")]
    SameCell,
    /// The cells that would gain contact already share a face.
    #[error("the cells at the two ends of the edge are already neighbours")]
    AlreadyNeighbours,
    /// The new edge would leave a cell inside out (a non-positive volume or a folded face).
    #[error("the new edge would leave a cell inside out")]
    WouldInvert {
        /// The first such cell.
        cell: CellHandle,
    },
    /// A new edge length that is not positive and finite.
    #[error("the new edge length {0} is not positive and finite")]
    BadLength(f64),
    /// The neighbourhood is not that of a valid monolayer.
    #[error("malformed neighbourhood: {0}")]
    Malformed(&'static str),
}

/// One sheet's view of a cell: its face on that sheet with the cell's orientation applied.
struct SheetFace {
    face: FaceHandle,
    seen: Vec<VertexHandle>,
}

/// Everything the transition needs, gathered (and checked) before anything changes.
struct Plan {
    p: VertexHandle,
    q: VertexHandle,
    lateral: FaceHandle,
    cells: [CellHandle; 4],      // A, B, C, D
    sheets: [[SheetFace; 4]; 2], // [apical, basal][A, B, C, D]
    twin: [VertexHandle; 2],     // p', q'
    p_b: VertexHandle,
    q_a: VertexHandle,
}

/// Performs the T1 transition on the apical edge p–q and its basal twin (see the module doc).
pub fn t1_transition(
    mesh: &mut Mesh,
    p: VertexHandle,
    q: VertexHandle,
    lengths: T1Lengths,
) -> Result<T1Outcome, T1Refusal> {
    for length in [lengths.apical, lengths.basal] {
        if !(length.is_finite() && length > 0.0) {
            return Err(T1Refusal::BadLength(length));
        }
    }
    let plan = plan(mesh, p, q)?;
    let edits = edits(mesh, &plan, lengths);
    check_geometry(mesh, &plan, &edits)?;
    // Debug builds check what the transition touched (cells A, B, C, D) in O(1) work.
    #[cfg(debug_assertions)]
    let euler_before = super::validity::region_euler_characteristic(mesh, &plan.cells);
    let outcome = commit(mesh, &plan, edits);
    #[cfg(debug_assertions)]
    if let Err(e) = super::validity::check_region(mesh, &plan.cells, euler_before) {
        panic!("T1 left an invalid mesh: {e}");
    }
    Ok(outcome)
}

/// The transition as data: new loops of the faces it edits, the new lateral face's loop and the
/// new positions of p, q, p', q'.
struct Edits {
    loops: Vec<(FaceHandle, Vec<VertexHandle>)>,
    new_face: Vec<VertexHandle>,
    positions: [(VertexHandle, V3); 4],
}

/// Refuses the transition if it would leave one of A, B, C, D inside out: a non-positive
/// volume, or a face whose outward normal points back at the cell's vertex mean (the solvers'
/// inverted-face test). Evaluated on the edits, before anything changes.
fn check_geometry(mesh: &Mesh, plan: &Plan, edits: &Edits) -> Result<(), T1Refusal> {
    let position = |v: VertexHandle| {
        edits.positions.iter().find(|(u, _)| *u == v).map_or_else(
            || mesh.vertex(v).expect("live vertex").position,
            |(_, x)| *x,
        )
    };
    let [_, _, c, d] = plan.cells;
    for cell in plan.cells {
        // Each face as the cell sees it after the transition.
        let mut faces: Vec<Vec<V3>> = Vec::with_capacity(10);
        for o in &mesh.cell(cell).expect("live cell").faces {
            if o.face == plan.lateral {
                continue;
            }
            let loop_ = edits.loops.iter().find(|(f, _)| *f == o.face).map_or_else(
                || &mesh.face(o.face).expect("live face").vertices,
                |(_, l)| l,
            );
            let mut points: Vec<V3> = loop_.iter().map(|&v| position(v)).collect();
            if o.reversed {
                points.reverse();
            }
            faces.push(points);
        }
        if cell == c || cell == d {
            let mut points: Vec<V3> = edits.new_face.iter().map(|&v| position(v)).collect();
            if cell == d {
                points.reverse();
            }
            faces.push(points);
        }
        let count: usize = faces.iter().map(Vec::len).sum();
        let mean = faces.iter().flatten().sum::<V3>() / count as f64;
        let volume: f64 = faces.iter().map(|f| volume_term(f, &mean)).sum();
        // The vertex mean counts shared vertices once; this mean counts them per face, which is
        // as good a centre for a star-shaped cell and needs no de-duplication.
        let folded = faces
            .iter()
            .any(|f| (centroid(f) - mean).dot(&vector_area(f)) <= 0.0);
        if volume <= 0.0 || folded {
            return Err(T1Refusal::WouldInvert { cell });
        }
    }
    Ok(())
}

fn plan(mesh: &Mesh, p: VertexHandle, q: VertexHandle) -> Result<Plan, T1Refusal> {
    if mesh.kind() != MeshKind::Monolayer {
        return Err(T1Refusal::NotMonolayer);
    }
    let apical = |v| mesh.vertex(v).is_some_and(|x| x.side == Side::Apical);
    if !(apical(p) && apical(q)) {
        return Err(T1Refusal::NotAnApicalEdge);
    }
    let laterals: Vec<FaceHandle> = mesh
        .edge_faces(p, q)
        .into_iter()
        .filter(|&f| mesh.face(f).is_some_and(|f| f.kind == FaceKind::Lateral))
        .collect();
    let [lateral] = laterals[..] else {
        return Err(T1Refusal::NotAnApicalEdge);
    };
    let &[x, y] = mesh.face_cells(lateral) else {
        return Err(T1Refusal::BoundaryEdge);
    };
    let twin = |v| mesh.vertex(v).and_then(|x| x.twin);
    let (Some(p_twin), Some(q_twin)) = (twin(p), twin(q)) else {
        return Err(T1Refusal::Malformed("an end of the edge has no basal twin"));
    };
    // A is the cell that walks p → q on its outward apical loop.
    let apical_x = sheet_face(mesh, x, FaceKind::Apical)?;
    let (a, b) = if follows(&apical_x.seen, p, q) {
        (x, y)
    } else {
        (y, x)
    };
    // Checked first: the most specific reason (a triangle's C and D are also neighbours).
    for cell in [a, b] {
        let sides = sheet_face(mesh, cell, FaceKind::Apical)?.seen.len();
        if sides < 4 {
            return Err(T1Refusal::TooFewSides { cell, sides });
        }
    }
    let at = |v| mesh.vertex_cells(v);
    let (cells_p, cells_q) = (at(p), at(q));
    for cells in [&cells_p, &cells_q] {
        match cells.len() {
            3 => {}
            n if n < 3 => return Err(T1Refusal::BoundaryVertex { cells: n }),
            n => return Err(T1Refusal::NotTrivalent { cells: n }),
        }
    }
    let other = |cells: &[CellHandle]| cells.iter().copied().find(|&c| c != a && c != b);
    let (Some(c), Some(d)) = (other(&cells_p), other(&cells_q)) else {
        return Err(T1Refusal::Malformed("an end is not shared by both cells"));
    };
    if c == d {
        return Err(T1Refusal::SameCell);
    }
    if share_a_face(mesh, c, d) {
        return Err(T1Refusal::AlreadyNeighbours);
    }
    let cells = [a, b, c, d];
    let sheet = |kind| -> Result<[SheetFace; 4], T1Refusal> {
        Ok([
            sheet_face(mesh, a, kind)?,
            sheet_face(mesh, b, kind)?,
            sheet_face(mesh, c, kind)?,
            sheet_face(mesh, d, kind)?,
        ])
    };
    let sheets = [sheet(FaceKind::Apical)?, sheet(FaceKind::Basal)?];
    let [face_a, face_b, ..] = &sheets[0];
    if !follows(&face_a.seen, p, q) || !follows(&face_b.seen, q, p) {
        return Err(T1Refusal::Malformed(
            "A and B do not share the edge oppositely",
        ));
    }
    Ok(Plan {
        p,
        q,
        lateral,
        cells,
        twin: [p_twin, q_twin],
        p_b: after(&face_b.seen, p),
        q_a: after(&face_a.seen, q),
        sheets,
    })
}

fn edits(mesh: &Mesh, plan: &Plan, lengths: T1Lengths) -> Edits {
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
        loops.push(edited(face_a.face, &|l| l.retain(|&v| v != q)));
        loops.push(edited(face_b.face, &|l| l.retain(|&v| v != p)));
        loops.push(edited(face_c.face, &|l| insert_between(l, p_b, p, q)));
        loops.push(edited(face_d.face, &|l| insert_between(l, q_a, q, p)));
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

fn commit(mesh: &mut Mesh, plan: &Plan, edits: Edits) -> T1Outcome {
    let [a, b, c, d] = plan.cells;
    for (face, loop_) in edits.loops {
        mesh.replace_face_vertices(face, loop_)
            .expect("a planned edit keeps at least 3 distinct vertices");
    }
    for cell in [a, b] {
        mesh.remove_cell_face(cell, plan.lateral)
            .expect("A and B bound the old lateral face");
    }
    mesh.remove_face(plan.lateral)
        .expect("no cell uses the old lateral face");
    let new_face = mesh.add_face(FaceKind::Lateral, edits.new_face);
    for (cell, reversed) in [(c, false), (d, true)] {
        mesh.add_cell_face(
            cell,
            OrientedFace {
                face: new_face,
                reversed,
            },
        )
        .expect("C and D do not have the new face yet");
    }
    for (v, x) in edits.positions {
        mesh.set_position(v, x);
    }
    T1Outcome {
        edge: (plan.p, plan.q),
        lost: [a, b],
        gained: [c, d],
        removed_face: plan.lateral,
        new_face,
    }
}

/// New positions of (p, q) on one sheet: centred at the old midpoint, along n × t with p on A's
/// side, `length` apart.
fn new_ends(
    mesh: &Mesh,
    faces: &[SheetFace; 4],
    p: VertexHandle,
    q: VertexHandle,
    length: f64,
) -> [V3; 2] {
    let position = |v| mesh.vertex(v).expect("live vertex").position;
    let points = |f: &SheetFace| f.seen.iter().map(|&v| position(v)).collect::<Vec<V3>>();
    let (points_a, points_b) = (points(&faces[0]), points(&faces[1]));
    let (xp, xq) = (position(p), position(q));
    let midpoint = 0.5 * (xp + xq);
    let normal = vector_area(&points_a) + vector_area(&points_b);
    let towards_a = centroid(&points_a) - centroid(&points_b);
    let mut direction = normal.cross(&(xq - xp));
    if direction.norm() <= 1e-14 * normal.norm() * towards_a.norm() {
        // Coincident ends: the in-plane direction from B's centroid to A's.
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

fn sheet_face(mesh: &Mesh, cell: CellHandle, kind: FaceKind) -> Result<SheetFace, T1Refusal> {
    let faces = &mesh.cell(cell).expect("live cell").faces;
    let mut found = faces
        .iter()
        .filter(|o| mesh.face(o.face).is_some_and(|f| f.kind == kind));
    let (Some(oriented), None) = (found.next(), found.next()) else {
        return Err(T1Refusal::Malformed(
            "a cell without exactly one apical and one basal face",
        ));
    };
    let mut seen = mesh
        .face(oriented.face)
        .expect("live face")
        .vertices
        .clone();
    if oriented.reversed {
        seen.reverse();
    }
    Ok(SheetFace {
        face: oriented.face,
        seen,
    })
}

fn share_a_face(mesh: &Mesh, c: CellHandle, d: CellHandle) -> bool {
    mesh.cell(c)
        .expect("live cell")
        .faces
        .iter()
        .any(|o| mesh.face_cells(o.face).contains(&d))
}

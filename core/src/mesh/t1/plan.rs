//! What a T1 needs, gathered and checked before anything changes: the edge, its lateral face, the
//! cells A, B, C, D (one of them missing at the free boundary) and their faces on each sheet.

use super::T1Refusal;
use crate::mesh::handles::{CellHandle, FaceHandle, VertexHandle};
use crate::mesh::loops::{after, follows};
use crate::mesh::storage::{FaceKind, Mesh, Side};
use crate::mesh::validity::MeshKind;

/// One sheet's view of a cell: its face on that sheet with the cell's orientation applied.
pub(super) struct SheetFace {
    pub face: FaceHandle,
    pub seen: Vec<VertexHandle>,
}

/// Everything the transition needs. `cells` are A, B, C, D: A walks p → q on its outward
/// apical loop (always present), B walks q → p, C holds p and D holds q besides A and B. At the
/// free boundary one of B, C is missing (the void); D is always present.
pub(super) struct Plan {
    pub p: VertexHandle,
    pub q: VertexHandle,
    pub lateral: FaceHandle,
    pub cells: [Option<CellHandle>; 4],
    /// [apical, basal][A, B, C, D].
    pub sheets: [[Option<SheetFace>; 4]; 2],
    /// p', q'.
    pub twin: [VertexHandle; 2],
    /// The apical neighbour of p on the edge between B and C (B's next vertex after p).
    pub p_b: VertexHandle,
    /// The apical neighbour of q on the edge between A and D (A's next vertex after q).
    pub q_a: VertexHandle,
}

impl Plan {
    /// The cells present (A, then B, C, D where they exist).
    pub fn present(&self) -> Vec<CellHandle> {
        self.cells.iter().flatten().copied().collect()
    }
}

/// The edge's lateral face, checked to be an apical edge of a monolayer.
fn lateral_of(mesh: &Mesh, p: VertexHandle, q: VertexHandle) -> Result<FaceHandle, T1Refusal> {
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
    Ok(lateral)
}

fn twins(mesh: &Mesh, p: VertexHandle, q: VertexHandle) -> Result<[VertexHandle; 2], T1Refusal> {
    let twin = |v| mesh.vertex(v).and_then(|x| x.twin);
    let (Some(p_twin), Some(q_twin)) = (twin(p), twin(q)) else {
        return Err(T1Refusal::Malformed("an end of the edge has no basal twin"));
    };
    Ok([p_twin, q_twin])
}

/// The plan of an interior T1: the edge joins two cells and each end is shared by three.
pub(super) fn plan(mesh: &Mesh, p: VertexHandle, q: VertexHandle) -> Result<Plan, T1Refusal> {
    let lateral = lateral_of(mesh, p, q)?;
    let &[x, y] = mesh.face_cells(lateral) else {
        return Err(T1Refusal::BoundaryEdge);
    };
    let twin = twins(mesh, p, q)?;
    let (a, b) = ordered_pair(mesh, x, y, p, q)?;
    // Checked first: the most specific reason (a triangle's C and D are also neighbours).
    require_sides(mesh, &[a, b])?;
    let at = |v| mesh.vertex_cells(v);
    let (cells_p, cells_q) = (at(p), at(q));
    for cells in [&cells_p, &cells_q] {
        match cells.len() {
            3 => {}
            n if n < 3 => return Err(T1Refusal::BoundaryVertex { cells: n }),
            n => return Err(T1Refusal::NotTrivalent { cells: n }),
        }
    }
    let (Some(c), Some(d)) = (other(&cells_p, &[a, b]), other(&cells_q, &[a, b])) else {
        return Err(T1Refusal::Malformed("an end is not shared by both cells"));
    };
    if c == d {
        return Err(T1Refusal::SameCell);
    }
    if share_a_face(mesh, c, d) {
        return Err(T1Refusal::AlreadyNeighbours);
    }
    finish(
        mesh,
        p,
        q,
        lateral,
        twin,
        [Some(a), Some(b), Some(c), Some(d)],
    )
}

/// The plan of a T1 at the free boundary (see the module doc): an interior edge with exactly
/// one end on the boundary (C missing, after naming that end p), or a boundary edge whose ends
/// are each shared with one more cell (B missing).
pub(super) fn plan_free_boundary(
    mesh: &Mesh,
    p: VertexHandle,
    q: VertexHandle,
) -> Result<Plan, T1Refusal> {
    let lateral = lateral_of(mesh, p, q)?;
    for v in [p, q] {
        let edges = lateral_degree(mesh, v);
        if edges > 3 {
            return Err(T1Refusal::NotTrivalent {
                cells: mesh.vertex_cells(v).len(),
            });
        }
    }
    let (np, nq) = (mesh.vertex_cells(p).len(), mesh.vertex_cells(q).len());
    match *mesh.face_cells(lateral) {
        [x, y] => {
            // p is the end on the boundary.
            let (p, q) = match (np, nq) {
                (2, 3) => (p, q),
                (3, 2) => (q, p),
                (3, 3) => return Err(T1Refusal::InteriorEdge),
                (2, 2) => return Err(T1Refusal::WouldSplit),
                _ => {
                    return Err(T1Refusal::Malformed(
                        "an interior edge with an end in one cell",
                    ))
                }
            };
            let twin = twins(mesh, p, q)?;
            let (a, b) = ordered_pair(mesh, x, y, p, q)?;
            require_sides(mesh, &[a, b])?;
            let Some(d) = other(&mesh.vertex_cells(q), &[a, b]) else {
                return Err(T1Refusal::Malformed("an end is not shared by both cells"));
            };
            finish(mesh, p, q, lateral, twin, [Some(a), Some(b), None, Some(d)])
        }
        [a] => {
            match (np, nq) {
                (2, 2) => {}
                (n, m) if n.min(m) < 2 => {
                    return Err(T1Refusal::BoundaryVertex { cells: n.min(m) })
                }
                (n, m) => return Err(T1Refusal::NotTrivalent { cells: n.max(m) }),
            }
            // A walks p → q.
            let seen = sheet_face(mesh, a, FaceKind::Apical)?.seen;
            let (p, q) = if follows(&seen, p, q) { (p, q) } else { (q, p) };
            let twin = twins(mesh, p, q)?;
            require_sides(mesh, &[a])?;
            let (Some(c), Some(d)) = (
                other(&mesh.vertex_cells(p), &[a]),
                other(&mesh.vertex_cells(q), &[a]),
            ) else {
                return Err(T1Refusal::Malformed(
                    "a boundary end not shared by two cells",
                ));
            };
            if c == d {
                return Err(T1Refusal::SameCell);
            }
            // A common vertex (a triangular gap of the boundary between them) or a common face:
            // the exchange would give C and D a second contact.
            if share_a_vertex(mesh, c, d) {
                return Err(T1Refusal::AlreadyNeighbours);
            }
            finish(mesh, p, q, lateral, twin, [Some(a), None, Some(c), Some(d)])
        }
        _ => Err(T1Refusal::Malformed("a lateral face of no cell")),
    }
}

/// The plan from its cells: the sheet faces, the orientation check and the two neighbours p_b
/// and q_a.
fn finish(
    mesh: &Mesh,
    p: VertexHandle,
    q: VertexHandle,
    lateral: FaceHandle,
    twin: [VertexHandle; 2],
    cells: [Option<CellHandle>; 4],
) -> Result<Plan, T1Refusal> {
    let sheet = |kind| -> Result<[Option<SheetFace>; 4], T1Refusal> {
        let face = |cell: Option<CellHandle>| cell.map(|c| sheet_face(mesh, c, kind)).transpose();
        Ok([
            face(cells[0])?,
            face(cells[1])?,
            face(cells[2])?,
            face(cells[3])?,
        ])
    };
    let sheets = [sheet(FaceKind::Apical)?, sheet(FaceKind::Basal)?];
    let [face_a, face_b, face_c, _] = &sheets[0];
    let face_a = face_a.as_ref().expect("A is present");
    if !follows(&face_a.seen, p, q) || face_b.as_ref().is_some_and(|b| !follows(&b.seen, q, p)) {
        return Err(T1Refusal::Malformed(
            "A and B do not share the edge oppositely",
        ));
    }
    // B walks q → p → p_b; C, on the other side of p–p_b, walks p_b → p.
    let p_b = match (face_b, face_c) {
        (Some(b), _) => after(&b.seen, p),
        (None, Some(c)) => before(&c.seen, p),
        (None, None) => unreachable!("B or C is present"),
    };
    Ok(Plan {
        p,
        q,
        lateral,
        cells,
        twin,
        p_b,
        q_a: after(&face_a.seen, q),
        sheets,
    })
}

/// (A, B): A is the cell of `x`, `y` that walks p → q on its outward apical loop.
fn ordered_pair(
    mesh: &Mesh,
    x: CellHandle,
    y: CellHandle,
    p: VertexHandle,
    q: VertexHandle,
) -> Result<(CellHandle, CellHandle), T1Refusal> {
    let apical_x = sheet_face(mesh, x, FaceKind::Apical)?;
    Ok(if follows(&apical_x.seen, p, q) {
        (x, y)
    } else {
        (y, x)
    })
}

/// Refuses if one of the cells losing a side has only 3.
fn require_sides(mesh: &Mesh, cells: &[CellHandle]) -> Result<(), T1Refusal> {
    for &cell in cells {
        let sides = sheet_face(mesh, cell, FaceKind::Apical)?.seen.len();
        if sides < 4 {
            return Err(T1Refusal::TooFewSides { cell, sides });
        }
    }
    Ok(())
}

/// The cell of `cells` that is not in `not`.
fn other(cells: &[CellHandle], not: &[CellHandle]) -> Option<CellHandle> {
    cells.iter().copied().find(|c| !not.contains(c))
}

/// The vertex right before `u` in the cyclic loop (`u` must be in it).
fn before(loop_: &[VertexHandle], u: VertexHandle) -> VertexHandle {
    let i = loop_.iter().position(|&x| x == u).expect("vertex in loop");
    loop_[(i + loop_.len() - 1) % loop_.len()]
}

/// The number of apical edges at an apical vertex: each stands under one lateral face.
pub(crate) fn lateral_degree(mesh: &Mesh, v: VertexHandle) -> usize {
    (mesh.vertex_faces(v).iter())
        .filter(|&&f| mesh.face(f).is_some_and(|f| f.kind == FaceKind::Lateral))
        .count()
}

pub(super) fn sheet_face(
    mesh: &Mesh,
    cell: CellHandle,
    kind: FaceKind,
) -> Result<SheetFace, T1Refusal> {
    let Some(oriented) = mesh.sheet_face(cell, kind) else {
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

fn share_a_vertex(mesh: &Mesh, c: CellHandle, d: CellHandle) -> bool {
    let apical = |cell| sheet_face(mesh, cell, FaceKind::Apical).map(|f| f.seen);
    match (apical(c), apical(d)) {
        (Ok(c), Ok(d)) => c.iter().any(|v| d.contains(v)),
        _ => true,
    }
}

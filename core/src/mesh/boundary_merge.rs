//! Merging a short edge of the free boundary into one vertex, in both sheets at once: Chaste's
//! node merge for a boundary edge with an end that belongs to one cell only (its
//! `IdentifySwapType` cases "each node in one element" and "one node in one element, the other in
//! two"), where no T1 is defined because no cell is there to gain contact.
//!
//! ```text
//!      void                         void
//!   --x----r--k--            →   --x------k--      (r–k: A's boundary edge; r in A only)
//!      \   A   \ D                  \  A    \ D
//! ```
//!
//! The apical edge r–k and its basal twin r'–k' bound cell A alone (the edge's lateral face
//! has one cell) and r belongs to A only (its two apical edges are A's boundary edges r–k and
//! x–r). The merge removes r and r' and the lateral face on r–k, A's apical and basal faces drop
//! them, the lateral face on x–r now stands on x–k, and k, k' move to the old edge's midpoints
//! (Chaste's merged node). A loses one side; the vertex, edge and face counts each drop by one
//! (V − 1, E − 1, and on each sheet F unchanged), so the Euler characteristic is kept. When both
//! ends belong to A alone, the first is kept.
//!
//! Refused (an error, the mesh untouched): not an apical edge of a monolayer, an edge between two
//! cells or with both ends shared by two cells (a [`super::free_boundary_t1`] case), A with only
//! 3 sides, x and k already joined by an edge, and a merge that would leave a cell inside out (A
//! or a cell at k: a non-positive volume or a folded face). Only k and k' move, so volumes
//! change: the caller restores the volume constraint afterwards.

use nalgebra::Vector3;

use super::handles::{CellHandle, FaceHandle, VertexHandle};
use super::pending::{inverted_cell, PendingEdit};
use super::storage::{FaceKind, Mesh, Side};
use super::t1::lateral_degree;
use super::validity::MeshKind;

type V3 = Vector3<f64>;

/// What a performed boundary merge changed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BoundaryMerge {
    /// The apical end that stays (k), now at the old edge's midpoint.
    pub kept: VertexHandle,
    /// The apical end removed with its twin (r).
    pub removed: VertexHandle,
    /// The cell that lost a side (A).
    pub cell: CellHandle,
    /// The removed lateral face (A's boundary face on r–k).
    pub removed_face: FaceHandle,
}

/// Why a boundary merge was refused; the mesh is unchanged.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MergeRefusal {
    /// Merges are defined on monolayers only.
    #[error("the mesh is not a monolayer")]
    NotMonolayer,
    /// The vertices are not the ends of an apical edge with one lateral face.
    #[error("the two vertices are not the ends of an apical edge with a lateral face")]
    NotAnApicalEdge,
    /// The edge joins two cells: it is not on the free boundary.
    #[error("the edge joins two cells (not on the free boundary)")]
    NotOnBoundary,
    /// Each end is shared with a second cell: a free-boundary T1's case, not a merge.
    #[error("both ends of the boundary edge are shared with a second cell (a free-boundary T1)")]
    BothEndsShared,
    /// The cell would be left with fewer than 3 sides.
    #[error("the cell has {sides} sides and would be left with {}", sides - 1)]
    TooFewSides {
        /// The cell.
        cell: CellHandle,
        /// Its number of sides now.
        sides: usize,
    },
    /// The merged vertex would join two vertices that already share an edge.
    #[error("the merge would repeat an existing edge")]
    EdgeExists,
    /// The merge would leave a cell inside out (a non-positive volume or a folded face).
    #[error("the merge would leave a cell inside out")]
    WouldInvert {
        /// The first such cell.
        cell: CellHandle,
    },
    /// The neighbourhood is not that of a valid monolayer.
    #[error("malformed neighbourhood: {0}")]
    Malformed(&'static str),
}

/// Merges the boundary edge p–q and its basal twin into one vertex pair (see the module doc).
pub fn merge_boundary_edge(
    mesh: &mut Mesh,
    p: VertexHandle,
    q: VertexHandle,
) -> Result<BoundaryMerge, MergeRefusal> {
    let plan = plan(mesh, p, q)?;
    let loops = loops(mesh, &plan);
    let positions = [
        (plan.kept[0], plan.midpoints[0]),
        (plan.kept[1], plan.midpoints[1]),
    ];
    let mut cells = vec![plan.cell];
    cells.extend(
        mesh.vertex_cells(plan.kept[0])
            .into_iter()
            .filter(|&c| c != plan.cell),
    );
    let edit = PendingEdit {
        loops: &loops,
        removed: &[plan.lateral],
        added: &[],
        positions: &positions,
    };
    if let Some(cell) = inverted_cell(mesh, &cells, &edit) {
        return Err(MergeRefusal::WouldInvert { cell });
    }
    #[cfg(any(debug_assertions, feature = "invariant-checks"))]
    let euler_before = super::validity::region_euler_characteristic(mesh, &cells);
    for (face, loop_) in loops {
        mesh.replace_face_vertices(face, loop_)
            .expect("a planned merge keeps at least 3 distinct vertices");
    }
    mesh.remove_cell_face(plan.cell, plan.lateral)
        .expect("A bounds the removed face");
    mesh.remove_face(plan.lateral)
        .expect("no cell uses the removed face");
    for v in plan.removed {
        mesh.remove_vertex(v)
            .expect("no face uses the removed vertex");
    }
    for (v, x) in positions {
        mesh.set_position(v, x);
    }
    #[cfg(any(debug_assertions, feature = "invariant-checks"))]
    if let Err(e) = super::validity::check_region(mesh, &cells, euler_before) {
        panic!("a boundary merge left an invalid mesh: {e}");
    }
    Ok(BoundaryMerge {
        kept: plan.kept[0],
        removed: plan.removed[0],
        cell: plan.cell,
        removed_face: plan.lateral,
    })
}

struct Plan {
    cell: CellHandle,
    lateral: FaceHandle,
    /// k, k'.
    kept: [VertexHandle; 2],
    /// r, r'.
    removed: [VertexHandle; 2],
    /// x, x': the other neighbours of r and r' in A's faces.
    outer: [VertexHandle; 2],
    /// Where k and k' go.
    midpoints: [V3; 2],
    /// A's apical and basal faces.
    faces: [FaceHandle; 2],
}

fn plan(mesh: &Mesh, p: VertexHandle, q: VertexHandle) -> Result<Plan, MergeRefusal> {
    if mesh.kind() != MeshKind::Monolayer {
        return Err(MergeRefusal::NotMonolayer);
    }
    let apical = |v| mesh.vertex(v).is_some_and(|x| x.side == Side::Apical);
    if !(apical(p) && apical(q)) {
        return Err(MergeRefusal::NotAnApicalEdge);
    }
    let lateral_kind = |f: FaceHandle| mesh.face(f).is_some_and(|f| f.kind == FaceKind::Lateral);
    let laterals: Vec<FaceHandle> = (mesh.edge_faces(p, q).into_iter())
        .filter(|&f| lateral_kind(f))
        .collect();
    let [lateral] = laterals[..] else {
        return Err(MergeRefusal::NotAnApicalEdge);
    };
    let &[cell] = mesh.face_cells(lateral) else {
        return Err(MergeRefusal::NotOnBoundary);
    };
    let (np, nq) = (mesh.vertex_cells(p).len(), mesh.vertex_cells(q).len());
    let (k, r) = match (np, nq) {
        (_, 1) => (p, q),
        (1, _) => (q, p),
        _ => return Err(MergeRefusal::BothEndsShared),
    };
    if lateral_degree(mesh, r) != 2 {
        return Err(MergeRefusal::Malformed(
            "a vertex of one cell with more than 2 edges",
        ));
    }
    let twin = |v: VertexHandle| mesh.vertex(v).and_then(|x| x.twin);
    let (Some(k_twin), Some(r_twin)) = (twin(k), twin(r)) else {
        return Err(MergeRefusal::Malformed(
            "an end of the edge has no basal twin",
        ));
    };
    let face_of = |kind| {
        (mesh.sheet_face(cell, kind).map(|o| o.face)).ok_or(MergeRefusal::Malformed(
            "a cell without exactly one apical and one basal face",
        ))
    };
    let faces = [face_of(FaceKind::Apical)?, face_of(FaceKind::Basal)?];
    let apical_loop = &mesh.face(faces[0]).expect("live face").vertices;
    let sides = apical_loop.len();
    if sides < 4 {
        return Err(MergeRefusal::TooFewSides { cell, sides });
    }
    let (Some(x), Some(x_twin)) = (
        neighbour_other_than(apical_loop, r, k),
        neighbour_other_than(
            &mesh.face(faces[1]).expect("live face").vertices,
            r_twin,
            k_twin,
        ),
    ) else {
        return Err(MergeRefusal::Malformed(
            "the edge is not in the cell's faces",
        ));
    };
    if !mesh.edge_faces(x, k).is_empty() || !mesh.edge_faces(x_twin, k_twin).is_empty() {
        return Err(MergeRefusal::EdgeExists);
    }
    let position = |v: VertexHandle| mesh.vertex(v).expect("live vertex").position;
    Ok(Plan {
        cell,
        lateral,
        kept: [k, k_twin],
        removed: [r, r_twin],
        outer: [x, x_twin],
        midpoints: [
            0.5 * (position(k) + position(r)),
            0.5 * (position(k_twin) + position(r_twin)),
        ],
        faces,
    })
}

/// The neighbour of `r` in the cyclic loop that is not `k` (`None` if r–k is not an edge of it).
fn neighbour_other_than(
    loop_: &[VertexHandle],
    r: VertexHandle,
    k: VertexHandle,
) -> Option<VertexHandle> {
    let n = loop_.len();
    let i = loop_.iter().position(|&v| v == r)?;
    let (before, after) = (loop_[(i + n - 1) % n], loop_[(i + 1) % n]);
    match (before == k, after == k) {
        (true, false) => Some(after),
        (false, true) => Some(before),
        _ => None,
    }
}

/// New loops: A's apical and basal faces without r and r', the lateral face on x–r on x–k.
fn loops(mesh: &Mesh, plan: &Plan) -> Vec<(FaceHandle, Vec<VertexHandle>)> {
    let [r, r_twin] = plan.removed;
    let [k, k_twin] = plan.kept;
    let mut loops = Vec::with_capacity(3);
    for (face, drop) in [(plan.faces[0], r), (plan.faces[1], r_twin)] {
        let mut loop_ = mesh.face(face).expect("live face").vertices.clone();
        loop_.retain(|&v| v != drop);
        loops.push((face, loop_));
    }
    let outer_lateral = (mesh.edge_faces(plan.outer[0], r).into_iter())
        .find(|&f| mesh.face(f).is_some_and(|f| f.kind == FaceKind::Lateral))
        .expect("every apical edge of a valid monolayer has a lateral face");
    let mut loop_ = mesh
        .face(outer_lateral)
        .expect("live face")
        .vertices
        .clone();
    for v in loop_.iter_mut() {
        if *v == r {
            *v = k;
        } else if *v == r_twin {
            *v = k_twin;
        }
    }
    loops.push((outer_lateral, loop_));
    loops
}

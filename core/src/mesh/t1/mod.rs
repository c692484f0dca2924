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
//! [`t1_transition`] is the interior exchange. It refuses (an error, the mesh untouched): an
//! edge on the free boundary (its lateral face bounds one cell), an edge with an end on the free
//! boundary (no cell C or D), an end shared by more than three cells, A or B with only 3 sides
//! (it would be left with 2), C = D, and C and D already in contact (the exchange would give them
//! two shared faces), and a new edge that would leave one of A, B, C, D inside out (tried first
//! on a copy of the four cells: a non-positive volume or a face folded back into its cell).
//! Positions are read from and written to the mesh: the run syncs them into the mesh before
//! topology changes.
//!
//! # At the free boundary
//!
//! [`free_boundary_t1`] is the same exchange with the void outside the tissue in the place of one
//! cell, the two swaps Chaste's `MutableVertexMesh::IdentifySwapType` (and OrganoidChaste's
//! monolayer version) performs at a free boundary:
//!
//! ```text
//!   an end on the boundary (C is the void)       a boundary edge (B is the void)
//!          void                 void                  void                  void
//!    ------p------        -----p---q-----      ---------p-----q------   -----------q-----------
//!      A   |   B     →      A /  D  \ B            C    |  A  |   D   →      C     |     D
//!          q                 /       \                  |     |                   p
//!       A / \ B                                                                 / \
//!        / D \                                                               / A \
//! ```
//!
//! - an interior edge A|B with one end p on the boundary (shared by A and B only) and the other
//!   trivalent (A, B, D): C is the void. A and B part, the boundary vertex moves to the other
//!   pair: D reaches the boundary, the new edge p–q is D's boundary edge (its lateral face bounds
//!   D alone), p ends between A and D, q between B and D;
//! - a boundary edge of A whose ends are each shared with one more cell (C at p, D at q): B is
//!   the void. A leaves the boundary there, C and D meet on the new edge p–q, p ends between A,
//!   C and D, q on the boundary between C and D.
//!
//! Both keep the vertex, edge and face counts. Where B is missing the new edge is centred at the
//! old midpoint along A's side as seen from that midpoint (OrganoidChaste's choice). Refused, as
//! well as the interior refusals that apply: an interior edge ([`T1Refusal::InteriorEdge`], use
//! [`t1_transition`]), an edge whose two ends are both on the boundary while it joins two cells
//! (the exchange would cut the tissue in two, [`T1Refusal::WouldSplit`]), a boundary edge with an
//! end in one cell only (no cell to gain contact: [`super::merge_boundary_edge`] collapses such an
//! edge), and C and D that already share a vertex (a triangular gap of the boundary).

use super::handles::{CellHandle, FaceHandle, VertexHandle};
use super::storage::Mesh;

mod edit;
mod plan;

pub(crate) use plan::lateral_degree;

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
    /// A free-boundary T1 asked of an interior edge (both ends shared by three cells).
    #[error("the edge and both its ends are interior (an interior T1's edge)")]
    InteriorEdge,
    /// An edge joining two cells with both ends on the free boundary: the exchange would cut the
    /// tissue in two.
    #[error("both ends of an edge between two cells lie on the free boundary (the exchange would cut the tissue)")]
    WouldSplit,
}

/// What a performed free-boundary T1 changed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BoundaryT1Outcome {
    /// The apical ends (p, q) of the swapped edge, named as in the module doc.
    pub edge: (VertexHandle, VertexHandle),
    /// Which of the two boundary exchanges it was.
    pub kind: BoundaryT1Kind,
    /// Every cell whose faces changed (A, then B, C, D where present).
    pub cells: Vec<CellHandle>,
    /// The removed lateral face (A|B, or A's boundary face).
    pub removed_face: FaceHandle,
    /// The new lateral face (D's boundary face, or C|D).
    pub new_face: FaceHandle,
}

/// The two exchanges at the free boundary.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoundaryT1Kind {
    /// An interior edge with one end on the boundary: A and B part, D reaches the boundary.
    EndOnBoundary {
        /// The cells that lost contact (A keeps p, B keeps q).
        lost: [CellHandle; 2],
        /// The cell that reached the boundary.
        reached: CellHandle,
    },
    /// A boundary edge: A leaves the boundary there, C and D gain contact.
    EdgeOnBoundary {
        /// The cell that left the boundary.
        left: CellHandle,
        /// The cells that gained contact (C at p, D at q).
        gained: [CellHandle; 2],
    },
}

/// Performs the T1 transition on the apical edge p–q and its basal twin (see the module doc).
pub fn t1_transition(
    mesh: &mut Mesh,
    p: VertexHandle,
    q: VertexHandle,
    lengths: T1Lengths,
) -> Result<T1Outcome, T1Refusal> {
    check_lengths(lengths)?;
    let plan = plan::plan(mesh, p, q)?;
    let new_face = perform(mesh, &plan, lengths)?;
    let [a, b, c, d] = plan
        .cells
        .map(|c| c.expect("an interior T1 has four cells"));
    Ok(T1Outcome {
        edge: (plan.p, plan.q),
        lost: [a, b],
        gained: [c, d],
        removed_face: plan.lateral,
        new_face,
    })
}

/// Performs a T1 transition at the free boundary on the apical edge p–q and its basal twin: the
/// exchange with the void in the place of one cell (see the module doc, "At the free boundary").
pub fn free_boundary_t1(
    mesh: &mut Mesh,
    p: VertexHandle,
    q: VertexHandle,
    lengths: T1Lengths,
) -> Result<BoundaryT1Outcome, T1Refusal> {
    check_lengths(lengths)?;
    let plan = plan::plan_free_boundary(mesh, p, q)?;
    let new_face = perform(mesh, &plan, lengths)?;
    let kind = match plan.cells {
        [Some(a), Some(b), None, Some(d)] => BoundaryT1Kind::EndOnBoundary {
            lost: [a, b],
            reached: d,
        },
        [Some(a), None, Some(c), Some(d)] => BoundaryT1Kind::EdgeOnBoundary {
            left: a,
            gained: [c, d],
        },
        _ => unreachable!("a free-boundary plan misses exactly B or C"),
    };
    Ok(BoundaryT1Outcome {
        edge: (plan.p, plan.q),
        kind,
        cells: plan.present(),
        removed_face: plan.lateral,
        new_face,
    })
}

fn check_lengths(lengths: T1Lengths) -> Result<(), T1Refusal> {
    for length in [lengths.apical, lengths.basal] {
        if !(length.is_finite() && length > 0.0) {
            return Err(T1Refusal::BadLength(length));
        }
    }
    Ok(())
}

/// The planned exchange: edits, the geometric check, the commit; returns the new lateral face.
fn perform(
    mesh: &mut Mesh,
    plan: &plan::Plan,
    lengths: T1Lengths,
) -> Result<FaceHandle, T1Refusal> {
    let edits = edit::edits(mesh, plan, lengths);
    edit::check_geometry(mesh, plan, &edits)?;
    // Debug builds (and `invariant-checks`) check what the transition touched in O(1) work.
    #[cfg(any(debug_assertions, feature = "invariant-checks"))]
    let (cells, euler_before) = {
        let cells = plan.present();
        let euler = super::validity::region_euler_characteristic(mesh, &cells);
        (cells, euler)
    };
    let new_face = edit::commit(mesh, plan, edits);
    #[cfg(any(debug_assertions, feature = "invariant-checks"))]
    if let Err(e) = super::validity::check_region(mesh, &cells, euler_before) {
        panic!("T1 left an invalid mesh: {e}");
    }
    Ok(new_face)
}

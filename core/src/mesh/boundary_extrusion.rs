//! Extrusion of a cell on the free boundary: the cell leaves the layer and the boundary retracts
//! around the gap (no far side to close it from, as in the interior T2-like collapse).
//!
//! The cell X touches the void along one arc of its apical loop (consecutive boundary edges).
//! X, its apical and basal faces and its lateral faces on the boundary are removed, and so are
//! the vertices (and their twins) that belong to X alone; each lateral face X shared with a
//! neighbour stays, now on the boundary of that neighbour alone. No vertex moves, so every other
//! cell keeps its volume bitwise and the layer's total volume drops by X's volume exactly. On the
//! apical sheet one face, the k vertices inside the arc and its k + 1 edges go, so V − E + F is
//! unchanged. Refused (the mesh untouched): a cell not on the boundary (see
//! [`super::extrude_cell`]), a cell touching the void along two or more arcs (its removal would
//! cut the tissue or join the void across it), and a cell with no neighbour (the last cell of
//! its piece of tissue).

use super::handles::{CellHandle, FaceHandle, VertexHandle};
use super::storage::{FaceKind, Mesh};
use super::validity::MeshKind;

/// What a boundary extrusion did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BoundaryExtrusion {
    /// The removed cell (its handle is dead now).
    pub cell: CellHandle,
    /// Its former neighbours, now on the boundary where they touched it.
    pub neighbours: Vec<CellHandle>,
    /// The removed apical vertices (X's alone; their basal twins went too).
    pub removed_vertices: Vec<VertexHandle>,
}

/// Why a boundary extrusion was refused; the mesh is unchanged.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum BoundaryExtrusionRefusal {
    /// Extrusion is defined on monolayers only.
    #[error("the mesh is not a monolayer")]
    NotMonolayer,
    /// No such cell.
    #[error("the cell does not exist")]
    NoCell,
    /// The cell has no lateral face on the free boundary.
    #[error("the cell is not on the free boundary")]
    NotOnBoundary,
    /// The cell touches the void along more than one arc.
    #[error("the cell touches the free boundary along {arcs} separate arcs")]
    SeveralArcs {
        /// How many arcs.
        arcs: usize,
    },
    /// The cell has no neighbour.
    #[error("the cell has no neighbour")]
    NoNeighbour,
    /// The cell is not a prism of one apical and one basal face with laterals on its edges.
    #[error("malformed cell: {0}")]
    Malformed(&'static str),
}

/// Removes the boundary cell `cell` from the monolayer (see the module documentation).
pub fn extrude_boundary_cell(
    mesh: &mut Mesh,
    cell: CellHandle,
) -> Result<BoundaryExtrusion, BoundaryExtrusionRefusal> {
    if mesh.kind() != MeshKind::Monolayer {
        return Err(BoundaryExtrusionRefusal::NotMonolayer);
    }
    let faces = (mesh
        .cell(cell)
        .ok_or(BoundaryExtrusionRefusal::NoCell)?
        .faces)
        .clone();
    let kind = |f: FaceHandle| mesh.face(f).expect("live face").kind;
    let of_kind = |k: FaceKind| {
        (mesh.sheet_face(cell, k).map(|o| o.face)).ok_or(BoundaryExtrusionRefusal::Malformed(
            "not exactly one apical and one basal face",
        ))
    };
    let (apical_face, basal_face) = (of_kind(FaceKind::Apical)?, of_kind(FaceKind::Basal)?);
    let apical = mesh.face(apical_face).expect("live face").vertices.clone();
    // Whether each apical edge (apical[i], apical[i + 1]) is on the boundary, and its lateral.
    let n = apical.len();
    let mut on_boundary = Vec::with_capacity(n);
    let mut neighbours = Vec::with_capacity(n);
    let mut boundary_faces = Vec::new();
    for i in 0..n {
        let (u, v) = (apical[i], apical[(i + 1) % n]);
        let lateral = (mesh.edge_faces(u, v).into_iter())
            .find(|&f| kind(f) == FaceKind::Lateral && faces.iter().any(|o| o.face == f))
            .ok_or(BoundaryExtrusionRefusal::Malformed(
                "an apical edge without its lateral face",
            ))?;
        match mesh.face_cells(lateral) {
            [_] => {
                on_boundary.push(true);
                boundary_faces.push(lateral);
            }
            cells => {
                on_boundary.push(false);
                let other = cells.iter().copied().find(|&c| c != cell);
                neighbours.extend(other.filter(|c| !neighbours.contains(c)));
            }
        }
    }
    let arcs = (0..n)
        .filter(|&i| on_boundary[i] && !on_boundary[(i + n - 1) % n])
        .count();
    match arcs {
        0 => return Err(BoundaryExtrusionRefusal::NotOnBoundary),
        1 => {}
        arcs => return Err(BoundaryExtrusionRefusal::SeveralArcs { arcs }),
    }
    if neighbours.is_empty() {
        return Err(BoundaryExtrusionRefusal::NoNeighbour);
    }
    let own: Vec<VertexHandle> = (apical.iter().copied())
        .filter(|&v| mesh.vertex_cells(v) == [cell])
        .collect();
    let twins: Vec<VertexHandle> = (own.iter())
        .map(|&v| mesh.vertex(v).and_then(|x| x.twin))
        .collect::<Option<_>>()
        .ok_or(BoundaryExtrusionRefusal::Malformed(
            "a vertex without a twin",
        ))?;
    #[cfg(any(debug_assertions, feature = "invariant-checks"))]
    let euler_before = super::validity::euler_characteristic(mesh);
    mesh.remove_cell(cell);
    for f in boundary_faces.into_iter().chain([apical_face, basal_face]) {
        mesh.remove_face(f)
            .expect("no cell uses the cell's own faces now");
    }
    for &v in own.iter().chain(&twins) {
        mesh.remove_vertex(v)
            .expect("no face uses the cell's own vertices now");
    }
    // The whole mesh: the operation changes the boundary of the region around it.
    #[cfg(any(debug_assertions, feature = "invariant-checks"))]
    if let Err(e) = super::validity::check_after_operation(mesh, euler_before) {
        panic!("a boundary extrusion left an invalid mesh: {e}");
    }
    Ok(BoundaryExtrusion {
        cell,
        neighbours,
        removed_vertices: own,
    })
}

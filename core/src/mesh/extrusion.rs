//! Extrusion of a cell from a monolayer: a T2-like collapse that removes the cell and closes
//! the gap.
//!
//! The cell X leaves the layer: its apical face collapses to one new apical vertex at the face's
//! centroid, its basal face to one new basal vertex (the twin of the apical one) at the basal
//! face's centroid, its lateral faces are removed and so are X and its vertices. Every face of
//! another cell that used X's vertices uses the new pair instead (consecutive repeats merged):
//! each neighbour's apical and basal face loses the edge it shared with X (one side fewer), and
//! each lateral face between two neighbours that stood on a vertex of X now stands on the new
//! lateral edge. Each neighbour is still closed: the lateral face it shared with X degenerates
//! into the new lateral edge, where its two other lateral faces at X now meet. The new apical
//! vertex is shared by all of X's neighbours (a rosette for a cell of 4 sides or more; a
//! trivalent vertex for a triangle, Chaste's T2 swap). V − E + F of the apical surface is
//! unchanged (n vertices and n edges and one face go, one vertex comes).
//!
//! Refused (the mesh untouched): a cell on the free boundary (a lateral face of one cell: its
//! gap has no far side to close from), and a neighbour that would be left with fewer than 3
//! sides (a triangle beside the cell) or that touches the cell along more than one edge. The
//! neighbours' volumes change with the moved vertices; the caller restores the volume
//! constraint afterwards (`System::restore`), which then holds every remaining cell at its
//! target, so the layer's total volume drops by the extruded cell's target exactly.

use std::collections::BTreeSet;

use nalgebra::Vector3;

use super::handles::{CellHandle, FaceHandle, VertexHandle};
use super::storage::{FaceKind, Mesh};
use super::validity::MeshKind;
use crate::geometry::face::centroid;

type V3 = Vector3<f64>;

/// What an extrusion did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Extrusion {
    /// The removed cell (its handle is dead now).
    pub cell: CellHandle,
    /// Its former neighbours, which closed the gap.
    pub neighbours: Vec<CellHandle>,
    /// The new apical vertex where the cell's apical face collapsed.
    pub apical: VertexHandle,
    /// The new basal vertex (the apical one's twin).
    pub basal: VertexHandle,
}

/// Why an extrusion was refused; the mesh is unchanged.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ExtrusionRefusal {
    /// Extrusion is defined on monolayers only.
    #[error("the mesh is not a monolayer")]
    NotMonolayer,
    /// No such cell.
    #[error("the cell does not exist")]
    NoCell,
    /// The cell has a lateral face on the free boundary.
    #[error("the cell lies on the free boundary")]
    BoundaryCell,
    /// A neighbour would be left with fewer than 3 sides.
    #[error("a neighbour has {sides} sides and would be left with {}", sides - 1)]
    TooFewSides {
        /// The neighbour.
        cell: CellHandle,
        /// Its number of sides now.
        sides: usize,
    },
    /// A neighbour shares more than one lateral face with the cell, or a face of another cell
    /// would be left with fewer than 3 vertices.
    #[error("malformed neighbourhood: {0}")]
    Malformed(&'static str),
}

/// Removes `cell` from the monolayer and closes the gap (see the module documentation).
pub fn extrude_cell(mesh: &mut Mesh, cell: CellHandle) -> Result<Extrusion, ExtrusionRefusal> {
    if mesh.kind() != MeshKind::Monolayer {
        return Err(ExtrusionRefusal::NotMonolayer);
    }
    let faces = mesh
        .cell(cell)
        .ok_or(ExtrusionRefusal::NoCell)?
        .faces
        .clone();
    let kind = |f: FaceHandle| mesh.face(f).expect("live face").kind;
    let of_kind = |k: FaceKind| {
        (mesh.sheet_face(cell, k).map(|o| o.face)).ok_or(ExtrusionRefusal::Malformed(
            "a cell without exactly one apical and one basal face",
        ))
    };
    let (apical_face, basal_face) = (of_kind(FaceKind::Apical)?, of_kind(FaceKind::Basal)?);
    let laterals: Vec<FaceHandle> = (faces.iter().map(|o| o.face))
        .filter(|&f| kind(f) == FaceKind::Lateral)
        .collect();
    let mut neighbours = Vec::with_capacity(laterals.len());
    for &f in &laterals {
        match mesh.face_cells(f) {
            [x, y] => neighbours.push(if *x == cell { *y } else { *x }),
            _ => return Err(ExtrusionRefusal::BoundaryCell),
        }
    }
    if neighbours.iter().collect::<BTreeSet<_>>().len() != neighbours.len() {
        return Err(ExtrusionRefusal::Malformed(
            "a neighbour shares two lateral faces with the cell",
        ));
    }
    let loop_of = |f: FaceHandle| mesh.face(f).expect("live face").vertices.clone();
    let (apical_loop, basal_loop) = (loop_of(apical_face), loop_of(basal_face));
    let apical_set: BTreeSet<VertexHandle> = apical_loop.iter().copied().collect();
    let basal_set: BTreeSet<VertexHandle> = basal_loop.iter().copied().collect();
    let own: BTreeSet<FaceHandle> = faces.iter().map(|o| o.face).collect();

    // Every other face using the cell's vertices, with its loop after the collapse (the new
    // vertices stand in as `None` until they exist).
    let touched: BTreeSet<FaceHandle> = (apical_loop.iter().chain(&basal_loop))
        .flat_map(|&v| mesh.adjacency().vertex_faces(v).iter().copied())
        .filter(|f| !own.contains(f))
        .collect();
    let mut edits: Vec<(FaceHandle, Vec<Slot>)> = Vec::with_capacity(touched.len());
    for &f in &touched {
        let old = loop_of(f);
        let slots: Vec<Slot> = old
            .iter()
            .map(|v| match () {
                _ if apical_set.contains(v) => Slot::Apical,
                _ if basal_set.contains(v) => Slot::Basal,
                _ => Slot::Old(*v),
            })
            .collect();
        let merged = merge_repeats(&slots);
        // A face may lose at most one edge on each sheet (the one it shared with the cell), so
        // each new vertex appears once, and it must keep 3 vertices.
        let count = |slot: Slot| merged.iter().filter(|&&s| s == slot).count();
        if count(Slot::Apical) > 1 || count(Slot::Basal) > 1 || merged.len() < 3 {
            return Err(ExtrusionRefusal::Malformed(
                "a face touches the cell along more than one edge",
            ));
        }
        edits.push((f, merged));
    }
    // Sides: each neighbour's apical face loses one vertex and must keep 3.
    for &n in &neighbours {
        let face = (mesh.cell(n).expect("live cell").faces.iter())
            .find(|o| kind(o.face) == FaceKind::Apical)
            .ok_or(ExtrusionRefusal::Malformed(
                "a neighbour without an apical face",
            ))?;
        let sides = mesh.face(face.face).expect("live face").vertices.len();
        if sides <= 3 {
            return Err(ExtrusionRefusal::TooFewSides { cell: n, sides });
        }
    }

    let position = |v: &VertexHandle| mesh.vertex(*v).expect("live vertex").position;
    let points = |l: &[VertexHandle]| l.iter().map(position).collect::<Vec<V3>>();
    let (at_apical, at_basal) = (
        centroid(&points(&apical_loop)),
        centroid(&points(&basal_loop)),
    );
    // Debug builds (and `invariant-checks`) check what the extrusion touched (the cell's neighbours) in O(1) work.
    #[cfg(any(debug_assertions, feature = "invariant-checks"))]
    let euler_before = {
        let mut region = neighbours.clone();
        region.push(cell);
        super::validity::region_euler_characteristic(mesh, &region)
    };
    let (apical, basal) = mesh.add_vertex_pair(at_apical, at_basal);
    for (f, slots) in edits {
        let new_loop = slots
            .iter()
            .map(|s| match s {
                Slot::Apical => apical,
                Slot::Basal => basal,
                Slot::Old(v) => *v,
            })
            .collect();
        mesh.replace_face_vertices(f, new_loop)
            .expect("checked: at least 3 distinct vertices");
    }
    for (&f, &n) in laterals.iter().zip(&neighbours) {
        mesh.remove_cell_face(n, f).expect("the neighbour has it");
    }
    mesh.remove_cell(cell);
    for f in laterals.into_iter().chain([apical_face, basal_face]) {
        mesh.remove_face(f)
            .expect("no cell uses the cell's faces now");
    }
    for v in apical_loop.into_iter().chain(basal_loop) {
        mesh.remove_vertex(v)
            .expect("no face uses the cell's vertices now");
    }
    #[cfg(any(debug_assertions, feature = "invariant-checks"))]
    if let Err(e) = super::validity::check_region(mesh, &neighbours, euler_before) {
        panic!("extrusion left an invalid mesh: {e}");
    }
    Ok(Extrusion {
        cell,
        neighbours,
        apical,
        basal,
    })
}

/// A vertex of a loop after the collapse: one of the new pair, or an old vertex.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Slot {
    Apical,
    Basal,
    Old(VertexHandle),
}

/// The cyclic loop with consecutive repeats merged (the collapsed edges).
fn merge_repeats(slots: &[Slot]) -> Vec<Slot> {
    let mut merged: Vec<Slot> = Vec::with_capacity(slots.len());
    for &s in slots {
        if merged.last() != Some(&s) {
            merged.push(s);
        }
    }
    while merged.len() > 1 && merged.first() == merged.last() {
        merged.pop();
    }
    merged
}

//! Cell division of a monolayer: a cell is split by a plane into two daughters, in both sheets at
//! once.
//!
//! The plane (a point and a normal, see [`super::division_plane`]) crosses exactly two edges of
//! the mother's apical face (a convex-enough face); each crossed apical edge u–w and its basal
//! twin u'–w' gain a vertex pair m, m' (apical at the plane's crossing of u–w, basal at its
//! crossing of u'–w', or at the apical edge's parameter when the basal edge does not cross). The
//! faces on the other side of a crossed edge (the neighbour's apical and basal face) gain m and
//! m', and the lateral quad u w w' u' becomes the two quads u m m' u' and m w w' m', both shared
//! with the neighbour. The mother's apical and basal faces are then cut along m1–m2 and m1'–m2',
//! a new lateral face m1 m2 m2' m1' joins the two daughters, and the mother is replaced by two
//! new cells (the caller records the lineage and the properties).
//!
//! Counts on each sheet: V + 2, E + 3 (two edges split, one new), F + 1, so the Euler
//! characteristic of the apical surface is unchanged.
//!
//! New vertices lie on the old edges, so every planar face keeps its shape and the daughters'
//! volumes add up to the mother's exactly (to round-off); a non-planar face's centroid fan moves
//! by the face's non-planarity, which the volume constraint's restore removes.
//!
//! Refused (an error, the mesh untouched): a cell that is not a monolayer prism, a plane that
//! does not cross the apical face in exactly two edges, a plane that cuts two adjacent edges (a
//! daughter would be a triangle; a triangle therefore never divides), a non-finite plane, and a
//! split that
//! would leave a daughter or a neighbour with a folded face (tried, then undone).

use nalgebra::Vector3;

use super::handles::{CellHandle, FaceHandle, VertexHandle};
use super::loops::insert_between;
use super::storage::{FaceKind, Mesh, OrientedFace};
use super::validity::MeshKind;

type V3 = Vector3<f64>;

/// A division plane: the points x with `normal · (x − point) = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DivisionPlane {
    /// A point of the plane (the cell's centre).
    pub point: V3,
    /// The plane's unit normal (the direction along which the daughters lie).
    pub normal: V3,
}

impl DivisionPlane {
    /// Signed distance of `x` from the plane.
    pub fn distance(&self, x: &V3) -> f64 {
        self.normal.dot(&(x - self.point))
    }
}

/// What a division changed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DivisionOutcome {
    /// The removed mother cell.
    pub mother: CellHandle,
    /// The two daughters: `daughters[0]` on the plane's negative side, `[1]` on its positive.
    pub daughters: [CellHandle; 2],
    /// The new lateral face between the daughters.
    pub new_face: FaceHandle,
    /// The new apical vertices (m1, m2); their basal twins are the new basal vertices.
    pub new_vertices: [VertexHandle; 2],
}

/// Why a division was refused; the mesh is unchanged.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DivisionRefusal {
    /// Division is defined on monolayers only.
    #[error("the mesh is not a monolayer")]
    NotMonolayer,
    /// The cell is not in the mesh.
    #[error("the cell is not in the mesh")]
    MissingCell,
    /// The cell is not a prism with one apical and one basal face joined by lateral quads.
    #[error("malformed cell: {0}")]
    Malformed(&'static str),
    /// The plane crosses the apical face in other than two edges (it misses the face, or the
    /// face is too far from convex).
    #[error("the plane crosses the apical face in {crossings} edges, not 2")]
    Crossings {
        /// How many edges change sign.
        crossings: usize,
    },
    /// The split would leave a daughter or a neighbour with a face folded back towards its
    /// vertex mean (the solvers' inverted-face test), e.g. a cut very close to a vertex of a
    /// strongly non-convex face.
    #[error("the division would leave a cell with a folded face")]
    WouldInvert {
        /// The first such cell (after the split: a daughter or a neighbour).
        cell: CellHandle,
    },
    /// The plane cuts two adjacent edges: one daughter would be a triangle (vertex models
    /// without T2 transitions cannot resolve shrinking triangles, so none are made by division).
    #[error("the plane cuts two adjacent edges: a daughter would be a triangle")]
    TriangleDaughter,
    /// A plane with a non-finite point or normal, or a zero normal.
    #[error("the division plane is not finite")]
    BadPlane,
}

/// One crossed apical edge u–w (in the mother's stored apical loop order) and where it is cut.
struct Crossing {
    u: VertexHandle,
    w: VertexHandle,
    /// The end of u–w on the plane's negative side.
    negative: VertexHandle,
    apical: V3,
    basal: V3,
}

/// Splits `cell` by `plane` (see the module documentation).
pub fn divide_cell(
    mesh: &mut Mesh,
    cell: CellHandle,
    plane: &DivisionPlane,
) -> Result<DivisionOutcome, DivisionRefusal> {
    if mesh.kind() != MeshKind::Monolayer {
        return Err(DivisionRefusal::NotMonolayer);
    }
    let finite = plane
        .point
        .iter()
        .chain(plane.normal.iter())
        .all(|x| x.is_finite());
    if !finite || plane.normal.norm() == 0.0 {
        return Err(DivisionRefusal::BadPlane);
    }
    let faces = mesh
        .cell(cell)
        .ok_or(DivisionRefusal::MissingCell)?
        .faces
        .clone();
    let sheet = |kind| {
        mesh.sheet_face(cell, kind)
            .ok_or(DivisionRefusal::Malformed(
                "not exactly one apical and one basal face",
            ))
    };
    let (apical, basal) = (sheet(FaceKind::Apical)?, sheet(FaceKind::Basal)?);
    let crossings = crossings(mesh, apical.face, plane)?;
    // Kept to undo a split that folds a face (checked at the end, on the cells it touched).
    let backup = mesh.clone();
    let mut touched: Vec<CellHandle> = neighbours(mesh, cell, &faces);
    #[cfg(any(debug_assertions, feature = "invariant-checks"))]
    let euler_before = {
        let mut region = touched.clone();
        region.push(cell);
        super::validity::region_euler_characteristic(mesh, &region)
    };

    let mut new_vertices = Vec::with_capacity(2);
    for crossing in &crossings {
        new_vertices.push(split_prism_edge(mesh, crossing));
    }
    let (m1, m2) = (new_vertices[0], new_vertices[1]);
    let twin = |mesh: &Mesh, v: VertexHandle| mesh.vertex(v).and_then(|x| x.twin).expect("paired");
    let (m1b, m2b) = (twin(mesh, m1), twin(mesh, m2));

    // Cut the apical and basal faces; `halves[s][i]` is daughter i's face on sheet s.
    let apical_halves = cut_face(mesh, apical.face, m1, m2);
    let basal_halves = cut_face(mesh, basal.face, m1b, m2b);
    // Daughter 0 holds the first crossing's end on the negative side, on both sheets.
    let negative = crossings[0].negative;
    let apical_halves = order_halves(apical_halves, negative);
    let basal_halves = order_halves(basal_halves, twin(mesh, negative));

    // The mother's lateral faces (after the edge splits), each to the daughter holding its
    // apical edge.
    let laterals: Vec<OrientedFace> = mesh
        .cell(cell)
        .expect("live")
        .faces
        .iter()
        .copied()
        .filter(|o| {
            mesh.face(o.face)
                .is_some_and(|f| f.kind == FaceKind::Lateral)
        })
        .collect();
    let mut daughter_faces: [Vec<OrientedFace>; 2] = [Vec::new(), Vec::new()];
    for o in laterals {
        let loop_ = &mesh.face(o.face).expect("live").vertices;
        let ends: Vec<VertexHandle> = loop_
            .iter()
            .copied()
            .filter(|&v| {
                mesh.vertex(v)
                    .is_some_and(|x| x.side == super::Side::Apical)
            })
            .collect();
        let in_half = |i: usize| ends.iter().all(|v| apical_halves[i].1.contains(v));
        let i = if in_half(0) {
            0
        } else if in_half(1) {
            1
        } else {
            return Err(DivisionRefusal::Malformed("a lateral face on neither half"));
        };
        daughter_faces[i].push(o);
    }
    // The new lateral face, outward for daughter 0. Its outward apical loop (the stored loop,
    // reversed if the mother saw it reversed) runs m1 → ... → m2 or m2 → ... → m1; a cell whose
    // outward apical loop has q → p sees the lateral face on that edge as q' p' p q (as in the
    // generators and the T1).
    let seen0 = seen(&apical_halves[0].1, apical.reversed);
    let (q, p) = if super::loops::follows(&seen0, m2, m1) {
        (m2, m1)
    } else {
        (m1, m2)
    };
    let (qb, pb) = (twin(mesh, q), twin(mesh, p));
    let new_face = mesh.add_face(FaceKind::Lateral, vec![qb, pb, p, q]);

    // Daughters first, then the mother goes: a daughter never takes the mother's slot, so data
    // keyed on the mother's handle (properties, lineage) stays readable for both daughters.
    let mut daughters = [cell; 2];
    for (i, faces) in daughter_faces.into_iter().enumerate() {
        let mut all = vec![
            OrientedFace {
                face: apical_halves[i].0,
                reversed: apical.reversed,
            },
            OrientedFace {
                face: basal_halves[i].0,
                reversed: basal.reversed,
            },
        ];
        all.extend(faces);
        all.push(OrientedFace {
            face: new_face,
            reversed: i == 1,
        });
        daughters[i] = mesh.add_cell(all);
    }
    mesh.remove_cell(cell).expect("live");
    for f in [apical.face, basal.face] {
        mesh.remove_face(f)
            .expect("no cell uses the mother's sheet faces");
    }
    touched.extend(daughters);
    if let Some(&cell) = touched.iter().find(|&&c| has_folded_face(mesh, c)) {
        *mesh = backup;
        return Err(DivisionRefusal::WouldInvert { cell });
    }
    #[cfg(any(debug_assertions, feature = "invariant-checks"))]
    if let Err(e) = super::validity::check_region(mesh, &touched, euler_before) {
        panic!("division left an invalid mesh: {e}");
    }
    Ok(DivisionOutcome {
        mother: cell,
        daughters,
        new_face,
        new_vertices: [m1, m2],
    })
}

/// Whether a face of `cell`, as the cell sees it, points back at the cell's vertex mean (the
/// solvers' inverted-face test, `geometry::quality`).
fn has_folded_face(mesh: &Mesh, cell: CellHandle) -> bool {
    let faces = &mesh.cell(cell).expect("live").faces;
    let mut vertices: Vec<VertexHandle> = faces
        .iter()
        .flat_map(|o| mesh.face(o.face).expect("live").vertices.iter().copied())
        .collect();
    vertices.sort_unstable();
    vertices.dedup();
    let position = |v: VertexHandle| mesh.vertex(v).expect("live").position;
    let centre = vertices.iter().map(|&v| position(v)).sum::<V3>() / vertices.len() as f64;
    faces.iter().any(|o| {
        let points: Vec<V3> = (mesh.face(o.face).expect("live").vertices.iter())
            .map(|&v| position(v))
            .collect();
        let area = crate::geometry::vector_area(&points);
        let outward = if o.reversed { -area } else { area };
        (crate::geometry::centroid(&points) - centre).dot(&outward) <= 0.0
    })
}

/// The cells other than `cell` that share a face with it.
fn neighbours(mesh: &Mesh, cell: CellHandle, faces: &[OrientedFace]) -> Vec<CellHandle> {
    let mut cells: Vec<CellHandle> = Vec::new();
    for o in faces {
        for &c in mesh.face_cells(o.face) {
            if c != cell && !cells.contains(&c) {
                cells.push(c);
            }
        }
    }
    cells
}

/// The two apical edges whose ends lie on opposite sides of the plane (a vertex on the plane
/// counts as positive), with their cut points on both sheets.
fn crossings(
    mesh: &Mesh,
    apical: FaceHandle,
    plane: &DivisionPlane,
) -> Result<Vec<Crossing>, DivisionRefusal> {
    let loop_ = &mesh.face(apical).expect("live").vertices;
    let n = loop_.len();
    let position = |v: VertexHandle| mesh.vertex(v).expect("live").position;
    let twin_position = |v: VertexHandle| {
        let t = mesh.vertex(v).and_then(|x| x.twin);
        t.and_then(|t| mesh.vertex(t)).map(|x| x.position)
    };
    let mut found = Vec::new();
    let mut edges = Vec::new();
    for i in 0..n {
        let (u, w) = (loop_[i], loop_[(i + 1) % n]);
        let (du, dw) = (plane.distance(&position(u)), plane.distance(&position(w)));
        if (du >= 0.0) == (dw >= 0.0) {
            continue;
        }
        let t = du / (du - dw);
        let apical = position(u) + t * (position(w) - position(u));
        let (Some(ub), Some(wb)) = (twin_position(u), twin_position(w)) else {
            return Err(DivisionRefusal::Malformed(
                "an apical vertex without a twin",
            ));
        };
        let (dub, dwb) = (plane.distance(&ub), plane.distance(&wb));
        let tb = if (dub >= 0.0) != (dwb >= 0.0) {
            dub / (dub - dwb)
        } else {
            t
        };
        edges.push(i);
        found.push(Crossing {
            u,
            w,
            negative: if du < 0.0 { u } else { w },
            apical,
            basal: ub + tb * (wb - ub),
        });
    }
    if found.len() != 2 {
        return Err(DivisionRefusal::Crossings {
            crossings: found.len(),
        });
    }
    // Each daughter keeps the mother's vertices on its side plus the two new ones.
    let between = edges[1] - edges[0];
    let sides = 2 + between.min(n - between);
    if sides < 4 {
        return Err(DivisionRefusal::TriangleDaughter);
    }
    Ok(found)
}

/// Splits apical edge u–w and its basal twin at the crossing: a new vertex pair inserted in
/// every apical and basal face of the edge, the lateral quad on it split in two (both halves
/// shared by the cells of the old quad, with its orientation). Returns the new apical vertex.
fn split_prism_edge(mesh: &mut Mesh, crossing: &Crossing) -> VertexHandle {
    let Crossing { u, w, .. } = *crossing;
    let twin = |mesh: &Mesh, v: VertexHandle| mesh.vertex(v).and_then(|x| x.twin).expect("paired");
    let (ub, wb) = (twin(mesh, u), twin(mesh, w));
    let lateral = mesh
        .edge_faces(u, w)
        .into_iter()
        .find(|&f| mesh.face(f).is_some_and(|f| f.kind == FaceKind::Lateral))
        .expect("every apical edge of a monolayer has a lateral face");
    let (m, mb) = mesh.add_vertex_pair(crossing.apical, crossing.basal);
    for (a, b, new) in [(u, w, m), (ub, wb, mb)] {
        for f in mesh.edge_faces(a, b) {
            if f == lateral {
                continue;
            }
            let mut loop_ = mesh.face(f).expect("live").vertices.clone();
            insert_between(&mut loop_, a, b, new);
            mesh.replace_face_vertices(f, loop_).expect("a longer loop");
        }
    }
    // The quad's cyclic order walks u w w' u' one way or the other; the halves keep it.
    let quad = mesh.face(lateral).expect("live").vertices.clone();
    let keep = |drop: [VertexHandle; 2], add: [(VertexHandle, VertexHandle, VertexHandle); 2]| {
        let mut loop_ = quad.clone();
        for (a, b, new) in add {
            insert_between(&mut loop_, a, b, new);
        }
        loop_.retain(|v| !drop.contains(v));
        loop_
    };
    let first = keep([w, wb], [(u, w, m), (ub, wb, mb)]);
    let second = keep([u, ub], [(u, w, m), (ub, wb, mb)]);
    mesh.replace_face_vertices(lateral, first).expect("a quad");
    let half = mesh.add_face(FaceKind::Lateral, second);
    let users: Vec<(CellHandle, bool)> = mesh
        .face_cells(lateral)
        .iter()
        .map(|&c| {
            let cell = mesh.cell(c).expect("live");
            let o = cell
                .faces
                .iter()
                .find(|o| o.face == lateral)
                .expect("has it");
            (c, o.reversed)
        })
        .collect();
    for (c, reversed) in users {
        mesh.add_cell_face(
            c,
            OrientedFace {
                face: half,
                reversed,
            },
        )
        .expect("a new face");
    }
    m
}

/// Cuts face `f` along its vertices a–b into two new faces (same kind, same orientation);
/// returns them with their loops. The old face stays until the caller removes it.
fn cut_face(
    mesh: &mut Mesh,
    f: FaceHandle,
    a: VertexHandle,
    b: VertexHandle,
) -> [(FaceHandle, Vec<VertexHandle>); 2] {
    let face = mesh.face(f).expect("live").clone();
    let n = face.vertices.len();
    let i = face
        .vertices
        .iter()
        .position(|&v| v == a)
        .expect("a in face");
    let j = face
        .vertices
        .iter()
        .position(|&v| v == b)
        .expect("b in face");
    let run = |from: usize, to: usize| {
        let mut out = Vec::new();
        let mut k = from;
        loop {
            out.push(face.vertices[k]);
            if k == to {
                break;
            }
            k = (k + 1) % n;
        }
        out
    };
    let (one, other) = (run(i, j), run(j, i));
    let first = mesh.add_face(face.kind, one.clone());
    let second = mesh.add_face(face.kind, other.clone());
    [(first, one), (second, other)]
}

/// The halves ordered so that the first holds `first`.
fn order_halves(
    halves: [(FaceHandle, Vec<VertexHandle>); 2],
    first: VertexHandle,
) -> [(FaceHandle, Vec<VertexHandle>); 2] {
    let [x, y] = halves;
    if x.1.contains(&first) {
        [x, y]
    } else {
        [y, x]
    }
}

/// A stored loop as the cell sees it.
fn seen(loop_: &[VertexHandle], reversed: bool) -> Vec<VertexHandle> {
    let mut out = loop_.to_vec();
    if reversed {
        out.reverse();
    }
    out
}

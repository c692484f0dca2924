//! Where a cell divides: its centre, its local apico-basal axis, the long axis of its apical
//! face, and the division plane through the centre that contains the apico-basal axis and is
//! perpendicular to a chosen direction (projected onto the plane normal to the axis).
//!
//! Convention (Hertwig's rule, as in Chaste and tyssue): an orientation *direction* d is the
//! direction along which the daughters lie; the plane's normal is d with its apico-basal
//! component removed. "Along the long axis" therefore cuts the apical face across its long axis.

use nalgebra::{Matrix3, Vector3};

use super::division::{DivisionPlane, DivisionRefusal};
use super::handles::{CellHandle, VertexHandle};
use super::storage::{FaceKind, Mesh};

type V3 = Vector3<f64>;

/// The vertex loop of `cell`'s face of `kind` (stored order).
fn face_loop(mesh: &Mesh, cell: CellHandle, kind: FaceKind) -> Option<&[VertexHandle]> {
    let cell = mesh.cell(cell)?;
    cell.faces.iter().find_map(|o| {
        let face = mesh.face(o.face)?;
        (face.kind == kind).then_some(face.vertices.as_slice())
    })
}

fn points(mesh: &Mesh, loop_: &[VertexHandle]) -> Vec<V3> {
    loop_
        .iter()
        .filter_map(|&v| mesh.vertex(v).map(|x| x.position))
        .collect()
}

fn mean(points: &[V3]) -> V3 {
    points.iter().sum::<V3>() / points.len().max(1) as f64
}

/// The cell's centre: the mean of its apical and basal face centroids (the vertex mean of a
/// prism), `None` for a cell without both faces.
pub fn cell_centre(mesh: &Mesh, cell: CellHandle) -> Option<V3> {
    let apical = points(mesh, face_loop(mesh, cell, FaceKind::Apical)?);
    let basal = points(mesh, face_loop(mesh, cell, FaceKind::Basal)?);
    Some(0.5 * (mean(&apical) + mean(&basal)))
}

/// The unit apico-basal axis of the cell: from its basal face centroid to its apical one.
pub fn apico_basal_axis(mesh: &Mesh, cell: CellHandle) -> Option<V3> {
    let apical = points(mesh, face_loop(mesh, cell, FaceKind::Apical)?);
    let basal = points(mesh, face_loop(mesh, cell, FaceKind::Basal)?);
    (mean(&apical) - mean(&basal)).try_normalize(0.0)
}

/// The long axis of the cell's apical face: the principal direction of largest spread of its
/// vertices about their mean, in the plane normal to the apico-basal axis (unit, sign arbitrary
/// but deterministic).
pub fn apical_long_axis(mesh: &Mesh, cell: CellHandle) -> Option<V3> {
    let axis = apico_basal_axis(mesh, cell)?;
    let apical = points(mesh, face_loop(mesh, cell, FaceKind::Apical)?);
    let centre = mean(&apical);
    let project = Matrix3::identity() - axis * axis.transpose();
    let mut moment = Matrix3::zeros();
    for x in &apical {
        let r = project * (x - centre);
        moment += r * r.transpose();
    }
    let eigen = moment.symmetric_eigen();
    let (k, _) =
        eigen
            .eigenvalues
            .iter()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |best, (i, &l)| {
                if l > best.1 {
                    (i, l)
                } else {
                    best
                }
            });
    let mut long = eigen.eigenvectors.column(k).into_owned();
    // A deterministic sign: the largest component positive.
    let largest = long.iamax();
    if long[largest] < 0.0 {
        long = -long;
    }
    Some(long)
}

/// A unit direction normal to `axis` at angle `angle` from a fixed reference in that plane (the
/// x axis projected, or the y axis where x is nearly along `axis`): random orientations draw
/// `angle` uniformly.
pub fn direction_at_angle(axis: &V3, angle: f64) -> V3 {
    let reference = if axis.x.abs() < 0.9 { V3::x() } else { V3::y() };
    let e1 = (reference - reference.dot(axis) * axis).normalize();
    let e2 = axis.cross(&e1);
    angle.cos() * e1 + angle.sin() * e2
}

/// The division plane of `cell` through its centre, containing its apico-basal axis, with its
/// normal along `direction` minus its apico-basal component. Refused for a direction (nearly)
/// along the axis.
pub fn division_plane(
    mesh: &Mesh,
    cell: CellHandle,
    direction: &V3,
) -> Result<DivisionPlane, DivisionRefusal> {
    let missing = DivisionRefusal::Malformed("a cell without an apical and a basal face");
    let axis = apico_basal_axis(mesh, cell).ok_or(missing.clone())?;
    let point = cell_centre(mesh, cell).ok_or(missing)?;
    let normal = direction - direction.dot(&axis) * axis;
    // Also refuses a non-finite direction (NaN compares false).
    let along_axis = normal.norm().partial_cmp(&(1e-9 * direction.norm()));
    if along_axis != Some(std::cmp::Ordering::Greater) {
        return Err(DivisionRefusal::BadPlane);
    }
    Ok(DivisionPlane {
        point,
        normal: normal.normalize(),
    })
}

/// The volume of `cell` from the mesh's positions (the centroid-fan volume the kernels use).
pub fn cell_volume_of(mesh: &Mesh, cell: CellHandle) -> Option<f64> {
    let faces = &mesh.cell(cell)?.faces;
    let first = faces
        .first()
        .and_then(|o| mesh.face(o.face))?
        .vertices
        .first()?;
    let origin = mesh.vertex(*first)?.position;
    let mut volume = 0.0;
    for o in faces {
        let loop_ = points(mesh, &mesh.face(o.face)?.vertices);
        let term = crate::geometry::face::volume_term(&loop_, &origin);
        volume += if o.reversed { -term } else { term };
    }
    Some(volume)
}

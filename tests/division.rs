//! Cell division (`epivm_core::mesh::divide_cell`) and its orientation rules, on plates and
//! shells: the daughters' volumes add up to the mother's at the split, the mesh stays valid
//! through 10³ divisions, and the plane follows each rule (checked on the new edge's geometry).

mod t1_support;

use epivm_core::geometry::{cell_volume, vector_area};
use epivm_core::mesh::division_plane::direction_at_angle;
use epivm_core::mesh::{
    apical_long_axis, apico_basal_axis, cell_centre, check_after_operation, divide_cell,
    division_plane, euler_characteristic, CellHandle, DivisionOutcome, FaceKind, Mesh, MeshIndex,
};
use epivm_core::prelude::*;
use epivm_core::rng::SplitMix64;
use t1_support::{plate, shell};

type V3 = Vector3<f64>;

/// Volume of every cell by handle.
fn volumes(mesh: &Mesh) -> Vec<(CellHandle, f64)> {
    let index = MeshIndex::build(mesh);
    let x = index.gather_positions(mesh);
    (0..index.cell_count())
        .map(|c| (index.cell_handles[c], cell_volume(&index, &x, c)))
        .collect()
}

fn volume_of(mesh: &Mesh, cell: CellHandle) -> f64 {
    let index = MeshIndex::build(mesh);
    let x = index.gather_positions(mesh);
    cell_volume(&index, &x, index.cell_id(cell).unwrap())
}

fn position(mesh: &Mesh, v: VertexHandle) -> V3 {
    mesh.vertex(v).unwrap().position
}

/// The apical area of a cell (its apical face's vector area norm).
fn apical_area(mesh: &Mesh, cell: CellHandle) -> f64 {
    let face = mesh.cell(cell).unwrap().faces.iter().find_map(|o| {
        let f = mesh.face(o.face)?;
        (f.kind == FaceKind::Apical).then_some(f)
    });
    let points: Vec<V3> = face
        .unwrap()
        .vertices
        .iter()
        .map(|&v| position(mesh, v))
        .collect();
    vector_area(&points).norm()
}

/// The interior cell nearest the plate's centre.
fn central_cell(mesh: &Mesh) -> CellHandle {
    let centres: Vec<(CellHandle, V3)> = mesh
        .cells()
        .map(|(c, _)| (c, cell_centre(mesh, c).unwrap()))
        .collect();
    let mean = centres.iter().map(|(_, x)| x).sum::<V3>() / centres.len() as f64;
    centres
        .iter()
        .min_by(|a, b| (a.1 - mean).norm().total_cmp(&(b.1 - mean).norm()))
        .unwrap()
        .0
}

/// Divides `cell` with the daughters along `direction`.
fn divide_along(mesh: &mut Mesh, cell: CellHandle, direction: &V3) -> DivisionOutcome {
    let plane = division_plane(mesh, cell, direction).unwrap();
    divide_cell(mesh, cell, &plane).unwrap()
}

/// The new apical edge m1–m2 and the cell's apico-basal axis must be normal to the daughters'
/// direction; the new vertices lie on the plane through the mother's centre.
fn assert_plane_follows(mesh: &Mesh, outcome: &DivisionOutcome, centre: V3, direction: &V3) {
    let [m1, m2] = outcome.new_vertices;
    let twin = |v| mesh.vertex(v).unwrap().twin.unwrap();
    for v in [m1, m2, twin(m1), twin(m2)] {
        let off = direction.normalize().dot(&(position(mesh, v) - centre));
        assert!(off.abs() < 1e-12, "new vertex {off} off the plane");
    }
    let edge = (position(mesh, m2) - position(mesh, m1)).normalize();
    assert!(edge.dot(&direction.normalize()).abs() < 1e-12);
}

#[test]
fn daughters_volumes_add_up_to_the_mothers_at_the_split_on_planar_faces() {
    // Without noise every face of the generated plate is planar, and new vertices lie on its
    // straight edges: no face changes shape, so volumes are unchanged up to round-off.
    let mut mesh = plate(6, 6, 1.0, 0.0, 3).mesh;
    let before = volumes(&mesh);
    for direction in [V3::new(1.0, 0.3, 0.0), V3::new(-0.2, 1.0, 0.5)] {
        let cell = central_cell(&mesh);
        let mother = volume_of(&mesh, cell);
        let outcome = divide_along(&mut mesh, cell, &direction);
        let [a, b] = outcome.daughters.map(|d| volume_of(&mesh, d));
        assert!(
            (a + b - mother).abs() < 1e-12,
            "V1 + V2 − V = {:e}",
            a + b - mother
        );
        assert!(
            a > 0.3 * mother && b > 0.3 * mother,
            "halves {a} {b} of {mother}"
        );
    }
    for (c, v) in before.iter().filter(|(c, _)| mesh.cell(*c).is_some()) {
        assert!(
            (volume_of(&mesh, *c) - v).abs() < 1e-12,
            "a neighbour's volume moved"
        );
    }
}

#[test]
fn the_plane_contains_the_apico_basal_axis_and_is_normal_to_a_given_direction() {
    let mut mesh = plate(6, 6, 1.0, 0.05, 5).mesh;
    for direction in [
        V3::new(1.0, 0.3, 0.2),
        V3::new(0.0, 1.0, -0.4),
        V3::new(-1.0, 1.0, 0.0),
    ] {
        let cell = central_cell(&mesh);
        let (centre, axis) = (
            cell_centre(&mesh, cell).unwrap(),
            apico_basal_axis(&mesh, cell).unwrap(),
        );
        // The daughters' direction with its apico-basal part removed is the plane's normal.
        let normal = direction - direction.dot(&axis) * axis;
        let outcome = divide_along(&mut mesh, cell, &direction);
        assert_plane_follows(&mesh, &outcome, centre, &normal);
        assert!(
            normal.dot(&axis).abs() < 1e-12,
            "the plane contains the axis"
        );
        check_after_operation(&mesh, 1).unwrap();
    }
}

/// A plate stretched by x → x + 0.6 (x·e) e: its regular hexagons' vertex covariance (isotropic)
/// becomes ∝ S², whose principal axis is e exactly; the long-axis rule cuts across e.
#[test]
fn long_axis_division_cuts_across_the_stretch_direction() {
    // Not along a hexagon's axes: a plane through two vertices would make zero-length edges,
    // which `divide_cell` refuses (a folded face).
    for degrees in [10.0_f64, 40.0, 75.0, 125.0] {
        let e = V3::new(degrees.to_radians().cos(), degrees.to_radians().sin(), 0.0);
        let mut mesh = plate(5, 5, 1.0, 0.0, 0).mesh;
        let vertices: Vec<VertexHandle> = mesh.vertices().map(|(v, _)| v).collect();
        for v in vertices {
            let x = position(&mesh, v);
            mesh.set_position(v, x + 0.6 * x.dot(&e) * e);
        }
        let cell = central_cell(&mesh);
        let long = apical_long_axis(&mesh, cell).unwrap();
        assert!(
            (long.dot(&e).abs() - 1.0).abs() < 1e-9,
            "{degrees}°: long axis {long}"
        );
        let centre = cell_centre(&mesh, cell).unwrap();
        let outcome = divide_along(&mut mesh, cell, &long);
        assert_plane_follows(&mesh, &outcome, centre, &e);
    }
}

/// The random rule's angle about the axis is uniform on [0, π) (Kolmogorov–Smirnov at the 1 %
/// level: D < 1.63/√n) and a pure function of (seed, step, id).
#[test]
fn random_division_angles_are_uniform_and_a_pure_function_of_seed_step_and_id() {
    let axis = V3::new(0.2, -0.3, 1.0).normalize();
    let reference = direction_at_angle(&axis, 0.0);
    let n = 4000;
    let mut angles: Vec<f64> = (0..n)
        .map(|i| {
            let d = epivm_plugins::modifiers::cell_division::CellDivision::random_direction(
                7,
                i / 40,
                (i % 40) as u32,
                &axis,
            );
            assert!(d.dot(&axis).abs() < 1e-12 && (d.norm() - 1.0).abs() < 1e-12);
            let angle = d.dot(&reference).clamp(-1.0, 1.0).acos();
            // acos gives [0, π] whichever way round the axis: fold with the sign of the turn.
            if axis.dot(&reference.cross(&d)) < 0.0 {
                std::f64::consts::PI - angle
            } else {
                angle
            }
        })
        .collect();
    angles.sort_by(f64::total_cmp);
    let d = (angles.iter().enumerate())
        .map(|(i, a)| {
            let cdf = a / std::f64::consts::PI;
            (cdf - i as f64 / n as f64)
                .abs()
                .max((cdf - (i + 1) as f64 / n as f64).abs())
        })
        .fold(0.0, f64::max);
    assert!(d < 1.63 / (n as f64).sqrt(), "KS distance {d}");
    use epivm_plugins::modifiers::cell_division::CellDivision;
    let once = CellDivision::random_direction(3, 10, 42, &axis);
    assert_eq!(once, CellDivision::random_direction(3, 10, 42, &axis));
    assert_ne!(once, CellDivision::random_direction(3, 11, 42, &axis));
    assert_ne!(once, CellDivision::random_direction(4, 10, 42, &axis));
}

/// 10³ divisions, each of the cell with the largest apical area (ties by handle), alternating
/// the long-axis and the random rule; the region of each is checked in debug builds, the whole
/// mesh and its Euler characteristic every 100 divisions.
fn thousand_divisions(mut mesh: Mesh) -> usize {
    let euler = euler_characteristic(&mesh);
    let cells = mesh.cell_count();
    let mut refused = 0;
    for k in 0..1000 {
        let mut order: Vec<(f64, CellHandle)> = mesh
            .cells()
            .map(|(c, _)| (apical_area(&mesh, c), c))
            .collect();
        order.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        let divided = order.iter().take(10).any(|&(_, cell)| {
            let axis = apico_basal_axis(&mesh, cell).unwrap();
            let direction = if k % 2 == 0 {
                apical_long_axis(&mesh, cell).unwrap()
            } else {
                let angle = SplitMix64::keyed(&[k as u64]).uniform() * std::f64::consts::PI;
                direction_at_angle(&axis, angle)
            };
            let plane = division_plane(&mesh, cell, &direction).unwrap();
            let ok = divide_cell(&mut mesh, cell, &plane).is_ok();
            refused += usize::from(!ok);
            ok
        });
        assert!(divided, "division {k}: the ten largest cells all refused");
        if k % 100 == 99 {
            check_after_operation(&mesh, euler).unwrap_or_else(|e| panic!("after {k}: {e}"));
        }
    }
    assert_eq!(mesh.cell_count(), cells + 1000);
    eprintln!("{refused} refused divisions (triangle daughters) on the way");
    for (c, v) in volumes(&mesh) {
        assert!(v > 0.0, "cell {c:?} has volume {v}");
    }
    refused
}

#[test]
fn the_mesh_stays_valid_through_a_thousand_divisions_on_a_plate() {
    // Refused: planes that would cut off a triangle (two adjacent edges); the next cell divides.
    let refused = thousand_divisions(plate(10, 10, 1.0, 0.05, 1).mesh);
    assert!(refused < 100, "{refused} refused divisions");
}

#[test]
fn the_mesh_stays_valid_through_a_thousand_divisions_on_a_shell() {
    let refused = thousand_divisions(shell(5, 0).mesh);
    assert!(refused < 100, "{refused} refused divisions");
}

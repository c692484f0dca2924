//! The lumen of a closed shell (its apical side): the enclosed volume and its gradient, a fixed
//! lumen volume kept exactly while the shell relaxes, and the relaxed lumen volume under a
//! pressure: monotone in P and close to the Laplace-law estimate of a spherical shell.

mod t1_support;

use epivm_core::geometry::cell_volume;
use epivm_core::geometry::enclosed::{enclosed_volume, enclosed_volume_with_gradient};
use epivm_core::mesh::MeshIndex;
use epivm_core::prelude::*;
use epivm_core::rng::SplitMix64;
use epivm_core::scene::Scene;
use epivm_core::simulation::Simulation;
use epivm_core::testing::check_gradient;
use epivm_plugins::prelude::SurfaceTension;
use epivm_plugins::vertex_model::lumen::{LumenPressure, LumenSheet, LumenVolume};
use epivm_plugins::vertex_model::volume_constraint::VolumeConstraint;
use t1_support::shell;

type V3 = Vector3<f64>;

fn perturbed(index: &MeshIndex, population: &Population, amplitude: f64) -> Vec<V3> {
    let mut x = index.gather_positions(&population.mesh);
    let mut rng = SplitMix64::new(11);
    for p in &mut x {
        *p += rng.vector(amplitude);
    }
    x
}

/// Divergence theorem: the basal sheet encloses the lumen plus every cell, so
/// V(basal) − V(lumen) = Σ V_cell (lateral faces cancel pairwise on a closed shell).
#[test]
fn the_basal_sheet_encloses_the_lumen_plus_the_cells_and_the_gradient_matches_differences() {
    let population = shell(2, 0);
    let index = MeshIndex::build(&population.mesh);
    let x = perturbed(&index, &population, 0.05);
    let lumen = enclosed_volume(&index, &x, FaceKind::Apical);
    // Basal faces seen from their cells point away from the lumen: the convention gives −V.
    let outer = -enclosed_volume(&index, &x, FaceKind::Basal);
    let cells: f64 = (0..index.cell_count())
        .map(|c| cell_volume(&index, &x, c))
        .sum();
    assert!(lumen > 0.0);
    assert!(
        (outer - lumen - cells).abs() < 1e-10 * outer,
        "{outer} − {lumen} ≠ {cells}"
    );
    for sheet in [FaceKind::Apical, FaceKind::Basal] {
        check_gradient(
            &x,
            |y| enclosed_volume(&index, y, sheet),
            |y, g| {
                enclosed_volume_with_gradient(&index, y, sheet, 1.0, g);
            },
        );
    }
    // The pressure force's energy −P·V_L and its gradient.
    let force = LumenPressure::new(0.3, LumenSheet::Apical);
    check_gradient(
        &x,
        |y| {
            force.energy(&Configuration {
                index: &index,
                positions: y,
            })
        },
        |y, g| {
            force.energy_and_gradient(
                &Configuration {
                    index: &index,
                    positions: y,
                },
                g,
            );
        },
    );
}

/// A (3, 0) shell with Γa ≠ Γb (it wants another curvature) relaxes by projected steepest
/// descent with the lumen volume fixed: the lumen stays at its initial volume to 1e-10, every
/// cell at volume 1 to 1e-10, after every step, while the energy falls at every step and the
/// largest force at least halves.
#[test]
fn a_fixed_lumen_volume_is_kept_exactly_while_the_shell_relaxes() {
    let mut population = shell(3, 0);
    let cells: Vec<CellHandle> = population.mesh.cells().map(|(c, _)| c).collect();
    for c in cells {
        population.properties.set("gamma_apical", c, 1.6);
        population.properties.set("gamma_basal", c, 0.6);
    }
    let index = MeshIndex::build(&population.mesh);
    let x0 = index.gather_positions(&population.mesh);
    let lumen0 = enclosed_volume(&index, &x0, FaceKind::Apical);
    let mut system = System::new(
        index.clone(),
        vec![Box::new(SurfaceTension::default())],
        vec![
            Box::new(VolumeConstraint::with_default_tolerance()),
            Box::new(LumenVolume::new(None, LumenSheet::Apical)),
        ],
    );
    system.setup(&population, &x0).unwrap();
    // The generated cells are at volume 1 only to the generator's accuracy: restore first (the
    // run's first step does the same), keeping the lumen at its generated volume.
    let mut x = x0.clone();
    system.restore(&mut x, 0).unwrap();
    let mut energy = system.evaluate(&x).energy;
    let mut first_force = None;
    for step in 0..200 {
        let evaluation = system.evaluate(&x);
        let force = system.projected_force(&x, &evaluation.gradient).unwrap();
        for (xi, fi) in x.iter_mut().zip(&force) {
            *xi += 0.02 * fi;
        }
        system.restore(&mut x, step).unwrap();
        let largest = force.iter().map(|f| f.norm()).fold(0.0, f64::max);
        let largest_first = *first_force.get_or_insert(largest);
        let now = system.evaluate(&x).energy;
        assert!(
            now < energy,
            "step {step}: the energy rose from {energy} to {now}"
        );
        energy = now;
        if step == 199 {
            assert!(
                largest < 0.5 * largest_first,
                "the force fell from {largest_first} to {largest}"
            );
        }
        let lumen = enclosed_volume(&index, &x, FaceKind::Apical);
        assert!(
            (lumen - lumen0).abs() < 1e-10,
            "step {step}: ΔV_L = {:e}",
            lumen - lumen0
        );
        for c in 0..index.cell_count() {
            assert!((cell_volume(&index, &x, c) - 1.0).abs() < 1e-10);
        }
    }
}

/// The relaxed lumen volume of a (5, 0) shell under lumen pressure P (L-BFGS to 1e-8).
fn relaxed_lumen(pressure: f64) -> f64 {
    let text = format!(
        r#"Scene(
            name: "lumen_test",
            generator: (name: "caspar_klug", params: (h: 5, k: 0)),
            forces: [(name: "surface_tension"), (name: "lumen_pressure", params: (pressure: {pressure}))],
            constraints: [(name: "volume_constraint")],
            solver: (name: "lbfgs", stop: (max_force: 1e-8, max_steps: 20000)),
        )"#
    );
    let mut simulation = Simulation::build(Scene::from_ron(&text, "test").unwrap()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let outcome = simulation.run(dir.path(), |_| {}).unwrap();
    assert!(
        outcome.summary.converged,
        "P = {pressure}: {:?}",
        outcome.diagnosis
    );
    let index = &simulation.system.index;
    enclosed_volume(index, simulation.positions(), FaceKind::Apical)
}

/// The Laplace-law estimate of a spherical shell of N cells of volume 1 (Γa = Γb = Γl = 1):
/// inner radius R_a, outer R_b with (4π/3)(R_b³ − R_a³) = N; per cell an apical area
/// a_a = 4πR_a²/N, a basal one a_b = 4πR_b²/N and, for regular hexagons of perimeter
/// c√a (c = 6·√(2/(3√3))), lateral energy ½·½(c√a_a + c√a_b)(R_b − R_a) (each lateral face
/// is shared by two cells). The lumen volume minimises E(R_a) − P·(4π/3)R_a³ (golden section).
fn laplace_estimate(cells: f64, pressure: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let c = 6.0 * (2.0 / (3.0 * 3f64.sqrt())).sqrt();
    let energy = |ra: f64| {
        let rb = (ra.powi(3) + 3.0 * cells / (4.0 * pi)).cbrt();
        let (aa, ab) = (4.0 * pi * ra * ra / cells, 4.0 * pi * rb * rb / cells);
        let lateral = 0.25 * c * (aa.sqrt() + ab.sqrt()) * (rb - ra);
        cells * (aa + ab + lateral) - pressure * 4.0 / 3.0 * pi * ra.powi(3)
    };
    // Large P has no minimum (−P·R³ wins at large R): the relaxed shell is the local minimum
    // near the unpressurised radius, searched in [0.5, 1.6] times that radius.
    let r0 = (3.0 * cells / (4.0 * pi)).cbrt();
    let (mut lo, mut hi) = (0.3 * r0, 1.6 * r0);
    let g = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..200 {
        let (a, b) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if energy(a) < energy(b) {
            hi = b;
        } else {
            lo = a;
        }
    }
    4.0 / 3.0 * pi * (0.5 * (lo + hi)).powi(3)
}

/// Monotone in P, and within 2 % of the Laplace-law estimate (measured: 0.7–0.8 %). The estimate
/// treats the 252 cells as regular hexagons on a sphere: the 12 pentagons (5 % of the cells,
/// with a perimeter per √area 2 % above a hexagon's, so ~0.1 % of the lateral energy), the cells'
/// departure from regular hexagons and the flat faces inscribed in the sphere (a relative volume
/// deficit of order a/R² ~ 1/N ≈ 0.4 %) each shift the lumen volume by well under a per cent.
#[test]
fn the_relaxed_lumen_grows_with_pressure_as_the_laplace_law_estimates() {
    let pressures = [0.0, 0.05, 0.1, 0.2];
    let volumes: Vec<f64> = pressures.iter().map(|&p| relaxed_lumen(p)).collect();
    for pair in volumes.windows(2) {
        assert!(pair[1] > pair[0], "not monotone: {volumes:?}");
    }
    for (p, v) in pressures.iter().zip(&volumes) {
        let estimate = laplace_estimate(252.0, *p);
        let error = (v - estimate).abs() / estimate;
        eprintln!("P = {p}: V_L = {v}, Laplace estimate {estimate}, relative {error:.3e}");
        assert!(error < 0.02, "P = {p}: V_L = {v} against {estimate}");
    }
}

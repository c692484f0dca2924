//! The core's restoration (chord steps from residuals alone, then Newton), its cache of rows and
//! Gram factor, and the volume constraint's residual-only evaluation, on a 400-cell plate (above
//! the parallel threshold of 256 cells).

use epivm_core::geometry::cell_volume;
use epivm_core::prelude::*;
use epivm_core::testing::SplitMix64;

use super::surface_tension::SurfaceTension;
use super::volume_constraint::VolumeConstraint;
use crate::generators::hex_plate::HexPlate;

type V3 = Vector3<f64>;

/// A restored, perturbed 20 × 20 plate (unit target volumes) and its system.
fn plate() -> (System, Vec<V3>) {
    let population = HexPlate::new(20, 20, 1.0).generate(0).unwrap();
    let index = MeshIndex::build(&population.mesh);
    let mut x = index.gather_positions(&population.mesh);
    let mut system = System::new(
        index,
        vec![Box::new(SurfaceTension::default())],
        vec![Box::new(VolumeConstraint::with_default_tolerance())],
    );
    system.setup(&population, &x).unwrap();
    let mut rng = SplitMix64::new(3);
    x.iter_mut().for_each(|p| *p += rng.vector(0.02));
    system.restore(&mut x, 0).unwrap();
    (system, x)
}

fn largest_volume_error(system: &System, x: &[V3]) -> f64 {
    (0..system.index.cell_count())
        .map(|c| (cell_volume(&system.index, x, c) - 1.0).abs())
        .fold(0.0, f64::max)
}

#[test]
fn residuals_alone_equal_the_rows_residuals_and_do_not_depend_on_the_thread_count() {
    let (system, mut x) = plate();
    let mut rng = SplitMix64::new(5);
    x.iter_mut().for_each(|p| *p += rng.vector(0.01));
    let rows = system.constraint_rows(&x).0;
    let config = Configuration {
        index: &system.index,
        positions: &x,
    };
    let constraint = {
        let population = HexPlate::new(20, 20, 1.0).generate(0).unwrap();
        let mut c = VolumeConstraint::with_default_tolerance();
        c.setup(&population, &system.index, &x).unwrap();
        c
    };
    let mut by_threads = Vec::new();
    for threads in [1, 2, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut residuals = Vec::new();
        pool.install(|| constraint.residuals(&config, &mut residuals));
        by_threads.push(residuals);
    }
    assert_eq!(by_threads[0], by_threads[1]);
    assert_eq!(by_threads[0], by_threads[2]);
    assert_eq!(by_threads[0].len(), rows.len());
    assert!(rows.residuals.iter().any(|r| r.abs() > 1e-4), "perturbed");
    // Two summation orders of the same signed volume: equal to round-off (|V| ≈ 1).
    for (alone, with_gradient) in by_threads[0].iter().zip(&rows.residuals) {
        assert!(
            (alone - with_gradient).abs() < 1e-14,
            "{alone} vs {with_gradient}"
        );
    }
}

#[test]
fn a_restore_after_a_tangent_step_takes_chord_steps_from_residuals_and_meets_the_tolerance() {
    let (mut system, x) = plate();
    assert!(largest_volume_error(&system, &x) <= 1e-12);
    // A small step along the projected force, as a solver takes: second-order residual.
    let gradient = system.evaluate(&x).gradient;
    let force = system.projected_force(&x, &gradient).unwrap();
    let scale = 0.005 / max_norm(&force);
    let mut trial: Vec<V3> = x.iter().zip(&force).map(|(p, f)| p + f * scale).collect();
    let before = system.profile();
    let worst = system.restore(&mut trial, 1).unwrap().unwrap();
    let spent = system.profile().since(&before);
    assert!(worst.residual.abs() <= 1e-12, "{worst:?}");
    assert!(largest_volume_error(&system, &trial) <= 1e-12);
    assert!(
        spent.residuals.calls >= 2,
        "chord steps were taken: {spent:?}"
    );
    assert_eq!(spent.factorize.calls, 0, "no factorisation: {spent:?}");
    assert_eq!(spent.rows.calls, 1, "full rows only to confirm: {spent:?}");
    // The projection at the restored point reuses those rows and factorises once.
    let gradient = system.evaluate(&trial).gradient;
    let before = system.profile();
    let force = system.projected_force(&trial, &gradient).unwrap();
    let spent = system.profile().since(&before);
    assert_eq!((spent.rows.calls, spent.factorize.calls), (0, 1));
    // The result is the exact projection: J·f = 0 to round-off.
    let rows = system.constraint_rows(&trial).0;
    let normal = rows.apply(&force);
    assert!(normal.iter().all(|v| v.abs() < 1e-12), "{:e}", normal[0]);
}

#[test]
fn a_large_step_takes_newton_steps_each_followed_by_residual_only_chord_steps() {
    let (mut system, x) = plate();
    let gradient = system.evaluate(&x).gradient;
    system.projected_force(&x, &gradient).unwrap();
    // A random (not tangent) displacement: first-order residuals, far above the chord start.
    let mut rng = SplitMix64::new(11);
    let mut trial: Vec<V3> = x.iter().map(|p| p + rng.vector(0.05)).collect();
    let before = system.profile();
    system.restore(&mut trial, 1).unwrap();
    let spent = system.profile().since(&before);
    assert!(largest_volume_error(&system, &trial) <= 1e-12);
    assert!(
        spent.rows.calls >= 2,
        "Newton steps with full rows: {spent:?}"
    );
    // Rows once per Newton step (each with its own factorisation: 400 rows are below the
    // iterative threshold) and once to confirm; the iterates between take chord steps from
    // residuals alone, with the last Newton step's factor.
    assert_eq!(
        spent.rows.calls,
        spent.factorize.calls + 1,
        "rows only for Newton steps and the confirmation: {spent:?}"
    );
    assert!(
        spent.residuals.calls >= 1,
        "chord steps after Newton: {spent:?}"
    );
}

#[test]
fn projections_at_unchanged_positions_reuse_rows_and_factor_and_equal_a_fresh_systems() {
    let (mut system, x) = plate();
    let gradient = system.evaluate(&x).gradient;
    let (fresh_system, _) = plate();
    let mut fresh_system = fresh_system;
    let fresh = fresh_system.projected_force(&x, &gradient).unwrap();
    let first = system.projected_force(&x, &gradient).unwrap();
    let before = system.profile();
    let second = system.projected_force(&x, &gradient).unwrap();
    let spent = system.profile().since(&before);
    assert_eq!((spent.rows.calls, spent.factorize.calls), (0, 0));
    assert_eq!(first, second);
    assert_eq!(first, fresh, "the cache changes no bit");
    // A change of one coordinate's bits (even 0.0 → −0.0 would count) evaluates again.
    let mut moved = x.clone();
    moved[0].x = f64::from_bits(moved[0].x.to_bits() + 1);
    let before = system.profile();
    system.projected_force(&moved, &gradient).unwrap();
    let spent = system.profile().since(&before);
    assert_eq!((spent.rows.calls, spent.factorize.calls), (1, 1));
}

/// The plate scaled about the origin so every cell's volume is 1 + `residual` (to first order).
fn inflated(x: &[V3], residual: f64) -> Vec<V3> {
    let factor = 1.0 + residual / 3.0;
    x.iter().map(|p| p * factor).collect()
}

#[test]
fn a_residual_within_a_tenth_of_the_tolerance_takes_no_extra_step_and_one_above_it_does() {
    let (mut system, x) = plate();
    let tolerance = 1e-12;
    // Above a tenth of the tolerance (but within it): one extra step, down to round-off.
    let mut trial = inflated(&x, 0.5 * tolerance);
    let before_worst = system.worst_residual(&trial).unwrap().residual.abs();
    assert!(
        before_worst > 0.1 * tolerance && before_worst <= tolerance,
        "{before_worst:e}"
    );
    let start = trial.clone();
    let worst = system.restore(&mut trial, 1).unwrap().unwrap();
    assert_ne!(trial, start, "an extra step was taken");
    assert!(worst.residual.abs() < 0.02 * tolerance, "{worst:?}");
    // Within a tenth of the tolerance: settled, no step.
    let mut trial = inflated(&x, 0.05 * tolerance);
    let before_worst = system.worst_residual(&trial).unwrap().residual.abs();
    assert!(
        before_worst <= 0.1 * tolerance && before_worst > 1e-15,
        "{before_worst:e}"
    );
    let start = trial.clone();
    let worst = system.restore(&mut trial, 2).unwrap().unwrap();
    assert_eq!(trial, start, "no step");
    assert!(worst.residual.abs() <= 0.1 * tolerance, "{worst:?}");
}

//! Tests of `sparse_newton` and of the vertex model's analytic Hessians it assembles.

use epivm_core::hessian::TangentHessian;
use epivm_core::prelude::*;
use epivm_core::testing::SplitMix64;

use super::lbfgs::{Lbfgs, LbfgsParams};
use super::measure::dot;
use super::sparse_newton::{SparseNewton, SparseNewtonParams};
use super::test_scenes::{assert_matches_euler, build, relax, Scene};
use crate::generators::hex_plate::HexPlate;
use crate::vertex_model::surface_tension::SurfaceTension;

type V3 = Vector3<f64>;

/// A scene's system at its generated state, restored onto the volume constraints (the plate is
/// perturbed, so this is far from equilibrium: λ ≠ 0 and every Hessian term counts).
fn restored(scene: Scene) -> (System, Vec<V3>) {
    let (mut system, mut x) = build(scene);
    system.restore(&mut x, 0).unwrap();
    (system, x)
}

fn assembled(system: &mut System, x: &[V3], lambda: &[f64]) -> SparseHessian {
    let (_, ranges) = system.constraint_rows(x);
    let mut hessian = SparseHessian::new();
    system
        .lagrangian_hessian(x, lambda, &ranges, &mut hessian)
        .unwrap();
    hessian
}

/// Central differences of `gradient` along random directions d against H·d.
/// Step 1e-6: truncation ≈ h²|∇³E| ≈ 1e-12 and round-off ε|∇E|/h ≈ 1e-10 relative to |H d| of
/// order 1–10; the tolerance 1e-7 relative leaves a 1000× margin and still catches any missing
/// term, whose entries are of order 0.1–1.
fn check_against_gradient_differences(
    x: &[V3],
    hessian: &SparseHessian,
    mut gradient: impl FnMut(&[V3]) -> Vec<V3>,
) {
    let mut rng = SplitMix64::new(17);
    for _ in 0..4 {
        let d: Vec<V3> = x.iter().map(|_| rng.vector(1.0)).collect();
        let h = 1e-6;
        let shifted = |s: f64| -> Vec<V3> { x.iter().zip(&d).map(|(p, q)| p + q * s).collect() };
        let (plus, minus) = (gradient(&shifted(h)), gradient(&shifted(-h)));
        let numeric: Vec<V3> = plus
            .iter()
            .zip(&minus)
            .map(|(p, m)| (p - m) / (2.0 * h))
            .collect();
        let analytic = hessian.apply(&d);
        let scale = dot(&analytic, &analytic).sqrt();
        let error: Vec<V3> = analytic.iter().zip(&numeric).map(|(a, n)| a - n).collect();
        let error = dot(&error, &error).sqrt();
        assert!(scale > 1.0, "|H d| = {scale}: a test without curvature");
        assert!(
            error < 1e-7 * scale,
            "|H d − ΔE'/Δ| = {error:.3e}, |H d| = {scale:.3e}"
        );
    }
}

#[test]
fn surface_tension_hessian_matches_differences_of_its_gradient() {
    for scene in [Scene::Plate, Scene::Shell] {
        let (mut system, x) = restored(scene);
        // No constraint term: all multipliers zero.
        let rows = system.constraint_rows(&x).0.len();
        let hessian = assembled(&mut system, &x, &vec![0.0; rows]);
        check_against_gradient_differences(&x, &hessian, |y| system.evaluate(y).gradient);
    }
}

#[test]
fn volume_constraint_hessian_matches_differences_of_its_rows() {
    // Random weights w: Σ w_c ∇²V_c against differences of Σ w_c ∇V_c. With the surface
    // tension's own (tested) part taken out by linearity: H(w) − H(0).
    let (mut system, x) = restored(Scene::Plate);
    let rows = system.constraint_rows(&x).0.len();
    let mut rng = SplitMix64::new(3);
    let lambda: Vec<f64> = (0..rows).map(|_| rng.symmetric(2.0)).collect();
    let with = assembled(&mut system, &x, &lambda);
    let without = assembled(&mut system, &x, &vec![0.0; rows]);
    let mut difference = SparseHessian::new();
    for &(i, j, m) in with.blocks() {
        difference.add(i, j, m);
    }
    for &(i, j, m) in without.blocks() {
        difference.add(i, j, -m);
    }
    check_against_gradient_differences(&x, &difference, |y| {
        let (rows, _) = system.constraint_rows(y);
        let mut g = vec![V3::zeros(); y.len()];
        // ∇²L's constraint part is −Σ λ_r ∇²g_r.
        rows.add_transpose(&lambda, -1.0, &mut g);
        g
    });
}

#[test]
fn assembled_hessian_products_equal_the_matrix_free_tangent_hessian() {
    for scene in [Scene::Plate, Scene::Shell] {
        let (mut system, x) = restored(scene);
        let mut matrix_free = TangentHessian::at(&mut system, &x).unwrap();
        let hessian = assembled(&mut system, &x, matrix_free.multipliers());
        let mut rng = SplitMix64::new(9);
        for _ in 0..3 {
            let mut v: Vec<V3> = x.iter().map(|_| rng.vector(1.0)).collect();
            matrix_free.project(&mut v);
            let expected = matrix_free.apply(&mut system, &v);
            let mut product = hessian.apply(&v);
            matrix_free.project(&mut product);
            let error: Vec<V3> = product.iter().zip(&expected).map(|(a, b)| a - b).collect();
            let (error, scale) = (dot(&error, &error).sqrt(), dot(&expected, &expected).sqrt());
            // The matrix-free products are central differences with a 1e-5 step: ≈ 1e-10
            // relative truncation and round-off (core/src/hessian.rs); 1e-7 leaves a margin.
            assert!(
                error < 1e-7 * scale,
                "{scene:?}: |PHPv − TangentHessian v| = {error:.3e} of {scale:.3e}"
            );
        }
    }
}

fn relax_both(scene: Scene) -> (f64, f64, usize) {
    let newton = relax(
        scene,
        Box::new(SparseNewton::new(SparseNewtonParams::default())),
        500,
    );
    let lbfgs = relax(scene, Box::new(Lbfgs::new(LbfgsParams::default())), 20_000);
    (newton.energy, lbfgs.energy, newton.steps)
}

/// Both relaxed to max force 1e-8 (`test_scenes::MAX_FORCE`), every cell volume checked to 1e-10
/// after every step by `relax`. At a force of 1e-8 the energy is within |f|²/(2 k_min) of the
/// minimum; with the plate's and shell's softest curvatures above 1e-2 that is ≤ 1e-14
/// absolute, far below 1e-12 relative of E ≈ 10–300.
#[test]
fn sparse_newton_reaches_the_lbfgs_energy_to_1e_12_with_volumes_kept_every_step() {
    for scene in [Scene::Plate, Scene::Shell] {
        let (newton, lbfgs, steps) = relax_both(scene);
        let relative = (newton - lbfgs).abs() / lbfgs.abs();
        println!("{scene:?}: sparse_newton E = {newton:.15} in {steps} steps, lbfgs {lbfgs:.15}");
        assert!(
            relative < 1e-12,
            "{scene:?}: relative energy difference {relative:.2e}"
        );
    }
}

#[test]
fn sparse_newton_reaches_the_euler_energy_on_a_perturbed_plate() {
    let solver = Box::new(SparseNewton::new(SparseNewtonParams::default()));
    assert_matches_euler(Scene::Plate, solver, 5.0);
}

/// A force without an analytic Hessian (the trait's default).
struct WithoutHessian;
impl Named for WithoutHessian {
    fn name(&self) -> &'static str {
        "force_without_hessian"
    }
}
impl Force for WithoutHessian {
    fn energy_and_gradient(&self, _: &Configuration, _: &mut [V3]) -> f64 {
        0.0
    }
}

#[test]
fn a_force_without_hessian_is_refused_by_name() {
    let population = HexPlate::new(2, 2, 0.5).generate(0).unwrap();
    let index = MeshIndex::build(&population.mesh);
    let x = index.gather_positions(&population.mesh);
    let mut system = System::new(
        index,
        vec![
            Box::new(SurfaceTension::default()),
            Box::new(WithoutHessian),
        ],
        vec![],
    );
    system.setup(&population, &x).unwrap();
    let mut state = SolverState {
        positions: x,
        time: 0.0,
        time_carry: 0.0,
        step: 0,
    };
    let mut solver = SparseNewton::new(SparseNewtonParams::default());
    let error = solver.initialize(&mut system, &mut state).unwrap_err();
    let text = error.to_string();
    assert!(
        text.contains("force `force_without_hessian`") && text.contains("newton"),
        "{text}"
    );
}

#[test]
fn registered_with_defaults_and_invalid_parameters_name_the_field() {
    let params = Params::empty("solver.params");
    let solver = epivm_core::registry::build::<dyn Solver>("sparse_newton", &params, "solver.name");
    assert_eq!(solver.unwrap().name(), "sparse_newton");
    let bad = |edit: fn(&mut SparseNewtonParams)| {
        let mut p = SparseNewtonParams::default();
        edit(&mut p);
        p.validate(&params).unwrap_err().field
    };
    assert_eq!(bad(|p| p.min_shift = 0.0), "solver.params.min_shift");
    assert_eq!(bad(|p| p.min_shift = 1.0), "solver.params.min_shift");
    assert_eq!(bad(|p| p.max_step = -1.0), "solver.params.max_step");
    assert_eq!(bad(|p| p.accept_ratio = 0.5), "solver.params.accept_ratio");
    assert_eq!(
        bad(|p| p.max_rejections = 0),
        "solver.params.max_rejections"
    );
}

//! L-BFGS with the graph-Laplacian preconditioner (`lbfgs`, `preconditioner: "laplacian"`):
//! H₀ = γ(L + c·d̄·I)⁻¹ in the two-loop recursion. These tests hold it to the plain solver: the
//! same minimum with volumes exact at every step, fewer iterations on a shell whose soft modes
//! are the reason for the preconditioner, and bitwise the same result on 1 and 2 threads.

mod common;

use common::*;
use epivm as _;

/// Relaxes the (12,0) shell (1442 cells) by L-BFGS with `params` to max force 1e-8. Returns
/// the energy, the largest volume residual after any step, and the number of steps.
fn relax_shell(params: &str) -> (f64, f64, usize) {
    let relaxed = relax_12_0_shell_by_lbfgs(params, |_| {});
    (relaxed.energy, relaxed.worst_volume, relaxed.steps)
}

/// The same minimum as plain L-BFGS: energies within 1e-12 relative at max force 1e-8 (issue
/// 14's criterion: at that force both are within ~1e-15 of the minimum), volumes within 1e-10
/// after every step. And fewer steps: measured 48 against 150 (the soft long-wavelength modes
/// of the shell, which cost the plain solver iterations that grow with its size); the bound,
/// 0.6 of the plain count, leaves room for round-off in the counts (a few per cent).
#[test]
fn laplacian_preconditioned_lbfgs_reaches_the_plain_minimum_in_fewer_steps_with_exact_volumes() {
    let (e_plain, v_plain, steps_plain) = relax_shell("");
    let (e_lap, v_lap, steps_lap) = relax_shell("preconditioner: \"laplacian\"");
    let relative = (e_lap - e_plain).abs() / e_plain;
    assert!(relative < 1e-12, "{e_lap} vs {e_plain}: {relative:e}");
    assert!(v_plain < 1e-10 && v_lap < 1e-10, "{v_plain:e} {v_lap:e}");
    assert!(
        (steps_lap as f64) < 0.6 * steps_plain as f64,
        "{steps_lap} preconditioned steps against {steps_plain} plain"
    );
}

/// A 32 × 32 plate (free edges: boundary vertices of lower degree) relaxed 40 steps with the
/// preconditioner: bitwise the same summary on 1 and 2 threads (the factor and its solves are
/// sequential).
#[test]
fn laplacian_preconditioned_lbfgs_gives_bitwise_identical_summaries_on_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let solver = "(name: \"lbfgs\", params: (preconditioner: \"laplacian\"), \
                  stop: (max_force: 1e-12, max_steps: 40))";
    let scene = plate_scene("nx: 32, ny: 32, noise: 0.05", solver, "");
    let path = write_scene(dir.path(), "scene.ron", &scene);
    let summaries = summaries_on_one_and_two_threads(dir.path(), &path);
    assert_eq!(summaries[0]["steps"], 40);
    for key in ["energy", "max_force", "steps", "max_volume_error"] {
        assert_eq!(summaries[0][key], summaries[1][key], "{key}");
    }
}

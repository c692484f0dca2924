//! `epivm bench relax --second-order`: the assembled-Hessian solver (`sparse_newton`) against
//! `lbfgs` and `newton` on the free (27,31) plate and the (12,0) and (23,0) shells, each run
//! `--repeats` times, interleaved (solver by solver within a repetition, so load bursts hit all
//! of them); medians of the wall time to max projected force 1e-7 and 1e-8 (steps and gradient
//! evaluations are deterministic). Energies are compared at 1e-8 with L-BFGS's.

use epivm_core::error::EpivmError;

use super::bench::{shell_scene, write_csv, BenchOptions};
use super::bench_relax::{plate_scene, relax_one};

/// The solvers compared, as RON components.
const SOLVERS: [(&str, &str); 3] = [
    ("lbfgs", "(name: \"lbfgs\")"),
    ("newton", "(name: \"newton\", params: (modes: 0))"),
    ("sparse_newton", "(name: \"sparse_newton\")"),
];
const TARGETS: [f64; 2] = [1e-7, 1e-8];

fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}

/// A benchmark problem: its name, its scene for a given solver entry, and whether it is a shell.
type Problem = (String, Box<dyn Fn(&str) -> String>, bool);

/// Runs the comparison; CSV lines go to `second_order.csv` under `--out`.
pub fn second_order(options: &BenchOptions) -> Result<(), EpivmError> {
    let problems: Vec<Problem> = if options.quick {
        vec![
            (
                "plate_10_10".into(),
                Box::new(|s: &str| plate_scene(10, 10, s)),
                false,
            ),
            (
                "shell_5_0".into(),
                Box::new(|s: &str| shell_scene(5, 1.0, s)),
                true,
            ),
        ]
    } else {
        vec![
            (
                "plate_27_31".into(),
                Box::new(|s: &str| plate_scene(27, 31, s)),
                false,
            ),
            (
                "shell_12_0".into(),
                Box::new(|s: &str| shell_scene(12, 1.0, s)),
                true,
            ),
            (
                "shell_23_0".into(),
                Box::new(|s: &str| shell_scene(23, 1.0, s)),
                true,
            ),
        ]
    };
    let mut csv = vec!["problem,cells,solver,target_force,converged,steps,gradient_evaluations,median_wall_seconds,min_wall_seconds,max_wall_seconds,repeats,energy,relative_energy_error_vs_lbfgs,load_before,load_after".to_owned()];
    for (problem, scene, shell) in &problems {
        let load_before = super::bench::load_average();
        let mut walls = vec![vec![Vec::new(); TARGETS.len()]; SOLVERS.len()];
        let mut runs = Vec::new();
        for _ in 0..options.repeats.max(1) {
            runs.clear();
            for (k, (name, spec)) in SOLVERS.iter().enumerate() {
                let run = relax_one(&scene(spec), name, &TARGETS, *shell, options.max_seconds)?;
                for (t, reached) in run.reached.iter().enumerate() {
                    walls[k][t].push(reached.as_ref().map_or(f64::NAN, |c| c.wall));
                }
                runs.push(run);
            }
        }
        let load_after = super::bench::load_average();
        let reference = runs[0].reached[1].as_ref().map(|c| c.energy);
        println!(
            "{problem} (load {load_before:.2} before, {load_after:.2} after, {} repeats):",
            options.repeats.max(1)
        );
        println!(
            "solver          target  steps  gradients  median [s]  (min – max)   rel. E vs lbfgs"
        );
        for (k, run) in runs.iter().enumerate() {
            for (t, &target) in TARGETS.iter().enumerate() {
                let samples = &mut walls[k][t];
                let (lo, hi) = samples
                    .iter()
                    .fold((f64::INFINITY, 0.0f64), |(a, b), &w| (a.min(w), b.max(w)));
                let wall = median(samples);
                let (converged, steps, gradients, energy) = match &run.reached[t] {
                    Some(c) => (true, c.steps, c.gradients, c.energy),
                    None => (false, run.last.steps, run.last.gradients, run.last.energy),
                };
                let error = reference.map_or(f64::NAN, |r| (energy - r).abs() / r.abs());
                let note = if converged {
                    String::new()
                } else {
                    format!(" NOT converged: {}", run.ended)
                };
                println!(
                    "{:<15} {target:>6.0e} {steps:>6} {gradients:>10} {wall:>11.3}  ({lo:.3} – {hi:.3}) {error:>12.2e}{note}",
                    run.solver
                );
                csv.push(format!(
                    "{problem},{},{},{target:e},{converged},{steps},{gradients},{wall:.4},{lo:.4},{hi:.4},{},{energy:.15},{error:.3e},{load_before:.2},{load_after:.2}",
                    run.cells, run.solver, options.repeats.max(1)
                ));
            }
        }
    }
    let path = write_csv(&options.out(), "second_order.csv", &csv)?;
    println!("-> {}", path.display());
    Ok(())
}

//! `epivm bench relax --large / --scaling / --huge`: the large shells. `--large` relaxes the
//! (23,0) shell (and with `--huge` the (32,0) one, 10 242 cells) with Euler (on (23,0) only: it
//! would hit the cap on (32,0)), L-BFGS, L-BFGS with the Laplacian preconditioner
//! (`lbfgs_laplacian`) and Newton to 1e-4, 1e-6 and 1e-7, prints times,
//! gradient evaluations, Euler / fastest at 1e-7 and the per-iteration breakdown
//! (`relax_large.csv`). `--scaling` times L-BFGS (and `lbfgs_laplacian`, Newton) to 1e-6 and 1e-7 from (5,0) to
//! (23,0) (or (32,0)) and fits the growth exponent of the wall time in cells
//! (`relax_scaling.csv`). `--solvers` filters both, L-BFGS always runs.

use epivm_core::error::EpivmError;

use super::bench::{log_slope, shell_scene, write_csv, BenchOptions};
use super::bench_relax::{relax_one, Run, SOLVERS};
use super::bench_relax_profile::kernel_seconds;

/// Force targets of the large comparison.
const LARGE_TARGETS: [f64; 3] = [1e-4, 1e-6, 1e-7];
/// Force targets of the scaling fit (1e-6 is the historical column).
const SCALING_TARGETS: [f64; 2] = [1e-6, 1e-7];

/// The solvers of the large runs and the scaling fit: Euler (large only), L-BFGS (both), Newton.
fn spec(name: &str) -> (&'static str, &'static str) {
    *SOLVERS
        .iter()
        .find(|(n, _)| *n == name)
        .expect("a benchmarked solver")
}

pub fn large(options: &BenchOptions, profile_csv: &mut Vec<String>) -> Result<(), EpivmError> {
    let mut lines =
        vec!["shell,cells,solver,target_force,converged,steps,gradient_evaluations,wall_seconds,reached_force,note".to_owned()];
    let shells: &[i64] = if options.huge { &[23, 32] } else { &[23] };
    for &h in shells {
        let mut names = vec!["lbfgs", "lbfgs_laplacian", "newton"];
        if h <= 23 {
            names.insert(0, "overdamped_euler");
        }
        let mut runs = Vec::new();
        for name in names {
            if name != "lbfgs" && !options.runs_solver(name) {
                continue;
            }
            let (name, text) = spec(name);
            let text = shell_scene(h, 1.0, text);
            runs.push(relax_one(
                &text,
                name,
                &LARGE_TARGETS,
                true,
                options.max_seconds,
            )?);
        }
        println!("shell_{h}_0 ({} cells):", runs[0].cells);
        for run in &runs {
            for (k, target) in LARGE_TARGETS.iter().enumerate() {
                let (c, done) = match &run.reached[k] {
                    Some(c) => (c, true),
                    None => (&run.last, false),
                };
                let note = if done { "" } else { run.ended.as_str() };
                println!(
                    "  {:<17} to {target:.0e}: {:>6} steps, {:>6} gradients, {:>8.2} s {note}",
                    run.solver, c.steps, c.gradients, c.wall
                );
                lines.push(format!(
                    "\"({h},0)\",{},{},{target:e},{done},{},{},{:.4},{:.3e},\"{note}\"",
                    run.cells, run.solver, c.steps, c.gradients, c.wall, c.force
                ));
            }
        }
        euler_over_fastest(h, &runs);
        let kernel = kernel_seconds(&shell_scene(h, 1.0, spec("lbfgs").1), 0.5)?;
        let profiled: Vec<_> = runs.iter().map(Run::profiled).collect();
        super::bench_relax_profile::print(&format!("shell_{h}_0"), kernel, &profiled, profile_csv);
    }
    write_csv(&options.out(), "relax_large.csv", &lines)?;
    Ok(())
}

/// Prints Euler's time to 1e-7 over the fastest other solver's (a lower bound when capped).
fn euler_over_fastest(h: i64, runs: &[Run]) {
    let k = LARGE_TARGETS.len() - 1;
    let wall = |r: &Run| r.reached[k].as_ref().map_or(r.last.wall, |c| c.wall);
    let Some(euler) = runs.iter().find(|r| r.solver == "overdamped_euler") else {
        return;
    };
    let others = runs.iter().filter(|r| r.solver != "overdamped_euler");
    let Some(fastest) = others
        .filter(|r| r.reached[k].is_some())
        .min_by(|a, b| wall(a).total_cmp(&wall(b)))
    else {
        return println!("shell_{h}_0: no solver reached 1e-7");
    };
    let capped = if euler.reached[k].is_none() {
        " (at least: Euler was capped)"
    } else {
        ""
    };
    println!(
        "shell_{h}_0: time to 1e-7: overdamped_euler {:.1} s ({}, {} steps, max force {:.2e}) / {} {:.2} s ({}) = {:.0}×{capped}",
        wall(euler),
        euler.ended,
        euler.last.steps,
        euler.last.force,
        fastest.solver,
        wall(fastest),
        fastest.ended,
        wall(euler) / wall(fastest)
    );
}

pub fn scaling(options: &BenchOptions) -> Result<(), EpivmError> {
    let mut lines = vec![
        "shell,cells,solver,target_force,converged,steps,gradient_evaluations,wall_seconds"
            .to_owned(),
    ];
    let mut sizes = vec![5, 8, 12, 16, 23];
    if options.huge {
        sizes.push(32);
    }
    let names = ["lbfgs", "lbfgs_laplacian", "newton"];
    let names = names
        .iter()
        .filter(|n| **n == "lbfgs" || options.runs_solver(n));
    for name in names {
        let (name, text) = spec(name);
        // Per target: (cells, wall) of each size.
        let mut points = vec![Vec::new(); SCALING_TARGETS.len()];
        for &h in &sizes {
            let run = relax_one(
                &shell_scene(h, 1.0, text),
                name,
                &SCALING_TARGETS,
                true,
                1e9,
            )?;
            for (k, target) in SCALING_TARGETS.iter().enumerate() {
                let c = run.reached[k].clone().unwrap_or(run.last.clone());
                let done = run.reached[k].is_some();
                println!(
                    "({h},0) {} cells: {name} to {target:.0e} in {} steps, {:.2} s",
                    run.cells, c.steps, c.wall
                );
                lines.push(format!(
                    "\"({h},0)\",{},{name},{target:e},{done},{},{},{:.4}",
                    run.cells, c.steps, c.gradients, c.wall
                ));
                points[k].push((run.cells as f64, c.wall));
            }
        }
        for (k, target) in SCALING_TARGETS.iter().enumerate() {
            println!(
                "{name} relaxation to {target:.0e}: wall time grows like cells^{:.2} ((5,0) to ({},0))",
                log_slope(&points[k]),
                sizes[sizes.len() - 1]
            );
        }
    }
    write_csv(&options.out(), "relax_scaling.csv", &lines)?;
    Ok(())
}

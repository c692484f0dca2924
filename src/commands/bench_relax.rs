//! `epivm bench relax`: the speed–accuracy trade of every solver. Each solver relaxes each
//! problem once, from the generated state (constraints restored), and the first state whose
//! largest projected force falls below each target is a checkpoint: exactly the state a run with
//! that stopping rule ends in, with its wall time (solver steps only; the checkpoint measurement
//! is not timed), gradient evaluations, energy and asphericity. The reference is L-BFGS relaxed to
//! 1e-10 (its own checkpoints are the `lbfgs` rows). Runs are capped (`--max-seconds`) and the rows
//! they did not reach say "not converged". `--large` adds the (23,0) time-to-1e-7 comparison,
//! `--scaling` L-BFGS to 1e-6 on (5,0) … (23,0) (see [`super::bench_relax_sizes`]; `--huge` adds (32,0)).

use std::process::ExitCode;
use std::time::Instant;

use epivm_core::error::EpivmError;
use epivm_core::params::Params;
use epivm_core::prelude::*;
use epivm_core::registry;
use epivm_plugins::modifiers::shell_observables::shell_shape;

use super::bench::{build, shell_scene, write_csv, BenchOptions};
use super::bench_relax_profile::{kernel_seconds, Profiled};

/// Force targets of the table; 1e-7 is the issue's speed-up comparison.
const TARGETS: [f64; 4] = [1e-4, 1e-6, 1e-7, 1e-8];
const REFERENCE: f64 = 1e-10;
pub(super) const SOLVERS: [(&str, &str); 7] = [
    (
        "overdamped_euler",
        "(name: \"overdamped_euler\", params: (dt: 0.1))",
    ),
    ("adaptive_euler", "(name: \"adaptive_euler\")"),
    ("fire", "(name: \"fire\")"),
    ("lbfgs", "(name: \"lbfgs\")"),
    // L-BFGS with H₀ from the mesh's graph Laplacian.
    (
        "lbfgs_laplacian",
        "(name: \"lbfgs\", params: (preconditioner: \"laplacian\"))",
    ),
    // No eigen-analysis at the end: the table times the relaxation only.
    ("newton", "(name: \"newton\", params: (modes: 0))"),
    ("sparse_newton", "(name: \"sparse_newton\")"),
];

/// The first state below one force target.
#[derive(Clone, Debug)]
pub(super) struct Checkpoint {
    pub(super) force: f64,
    pub(super) steps: usize,
    pub(super) gradients: usize,
    pub(super) wall: f64,
    pub(super) energy: f64,
    asphericity: f64,
}

/// One capped relaxation: a checkpoint per target reached, and how it ended.
pub(super) struct Run {
    pub(super) solver: &'static str,
    pub(super) cells: usize,
    pub(super) reached: Vec<Option<Checkpoint>>,
    pub(super) last: Checkpoint,
    pub(super) ended: String,
    /// The system's timers over the run's steps.
    profile: epivm_core::profile::Profile,
}

pub(super) fn plate_scene(nx: i64, ny: i64, solver: &str) -> String {
    format!(
        r#"Scene(name: "plate_{nx}_{ny}", seed: 1,
    generator: (name: "hex_plate", params: (nx: {nx}, ny: {ny}, noise: 0.02)),
    forces: [(name: "surface_tension")], constraints: [(name: "volume_constraint")],
    boundary_conditions: [(name: "orthogonal_boundary")], solver: {solver})"#
    )
}

pub(super) fn relax_one(
    text: &str,
    solver: &'static str,
    targets: &[f64],
    shell: bool,
    max_seconds: f64,
) -> Result<Run, EpivmError> {
    let simulation = build(text)?;
    let spec = &simulation.scene.solver;
    let params = Params::new(spec.params.clone(), "solver.params");
    let mut method = registry::build::<dyn Solver>(&spec.name, &params, "solver.name")?;
    let (mut system, mut state) = (simulation.system, simulation.state);
    let measure = |system: &System, state: &SolverState, report: &StepReport, wall: f64| {
        let asphericity = if shell {
            shell_shape(&system.index, &state.positions).asphericity
        } else {
            f64::NAN
        };
        Checkpoint {
            force: report.max_force,
            steps: state.step,
            gradients: system.gradient_evaluations,
            wall,
            energy: report.energy,
            asphericity,
        }
    };
    let mut reached = vec![None; targets.len()];
    let timers = system.profile();
    let (mut wall, started) = (0.0, Instant::now());
    let mut report = method.initialize(&mut system, &mut state)?;
    wall += started.elapsed().as_secs_f64();
    let ended = loop {
        for (k, &target) in targets.iter().enumerate() {
            if reached[k].is_none() && report.max_force < target {
                reached[k] = Some(measure(&system, &state, &report, wall));
            }
        }
        if reached.iter().all(Option::is_some) {
            break "converged".to_owned();
        }
        if wall > max_seconds {
            break format!("capped at {max_seconds} s");
        }
        let t = Instant::now();
        let step = method.step(&mut system, &mut state);
        wall += t.elapsed().as_secs_f64();
        state.step += 1;
        match step {
            Ok(r) if r.energy.is_finite() && r.max_force.is_finite() => report = r,
            Ok(_) => break "non-finite energy or force".to_owned(),
            Err(d) => break format!("diverged: {d}"),
        }
    };
    let last = measure(&system, &state, &report, wall);
    let cells = system.index.cell_count();
    let profile = system.profile().since(&timers);
    Ok(Run {
        solver,
        cells,
        reached,
        last,
        ended,
        profile,
    })
}

fn relative(a: f64, reference: f64) -> f64 {
    (a - reference).abs() / reference.abs()
}

/// Relaxes `problem` with every solver; table rows and CSV lines (the plot is drawn from the CSV).
fn compare(
    problem: &str,
    scene: &dyn Fn(&str) -> String,
    shell: bool,
    options: &BenchOptions,
    csv: &mut Vec<String>,
    profile_csv: &mut Vec<String>,
) -> Result<(), EpivmError> {
    let mut with_reference = TARGETS.to_vec();
    with_reference.push(REFERENCE);
    let lbfgs = relax_one(&scene(SOLVERS[3].1), "lbfgs", &with_reference, shell, 1e9)?;
    let reference = lbfgs.last.clone();
    println!(
        "{problem}: reference (lbfgs) max force {:.2e}, E = {:.15}, α = {:.6e} ({})",
        reference.force, reference.energy, reference.asphericity, lbfgs.ended
    );
    let mut runs = Vec::new();
    let others = SOLVERS.iter().filter(|(name, _)| *name != "lbfgs");
    for (name, spec) in others.filter(|(name, _)| options.runs_solver(name)) {
        runs.push(relax_one(
            &scene(spec),
            name,
            &TARGETS,
            shell,
            options.max_seconds,
        )?);
    }
    runs.push(lbfgs);
    println!(
        "solver            target  converged   steps  gradients   wall [s]  rel. E error  α error"
    );
    for run in &runs {
        for (k, &target) in TARGETS.iter().enumerate() {
            let (c, converged) = match &run.reached[k] {
                Some(c) => (c.clone(), true),
                None => (run.last.clone(), false),
            };
            let e_err = relative(c.energy, reference.energy);
            let a_err = relative(c.asphericity, reference.asphericity);
            let note = if converged { "" } else { run.ended.as_str() };
            println!(
                "{:<17} {target:>7.0e} {:>10} {:>7} {:>10} {:>10.3} {e_err:>13.2e} {a_err:>8.1e} {note}",
                run.solver,
                if converged { "yes" } else { "NOT" },
                c.steps,
                c.gradients,
                c.wall
            );
            csv.push(format!(
                "{problem},{},{},{target:e},{converged},{:.3e},{},{},{:.4},{:.15},{e_err:.3e},{:.6e},{a_err:.3e},\"{note}\"",
                run.cells, run.solver, c.force, c.steps, c.gradients, c.wall, c.energy, c.asphericity
            ));
        }
    }
    ratio(problem, &runs, 2);
    let kernel = kernel_seconds(&scene(SOLVERS[3].1), if options.quick { 0.05 } else { 0.5 })?;
    let profiled: Vec<Profiled> = runs.iter().map(Run::profiled).collect();
    super::bench_relax_profile::print(problem, kernel, &profiled, profile_csv);
    Ok(())
}

impl Run {
    /// What the per-iteration breakdown needs of this run.
    pub(super) fn profiled(&self) -> Profiled<'_> {
        Profiled {
            solver: self.solver,
            steps: self.last.steps,
            wall: self.last.wall,
            profile: self.profile,
        }
    }
}

/// Prints Euler's time to `TARGETS[k]` over the fastest other solver's (a lower bound when capped).
fn ratio(problem: &str, runs: &[Run], k: usize) {
    let Some(euler) = runs.iter().find(|r| r.solver == "overdamped_euler") else {
        return;
    };
    let others = runs.iter().filter(|r| r.solver != "overdamped_euler");
    let fastest = others
        .filter_map(|r| r.reached[k].as_ref().map(|c| (c.wall, r.solver)))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    let Some((best, name)) = fastest else {
        return println!("{problem}: no solver reached {:.0e}", TARGETS[k]);
    };
    let (euler, bound) = match &euler.reached[k] {
        Some(c) => (c.wall, ""),
        None => (euler.last.wall, " (at least: Euler was capped)"),
    };
    println!(
        "{problem}: time to {:.0e}: overdamped_euler {euler:.2} s / {name} {best:.3} s = {:.0}×{bound}",
        TARGETS[k],
        euler / best
    );
}

pub fn relax(options: &BenchOptions) -> Result<ExitCode, EpivmError> {
    if options.second_order {
        super::bench_second_order::second_order(options)?;
        return Ok(ExitCode::SUCCESS);
    }
    if options.plot_only {
        let (csv, png) = (
            options.out().join("relax.csv"),
            options.out().join("relax.png"),
        );
        super::bench_relax_plot::plot(&csv, &png)?;
        println!("-> {} (from {})", png.display(), csv.display());
        return Ok(ExitCode::SUCCESS);
    }
    let mut csv = vec!["problem,cells,solver,target_force,converged,reached_force,steps,gradient_evaluations,wall_seconds,energy,relative_energy_error,asphericity,asphericity_error,note".to_owned()];
    let mut profile_csv = vec![super::bench_relax_profile::HEADER.to_owned()];
    let load = super::bench::load_average();
    let (shell, (nx, ny)) = if options.quick {
        (5, (10, 10))
    } else {
        (12, (27, 31))
    };
    let name = format!("shell_{shell}_0");
    compare(
        &name,
        &|s| shell_scene(shell, 1.0, s),
        true,
        options,
        &mut csv,
        &mut profile_csv,
    )?;
    let name = format!("plate_{nx}_{ny}");
    let plate = |s: &str| plate_scene(nx, ny, s);
    if !options.no_plate {
        compare(&name, &plate, false, options, &mut csv, &mut profile_csv)?;
    }
    if options.large {
        super::bench_relax_sizes::large(options, &mut profile_csv)?;
    }
    if options.scaling {
        super::bench_relax_sizes::scaling(options)?;
    }
    let after = super::bench::load_average();
    println!("load average before/after: {load:.2} / {after:.2}");
    write_csv(&options.out(), "relax_profile.csv", &profile_csv)?;
    let path = write_csv(&options.out(), "relax.csv", &csv)?;
    // The PNG is drawn from the CSV just written: `--plot-only` redraws it the same way.
    let png = options.out().join("relax.png");
    super::bench_relax_plot::plot(&path, &png)?;
    println!("-> {}, {}", path.display(), png.display());
    Ok(ExitCode::SUCCESS)
}

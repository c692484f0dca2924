//! `epivm bench reindex`: what the run pays after a topology event (dense index rebuilt and
//! checked, positions carried over, every force and constraint set up again, constraints
//! restored, solver reset: [`Lifecycle::reindex`]) against one solver iteration on the same
//! (12,0) shell; the target is a re-index cheaper than 20 iterations.
//!
//! The re-index drops the Gram assembly plan and symbolic factorisation, so the restore pays for
//! new ones as after a real event (whose constraint pattern is another).
//!
//! Each solver's iterations are timed one by one from the generated shell (not yet relaxed, as
//! in a run), the re-index and its parts right after; medians of the samples are reported.

use std::process::ExitCode;
use std::time::Instant;

use epivm_core::error::EpivmError;
use epivm_core::lifecycle::{Lifecycle, Run};
use epivm_core::mesh::validate;
use epivm_core::prelude::*;
use epivm_core::registry;
use epivm_core::simulation::Simulation;

use super::bench::{build, shell_scene, write_csv, BenchOptions};
use super::bench_kernels::medians;

/// Seconds of `f`, once.
fn seconds<T>(f: impl FnOnce() -> T) -> (f64, T) {
    let clock = Instant::now();
    let value = f();
    (clock.elapsed().as_secs_f64(), value)
}

/// The medians of one solver's run: [iteration, re-index, index + check, set-up, restore, reset].
fn measure(h: i64, solver_name: &str, samples: usize) -> Result<[f64; 6], EpivmError> {
    let mut simulation: Simulation =
        build(&shell_scene(h, 1.0, &format!("(name: \"{solver_name}\")")))?;
    let field = Params::empty("solver.params");
    let mut solver = registry::build::<dyn Solver>(solver_name, &field, "solver.name")?;
    let Simulation {
        population,
        system,
        state,
        ..
    } = &mut simulation;
    solver.initialize(system, state)?;
    let mut lifecycle = Lifecycle::new(&system.index, &state.positions);
    let mut times: Vec<Vec<f64>> = (0..6).map(|_| Vec::with_capacity(samples)).collect();
    for _ in 0..samples {
        let (t, report) = seconds(|| solver.step(system, state));
        report?;
        state.step += 1;
        times[0].push(t);
    }
    let changes = Changes {
        topology: true,
        ..Changes::none()
    };
    for _ in 0..samples {
        let run = Run {
            population: &mut *population,
            system: &mut *system,
            state: &mut *state,
            solver: solver.as_mut(),
        };
        let (t, report) = seconds(|| lifecycle.reindex(run));
        report?;
        times[1].push(t);
        // The parts, one after another on the same state.
        let (t, index) = seconds(|| {
            let index = MeshIndex::build(&population.mesh);
            let x = index.gather_positions(&population.mesh);
            validate(&index, &x).map(|()| index)
        });
        system.set_index(index?);
        times[2].push(t);
        let x = state.positions.clone();
        let (t, setup) = seconds(|| system.setup(population, &x));
        setup?;
        times[3].push(t);
        let (t, restored) = seconds(|| system.restore(&mut state.positions, state.step));
        restored?;
        times[4].push(t);
        let (t, reset) = seconds(|| solver.reset(system, state, &changes));
        reset?;
        times[5].push(t);
    }
    let m = medians(&mut times);
    Ok([m[0], m[1], m[2], m[3], m[4], m[5]])
}

/// Runs the benchmark, prints the table and writes `reindex.csv`.
pub fn reindex(options: &BenchOptions) -> Result<ExitCode, EpivmError> {
    let (h, samples) = if options.quick { (3, 3) } else { (12, 15) };
    let mut lines = vec![
        "solver,h,iteration_s,reindex_s,index_and_check_s,setup_s,restore_s,solver_reset_s,reindex_per_iteration".to_owned(),
    ];
    println!("(h,0) = ({h},0), medians of {samples}: re-index = index + check + set-up + restore + solver reset");
    for solver in ["lbfgs", "overdamped_euler", "fire", "newton"] {
        let [step, reindex, index, setup, restore, reset] = measure(h, solver, samples)?;
        let ratio = reindex / step;
        println!(
            "{solver:>17}: iteration {:8.3} ms, re-index {:8.3} ms ({:.3} index+check, {:.3} set-up, {:.3} restore, {:.3} reset) = {ratio:.2} iterations",
            step * 1e3, reindex * 1e3, index * 1e3, setup * 1e3, restore * 1e3, reset * 1e3
        );
        lines.push(format!("{solver},{h},{step:.6e},{reindex:.6e},{index:.6e},{setup:.6e},{restore:.6e},{reset:.6e},{ratio:.4}"));
    }
    let path = write_csv(&options.out(), "reindex.csv", &lines)?;
    println!("wrote {}", path.display());
    Ok(ExitCode::SUCCESS)
}

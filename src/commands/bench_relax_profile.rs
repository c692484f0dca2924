//! The per-iteration breakdown of `epivm bench relax`: where each solver's iterations spend
//! their time, from the system's instrumented timers ([`epivm_core::profile::Profile`]), against
//! the kernel call (energy + gradient + constraint rows) timed on the same problem in the same run.

use epivm_core::error::EpivmError;
use epivm_core::profile::Profile;

use super::bench::build;
use super::bench_kernels::{kernel, medians, sample_seconds};

/// Consecutive kernel calls per sample block (as a solver's steps follow each other).
const BLOCK: usize = 16;

/// The median wall time of one kernel call on the problem `text` builds (2-thread pool, the
/// process's global one, as the solvers run).
pub fn kernel_seconds(text: &str, budget: f64) -> Result<f64, EpivmError> {
    let mut simulation = build(text)?;
    let x = simulation.state.positions.clone();
    let mut times = vec![Vec::new()];
    sample_seconds(budget, BLOCK, &mut times, |_| {
        kernel(&mut simulation.system, &x);
    });
    Ok(medians(&mut times)[0])
}

/// One solver's run on one problem, as the breakdown needs it.
pub struct Profiled<'a> {
    /// The solver's name.
    pub solver: &'a str,
    /// Its iterations (accepted steps).
    pub steps: usize,
    /// Wall time of its steps (and the initial evaluation).
    pub wall: f64,
    /// The timers over the same steps.
    pub profile: Profile,
}

/// CSV header of `relax_profile.csv`.
pub const HEADER: &str = "problem,solver,steps,wall_seconds,kernel_ms,iteration_ms,iteration_over_kernel,evaluate_ms,projection_ms,restore_ms,line_search_ms,other_ms,gradients_per_iteration,rows_per_iteration,factorizations_per_iteration,energies_per_iteration,residual_evaluations_per_iteration,kernel_in_run_ms,iteration_over_kernel_in_run,rows_ms,factorization_ms,residuals_ms,cg_solves_per_iteration,cg_iterations_per_solve,cg_solve_ms,assembly_ms";

/// Seconds per call of a timer (0 without calls).
fn per_call(t: &epivm_core::profile::Timer) -> f64 {
    if t.calls == 0 {
        0.0
    } else {
        t.seconds / t.calls as f64
    }
}

/// Prints the table of ms per iteration by part and appends its CSV lines. Two kernel costs:
/// `kernel`, timed on its own after the runs, and the kernel in the run (one `evaluate` plus one
/// row evaluation, at their mean cost during the run: the same load as the iterations).
pub fn print(problem: &str, kernel: f64, runs: &[Profiled], csv: &mut Vec<String>) {
    println!(
        "{problem}: per iteration [ms] (kernel call = energy + gradient + constraint rows: {:.3} ms timed alone; \"in run\": at its cost during the run)",
        kernel * 1e3
    );
    println!("solver            steps  iteration  ×kernel  kernel in run  ×in run | evaluate  projection  restore  line search  other | rows  factorisation  residuals [ms each] | gradients  rows  factorisations  energies  residuals [per iteration] | CG solves/it  CG its/solve  ms/solve  assembly [ms each]");
    for run in runs {
        let n = run.steps.max(1) as f64;
        let p = &run.profile;
        let per = |s: f64| s / n * 1e3;
        let parts = [p.evaluate, p.project, p.restore, p.energy];
        let timed: f64 = parts.iter().map(|t| t.seconds).sum();
        let iteration = per(run.wall);
        let other = per(run.wall - timed);
        let ratio = iteration / (kernel * 1e3);
        let in_run = (per_call(&p.evaluate) + per_call(&p.rows)) * 1e3;
        let ratio_in_run = iteration / in_run;
        let count = |c: usize| c as f64 / n;
        let each = |t: &epivm_core::profile::Timer| per_call(t) * 1e3;
        let solves = p.cg_solves.calls.max(1) as f64;
        let cg_per_solve = p.cg_iterations as f64 / solves;
        println!(
            "{:<17} {:>5} {iteration:>10.3} {ratio:>8.2} {in_run:>14.3} {ratio_in_run:>8.2} | {:>8.3} {:>11.3} {:>8.3} {:>12.3} {other:>6.3} | {:>5.3} {:>14.3} {:>10.3} | {:>9.2} {:>5.2} {:>15.2} {:>9.2} {:>10.2} | {:>12.2} {:>13.2} {:>8.3} {:>8.3}",
            run.solver,
            run.steps,
            per(p.evaluate.seconds),
            per(p.project.seconds),
            per(p.restore.seconds),
            per(p.energy.seconds),
            each(&p.rows),
            each(&p.factorize),
            each(&p.residuals),
            count(p.evaluate.calls),
            count(p.rows.calls),
            count(p.factorize.calls),
            count(p.energy.calls),
            count(p.residuals.calls),
            count(p.cg_solves.calls),
            cg_per_solve,
            each(&p.cg_solves),
            each(&p.assemble),
        );
        csv.push(format!(
            "{problem},{},{},{:.4},{:.4},{iteration:.4},{ratio:.3},{:.4},{:.4},{:.4},{:.4},{other:.4},{:.3},{:.3},{:.3},{:.3},{:.3},{in_run:.4},{ratio_in_run:.3},{:.4},{:.4},{:.4},{:.3},{cg_per_solve:.3},{:.4},{:.4}",
            run.solver,
            run.steps,
            run.wall,
            kernel * 1e3,
            per(p.evaluate.seconds),
            per(p.project.seconds),
            per(p.restore.seconds),
            per(p.energy.seconds),
            count(p.evaluate.calls),
            count(p.rows.calls),
            count(p.factorize.calls),
            count(p.energy.calls),
            count(p.residuals.calls),
            each(&p.rows),
            each(&p.factorize),
            each(&p.residuals),
            count(p.cg_solves.calls),
            each(&p.cg_solves),
            each(&p.assemble),
        ));
    }
}

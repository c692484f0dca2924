//! `epivm sweep SWEEP [--jobs N] [--shard I/N | --merge | --slurm]`: expand a sweep file into
//! scenes and run them (resumable), one shard of them, merge the shards, or write the Slurm
//! array job that runs the shards on a cluster.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use epivm_core::error::EpivmError;

use crate::sweep::slurm::{write_scripts, SlurmOptions, SweepJob};
use crate::sweep::{load, merge, run_shard, PointResult, Shard};

/// Options of `epivm sweep`.
#[derive(clap::Args)]
pub struct SweepArgs {
    /// Sweep file (RON).
    pub sweep: PathBuf,
    /// Points run at a time (default: all cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Output folder (overrides the sweep's `output`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Run only shard I of N (0 <= I < N; points at grid positions p with p mod N = I); its
    /// rows go to OUT/shards/shard_I_of_N.csv. Shards may run at once on a shared folder.
    #[arg(long, value_name = "I/N", value_parser = Shard::parse, conflicts_with_all = ["merge", "slurm"])]
    pub shard: Option<Shard>,
    /// Collect the finished points of all shards into OUT/sweep.csv (runs nothing).
    #[arg(long, conflicts_with = "slurm")]
    pub merge: bool,
    /// Write a Slurm array job (OUT/slurm/sweep.sbatch, merge.sbatch, submit.sh) instead of
    /// running: one task per shard, then the merge.
    #[arg(long)]
    pub slurm: bool,
    /// --slurm: number of shards (array tasks).
    #[arg(long, default_value_t = 4, requires = "slurm")]
    pub shards: usize,
    /// --slurm: CPUs per task (the points a task runs at once).
    #[arg(long, default_value_t = 1, requires = "slurm")]
    pub cpus_per_task: usize,
    /// --slurm: wall time per task, in Slurm's format.
    #[arg(long, default_value = "04:00:00", requires = "slurm")]
    pub time: String,
    /// --slurm: memory per task.
    #[arg(long, default_value = "4G", requires = "slurm")]
    pub mem: String,
    /// --slurm: partition to submit to.
    #[arg(long, requires = "slurm")]
    pub partition: Option<String>,
}

fn absolute(path: &Path) -> Result<PathBuf, EpivmError> {
    std::path::absolute(path).map_err(|e| EpivmError::io(path, e))
}

/// Runs `epivm sweep`.
pub fn sweep(args: SweepArgs) -> Result<ExitCode, EpivmError> {
    let (file, points) = load(&args.sweep)?;
    let output = args.out.clone().unwrap_or(file.output.clone());
    if args.slurm {
        return slurm(&args, &file.name, &output, points.len());
    }
    let jobs = args.jobs.unwrap_or_else(rayon::current_num_threads);
    let (results, csv) = if args.merge {
        (merge(points, &output)?, output.join("sweep.csv"))
    } else {
        let results = run_shard(points, &output, jobs, !args.quiet, args.shard)?;
        let csv = match args.shard {
            Some(s) => output.join("shards").join(s.csv_name()),
            None => output.join("sweep.csv"),
        };
        (results, csv)
    };
    report(&file.name, &results, &csv)
}

fn report(name: &str, results: &[PointResult], csv: &Path) -> Result<ExitCode, EpivmError> {
    let failed = results.iter().filter(|r| r.error.is_some()).count();
    println!(
        "{name}: {} points, {failed} failed -> {}",
        results.len(),
        csv.display()
    );
    for r in results.iter().filter(|r| r.error.is_some()) {
        eprintln!(
            "error: point {}: {}",
            r.point.id(),
            r.error.as_deref().unwrap_or_default()
        );
    }
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

fn slurm(
    args: &SweepArgs,
    name: &str,
    output: &Path,
    points: usize,
) -> Result<ExitCode, EpivmError> {
    if args.shards == 0 || args.cpus_per_task == 0 {
        let field = if args.shards == 0 {
            "--shards"
        } else {
            "--cpus-per-task"
        };
        return Err(epivm_core::error::ConfigError::new(field, "must be at least 1").into());
    }
    let options = SlurmOptions {
        shards: args.shards.min(points.max(1)),
        cpus_per_task: args.cpus_per_task,
        time: args.time.clone(),
        mem: args.mem.clone(),
        partition: args.partition.clone(),
    };
    let epivm = std::env::current_exe().map_err(|e| EpivmError::io("epivm", e))?;
    let (sweep, out) = (absolute(&args.sweep)?, absolute(output)?);
    let job = SweepJob {
        epivm: &epivm,
        sweep: &sweep,
        out: &out,
        name,
    };
    let files = write_scripts(&job, &options).map_err(|e| EpivmError::io(out.join("slurm"), e))?;
    println!(
        "{name}: {points} points in {} shards; submit with\n  {}\n(array: {}, merge: {})",
        options.shards,
        files.submit.display(),
        files.array.display(),
        files.merge.display()
    );
    Ok(ExitCode::SUCCESS)
}

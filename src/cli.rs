//! The `epivm` command line, reusable by a binary that links plugins of its own:
//!
//! ```ignore
//! use my_plugins as _; // links the crate, so its registrations are kept
//! fn main() -> std::process::ExitCode {
//!     epivm::cli::main()
//! }
//! ```
//!
//! Every subcommand, flag, exit code (0 ok, 1 not converged or failed checks where a command
//! says so, 2 bad input, 3 diverged) and the progress bar are those of `epivm`; `epivm plugins`
//! lists the plugins of every crate linked into the binary.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::commands;

#[derive(Parser)]
#[command(
    name = "epivm",
    version,
    about = "Three-dimensional vertex model of epithelia"
)]
struct Cli {
    /// Worker threads of run, sweep, reproduce and bench (default: all cores; results do not
    /// depend on it). plugins, theory and scene-help compute nothing in parallel: no effect there.
    #[arg(long, global = true)]
    threads: Option<usize>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene and write its output (VTK frames, summary.json).
    Run(commands::run::RunArgs),
    /// Validate a scene (parse, build every component, check the mesh) without running it.
    Check(commands::check::CheckArgs),
    /// List the registered plugins with their parameters.
    Plugins(commands::plugins::PluginsArgs),
    /// Print the continuum theory (moduli, bending constants, thresholds) for given tensions.
    Theory(commands::theory::TheoryArgs),
    /// Benchmarks: kernel throughput (1 and 2 threads) and solver speed against accuracy.
    Bench(commands::bench::BenchArgs),
    /// Reproduce a figure of the paper (sweep, CSV, PNG plots, table against the theory).
    Reproduce(commands::reproduce::ReproduceArgs),
    /// Run a parameter sweep (resumable, parallel) and write sweep.csv.
    Sweep(commands::sweep::SweepArgs),
    /// Every field a scene may write (type, default, meaning); components' params: `plugins`.
    SceneHelp(commands::scene_help::SceneHelpArgs),
}

/// Most worker threads accepted: far above any core count epivm runs on, far below the 10⁵ that
/// made `check` spend a minute spawning threads.
const MAX_THREADS: usize = 1024;

/// A closed pipe ends the process quietly, as it does `cat` or `grep`: Rust ignores SIGPIPE, so
/// `epivm sweep … | head -0` panicked in `println!` ("failed printing to stdout").
fn die_quietly_on_a_closed_pipe() {
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of one signal at the start of `main`, before any
    // thread exists; no handler is installed.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// The arguments with `help ... --help` read as `... --help`: clap's `help` subcommand takes no
/// flags, so `epivm help --help` was an error.
fn arguments() -> Vec<std::ffi::OsString> {
    let mut args: Vec<_> = std::env::args_os().collect();
    let asks_help = args.iter().skip(2).any(|a| a == "--help" || a == "-h");
    if args.get(1).is_some_and(|a| a == "help") && asks_help {
        args.remove(1);
    }
    args
}

/// Stack of each rayon worker: 8 MiB, the main thread's on Linux, since commands run on a worker.
const WORKER_STACK_BYTES: usize = 8 << 20;

/// Runs the command line of the process (`std::env::args`) and returns its exit code.
pub fn main() -> ExitCode {
    die_quietly_on_a_closed_pipe();
    let cli = Cli::parse_from(arguments());
    // The pool's workers get the main thread's stack size: the command runs on one of them.
    let mut pool = rayon::ThreadPoolBuilder::new().stack_size(WORKER_STACK_BYTES);
    if let Some(threads) = cli.threads {
        if threads == 0 || threads > MAX_THREADS {
            eprintln!("error: --threads: must be between 1 and {MAX_THREADS}, got {threads}");
            return ExitCode::from(2);
        }
        pool = pool.num_threads(threads);
    }
    if let Err(e) = pool.build_global() {
        eprintln!("error: the thread pool: {e}");
        return ExitCode::from(2);
    }
    // The command runs on a worker of the pool, not on the main thread: a parallel region then
    // starts from inside the pool (its caller works on its own chunks while the others steal)
    // instead of queueing a job, blocking the main thread and waking it when the pool is done.
    let result = rayon::scope(|_| match cli.command {
        Command::Run(args) => commands::run::run(args),
        Command::Check(args) => commands::check::check(args),
        Command::Plugins(args) => commands::plugins::plugins(args),
        Command::Theory(args) => commands::theory::theory(args),
        Command::Bench(args) => commands::bench::bench(args),
        Command::Reproduce(args) => commands::reproduce::reproduce(args),
        Command::Sweep(args) => commands::sweep::sweep(args),
        Command::SceneHelp(args) => commands::scene_help::scene_help(args),
    });
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

//! `epivm bench kernels|relax|reindex [--quick] [--out DIR]`: the kernel benchmark (see
//! [`super::bench_kernels`]) and the relaxation benchmark (every solver to several force
//! tolerances; see [`super::bench_relax`]), with the helpers both share.
//! Both print a table and write CSV (and the relaxation a PNG) under `--out` (`docs/bench`, the
//! committed measurements; `output/bench_quick` with `--quick`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use epivm_core::error::EpivmError;
use epivm_core::scene::Scene;
use epivm_core::simulation::Simulation;

#[derive(clap::Args)]
pub struct BenchArgs {
    #[command(subcommand)]
    pub what: BenchWhat,
}

#[derive(clap::Subcommand)]
pub enum BenchWhat {
    /// Energy + gradient + volume rows per shell size, 1 and 2 threads (kernels.csv).
    Kernels(BenchOptions),
    /// Every solver to max force 1e-4, 1e-6, 1e-8 on a shell and a plate (relax.csv, relax.png).
    Relax(BenchOptions),
    /// The re-index after a topology event against one solver iteration, (12,0) shell (reindex.csv).
    Reindex(BenchOptions),
}

#[derive(clap::Args)]
pub struct BenchOptions {
    /// Smaller problems and fewer repetitions (a smoke test, not a measurement).
    #[arg(long)]
    pub quick: bool,
    /// Folder for the CSV and PNG files (default: docs/bench, the committed measurements; with
    /// --quick, output/bench_quick, so a smoke test never overwrites them).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// relax: cap on each run's wall time (Euler's runs are the ones that hit it).
    #[arg(long, default_value_t = 600.0)]
    pub max_seconds: f64,
    /// relax: also compare Euler, L-BFGS (plain and Laplacian-preconditioned) and Newton on the (23,0) shell (to max force 1e-4, 1e-6, 1e-7).
    #[arg(long)]
    pub large: bool,
    /// relax: also time L-BFGS (and lbfgs_laplacian, Newton) to 1e-6 and 1e-7 on (5,0), (8,0), (12,0), (16,0), (23,0).
    #[arg(long)]
    pub scaling: bool,
    /// relax: only the second-order comparison (sparse_newton, newton, lbfgs on the (27,31)
    /// plate, (12,0) and (23,0); medians of --repeats runs; second_order.csv).
    #[arg(long)]
    pub second_order: bool,
    /// relax --second-order: runs per solver and problem (the medians' sample).
    #[arg(long, default_value_t = 3)]
    pub repeats: usize,
    /// relax: redraw relax.png from the folder's relax.csv (no benchmark run).
    #[arg(long)]
    pub plot_only: bool,
    /// relax: only these solvers besides the L-BFGS reference (comma-separated; default all).
    #[arg(long, value_delimiter = ',')]
    pub solvers: Vec<String>,
    /// relax: leave out the (27,31) plate.
    #[arg(long)]
    pub no_plate: bool,
    /// relax: also the (32,0) shell (10 242 cells) in --large and --scaling.
    #[arg(long)]
    pub huge: bool,
}

impl BenchOptions {
    /// Whether `bench relax` runs `solver` (`--solvers`, empty: every one).
    pub fn runs_solver(&self, solver: &str) -> bool {
        self.solvers.is_empty() || self.solvers.iter().any(|s| s == solver)
    }

    /// The output folder: `--out`, else `docs/bench` for a measurement and
    /// `output/bench_quick` for a `--quick` smoke test.
    pub fn out(&self) -> PathBuf {
        self.out.clone().unwrap_or_else(|| {
            PathBuf::from(if self.quick {
                "output/bench_quick"
            } else {
                "docs/bench"
            })
        })
    }
}

pub fn bench(args: BenchArgs) -> Result<ExitCode, EpivmError> {
    match args.what {
        BenchWhat::Kernels(o) => super::bench_kernels::kernels(&o),
        BenchWhat::Relax(o) => super::bench_relax::relax(&o),
        BenchWhat::Reindex(o) => super::bench_reindex::reindex(&o),
    }
}

/// The RON text of a shell scene at Γa = Γb = `gamma` relaxed by `solver` (a RON component).
pub fn shell_scene(h: i64, gamma: f64, solver: &str) -> String {
    format!(
        r#"Scene(name: "shell_{h}_0", seed: 1,
    generator: (name: "caspar_klug", params: (h: {h}, k: 0, gamma_apical: {gamma}, gamma_basal: {gamma})),
    forces: [(name: "surface_tension")], constraints: [(name: "volume_constraint")],
    solver: {solver})"#
    )
}

/// Builds a scene and restores its constraints: the system and the positions on the manifold.
pub fn build(text: &str) -> Result<Simulation, EpivmError> {
    let mut simulation = Simulation::build(Scene::from_ron(text, "bench")?)?;
    let (system, state) = (&mut simulation.system, &mut simulation.state);
    system.restore(&mut state.positions, 0)?;
    Ok(simulation)
}

/// The 1-minute load average (other processes compete for the cores on a shared machine).
pub fn load_average() -> f64 {
    let text = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    let first = text.split_whitespace().next().and_then(|v| v.parse().ok());
    first.unwrap_or(f64::NAN)
}

/// Least-squares slope of ln y against ln x.
pub fn log_slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = points.iter().map(|p| (p.0.ln(), p.1.ln())).unzip();
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx).powi(2)).sum();
    sxy / sxx
}

/// Writes `lines` (header first) to `dir/name`.
pub fn write_csv(dir: &Path, name: &str, lines: &[String]) -> Result<PathBuf, EpivmError> {
    std::fs::create_dir_all(dir).map_err(|e| EpivmError::io(dir, e))?;
    let path = dir.join(name);
    std::fs::write(&path, lines.join("\n") + "\n").map_err(|e| EpivmError::io(&path, e))?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_slope_of_a_power_law_is_its_exponent() {
        let points: Vec<(f64, f64)> = [10.0, 100.0, 1000.0]
            .iter()
            .map(|&x: &f64| (x, 3.0 * x.powf(1.25)))
            .collect();
        assert!((log_slope(&points) - 1.25).abs() < 1e-12);
    }

    /// Regression (issue 16): `bench kernels --quick` overwrote the committed docs/bench/kernels.csv.
    #[test]
    fn quick_runs_write_elsewhere_than_the_committed_measurements() {
        let options = |quick, out: Option<&str>| BenchOptions {
            quick,
            out: out.map(PathBuf::from),
            max_seconds: 600.0,
            large: false,
            scaling: false,
            second_order: false,
            repeats: 3,
            plot_only: false,
            solvers: Vec::new(),
            no_plate: false,
            huge: false,
        };
        assert_eq!(options(false, None).out(), PathBuf::from("docs/bench"));
        assert_eq!(
            options(true, None).out(),
            PathBuf::from("output/bench_quick")
        );
        assert_eq!(options(true, Some("x")).out(), PathBuf::from("x"));
    }
}

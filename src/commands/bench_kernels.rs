//! `epivm bench kernels`: energy + gradient + volume-constraint rows (what one solver step needs)
//! on Caspar–Klug shells, timed with 1 and 2 threads.
//!
//! The machine is shared, so every size is sampled in several passes spread over the run (a
//! burst of load then touches all sizes a little instead of one size entirely), the two pools
//! alternate within each pass, and medians are reported. Two timings: strictly alternating
//! calls (the 2-thread pool's worker has gone to sleep at each call) and blocks of calls back
//! to back, as a solver's steps follow one another.

use std::hint::black_box;
use std::process::ExitCode;
use std::time::Instant;

use epivm_core::error::EpivmError;
use epivm_core::prelude::*;

use super::bench::{build, load_average, log_slope, shell_scene, write_csv, BenchOptions};

/// Consecutive calls per pool in the back-to-back timing.
const BACK_TO_BACK: usize = 16;
/// Passes over all sizes; each size's samples come from all of them.
const PASSES: usize = 5;

/// One kernel call: what every solver step evaluates at least once.
pub fn kernel(system: &mut System, x: &[Vector3<f64>]) -> f64 {
    let eval = system.evaluate(x);
    let (rows, _) = system.constraint_rows(x);
    black_box(&eval.gradient);
    eval.energy + rows.residuals.iter().sum::<f64>()
}

/// Floating-point operations of one kernel call, counted from the kernels' source: the area and
/// its gradient cost ≈ 74 per face vertex (62 per fan triangle, the centroid's share, the
/// tension and the scatter), a face's volume term and its gradient ≈ 57 per face vertex.
pub fn kernel_flops(index: &MeshIndex) -> f64 {
    let area: usize = (0..index.face_count())
        .map(|f| index.face_vertices(f).len())
        .sum();
    let volume: usize = (0..index.cell_count())
        .flat_map(|c| {
            index
                .cell_faces(c)
                .map(|(f, _)| index.face_vertices(f).len())
        })
        .sum();
    74.0 * area as f64 + 57.0 * volume as f64
}

/// Appends to `times[k]` the seconds of calls `f(k)` for each variant k, timed alternately (load
/// on a shared machine hits all alike) over rounds filling about `budget` seconds (at least 3),
/// after one warm-up call each. Each round calls every variant `block` times back to back and times each
/// call: `block = 1` strictly alternates, a larger block measures calls that follow one another
/// as a solver's do (a thread pool's workers are still awake at the next call).
pub fn sample_seconds(budget: f64, block: usize, times: &mut [Vec<f64>], mut f: impl FnMut(usize)) {
    let (block, variants) = (block.max(1), times.len());
    let start = Instant::now();
    for k in 0..variants {
        f(k);
    }
    let round = start.elapsed().as_secs_f64().max(1e-9) * block as f64;
    let rounds = ((budget / round) as usize).clamp(3, 20_000);
    for _ in 0..rounds {
        for (k, t) in times.iter_mut().enumerate() {
            for _ in 0..block {
                let clock = Instant::now();
                f(k);
                t.push(clock.elapsed().as_secs_f64());
            }
        }
    }
}

/// The median of each variant's samples.
pub fn medians(times: &mut [Vec<f64>]) -> Vec<f64> {
    times
        .iter_mut()
        .map(|t| {
            t.sort_by(f64::total_cmp);
            t[t.len() / 2]
        })
        .collect()
}

/// The pools' samples of one shell: strictly alternating calls and back-to-back blocks.
struct Samples {
    alternating: Vec<Vec<f64>>,
    back_to_back: Vec<Vec<f64>>,
}

pub fn kernels(options: &BenchOptions) -> Result<ExitCode, EpivmError> {
    let sizes: &[i64] = if options.quick {
        &[5, 8, 12]
    } else {
        &[5, 8, 12, 16, 23]
    };
    // Seconds per size, mode and pass.
    let budget = if options.quick { 0.05 } else { 0.3 };
    let pools: Vec<(usize, rayon::ThreadPool)> = [1, 2]
        .into_iter()
        .map(|n| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(n).build();
            pool.map(|p| (n, p)).map_err(|e| EpivmError::io("rayon", e))
        })
        .collect::<Result<_, _>>()?;
    let mut shells = Vec::new();
    for &h in sizes {
        let simulation = build(&shell_scene(h, 1.0, "(name: \"lbfgs\")"))?;
        let x = simulation.state.positions.clone();
        let empty = || vec![Vec::new(); pools.len()];
        let samples = Samples {
            alternating: empty(),
            back_to_back: empty(),
        };
        shells.push((h, simulation, x, samples));
    }
    let load = load_average();
    for _ in 0..PASSES {
        for (_, simulation, x, samples) in &mut shells {
            let system = &mut simulation.system;
            let mut call = |k: usize| {
                pools[k].1.install(|| black_box(kernel(system, x)));
            };
            sample_seconds(budget, 1, &mut samples.alternating, &mut call);
            sample_seconds(budget, BACK_TO_BACK, &mut samples.back_to_back, &mut call);
        }
    }
    let mut csv = vec!["shell,cells,vertices,faces,threads,repetitions,median_seconds,cells_per_second,speedup,flops_per_cell,gflops,median_seconds_back_to_back,speedup_back_to_back".to_owned()];
    let mut times: Vec<Vec<(f64, f64)>> = vec![Vec::new(); pools.len()];
    println!(
        "shell     cells  threads     median    cells/s  speed-up  GFLOP/s  back-to-back  speed-up"
    );
    for (h, simulation, _, samples) in &mut shells {
        let index = &simulation.system.index;
        let cells = index.cell_count();
        let flops = kernel_flops(index) / cells as f64;
        let reps = samples.alternating[0].len();
        let alternating = medians(&mut samples.alternating);
        let back_to_back = medians(&mut samples.back_to_back);
        for (k, (threads, _)) in pools.iter().enumerate() {
            let median = alternating[k];
            let rate = cells as f64 / median;
            let (speedup, gflops) = (alternating[0] / median, rate * flops * 1e-9);
            let warm_speedup = back_to_back[0] / back_to_back[k];
            times[k].push((cells as f64, median));
            println!(
                "({h:>2},0) {cells:>7} {threads:>8} {:>8.3} ms {rate:>10.0} {speedup:>9.2} {gflops:>8.2} {:>10.3} ms {warm_speedup:>9.2}",
                median * 1e3,
                back_to_back[k] * 1e3
            );
            csv.push(format!(
                "\"({h},0)\",{cells},{},{},{threads},{reps},{median:.6e},{rate:.1},{speedup:.3},{flops:.0},{gflops:.3},{:.6e},{warm_speedup:.3}",
                index.vertex_count(),
                index.face_count(),
                back_to_back[k]
            ));
        }
    }
    for (k, (threads, _)) in pools.iter().enumerate() {
        let slope = log_slope(&times[k]);
        println!("{threads} thread(s): kernel time grows like cells^{slope:.3}");
    }
    println!(
        "load average before/after: {load:.2} / {:.2}",
        load_average()
    );
    let path = write_csv(&options.out(), "kernels.csv", &csv)?;
    println!("-> {}", path.display());
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_small_shell_kernel_is_finite_and_counts_one_gradient_per_call() {
        let mut simulation = build(&shell_scene(2, 1.0, "(name: \"lbfgs\")")).unwrap();
        let x = simulation.state.positions.clone();
        let before = simulation.system.gradient_evaluations;
        assert!(kernel(&mut simulation.system, &x).is_finite());
        assert_eq!(simulation.system.gradient_evaluations, before + 1);
        // A (2,0) shell: 42 cells, mostly hexagonal prisms of 8 faces: a few thousand flops each.
        let per_cell = kernel_flops(&simulation.system.index) / 42.0;
        assert!((2000.0..6000.0).contains(&per_cell), "{per_cell}");
    }

    #[test]
    fn samples_alternate_variants_and_block_repeats_calls() {
        let mut calls = Vec::new();
        let mut times = vec![Vec::new(); 2];
        sample_seconds(0.0, 3, &mut times, |k| calls.push(k));
        // One warm-up call each, then at least 3 rounds of 3 calls per variant, in blocks.
        assert_eq!(&calls[..8], &[0, 1, 0, 0, 0, 1, 1, 1]);
        assert_eq!(times[0].len(), times[1].len());
        assert_eq!(times[0].len() % 3, 0);
        assert!(medians(&mut times).iter().all(|t| *t >= 0.0));
    }
}

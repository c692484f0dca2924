//! Soak: 10⁴ T1 transitions on random eligible edges (seeded) of a (20, 20) plate and of an
//! (8, 0) shell, with relaxation steps on the re-indexed system after every round of T1s. The
//! mesh stays valid (the region of every T1 is checked in debug builds, the whole mesh here
//! after every round), every volume is at its target to 1e-10 after every relaxation, nothing
//! panics, and the run is bitwise identical on 1 and 2 threads.
//!
//! As in Chaste's `ReMesh`, the T1s of one round are the swaps found between two solver steps:
//! up to `ROUND` of them on random eligible edges whose cells no earlier T1 of the round touched
//! (so each new edge is placed on relaxed geometry), then one re-index and the relaxation steps.
//! This keeps the cost per T1 to a fraction of a re-index, so the soak fits a CI test. Eligible:
//! interior edges whose T1 keeps every cell between 4 and 8 sides ([`balanced_edges`]); the T1
//! itself may still refuse one (a new edge that would fold a face), which is counted.

mod t1_support;

use std::time::Instant;

use epivm_core::mesh::{t1_transition, validate, CellHandle, Mesh, T1Lengths, VertexHandle};
use epivm_core::prelude::*;
use epivm_core::rng::SplitMix64;
use t1_support::*;

const T1S: usize = 10_000;
/// Most T1s per round (on disjoint cells).
const ROUND: usize = 50;
/// Relaxation steps after each round (forward Euler on the projected force, then restore).
const RELAXATION_STEPS: usize = 2;
const DT: f64 = 0.05;

struct Soak {
    performed: usize,
    refused: usize,
    rounds: usize,
    max_volume_error: f64,
    position_bits: Vec<[u64; 3]>,
    seconds: f64,
    t1_seconds: f64,
}

/// Re-indexes, restores the volumes, takes the relaxation steps and checks the whole mesh;
/// returns the largest volume error after the last restore.
fn relax(population: &mut Population, round: usize) -> f64 {
    let (mut system, mut x) = system(population);
    system
        .restore(&mut x, round)
        .expect("restore after the T1s");
    for _ in 0..RELAXATION_STEPS {
        let evaluation = system.evaluate(&x);
        let force = system
            .projected_force(&x, &evaluation.gradient)
            .expect("projection");
        for (xi, fi) in x.iter_mut().zip(&force) {
            *xi += DT * fi;
        }
        system.restore(&mut x, round).expect("restore after a step");
    }
    validate(&system.index, &x).unwrap_or_else(|e| panic!("after round {round}: {e}"));
    system.index.scatter_positions(&mut population.mesh, &x);
    max_volume_error(&system, &x)
}

fn soak(mut population: Population, seed: u64) -> Soak {
    let start = Instant::now();
    let mut rng = SplitMix64::new(seed);
    let edges = apical_edges(&population.mesh);
    let mean_edge = edges
        .iter()
        .map(|&(a, b)| length(&population.mesh, a, b))
        .sum::<f64>()
        / edges.len() as f64;
    let lengths = T1Lengths::both(0.3 * mean_edge);
    let (mut performed, mut refused, mut max_volume_error) = (0, 0, 0.0f64);
    let mut round = 0;
    let mut t1_seconds = 0.0;
    while performed < T1S {
        round += 1;
        let candidates = balanced_edges(&population.mesh);
        assert!(
            !candidates.is_empty(),
            "round {round}: no eligible edge left"
        );
        let mut touched: Vec<CellHandle> = Vec::new();
        let mut in_round = 0;
        // A bounded number of draws per round: draws on touched cells are deferred, not refused.
        for _ in 0..4 * ROUND {
            if in_round == ROUND || performed == T1S {
                break;
            }
            let (p, q) = candidates[(rng.next_u64() % candidates.len() as u64) as usize];
            let mesh = &population.mesh;
            if [p, q]
                .iter()
                .any(|&v| mesh.vertex_cells(v).iter().any(|c| touched.contains(c)))
            {
                continue;
            }
            let t1_start = Instant::now();
            let result = t1_transition(&mut population.mesh, p, q, lengths);
            t1_seconds += t1_start.elapsed().as_secs_f64();
            match result {
                Ok(outcome) => {
                    performed += 1;
                    in_round += 1;
                    touched.extend(outcome.lost.into_iter().chain(outcome.gained));
                }
                Err(_) => refused += 1,
            }
        }
        let error = relax(&mut population, round);
        assert!(
            error < 1e-10,
            "after round {round}: max |V - 1| = {error:.2e}"
        );
        max_volume_error = max_volume_error.max(error);
    }
    let (_, x) = system(&population);
    Soak {
        performed,
        refused,
        rounds: round,
        max_volume_error,
        position_bits: x
            .iter()
            .map(|p| [p.x, p.y, p.z].map(f64::to_bits))
            .collect(),
        seconds: start.elapsed().as_secs_f64(),
        t1_seconds,
    }
}

/// Interior edges with trivalent ends whose T1 keeps every cell between 4 and 8 sides (the
/// cells losing contact have at least 5, those gaining it at most 7): random T1s on these keep
/// the tissue a tissue, where unrestricted ones drift towards triangles and giant cells on
/// which most T1s must be refused.
fn balanced_edges(mesh: &Mesh) -> Vec<(VertexHandle, VertexHandle)> {
    apical_edges(mesh)
        .into_iter()
        .filter(|&(p, q)| {
            let Some([a, b]) = edge_cells(mesh, p, q) else {
                return false;
            };
            let (at_p, at_q) = (mesh.vertex_cells(p), mesh.vertex_cells(q));
            if at_p.len() != 3 || at_q.len() != 3 {
                return false;
            }
            let gaining = at_p.iter().chain(&at_q).filter(|&&c| c != a && c != b);
            sides(mesh, a) >= 5
                && sides(mesh, b) >= 5
                && gaining.into_iter().all(|&c| sides(mesh, c) <= 7)
        })
        .collect()
}

fn on_threads(threads: usize, population: &Population, seed: u64) -> Soak {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(|| soak(population.clone(), seed))
}

fn assert_soak(name: &str, population: Population) {
    let one = on_threads(1, &population, 11);
    let two = on_threads(2, &population, 11);
    eprintln!(
        "{name}: {} T1s in {} rounds ({} refused draws), max |V - 1| {:.2e}, {:.1} s on 1 thread ({:.1} s in T1s), {:.1} s on 2",
        one.performed, one.rounds, one.refused, one.max_volume_error, one.seconds, one.t1_seconds, two.seconds
    );
    assert_eq!(one.performed, T1S);
    assert_eq!((one.performed, one.refused), (two.performed, two.refused));
    assert!(
        one.position_bits == two.position_bits,
        "{name}: positions differ between 1 and 2 threads"
    );
}

#[test]
fn ten_thousand_t1s_on_a_20_by_20_plate_stay_valid_exact_and_thread_independent() {
    assert_soak("(20,20) plate", plate(20, 20, 0.5, 0.05, 7));
}

#[test]
fn ten_thousand_t1s_on_an_8_0_shell_stay_valid_exact_and_thread_independent() {
    assert_soak("(8,0) shell", shell(8, 0));
}

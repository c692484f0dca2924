//! The plate-edge analysis finds the nodes the paper's boundary conditions act on, and finds
//! the same ones whatever the noise.

use epivm_core::prelude::*;
use epivm_plugins::prelude::{CasparKlug, HexPlate};

use super::support::plate;
use crate::plate_edges::{PlateEdges, X_MAX, X_MIN, Y_MAX, Y_MIN};

fn analyse(nx: i64, ny: i64, noise: f64, seed: u64) -> PlateEdges {
    let (_, index, x) = plate(nx, ny, noise, seed);
    PlateEdges::analyse(&index, &x).unwrap()
}

#[test]
fn counts_match_the_hexagonal_lattice() {
    for nx in 1..=5 {
        for ny in 1..=5 {
            let e = analyse(nx, ny, 0.0, 0);
            let (nxu, nyu) = (nx as usize, ny as usize);
            let counts = e.nodes.each_ref().map(|n| n.len());
            assert_eq!(
                counts,
                [2 * nyu, 2 * nyu, 2 * nxu + 1, 2 * nxu + 1],
                "({nx}, {ny})"
            );
            // Protruding columns: even rows on the left, odd rows on the right (a single row
            // protrudes on both sides); the tips of the zigzags on the y-edges.
            let right = if ny == 1 { 2 } else { 2 * (nyu / 2) };
            let outer = e.outermost.each_ref().map(|n| n.len());
            assert_eq!(
                outer,
                [2 * nyu.div_ceil(2), right, nxu, nxu],
                "({nx}, {ny})"
            );
            assert_eq!(e.x_pairs.len(), 2 * nyu);
            assert_eq!(e.y_pairs.len(), 2 * nxu + nyu % 2, "({nx}, {ny})");
            let (lx, ly) = HexPlate::new(nx, ny, 1.0).extents();
            assert!((e.length_x - lx).abs() < 1e-12 && (e.length_y - ly).abs() < 1e-12);
        }
    }
}

#[test]
fn partners_face_each_other_and_outermost_nodes_are_extreme() {
    let (_, index, x) = plate(4, 4, 0.0, 0);
    let e = PlateEdges::analyse(&index, &x).unwrap();
    for (a, b) in &e.x_pairs {
        assert!((a.centre(&x).y - b.centre(&x).y).abs() < 1e-12);
        assert!(a.centre(&x).x < 0.0 && b.centre(&x).x > 0.0);
    }
    for (a, b) in &e.y_pairs {
        assert!((a.centre(&x).x - b.centre(&x).x).abs() < 1e-12);
    }
    let extreme = |k: usize, sign: f64| x.iter().map(|p| p[k] * sign).fold(f64::MIN, f64::max);
    for (side, k, sign) in [
        (X_MIN, 0, -1.0),
        (X_MAX, 0, 1.0),
        (Y_MIN, 1, -1.0),
        (Y_MAX, 1, 1.0),
    ] {
        for n in &e.outermost[side] {
            assert!((n.centre(&x)[k] * sign - extreme(k, sign)).abs() < 1e-12);
        }
    }
}

#[test]
fn noise_does_not_change_which_nodes_are_found() {
    for (nx, ny) in [(3, 3), (4, 5), (6, 2), (1, 4)] {
        let reference = analyse(nx, ny, 0.0, 0);
        for seed in 0..6 {
            let noisy = analyse(nx, ny, 0.2, seed);
            assert_eq!(noisy.nodes, reference.nodes, "({nx}, {ny}) seed {seed}");
            assert_eq!(noisy.outermost, reference.outermost);
            assert_eq!(noisy.x_pairs, reference.x_pairs);
            assert_eq!(noisy.y_pairs, reference.y_pairs);
            // L_x is the extent of the y-edges: each end moves by at most the noise 0.2 s.
            let s = reference.edge_length;
            assert!((noisy.length_x - reference.length_x).abs() <= 0.4 * s);
        }
    }
}

#[test]
fn a_closed_shell_is_not_a_plate() {
    let shell = CasparKlug {
        h: 1,
        k: 1,
        gamma_apical: 1.0,
        gamma_basal: 1.0,
        gamma_lateral: 1.0,
        start_radius: Default::default(),
    };
    let population = shell.generate(0).unwrap();
    let index = MeshIndex::build(&population.mesh);
    let x = index.gather_positions(&population.mesh);
    let error = PlateEdges::analyse(&index, &x).unwrap_err();
    assert!(error.contains("no free boundary"), "{error}");
}

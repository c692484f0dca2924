//! σ_crit of the compressed plate from stability: the zero crossing of the flat plate's lowest
//! constrained-Hessian eigenvalue, against Timoshenko's formula and the sweep's onset, and its
//! dependence on the plate size.
//!
//! The 3D VM plate is stiffer than Timoshenko's thin plate, the more so the smaller and the
//! thicker it is (h/L_x = 0.05, 0.07, 0.10 for Γ = 0.7, 1.0, 1.3 at (27, 31)). With the flat
//! plates of [`super::buckling::Setup::threshold_sizes`] the relative excess σ_zero/σ_T − 1 is
//! extrapolated to an infinite plate ([`super::edge_extrapolation`]): quadratically in 1/√A
//! through every size (an edge share ∝ 1/√A and a thickness correction ∝ (h/L)² ∝ 1/A), and as
//! a line through the three largest, the spread of the two being the extrapolation's uncertainty;
//! plotted in fig4_threshold.png.

use std::path::Path;

use epivm_core::error::EpivmError;
use epivm_plugins::theory::reference::h_min;

use super::buckling::{self, sigma_crit, Sweep};
use super::edge_extrapolation::{extrapolate, extrapolate_quadratic, EdgeFit};
use super::plots::{gamma_colour, write_figure, Curve, Key, Line, Marks, Panel};
use super::{fit_line, percent, Cell, Csv, Plate, GAMMAS};
use plotters::style::BLACK;

/// The onset seen in the sweep: A² is linear in σ just above the pitchfork, so a line through
/// the two lowest buckled points (A > 0.05) meets A = 0 at the onset.
pub fn sweep_onset(sweep: &Sweep, plate: Plate) -> f64 {
    let mut buckled: Vec<(f64, f64)> = sweep
        .rows
        .iter()
        .filter(|r| r.plate == plate && r.amplitude > 0.05)
        .map(|r| (r.sigma, r.amplitude * r.amplitude))
        .collect();
    buckled.sort_by(|a, b| a.0.total_cmp(&b.0));
    buckled.truncate(2);
    let (a, b) = fit_line(&buckled);
    if buckled.len() < 2 || b <= 0.0 {
        return f64::NAN;
    }
    -a / b
}

/// σ_crit three ways (Timoshenko, the zero of the flat plate's lowest Hessian eigenvalue, the
/// sweep's onset) in fig4_threshold.csv, one row per flat-plate spectrum; then the threshold's
/// size dependence (fig4_threshold_sizes.csv, fig4_threshold_bulk.csv) where the run has more
/// plate sizes.
pub fn thresholds(sweep: &Sweep, out: &Path) -> Result<(), EpivmError> {
    main_plate(sweep, &out.join("fig4_threshold.csv"))?;
    if !sweep.setup.threshold_sizes.is_empty() {
        sizes(sweep, out)?;
    }
    Ok(())
}

fn main_plate(sweep: &Sweep, path: &Path) -> Result<(), EpivmError> {
    let mut csv = Csv::new(&[
        "gamma",
        "sigma_xx",
        "lowest_eigenvalue",
        "second_eigenvalue",
        "eigenvalues_converged",
        "sigma_zero_hessian",
        "sigma_onset_sweep",
        "sigma_crit_timoshenko",
    ]);
    println!("σ_crit: Timoshenko vs the zero crossing of the flat plate's lowest Hessian eigenvalue vs the sweep's onset");
    println!(
        "{:>4} {:>10} {:>10} {:>8} {:>10} {:>8}",
        "Γ", "Timoshenko", "Hessian", "Δ", "sweep", "Δ"
    );
    for plate in buckling::plates(&sweep.setup) {
        let sc = sigma_crit(plate);
        let zero = buckling::hessian_zero_crossing(&sweep.spectra, plate);
        let onset = sweep_onset(sweep, plate);
        println!(
            "{:>4.1} {:>10.5} {:>10.5} {:>+7.1}% {:>10.5} {:>+7.1}%",
            plate.gamma,
            sc,
            zero,
            percent(zero, sc),
            onset,
            percent(onset, sc)
        );
        for s in sweep.spectra.iter().filter(|s| s.plate == plate) {
            csv.push(vec![
                Cell::Num(plate.gamma),
                Cell::Num(s.sigma),
                Cell::Num(s.lowest[0]),
                Cell::Num(s.lowest[1]),
                Cell::Num(f64::from(u8::from(s.converged))),
                Cell::Num(zero),
                Cell::Num(onset),
                Cell::Num(sc),
            ]);
        }
    }
    csv.write(path)
}

/// Mid-plane area of a reference plate: N cells of area 1/h_min.
fn area(plate: Plate) -> f64 {
    plate.cells() / h_min(2.0 * plate.gamma)
}

/// One Γ's excess σ_zero/σ_T − 1 at every size, smallest plate first.
fn excesses(sweep: &Sweep, gamma: f64) -> Vec<(Plate, f64, f64)> {
    let mut plates: Vec<Plate> = buckling::plates(&sweep.setup)
        .into_iter()
        .chain(buckling::threshold_plates(&sweep.setup))
        .filter(|p| p.gamma == gamma)
        .collect();
    plates.sort_by(|a, b| a.cells().total_cmp(&b.cells()));
    plates
        .into_iter()
        .map(|p| {
            let zero = buckling::hessian_zero_crossing(&sweep.spectra, p);
            (p, zero, zero / sigma_crit(p) - 1.0)
        })
        .collect()
}

fn sizes(sweep: &Sweep, out: &Path) -> Result<(), EpivmError> {
    let mut per_size = Csv::new(&[
        "gamma",
        "nx",
        "ny",
        "cells",
        "sigma_zero_hessian",
        "sigma_crit_timoshenko",
        "excess",
    ]);
    let mut bulk = Csv::new(&[
        "gamma",
        "sizes",
        "bulk_excess_quadratic",
        "max_residual_quadratic",
        "bulk_excess_linear_largest_three",
        "max_residual_linear_largest_three",
    ]);
    println!("σ_crit against plate size: the Hessian's zero crossing over Timoshenko's σ_crit − 1");
    let mut panel = Panel {
        title: "σ_crit over plate size: Hessian zero / Timoshenko − 1".into(),
        x_label: "1/√A (A: plate mid-plane area)".into(),
        y_label: "excess over Timoshenko (%)".into(),
        x_range: 0.0..0.1,
        y_range: -2.0..40.0,
        curves: Vec::new(),
        marks: Vec::new(),
    };
    let mut x_max: f64 = 0.0;
    let mut y_max: f64 = 0.0;
    for (i, &gamma) in GAMMAS.iter().enumerate() {
        let rows = excesses(sweep, gamma);
        let line: Vec<String> = rows
            .iter()
            .map(|(p, _, e)| format!("{} {:+.1} %", p.size(), 100.0 * e))
            .collect();
        println!("Γ = {gamma:.1}: {}", line.join(", "));
        for (p, zero, e) in &rows {
            per_size.push(vec![
                Cell::Num(gamma),
                Cell::Num(p.nx.into()),
                Cell::Num(p.ny.into()),
                Cell::Num(p.cells()),
                Cell::Num(*zero),
                Cell::Num(sigma_crit(*p)),
                Cell::Num(*e),
            ]);
        }
        let points: Vec<(f64, f64)> = rows.iter().map(|(p, _, e)| (area(*p), *e)).collect();
        let quadratic = extrapolate_quadratic(&points);
        let linear = extrapolate(&points[points.len().saturating_sub(3)..]);
        let colour = gamma_colour(i);
        let xs: Vec<(f64, f64)> = points
            .iter()
            .map(|&(a, e)| (1.0 / a.sqrt(), 100.0 * e))
            .collect();
        let own_max = xs.iter().fold(0.0f64, |m, p| m.max(p.0));
        x_max = x_max.max(own_max);
        y_max = xs.iter().fold(y_max, |m, p| m.max(p.1));
        panel.marks.push(Marks {
            points: xs,
            colour,
            marker: 0,
        });
        for (fit, line) in [(quadratic, Line::Solid), (linear, Line::Dashed)] {
            if let Some(f) = fit {
                let curve = (0..=50).map(|k| {
                    let x = own_max * 1.05 * f64::from(k) / 50.0;
                    (x, 100.0 * (f.bulk + f.slope * x + f.quadratic * x * x))
                });
                panel.curves.push(Curve {
                    points: curve.collect(),
                    colour,
                    line,
                });
            }
        }
        let show = |f: Option<EdgeFit>| {
            f.map_or("-".to_owned(), |f| {
                format!(
                    "{:+.1} % (residual {:.2} %)",
                    100.0 * f.bulk,
                    100.0 * f.max_residual
                )
            })
        };
        println!(
            "        infinite plate: {} quadratic in 1/√A over {} sizes, {} linear over the largest three",
            show(quadratic),
            points.len(),
            show(linear)
        );
        let num =
            |f: Option<EdgeFit>, g: fn(&EdgeFit) -> f64| Cell::Num(f.as_ref().map_or(f64::NAN, g));
        bulk.push(vec![
            Cell::Num(gamma),
            Cell::Num(points.len() as f64),
            num(quadratic, |f| f.bulk),
            num(quadratic, |f| f.max_residual),
            num(linear, |f| f.bulk),
            num(linear, |f| f.max_residual),
        ]);
    }
    per_size.write(&out.join("fig4_threshold_sizes.csv"))?;
    bulk.write(&out.join("fig4_threshold_bulk.csv"))?;
    panel.x_range = 0.0..x_max.max(0.01) * 1.1;
    panel.y_range = -0.1 * y_max.max(1.0)..1.2 * y_max.max(1.0);
    panel.curves.push(Curve {
        points: vec![(0.0, 0.0), (panel.x_range.end, 0.0)],
        colour: BLACK,
        line: Line::Dotted,
    });
    let mut keys: Vec<(Key, String)> = GAMMAS
        .iter()
        .enumerate()
        .map(|(i, g)| (Key::Colour(gamma_colour(i)), format!("Γa = Γb = {g}")))
        .collect();
    keys.push((Key::Marker(0), "3D VM (Hessian zero)".into()));
    keys.push((
        Key::Line(Line::Solid),
        "quadratic in 1/√A, all sizes".into(),
    ));
    keys.push((Key::Line(Line::Dashed), "line, largest three sizes".into()));
    keys.push((Key::Line(Line::Dotted), "Timoshenko".into()));
    write_figure(&out.join("fig4_threshold.png"), &[panel], &keys, 2)
}

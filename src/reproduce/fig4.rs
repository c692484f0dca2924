//! Fig. 4: the buckling bifurcation A(σxx) of the simply supported (27, 31) plate for
//! Γ ∈ {0.7, 1.0, 1.3} against the supplement-VI one-mode energy minimised over A, C_x, C_y with
//! Y_post = k_Y Y, k_Y the ratio of the fitted post- and pre-buckling slopes (as the paper does;
//! the CSV also has k_Y = 1/2). The sweep is [`super::buckling`]'s; the VTK of Fig. 4(b)
//! (Γ = 0.7, σxx = 0.03, cell data `midplane_deflection`) is in its point folder.

use std::path::Path;

use epivm_core::error::EpivmError;
use epivm_plugins::theory::DEFAULT_K_Y;

use super::buckling::{self, sigma_crit, theory_amplitude, Sweep};
use super::plots::{gamma_colour, padded_range, write_figure, Curve, Key, Line, Marks, Panel};
use super::{Cell, Csv, Options};

/// Runs (or resumes) the sweep and writes fig4.csv, fig4.png and the table.
pub fn reproduce(options: &Options) -> Result<(), EpivmError> {
    let sweep = buckling::run(options)?;
    write_csv(&sweep, &options.out.join("fig4.csv"))?;
    print_table(&sweep);
    super::fig4_threshold::thresholds(&sweep, &options.out)?;
    plot(&sweep, &options.out.join("fig4.png"))
}

fn k_y(sweep: &Sweep, plate: super::Plate) -> f64 {
    sweep.fit(plate).map_or(f64::NAN, |f| f.k_y())
}

fn write_csv(sweep: &Sweep, path: &Path) -> Result<(), EpivmError> {
    let mut csv = Csv::new(&[
        "gamma",
        "nx",
        "ny",
        "sigma_xx",
        "strain_e",
        "amplitude_sim",
        "centre_deflection_sim",
        "amplitude_theory_k_y_fit",
        "amplitude_theory_k_y_half",
        "k_y_fit",
        "sigma_crit_timoshenko",
        "mean_height",
        "min_height",
        "max_height",
        "converged",
        "steps",
        "max_force",
        "max_volume_error",
        "max_support_residual",
        "wall_seconds",
    ]);
    for r in &sweep.rows {
        let k = k_y(sweep, r.plate);
        let num = Cell::Num;
        csv.push(vec![
            num(r.plate.gamma),
            num(r.plate.nx.into()),
            num(r.plate.ny.into()),
            num(r.sigma),
            num(r.strain),
            num(r.amplitude),
            num(r.get("centre_deflection")),
            num(theory_amplitude(r.plate, r.sigma, k)),
            num(theory_amplitude(r.plate, r.sigma, DEFAULT_K_Y)),
            num(k),
            num(sigma_crit(r.plate)),
            num(r.get("mean_height")),
            num(r.get("min_height")),
            num(r.get("max_height")),
            num(r.get("converged")),
            num(r.get("steps")),
            num(r.get("max_force")),
            num(r.get("max_volume_error")),
            num(r.get("support_residual")),
            num(r.get("wall_seconds")),
        ]);
    }
    csv.write(path)
}

fn print_table(sweep: &Sweep) {
    println!("Fig. 4: deflection amplitude A (half-wave coefficient) vs the supplement-VI theory");
    println!(
        "{:>4} {:>8} {:>8} {:>7} {:>8} {:>8} {:>8} {:>6} {:>6}",
        "Γ", "σxx", "σ/σc", "e", "A sim", "A(k_fit)", "A(1/2)", "steps", "conv"
    );
    for r in &sweep.rows {
        println!(
            "{:>4.1} {:>8.5} {:>8.3} {:>7.5} {:>8.4} {:>8.4} {:>8.4} {:>6} {:>6}",
            r.plate.gamma,
            r.sigma,
            r.sigma / sigma_crit(r.plate),
            r.strain,
            r.amplitude,
            theory_amplitude(r.plate, r.sigma, k_y(sweep, r.plate)),
            theory_amplitude(r.plate, r.sigma, DEFAULT_K_Y),
            r.get("steps"),
            r.get("converged"),
        );
    }
}

fn plot(sweep: &Sweep, path: &Path) -> Result<(), EpivmError> {
    let s_max = sweep.rows.iter().map(|r| r.sigma).fold(0.0, f64::max) * 1.08;
    let a_max = sweep
        .rows
        .iter()
        .map(|r| r.amplitude)
        .chain(
            sweep
                .rows
                .iter()
                .map(|r| theory_amplitude(r.plate, s_max, k_y(sweep, r.plate))),
        )
        .filter(|a| a.is_finite())
        .fold(0.0, f64::max);
    let y_range = padded_range([0.0, a_max].into_iter(), 0.1);
    let (mut curves, mut marks, mut keys) = (Vec::new(), Vec::new(), Vec::new());
    for (i, plate) in buckling::plates(&sweep.setup).into_iter().enumerate() {
        let colour = gamma_colour(i);
        let (sc, k) = (sigma_crit(plate), k_y(sweep, plate));
        let n = 200;
        let stable = (0..=n)
            .map(|j| {
                let s = s_max * j as f64 / n as f64;
                (s, theory_amplitude(plate, s, k))
            })
            .collect();
        curves.push(Curve {
            points: stable,
            colour,
            line: Line::Solid,
        });
        let unstable = vec![(sc, 0.0), (s_max, 0.0)];
        curves.push(Curve {
            points: unstable,
            colour,
            line: Line::Dashed,
        });
        let threshold = vec![(sc, y_range.start), (sc, y_range.end)];
        curves.push(Curve {
            points: threshold,
            colour,
            line: Line::Dotted,
        });
        let points = sweep
            .rows
            .iter()
            .filter(|r| r.plate == plate)
            .map(|r| (r.sigma, r.amplitude))
            .collect();
        marks.push(Marks {
            points,
            colour,
            marker: 0,
        });
        keys.push((
            Key::Colour(colour),
            format!("Γ = {:.1} (k_Y = {k:.3})", plate.gamma),
        ));
    }
    keys.push((Key::Marker(0), "3D VM".into()));
    keys.push((Key::Line(Line::Solid), "theory (stable)".into()));
    keys.push((Key::Line(Line::Dashed), "unbuckled (unstable)".into()));
    keys.push((Key::Line(Line::Dotted), "σ_crit".into()));
    let (nx, ny) = (sweep.setup.nx, sweep.setup.ny);
    let panel = Panel {
        title: format!("({nx}, {ny}) plate, simply supported, straight edges"),
        // The scenes load with σxx < 0 (compression): the axis is its magnitude.
        x_label: "compression −σxx (scenes: σxx < 0)".into(),
        y_label: "deflection amplitude A (length unit V^(1/3))".into(),
        x_range: 0.0..s_max,
        y_range,
        curves,
        marks,
    };
    // One panel, 560 px: one column keeps the longer keys from running into each other.
    write_figure(path, &[panel], &keys, 1)
}

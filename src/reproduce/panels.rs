//! The panels of Figs. 2 and 3 built from the measured rows and the theory curves: colour = Γ,
//! marker = plate size, solid = linear theory, dashed/dotted = nonlinear theory.

use std::path::Path;

use epivm_core::error::EpivmError;
use epivm_plugins::theory::bending::{bending_rigidity, saddle_splay_modulus};
use epivm_plugins::theory::nonlinear::{biaxial, exact_poisson_ratio, uniaxial};
use epivm_plugins::theory::stretching::{
    bulk_modulus_cubic, poisson_ratio_cubic, young_modulus, young_modulus_cubic,
};

use super::plots::{self, Curve, Key, Line, Marks, Panel};
use super::{fig2, fig3, Plate, GAMMAS};

/// Fig. 2: (b) B, (c) Y, (d) ν against εxx.
pub(super) fn fig2(
    rows: &[fig2::Row],
    sizes: &[(u32, u32)],
    path: &Path,
) -> Result<(), EpivmError> {
    let x_max = 1.1 * rows.iter().map(|r| r.strain.0).fold(0.0, f64::max);
    let xs: Vec<f64> = (0..=40).map(|i| x_max * f64::from(i) / 40.0).collect();
    let panel = |uni: bool, poisson: bool| {
        let mut curves = Vec::new();
        let mut marks = Vec::new();
        for (i, &gamma) in GAMMAS.iter().enumerate() {
            let (g, colour) = (2.0 * gamma, plots::gamma_colour(i));
            let law = |e: f64| -> [f64; 3] {
                match (uni, poisson) {
                    (_, true) => [0.5, poisson_ratio_cubic(e), exact_poisson_ratio(e)],
                    (true, _) => [
                        young_modulus(g),
                        young_modulus_cubic(g, e),
                        uniaxial(g, e).stress_secant,
                    ],
                    (false, _) => [
                        young_modulus(g),
                        bulk_modulus_cubic(g, e),
                        biaxial(g, e).stress_secant,
                    ],
                }
            };
            for (k, line) in [Line::Solid, Line::Dashed, Line::Dotted]
                .into_iter()
                .enumerate()
            {
                let points = xs.iter().map(|&e| (e, law(e)[k])).collect();
                // ν(ε) does not depend on Γ: one black set of curves.
                let colour = if poisson {
                    plotters::style::BLACK
                } else {
                    colour
                };
                if !poisson || i == 0 {
                    curves.push(Curve {
                        points,
                        colour,
                        line,
                    });
                }
            }
            for (m, &(nx, ny)) in sizes.iter().enumerate() {
                let points = rows
                    .iter()
                    .filter(|r| r.uniaxial == uni && r.plate == Plate { nx, ny, gamma })
                    .map(|r| (r.strain.0, if poisson { r.poisson() } else { r.modulus }))
                    .collect();
                marks.push(Marks {
                    points,
                    colour,
                    marker: m,
                });
            }
        }
        let values = marks.iter().flat_map(|m| m.points.iter().map(|p| p.1));
        let theory = curves.iter().flat_map(|c| c.points.iter().map(|p| p.1));
        let (title, y) = match (uni, poisson) {
            (_, true) => ("(c) uniaxial: Poisson ratio (paper's 2d)", "ν = −εyy/εxx"),
            (true, _) => ("(b) uniaxial: Young's modulus (paper's 2c)", "Y = σxx/εxx"),
            (false, _) => ("(a) isotropic: bulk modulus (paper's 2b)", "B = σxx/(2εxx)"),
        };
        Panel {
            title: title.into(),
            x_label: "strain εxx".into(),
            y_label: y.into(),
            x_range: 0.0..x_max,
            y_range: plots::padded_range(values.chain(theory), 0.05),
            curves,
            marks,
        }
    };
    let mut keys: Vec<(Key, String)> = GAMMAS
        .iter()
        .enumerate()
        .map(|(i, g)| {
            (
                Key::Colour(plots::gamma_colour(i)),
                format!("Γa = Γb = {g}"),
            )
        })
        .collect();
    for (m, (nx, ny)) in sizes.iter().enumerate() {
        keys.push((Key::Marker(m), format!("simulation ({nx}, {ny})")));
    }
    keys.push((
        Key::Line(Line::Solid),
        "linear theory: 3/2 (Γa+Γb), ν = 1/2".into(),
    ));
    keys.push((
        Key::Line(Line::Dashed),
        "paper's cubic Y_nl, B_nl, ν_nl (energy secant)".into(),
    ));
    keys.push((
        Key::Line(Line::Dotted),
        "exact nonlinear energy: stress secant σ/ε, ν(ε)".into(),
    ));
    let panels = [panel(false, false), panel(true, false), panel(true, true)];
    plots::write_figure(path, &panels, &keys, 3)
}

/// Fig. 3: (a) κ (cylinder), (b) κ_G (sphere) against c.
pub(super) fn fig3(
    rows: &[fig3::Row],
    k_c: f64,
    sizes: &[(u32, u32)],
    cs: &[f64],
    path: &Path,
) -> Result<(), EpivmError> {
    let c_max = 1.1 * cs.iter().copied().fold(0.0, f64::max);
    let xs: Vec<f64> = (1..=40).map(|i| c_max * f64::from(i) / 40.0).collect();
    let panel = |sphere: bool| {
        let (mut curves, mut marks) = (Vec::new(), Vec::new());
        for (i, &gamma) in GAMMAS.iter().enumerate() {
            let (g, colour) = (2.0 * gamma, plots::gamma_colour(i));
            let (kt, kgt) = (bending_rigidity(g, k_c), saddle_splay_modulus(g, k_c));
            let linear = xs
                .iter()
                .map(|&c| (c, if sphere { kgt } else { kt }))
                .collect();
            curves.push(Curve {
                points: linear,
                colour,
                line: Line::Solid,
            });
            let nonlinear = xs.iter().map(|&c| {
                let (k, s) = fig3::exact(g, c, k_c);
                (c, if sphere { s - 2.0 * kt } else { k })
            });
            // Within a line width of Eq. (5) at small c: a band beneath it, not a dashed line
            // hidden under the solid one.
            curves.push(Curve {
                points: nonlinear.collect(),
                colour,
                line: Line::Band,
            });
            for (m, &(nx, ny)) in sizes.iter().enumerate() {
                let points = rows
                    .iter()
                    .filter(|r| r.sphere == sphere && r.plate == Plate { nx, ny, gamma })
                    .map(|r| {
                        (
                            r.c,
                            if sphere {
                                fig3::kappa_g(r, k_c)
                            } else {
                                r.coefficient
                            },
                        )
                    })
                    .collect();
                marks.push(Marks {
                    points,
                    colour,
                    marker: m,
                });
            }
        }
        let values = marks.iter().flat_map(|m| m.points.iter().map(|p| p.1));
        let theory = curves.iter().flat_map(|c| c.points.iter().map(|p| p.1));
        let (title, y) = if sphere {
            (
                "(b) sphere: saddle-splay modulus",
                "κ_G = (ΔE − E_FEM)/(c²A) − 2κ",
            )
        } else {
            ("(a) cylinder: bending rigidity", "κ = 2ΔE/(c²A)")
        };
        Panel {
            title: title.into(),
            x_label: "curvature c = 1/R".into(),
            y_label: y.into(),
            x_range: 0.0..c_max,
            y_range: plots::padded_range(values.chain(theory), 0.05),
            curves,
            marks,
        }
    };
    let mut keys: Vec<(Key, String)> = GAMMAS
        .iter()
        .enumerate()
        .map(|(i, g)| {
            (
                Key::Colour(plots::gamma_colour(i)),
                format!("Γa = Γb = {g}"),
            )
        })
        .collect();
    for (m, (nx, ny)) in sizes.iter().enumerate() {
        keys.push((Key::Marker(m), format!("simulation ({nx}, {ny})")));
    }
    keys.push((
        Key::Line(Line::Solid),
        format!("theory Eq. (5), fitted k_c = {k_c:.3}"),
    ));
    keys.push((
        Key::Line(Line::Band),
        "exact mean-field bent cell (suppl. III), beneath".into(),
    ));
    plots::write_figure(path, &[panel(false), panel(true)], &keys, 2)
}

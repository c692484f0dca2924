//! The printed report of Fig. 5: faceting table per Γ, reference curve, k_ico, patterning and
//! collapse.

use super::fig5::{Row, Set, THRESHOLD};
use super::fig5_kico::{in_fit, reference_sizes, KIco, FIT_MIN_ALPHA, FIT_MIN_T, MIN_FIT_POINTS};

use super::fig5_collapse::{describe, events, smallest_area_fractions};

fn rows_of(rows: &[Row], set: Set) -> impl Iterator<Item = &Row> {
    rows.iter().filter(move |r| r.shell.set == set)
}

/// Patterning: which sign of ΔΓ puts the curvature at the defects (they move out to the
/// corners, `defect_radius_excess` > 0), and whether α grows with |ΔΓ| on that side.
pub(super) fn patterning_verdict(rows: &[Row]) -> (f64, bool) {
    let mut side: Vec<(f64, f64, f64)> = rows_of(rows, Set::Patterning)
        .map(|r| {
            (
                r.shell.delta_gamma,
                r.alpha(),
                r.get("defect_radius_excess"),
            )
        })
        .collect();
    side.sort_by(|a, b| a.0.total_cmp(&b.0));
    let excess = |positive: bool| {
        side.iter()
            .filter(|p| (p.0 > 0.0) == positive && p.0 != 0.0)
            .map(|p| p.2)
            .sum::<f64>()
    };
    let sign = if excess(true) >= excess(false) {
        1.0
    } else {
        -1.0
    };
    let mut branch: Vec<(f64, f64)> = side
        .iter()
        .filter(|p| p.0 * sign >= 0.0)
        .map(|p| (p.0 * sign, p.1))
        .collect();
    branch.sort_by(|a, b| a.0.total_cmp(&b.0));
    let grows = branch.len() >= 2 && branch.windows(2).all(|w| w[1].1 > w[0].1);
    (sign, grows)
}

pub(super) fn print(rows: &[Row], k_ico: &KIco) {
    println!("Fig. 5(a): asphericity α of Caspar–Klug shells, γ_VM = Y⟨R⟩²/κ (k_c = 1.26)");
    println!(
        "{:>5} {:>8} {:>6} {:>11} {:>8} {:>9} {:>9} {:>4} {:>6} {:>5}",
        "Γ", "(h,k)", "cells", "α", "⟨R⟩", "γ_VM", "k_ico γ", "fit", "steps", "conv"
    );
    for r in rows_of(rows, Set::Faceting) {
        println!(
            "{:>5.1} {:>8} {:>6} {:>11.4e} {:>8.3} {:>9.1} {:>9.1} {:>4} {:>6} {:>5}",
            r.shell.gamma,
            format!("({},{})", r.shell.h, r.shell.k),
            r.get("cells"),
            r.alpha(),
            r.get("mean_radius"),
            r.fvk(),
            k_ico.value * r.fvk(),
            if in_fit(r) { "yes" } else { "" },
            r.get("steps"),
            r.get("converged"),
        );
    }
    println!("\nreference (triangulated elastic shell): α against its relaxed γ = Y⟨R⟩²/κ");
    for (h, k) in reference_sizes(rows) {
        let line: Vec<String> = rows_of(rows, Set::Reference)
            .filter(|r| (r.shell.h, r.shell.k) == (h, k))
            .map(|r| {
                let flag = if r.get("converged") == 1.0 { "" } else { "*" };
                format!("{:.0}:{:.2e}{flag}", r.fvk(), r.alpha())
            })
            .collect();
        println!("  ({h},{k}): {}", line.join("  "));
    }
    if k_ico.points < MIN_FIT_POINTS {
        println!(
            "\nk_ico: {} point(s) pass the fit rule (T ≥ {FIT_MIN_T}, α ≥ {FIT_MIN_ALPHA:e}, converged): \
             fewer than {MIN_FIT_POINTS}, no fit (the factor they give, {:.3}, is not a result)",
            k_ico.points, k_ico.value
        );
    } else {
        println!(
            "\nk_ico = {:.3} ± {:.3} (bootstrap sd over {} points: T ≥ {FIT_MIN_T}, α ≥ {FIT_MIN_ALPHA:e}, \
             converged; rms ln-residual {:.3}); paper ≈ 0.5",
            k_ico.value, k_ico.bootstrap_sd, k_ico.points, k_ico.rms
        );
    }
    for (g, k) in &k_ico.per_gamma {
        println!("  per Γ = {g:.1}: k_ico = {k:.3}");
    }
    for (h, k, v) in &k_ico.per_reference {
        println!("  against the ({h},{k}) reference: k_ico = {v:.3}");
    }
    for cut in &k_ico.per_size_cut {
        let each: Vec<String> = cut
            .per_gamma
            .iter()
            .map(|(g, k)| format!("Γ = {g:.1}: {k:.3}"))
            .collect();
        if cut.all.is_finite() {
            println!(
                "  only T ≥ {}: k_ico = {:.3}; {}",
                cut.min_t,
                cut.all,
                each.join(", ")
            );
        } else {
            println!("  only T ≥ {}: no shells to fit", cut.min_t);
        }
    }
    println!(
        "  threshold k_ico γ_VM = {THRESHOLD} ↔ γ_VM = {:.0}",
        THRESHOLD / k_ico.value
    );

    println!("\nFig. 5(d): (5,0), Γ = 1.1, ΔΓ = Γa − Γb on defects + nearest neighbours");
    println!(
        "{:>7} {:>11} {:>12} {:>5}",
        "ΔΓ", "α", "defect ΔR/R", "conv"
    );
    for r in rows_of(rows, Set::Patterning) {
        println!(
            "{:>+7.3} {:>11.4e} {:>+12.4e} {:>5}",
            r.shell.delta_gamma,
            r.alpha(),
            r.get("defect_radius_excess"),
            r.get("converged")
        );
    }
    let (sign, grows) = patterning_verdict(rows);
    println!(
        "  ΔΓ {} 0 moves the defects out to corners (curvature at the defects); α grows with |ΔΓ| there: {grows}",
        if sign > 0.0 { ">" } else { "<" }
    );

    println!("\nFig. 5(c): membrane collapse (collapse_detector, action continue)");
    for r in rows_of(rows, Set::Collapse) {
        let e = describe(&events(r.result.summary.as_ref()));
        let (a, b) = smallest_area_fractions(r.result.summary.as_ref());
        println!(
            "  Γ = {:.1} ({},{}): α = {:.3e}, converged {}, steps {}, min A/A0 apical {a:.3} basal {b:.3}, events [{}]{}",
            r.shell.gamma,
            r.shell.h,
            r.shell.k,
            r.alpha(),
            r.get("converged"),
            r.get("steps"),
            e,
            r.result
                .summary
                .as_ref()
                .and_then(|s| s.get("diagnosis"))
                .and_then(|d| d.as_str())
                .map(|d| format!("; diagnosis: {d}"))
                .unwrap_or_default()
        );
    }
}

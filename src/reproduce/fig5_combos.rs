//! k_ico for every combination of cell centre × protocol × T1 (issue 15): the fits, their
//! CSV (`fig5_kico.csv`, one block per combination and centre) and the printed comparison of the
//! protocols: what α each leaves at each shell size, and the time each took.

use std::path::Path;

use epivm_core::error::EpivmError;
use epivm_plugins::modifiers::shell_observables::CellCentre;

use super::fig5::{Row, Set, MAIN_CENTRE};
use super::fig5_kico::{fit, reference_sizes, KIco};
use super::fig5_protocol::{Combination, Protocol};
use super::{Cell, Csv};

/// One fit: a combination read with one cell centre.
pub(super) struct ComboFit {
    pub(super) combo: Combination,
    pub(super) centre: CellCentre,
    pub(super) k_ico: KIco,
    /// Wall seconds of the combination's faceting points, summed.
    pub(super) wall_seconds: f64,
}

/// The rows of one combination read with `centre`: its faceting shells, and the shared
/// reference, patterning, collapse and stability points.
pub(super) fn rows_of(all: &[Row], combo: Combination, centre: CellCentre) -> Vec<Row> {
    all.iter()
        .filter(|r| r.shell.set != Set::Faceting || r.shell.combo == combo)
        .map(|r| r.with_centre(centre))
        .collect()
}

/// The centres in the order of the fits: the main one first.
fn centres() -> [CellCentre; 2] {
    let other = CellCentre::ALL.into_iter().find(|&c| c != MAIN_CENTRE);
    [MAIN_CENTRE, other.expect("two definitions")]
}

/// Every combination's fit under both centres, the main centre first.
pub(super) fn fit_all(all: &[Row], combos: &[Combination]) -> Vec<ComboFit> {
    let mut fits = Vec::new();
    for &combo in combos {
        let wall_seconds = all
            .iter()
            .filter(|r| r.shell.set == Set::Faceting && r.shell.combo == combo)
            .map(|r| r.get("wall_seconds"))
            .filter(|t| t.is_finite())
            .sum();
        for centre in centres() {
            fits.push(ComboFit {
                combo,
                centre,
                k_ico: fit(&rows_of(all, combo, centre)),
                wall_seconds,
            });
        }
    }
    fits
}

/// The main k_ico (main centre) of `combo`.
pub(super) fn main_k(fits: &[ComboFit], combo: Combination) -> f64 {
    fits.iter()
        .find(|f| f.combo == combo && f.centre == MAIN_CENTRE)
        .map_or(f64::NAN, |f| f.k_ico.value)
}

/// fig5_kico.csv: `protocol`, `t1`, `cell_centre`, then [`KIco::HEADER`]; the first row is the
/// main fit (first combination, main centre, all Γ).
pub(super) fn write_csv(all: &[Row], fits: &[ComboFit], path: &Path) -> Result<(), EpivmError> {
    let mut header = vec!["protocol", "t1", "cell_centre"];
    header.extend(KIco::HEADER);
    let mut csv = Csv::new(&header);
    let reference = reference_sizes(all).last().copied();
    for f in fits {
        let protocol = match f.combo.protocol {
            Protocol::Relaxed => "relaxed",
            Protocol::Paper => "paper",
        };
        for row in f.k_ico.csv_rows(reference) {
            let mut cells = vec![
                Cell::Text(protocol.into()),
                Cell::Text(if f.combo.t1 { "on" } else { "off" }.into()),
                Cell::Text(f.centre.label().into()),
            ];
            cells.extend(row);
            csv.push(cells);
        }
    }
    csv.write(path)
}

/// Prints the k_ico table of the combinations and, per shell, α under each protocol.
pub(super) fn print(all: &[Row], fits: &[ComboFit]) {
    println!("\nk_ico by combination (fit of all Γ, T ≥ 25, against the largest reference):");
    println!(
        "{:>12} {:>12} {:>8} {:>7} {:>6}  {:>10}  per Γ",
        "combination", "centre", "k_ico", "± sd", "points", "wall s"
    );
    for f in fits {
        let k = &f.k_ico;
        let per: Vec<String> = (k.per_gamma.iter())
            .map(|(g, v)| format!("{g:.1}: {v:.3}"))
            .collect();
        println!(
            "{:>12} {:>12} {:>8.3} {:>7.3} {:>6}  {:>10.1}  {}",
            f.combo.label(),
            f.centre.label(),
            k.value,
            k.bootstrap_sd,
            k.points,
            f.wall_seconds,
            per.join(", ")
        );
    }
    let combos: Vec<Combination> = fits.iter().map(|f| f.combo).collect();
    let mut combos_unique = combos.clone();
    combos_unique.dedup();
    if combos_unique.len() < 2 {
        return;
    }
    println!(
        "\nα ({} centres) per shell under each combination, simulated time t and wall seconds:",
        MAIN_CENTRE.label()
    );
    let first: Vec<&Row> = (all.iter())
        .filter(|r| r.shell.set == Set::Faceting && r.shell.combo == combos_unique[0])
        .collect();
    for r in first {
        let same = |c: Combination| {
            all.iter().find(|o| {
                o.shell.set == Set::Faceting
                    && o.shell.combo == c
                    && (o.shell.gamma, o.shell.h, o.shell.k)
                        == (r.shell.gamma, r.shell.h, r.shell.k)
            })
        };
        let cells: Vec<String> = combos_unique
            .iter()
            .map(|&c| match same(c) {
                Some(o) => format!(
                    "{}: α {:.4e} t {:.0} {:.1} s",
                    c.label(),
                    o.alpha(),
                    o.get("time"),
                    o.get("wall_seconds")
                ),
                None => format!("{}: -", c.label()),
            })
            .collect();
        println!(
            "  Γ = {:.1} ({},{}): {}",
            r.shell.gamma,
            r.shell.h,
            r.shell.k,
            cells.join("; ")
        );
    }
}

//! fig5.csv: one row per point of every combination, both cell centres.

use std::path::Path;

use epivm_core::error::EpivmError;
use epivm_plugins::modifiers::shell_observables::CellCentre;

use super::fig5::{Row, Set};
use super::fig5_collapse::{describe, events, smallest_area_fractions};
use super::fig5_combos::{main_k, ComboFit};
use super::fig5_kico::in_fit;
use super::{Cell, Csv};

/// fig5.csv: every point of every combination; `asphericity`, `mean_radius`, `fvk_number`,
/// `rescaled_x` and `k_ico` (the combination's main fit) with the main centre, then both
/// centres' values under suffixed names.
pub(super) fn write_csv(rows: &[Row], fits: &[ComboFit], out: &Path) -> Result<(), EpivmError> {
    let mut csv = Csv::new(&[
        "model",
        "set",
        "gamma",
        "h",
        "k",
        "cells",
        "delta_gamma",
        "asphericity",
        "mean_radius",
        "fvk_number",
        "rescaled_x",
        "k_ico",
        "in_fit",
        "defect_radius_excess",
        "events",
        "min_apical_area_fraction",
        "min_basal_area_fraction",
        "lowest_eigenvalue",
        "converged",
        "steps",
        "max_force",
        "max_volume_error",
        "wall_seconds",
        "protocol",
        "t1",
        "asphericity_centroid",
        "asphericity_vertex_mean",
        "mean_radius_centroid",
        "mean_radius_vertex_mean",
        "fvk_number_centroid",
        "fvk_number_vertex_mean",
        "time",
        "max_area_change",
        "t1_performed",
    ]);
    let first = fits.first().map(|f| f.combo).unwrap_or_default();
    for row in rows {
        let s = row.shell;
        let (apical, basal) = if s.set == Set::Collapse {
            smallest_area_fractions(row.result.summary.as_ref())
        } else {
            (f64::NAN, f64::NAN)
        };
        let combo = if s.set == Set::Faceting {
            s.combo
        } else {
            first
        };
        let k_ico = main_k(fits, combo);
        let x = if s.set == Set::Reference {
            row.fvk()
        } else {
            k_ico * row.fvk()
        };
        let both =
            |key: &str| CellCentre::ALL.map(|c| Cell::Num(row.with_centre(c).observable(key)));
        let [ac, av] = both("asphericity");
        let [rc, rv] = both("mean_radius");
        let [fc, fv] = both("fvk_number");
        let num = Cell::Num;
        let get = |k: &str| Cell::Num(row.get(k));
        csv.push(vec![
            Cell::Text(s.model().into()),
            Cell::Text(s.set.label().into()),
            num(s.gamma),
            num(s.h.into()),
            num(s.k.into()),
            get("cells"),
            num(s.delta_gamma),
            num(row.alpha()),
            num(row.mean_radius()),
            num(row.fvk()),
            num(x),
            num(k_ico),
            num(f64::from(u8::from(in_fit(row)))),
            get("defect_radius_excess"),
            Cell::Text(describe(&events(row.result.summary.as_ref()))),
            num(apical),
            num(basal),
            num(super::fig5_stability::lowest_eigenvalue(row)),
            get("converged"),
            get("steps"),
            get("max_force"),
            get("max_volume_error"),
            get("wall_seconds"),
            Cell::Text(combo.label().split('_').next().unwrap_or("").into()),
            Cell::Text(if combo.t1 { "on" } else { "off" }.into()),
            ac,
            av,
            rc,
            rv,
            fc,
            fv,
            get("time"),
            get("max_area_change"),
            get("t1_performed"),
        ]);
    }
    csv.write(&out.join("fig5.csv"))
}

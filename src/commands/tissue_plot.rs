//! After `epivm run`: a growth run's `tissue.csv` (the `tissue_csv` writer) drawn as
//! `tissue_sides.png`, the fractions of 4- to 8-sided apical faces against the cell count.

use std::path::Path;

use epivm_core::error::EpivmError;

use crate::plot::{write_png, Chart, Series};

/// Draws `dir/tissue_sides.png` from `dir/tissue.csv` when the run wrote one; returns its path.
pub fn plot_tissue_sides(dir: &Path) -> Result<Option<std::path::PathBuf>, EpivmError> {
    let csv = dir.join("tissue.csv");
    let Ok(text) = std::fs::read_to_string(&csv) else {
        return Ok(None);
    };
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name);
    let Some(cells) = column("cells") else {
        return Ok(None);
    };
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.parse().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    let series: Vec<Series> = (4..=8)
        .filter_map(|n| {
            let k = column(&format!("sides_{n}"))?;
            let points = rows.iter().map(|r| (r[cells], r[k])).collect();
            Some(Series::new(format!("{n} sides"), points))
        })
        .collect();
    let path = dir.join("tissue_sides.png");
    let chart = Chart::new(
        "Apical polygon sides during growth",
        "cells",
        "fraction of cells",
    );
    write_png(&path, &chart, &series)?;
    Ok(Some(path))
}

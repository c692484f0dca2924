//! relax.png from relax.csv: the speed–accuracy frontier of `epivm bench relax`, redrawn from
//! the CSV alone (`epivm bench relax --plot-only`), so a committed CSV can be re-plotted without
//! re-running the benchmark.
//!
//! One series per problem and solver: (wall time, relative energy error) of each target it
//! reached (the 1e-7 target is left out, as the benchmark's table has it beside 1e-6 and 1e-8).
//! Runs that hit the wall-time cap (`note` "capped at …") are crosses in their run's colour at
//! their last state, with one black cross in the legend saying so.

use std::path::Path;

use epivm_core::error::EpivmError;

use crate::plot::{self, Chart, Marker, Scale, Series};

/// Splits a CSV line at commas outside double quotes.
fn fields(line: &str) -> Vec<String> {
    let (mut out, mut cur, mut quoted) = (Vec::new(), String::new(), false);
    for ch in line.chars() {
        match ch {
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut cur)),
            _ => cur.push(ch),
        }
    }
    out.push(cur);
    out
}

/// The series of relax.csv's text.
pub fn series_from_csv(text: &str) -> Result<Vec<Series>, String> {
    let mut lines = text.lines();
    let header = fields(lines.next().ok_or("empty relax.csv")?);
    let col = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or(format!("relax.csv has no column `{name}`"))
    };
    let [problem, solver, target, converged, wall, error, note] = [
        "problem",
        "solver",
        "target_force",
        "converged",
        "wall_seconds",
        "relative_energy_error",
        "note",
    ]
    .map(col);
    let (problem, solver, target, converged, wall, error, note) =
        (problem?, solver?, target?, converged?, wall?, error?, note?);
    let mut series: Vec<Series> = Vec::new();
    let mut capped = Series {
        marker: Marker::Cross,
        ..Series::new("capped (not converged; last state)", Vec::new())
    };
    let mut cap_label = None;
    for (i, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let f = fields(line);
        let num = |c: usize| -> Result<f64, String> {
            let v = f
                .get(c)
                .ok_or(format!("relax.csv line {}: too few fields", i + 2))?;
            v.parse()
                .map_err(|_| format!("relax.csv line {}: `{v}` is not a number", i + 2))
        };
        let label = format!("{} {}", f[problem], f[solver]);
        if series.last().is_none_or(|s| s.label != label) {
            series.push(Series::new(label, Vec::new()));
        }
        let point = (num(wall)?, num(error)?);
        if f[converged] == "true" {
            if num(target)? != 1e-7 {
                series.last_mut().expect("pushed").points.push(point);
            }
        } else if f[note].starts_with("capped") {
            cap_label.get_or_insert_with(|| f[note].clone());
            let run = series.last_mut().expect("pushed");
            if !run.capped.contains(&point) {
                run.capped.push(point);
            }
        }
    }
    if let Some(cap) = cap_label {
        capped.label = format!("{cap} (not converged; last state, in its run's colour)");
        series.push(capped);
    }
    Ok(series)
}

/// Draws `png` from `csv`.
pub fn plot(csv: &Path, png: &Path) -> Result<(), EpivmError> {
    let text = std::fs::read_to_string(csv).map_err(|e| EpivmError::io(csv, e))?;
    let series =
        series_from_csv(&text).map_err(|e| EpivmError::io(csv, std::io::Error::other(e)))?;
    let chart = Chart {
        x_scale: Scale::Log,
        y_scale: Scale::Log,
        legend_headroom: 0.65,
        ..Chart::new(
            "speed–accuracy frontier (max force 1e-4, 1e-6, 1e-8)",
            "wall time [s]",
            "relative energy error vs L-BFGS at 1e-10",
        )
    };
    plot::write_png(png, &chart, &series)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_come_from_the_csv_with_capped_runs_apart() {
        let text = "problem,cells,solver,target_force,converged,reached_force,steps,gradient_evaluations,wall_seconds,energy,relative_energy_error,asphericity,asphericity_error,note\n\
            p,1,euler,1e-4,true,1,1,1,1.5,1,1e-5,1,1,\"\"\n\
            p,1,euler,1e-6,false,1,1,1,240.0,1,2e-5,1,1,\"capped at 240 s\"\n\
            p,1,euler,1e-7,false,1,1,1,240.0,1,2e-5,1,1,\"capped at 240 s\"\n\
            p,1,lbfgs,1e-7,true,1,1,1,0.5,1,1e-9,1,1,\"\"\n\
            p,1,lbfgs,1e-8,true,1,1,1,0.6,1,1e-12,1,1,\"\"\n";
        let series = series_from_csv(text).unwrap();
        assert_eq!(series.len(), 3);
        assert_eq!(series[0].points, vec![(1.5, 1e-5)]);
        assert_eq!(series[1].points, vec![(0.6, 1e-12)], "1e-7 left out");
        assert_eq!(
            series[0].capped,
            vec![(240.0, 2e-5)],
            "one cross per capped run, on its own series"
        );
        assert!(series[1].capped.is_empty());
        // The legend's entry for the crosses: no points of its own.
        assert_eq!(series[2].marker, Marker::Cross);
        assert!(series[2].points.is_empty() && series[2].capped.is_empty());
        assert!(series[2].label.starts_with("capped at 240 s"));
    }
}

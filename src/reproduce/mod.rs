//! `epivm reproduce`: the sweeps behind the paper's figures, run through [`crate::sweep`]
//! (parallel, resumable, with a progress bar), compared with the continuum theory of
//! `epivm_plugins::theory`, written as a CSV of every point and PNG panels.
//!
//! Every point is a `hex_plate` (seed 1, noise 0.02) relaxed by `lbfgs` to a projected force of
//! 1e-8 under `surface_tension` and `volume_constraint`, with `orthogonal_boundary`, the
//! figure's boundary conditions and the `plate_strain` observables. A point's folder
//! (`<out>/points/ID/summary.json`) is reused on a rerun: delete `<out>` after changing the code.

use std::io::Write;
use std::path::{Path, PathBuf};

use epivm_core::error::EpivmError;

use crate::sweep::{run_sweep, PointResult, SweepPoint};

/// The compressed-plate sweep shared by Fig. 4 and Table S1.
pub mod buckling;
/// The bulk value of a plate measurement: a line in 1/√A over plate sizes.
pub mod edge_extrapolation;
/// Figure 2: bulk and Young's moduli and the Poisson ratio of stretched plates.
pub mod fig2;
/// Figure 3: bending rigidity and saddle-splay modulus of bent plates.
pub mod fig3;
/// Figure 4: buckling of a compressed, simply supported plate.
pub mod fig4;
/// Fig. 4's thresholds: the Hessian's zero crossing against Timoshenko, over plate sizes.
pub mod fig4_threshold;
/// Figure 5: icosahedral faceting of shells, defect patterning and membrane collapse.
pub mod fig5;
/// Fig. 5(c): collapse events and the smallest apical/basal area fractions of a point.
pub mod fig5_collapse;
/// Fig. 5: k_ico for every cell centre × protocol × T1 combination.
pub mod fig5_combos;
/// fig5.csv: every point, both cell centres.
pub mod fig5_csv;
/// Fig. 5(a): the k_ico fit of the VM asphericities onto the reference curve.
pub mod fig5_fit;
/// Fig. 5(a): which rows enter the k_ico fit, and the fits.
pub mod fig5_kico;
/// fig5.png: the faceting and the patterning panels.
pub mod fig5_plots;
/// Fig. 5: the relaxed and the paper's protocol of a shell, T1 transitions off or on.
pub mod fig5_protocol;
/// The shells' lowest Hessian eigenvalue across sizes.
pub mod fig5_stability;
/// The printed report of Fig. 5.
pub mod fig5_table;
/// The panels of Figs. 2 and 3 from the measured rows and the theory.
pub mod panels;
/// PNG panels in the paper's style (plotters, DejaVu Sans through ab_glyph).
pub mod plots;
/// Table S1: pre- and post-buckling slopes of the compressed plate.
pub mod table_s1;

/// Tensions Γa = Γb = Γ of the paper's figures.
pub const GAMMAS: [f64; 3] = [0.7, 1.0, 1.3];

/// What to run and where.
#[derive(Clone, Debug)]
pub struct Options {
    /// A reduced sweep (seconds) for tests.
    pub quick: bool,
    /// Output folder (the CSV, the PNGs and `points/`).
    pub out: PathBuf,
    /// Points run at a time.
    pub jobs: usize,
    /// Show the progress bar.
    pub progress: bool,
    /// Fig. 5's protocols, T1 settings and restrictions.
    pub fig5: fig5::Fig5Options,
}

/// A plate: size (nx, ny) and tension Γ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plate {
    pub nx: u32,
    pub ny: u32,
    pub gamma: f64,
}

impl Plate {
    /// Size label, e.g. `10x10`.
    pub fn size(&self) -> String {
        format!("{}x{}", self.nx, self.ny)
    }

    /// The number of cells.
    pub fn cells(&self) -> f64 {
        f64::from(self.nx * self.ny)
    }
}

/// The scene text of one point: `boundary_conditions` are RON entries after `orthogonal_boundary`.
pub fn plate_scene(name: &str, plate: Plate, boundary_conditions: &str) -> String {
    let Plate { nx, ny, gamma } = plate;
    format!(
        r#"Scene(
    name: "{name}",
    seed: 1,
    generator: (name: "hex_plate", params: (nx: {nx}, ny: {ny}, gamma_apical: {gamma:?}, gamma_basal: {gamma:?}, noise: 0.02)),
    forces: [(name: "surface_tension")],
    constraints: [(name: "volume_constraint")],
    boundary_conditions: [(name: "orthogonal_boundary"), {boundary_conditions}],
    modifiers: [(name: "plate_strain")],
    solver: (name: "lbfgs", stop: (max_force: 1e-8, max_steps: 20000)),
)"#
    )
}

/// A point with its parameters (the first are Γ and the size).
pub fn point(plate: Plate, extra: &[(&str, String)], scene: String) -> SweepPoint {
    let mut params = vec![
        ("gamma".to_owned(), format!("{:?}", plate.gamma)),
        ("size".to_owned(), plate.size()),
    ];
    params.extend(extra.iter().map(|(k, v)| (k.to_string(), v.clone())));
    SweepPoint { params, scene }
}

/// Runs the points; fails on a point that errored, warns about one that did not converge.
pub fn run_points(
    points: Vec<SweepPoint>,
    options: &Options,
) -> Result<Vec<PointResult>, EpivmError> {
    let results = run_sweep(points, &options.out, options.jobs, options.progress)?;
    let failed: Vec<String> = results
        .iter()
        .filter_map(|r| Some(format!("{}: {}", r.point.id(), r.error.as_ref()?)))
        .collect();
    if !failed.is_empty() {
        let message = format!("{} point(s) failed: {}", failed.len(), failed.join("; "));
        return Err(EpivmError::io(&options.out, message));
    }
    for r in results
        .iter()
        .filter(|r| value(r, "converged") != Some(1.0))
    {
        eprintln!(
            "warning: point {} did not converge (kept, see the CSV)",
            r.point.id()
        );
    }
    Ok(results)
}

/// A number from a point's summary (`true`/`false` read as 1/0).
pub fn value(result: &PointResult, key: &str) -> Option<f64> {
    let v = result.summary.as_ref()?.get(key)?;
    v.as_f64()
        .or_else(|| v.as_bool().map(|b| f64::from(u8::from(b))))
}

/// A parameter of a point.
pub fn param<'a>(result: &'a PointResult, key: &str) -> &'a str {
    result
        .point
        .params
        .iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| v.as_str())
        .unwrap_or("")
}

/// The plate's own energy (without the load potential): energy density × initial area.
pub fn plate_energy(result: &PointResult) -> f64 {
    value(result, "energy_density").unwrap_or(f64::NAN)
        * value(result, "initial_midplane_area").unwrap_or(f64::NAN)
}

/// A CSV table: a header and rows of cells.
#[derive(Debug, Default)]
pub struct Csv {
    pub header: Vec<&'static str>,
    pub rows: Vec<Vec<String>>,
}

impl Csv {
    pub fn new(header: &[&'static str]) -> Self {
        Self {
            header: header.to_vec(),
            rows: Vec::new(),
        }
    }

    /// Appends a row of numbers and labels (numbers with 10 significant digits).
    pub fn push(&mut self, row: Vec<Cell>) {
        debug_assert_eq!(row.len(), self.header.len());
        self.rows
            .push(row.into_iter().map(|c| c.to_string()).collect());
    }

    /// Writes the table atomically.
    pub fn write(&self, path: &Path) -> Result<(), EpivmError> {
        let mut text = self.header.join(",") + "\n";
        for row in &self.rows {
            text += &(row.join(",") + "\n");
        }
        epivm_writers::atomic::write_atomically(path, |w| w.write_all(text.as_bytes()))
            .map_err(|e| EpivmError::io(path, std::io::Error::other(e.to_string())))
    }
}

/// One CSV cell.
pub enum Cell {
    Num(f64),
    Text(String),
}

impl std::fmt::Display for Cell {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Cell::Num(v) if v.is_finite() => write!(f, "{v:.10e}"),
            Cell::Num(_) => Ok(()),
            Cell::Text(s) => write!(f, "{s}"),
        }
    }
}

/// Relative deviation in percent.
pub fn percent(measured: f64, theory: f64) -> f64 {
    100.0 * (measured / theory - 1.0)
}

/// Least-squares line y = a + b x through the points; (a, b).
pub fn fit_line(points: &[(f64, f64)]) -> (f64, f64) {
    let n = points.len() as f64;
    let (mx, my) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let sxx: f64 = points.iter().map(|(x, _)| (x - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    if points.len() < 2 || sxx == 0.0 {
        return (my, 0.0);
    }
    let b = sxy / sxx;
    (my - b * mx, b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scenes_parse_and_lines_fit() {
        let plate = Plate {
            nx: 4,
            ny: 3,
            gamma: 0.7,
        };
        let text = plate_scene(
            "t",
            plate,
            r#"(name: "edge_stress", params: (sigma_xx: 0.1))"#,
        );
        let scene = epivm_core::scene::Scene::from_ron(&text, "t").unwrap();
        assert_eq!(scene.boundary_conditions.len(), 2);
        assert_eq!(point(plate, &[], text).id(), "gamma_0.7__size_4x3");
        let (a, b) = fit_line(&[(0.0, 1.0), (1.0, 3.0), (2.0, 5.0)]);
        assert!((a - 1.0).abs() < 1e-14 && (b - 2.0).abs() < 1e-14);
        assert_eq!(Cell::Num(f64::NAN).to_string(), "");
    }
}

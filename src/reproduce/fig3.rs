//! Fig. 3: bent plates. Every lateral-edge centre is held on a cylinder (`midplane_cylinder`)
//! or a sphere (`midplane_sphere`) of curvature c; E(0) is the plate held flat (c = 0, same
//! conditions). With A the mid-plane area of that relaxed flat plate (≈ the undeformed area the
//! theory's densities refer to):
//! * cylinder (H = c, K = 0): κ = 2(E(c) − E(0))/(c² A); k_c = κ/κ(k_c = 1) fitted at Γ = 1 as
//!   the c → 0 intercept of a line in c² through c ≤ 0.05 on the largest plate;
//! * sphere (H = 2c, K = c²): (E(c) − E(0) − E_FEM)/(c² A) = 2κ + κ_G, so
//!   κ_G = that − 2κ_theory(k_c). The theory's corrected κ_G (Eq. (S41)) is defined so that the
//!   sphere energy 2 k_c κ₁ + k_G κ_G₁ equals the uncorrected 2κ₁ + κ_G₁: subtracting κ with the
//!   *same* k_c makes measured − theory independent of k_c. `kappa_g_with_measured_kappa`
//!   subtracts the cylinder's measured κ at the same c instead.
//!
//! The free edges add a share ∝ perimeter/area ∝ 1/√A to both moduli (to κ_G far more than to
//! κ), so `fig3_bulk.csv` extrapolates each Γ's smallest-c κ and κ_G over all plate sizes to
//! 1/√A = 0 ([`super::edge_extrapolation`]): the bulk moduli the closed forms describe. Its
//! `theory` column uses the k_c this run fitted (`k_c_fit`), so at Γ = 1 the cylinder's κ agrees
//! partly by construction; `*_kc_paper` columns compare with the paper's k_c ≈ 1.26 instead
//! (κ_G's absolute error is the same under both, see above).
//!
//! E_FEM is the stretching energy of the sphere's deflection on the Lx × Ly rectangle
//! (supplement V; Lx = √3 nx s, Ly = 3/2 ny s with N ζ s² = A), μ = G/2, λ = G, Richardson-
//! extrapolated from 64² and 128² elements. A pale band beneath each line: the exact mean-field
//! bent-cell energy (supplement III before its Taylor expansion), with k_c on the cylinder.

use epivm_core::error::EpivmError;
use epivm_plugins::theory::bending::{bending_rigidity, saddle_splay_modulus};
use epivm_plugins::theory::bent_cell::bent_cell_energy_density;
use epivm_plugins::theory::fem::{richardson, sphere_stretching_energy};
use epivm_plugins::theory::reference::h_min;
use epivm_plugins::theory::{DEFAULT_K_C, ZETA};

use super::edge_extrapolation::{extrapolate, EdgeFit};
use super::{fit_line, param, percent, plate_energy, plate_scene, point, value, Cell, Csv};
use super::{Options, Plate, GAMMAS};
use crate::sweep::PointResult;

pub(super) struct Row {
    pub(super) plate: Plate,
    pub(super) sphere: bool,
    pub(super) c: f64,
    pub(super) area: f64,
    pub(super) delta: f64,
    pub(super) fem: f64,
    /// κ (cylinder) or 2κ + κ_G (sphere).
    pub(super) coefficient: f64,
    pub(super) result: PointResult,
}

fn setup(quick: bool) -> (Vec<(u32, u32)>, Vec<f64>) {
    if quick {
        (vec![(8, 8)], vec![0.02, 0.05])
    } else {
        let sizes = vec![(10, 10), (16, 18), (24, 28), (31, 35)];
        (sizes, vec![0.01, 0.02, 0.03, 0.05, 0.07, 0.09])
    }
}

fn scene(plate: Plate, surface: &str, c: f64) -> String {
    let bc = format!("(name: \"{surface}\", params: (curvature: {c:?}))");
    plate_scene("fig3", plate, &bc)
}

/// Richardson-extrapolated FEM stretching energy of the sphere of curvature c on lx × ly.
fn fem_energy(lx: f64, ly: f64, c: f64, g: f64) -> f64 {
    let e = |n| sphere_stretching_energy(lx, ly, 1.0 / c, 0.5 * g, g, n, n).unwrap_or(f64::NAN);
    richardson(e(64), e(128))
}

/// Whether the sphere of curvature c covers the generated plate's rectangle with a margin.
fn fem_fits(plate: Plate, c: f64) -> bool {
    let s = (2.0 / (9.0 * 2.0 * plate.gamma)).cbrt();
    let (lx, ly) = (
        3f64.sqrt() * f64::from(plate.nx) * s,
        1.5 * f64::from(plate.ny) * s,
    );
    c * 0.5 * lx.hypot(ly) < 0.95
}

/// Mean-field exact (κ, 2κ + κ_G) at curvature c from the bent-cell energy.
pub(super) fn exact(g: f64, c: f64, k_c: f64) -> (f64, f64) {
    let h = h_min(g);
    let e = |c1, c2| bent_cell_energy_density(0.5 * g, 0.5 * g, h, c1, c2);
    let flat = e(0.0, 0.0);
    (
        k_c * 2.0 * (e(c, 0.0) - flat) / (c * c),
        (e(c, c) - flat) / (c * c),
    )
}

/// Runs the sweep and writes fig3.csv, fig3.png and the table.
pub fn reproduce(options: &Options) -> Result<(), EpivmError> {
    let (sizes, curvatures) = setup(options.quick);
    let plates: Vec<Plate> = GAMMAS
        .iter()
        .flat_map(|&gamma| sizes.iter().map(move |&(nx, ny)| Plate { nx, ny, gamma }))
        .collect();
    let mut points = Vec::new();
    for &plate in &plates {
        let flat = [("shape", "flat".into()), ("c", "0".into())];
        points.push(point(plate, &flat, scene(plate, "midplane_cylinder", 0.0)));
        for (sphere, shape) in [(false, "cylinder"), (true, "sphere")] {
            let surface = if sphere {
                "midplane_sphere"
            } else {
                "midplane_cylinder"
            };
            for &c in curvatures
                .iter()
                .filter(|&&c| !sphere || fem_fits(plate, c))
            {
                let extra = [("shape", shape.into()), ("c", format!("{c:?}"))];
                points.push(point(plate, &extra, scene(plate, surface, c)));
            }
        }
    }
    let results = super::run_points(points, options)?;
    let rows = measure(&results, &plates);
    let k_c = fit_k_c(&rows, &sizes);
    write_csv(&rows, k_c, &options.out.join("fig3.csv"))?;
    print_table(&rows, k_c, &sizes);
    let bulk = bulk_moduli(&rows, k_c, &sizes);
    write_bulk_csv(&bulk, &options.out.join("fig3_bulk.csv"))?;
    print_bulk(&bulk);
    super::panels::fig3(
        &rows,
        k_c,
        &sizes,
        &curvatures,
        &options.out.join("fig3.png"),
    )
}

fn measure(results: &[PointResult], plates: &[Plate]) -> Vec<Row> {
    let mut rows = Vec::new();
    for &plate in plates {
        let gamma = format!("{:?}", plate.gamma);
        let mine =
            |r: &&PointResult| param(r, "gamma") == gamma && param(r, "size") == plate.size();
        let Some(flat) = results
            .iter()
            .filter(mine)
            .find(|r| param(r, "shape") == "flat")
        else {
            continue;
        };
        let area = value(flat, "midplane_area").unwrap_or(f64::NAN);
        let s = (area / (plate.cells() * ZETA)).sqrt();
        let (lx, ly) = (
            3f64.sqrt() * f64::from(plate.nx) * s,
            1.5 * f64::from(plate.ny) * s,
        );
        for r in results
            .iter()
            .filter(mine)
            .filter(|r| param(r, "shape") != "flat")
        {
            let sphere = param(r, "shape") == "sphere";
            let c: f64 = param(r, "c").parse().unwrap_or(f64::NAN);
            let delta = plate_energy(r) - plate_energy(flat);
            let fem = if sphere {
                fem_energy(lx, ly, c, 2.0 * plate.gamma)
            } else {
                0.0
            };
            let coefficient = if sphere {
                (delta - fem) / (c * c * area)
            } else {
                2.0 * delta / (c * c * area)
            };
            let result = r.clone();
            rows.push(Row {
                plate,
                sphere,
                c,
                area,
                delta,
                fem,
                coefficient,
                result,
            });
        }
    }
    rows
}

/// The c → 0 intercept of the coefficient against c² through c ≤ 0.05.
fn intercept(rows: &[Row], plate: Plate, sphere: bool) -> f64 {
    let points: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.plate == plate && r.sphere == sphere && r.c <= 0.05 + 1e-12)
        .map(|r| (r.c * r.c, r.coefficient))
        .collect();
    if points.is_empty() {
        f64::NAN
    } else {
        fit_line(&points).0
    }
}

/// k_c at Γ = 1 on the largest plate.
fn fit_k_c(rows: &[Row], sizes: &[(u32, u32)]) -> f64 {
    let &(nx, ny) = sizes.last().expect("at least one size");
    intercept(rows, Plate { nx, ny, gamma: 1.0 }, false) / bending_rigidity(2.0, 1.0)
}

/// κ_G from a sphere row: coefficient − 2 κ_theory(k_c).
pub(super) fn kappa_g(row: &Row, k_c: f64) -> f64 {
    row.coefficient - 2.0 * bending_rigidity(2.0 * row.plate.gamma, k_c)
}

fn write_csv(rows: &[Row], k_c: f64, path: &std::path::Path) -> Result<(), EpivmError> {
    let mut csv = Csv::new(&[
        "gamma",
        "nx",
        "ny",
        "shape",
        "c",
        "midplane_area_flat",
        "delta_energy",
        "fem_stretching_energy",
        "measured_kappa",
        "measured_kappa_g",
        "kappa_g_with_measured_kappa",
        "k_c_fit",
        "theory_kappa_kc1",
        "theory_kappa_kc_fit",
        "theory_kappa_kc_1.26",
        "theory_kappa_g_kc_fit",
        "theory_kappa_g_kc_1.26",
        "theory_exact_cell_kappa_or_2kappa_plus_kappa_g",
        "converged",
        "max_force",
        "max_volume_error",
        "steps",
        "wall_seconds",
    ]);
    for row in rows {
        let g = 2.0 * row.plate.gamma;
        let num = Cell::Num;
        let cylinder = rows
            .iter()
            .find(|r| !r.sphere && r.plate == row.plate && r.c == row.c);
        let (kappa, kg, kg_measured) = if row.sphere {
            let measured = cylinder.map_or(f64::NAN, |r| row.coefficient - 2.0 * r.coefficient);
            (f64::NAN, kappa_g(row, k_c), measured)
        } else {
            (row.coefficient, f64::NAN, f64::NAN)
        };
        let (ex_k, ex_s) = exact(g, row.c, k_c);
        let get = |k: &str| Cell::Num(value(&row.result, k).unwrap_or(f64::NAN));
        csv.push(vec![
            num(row.plate.gamma),
            num(row.plate.nx.into()),
            num(row.plate.ny.into()),
            Cell::Text(if row.sphere { "sphere" } else { "cylinder" }.into()),
            num(row.c),
            num(row.area),
            num(row.delta),
            num(row.fem),
            num(kappa),
            num(kg),
            num(kg_measured),
            num(k_c),
            num(bending_rigidity(g, 1.0)),
            num(bending_rigidity(g, k_c)),
            num(bending_rigidity(g, DEFAULT_K_C)),
            num(saddle_splay_modulus(g, k_c)),
            num(saddle_splay_modulus(g, DEFAULT_K_C)),
            num(if row.sphere { ex_s } else { ex_k }),
            get("converged"),
            get("max_force"),
            get("max_volume_error"),
            get("steps"),
            get("wall_seconds"),
        ]);
    }
    csv.write(path)
}

fn print_table(rows: &[Row], k_c: f64, sizes: &[(u32, u32)]) {
    println!("Fig. 3: κ = 2ΔE/(c²A) (cylinder), κ_G = (ΔE − E_FEM)/(c²A) − 2κ(k_c) (sphere)");
    println!(
        "{:>5} {:>6} {:>8} {:>6} {:>11} {:>11} {:>9} {:>9} {:>9}",
        "Γ", "size", "shape", "c", "ΔE", "E_FEM", "measured", "theory", "Δ"
    );
    for r in rows {
        let g = 2.0 * r.plate.gamma;
        let (m, t) = if r.sphere {
            (kappa_g(r, k_c), saddle_splay_modulus(g, k_c))
        } else {
            (r.coefficient, bending_rigidity(g, k_c))
        };
        let shape = if r.sphere { "sphere" } else { "cylinder" };
        println!(
            "{:>5.1} {:>6} {:>8} {:>6.3} {:>11.4e} {:>11.4e} {:>9.4} {:>9.4} {:>+9.4}",
            r.plate.gamma,
            r.plate.size(),
            shape,
            r.c,
            r.delta,
            r.fem,
            m,
            t,
            m - t
        );
    }
    println!("\nfitted k_c (Γ = 1, c → 0 intercept): {k_c:.4} (paper ≈ 1.26; issue: [1.20, 1.32])");
    for &(nx, ny) in sizes {
        for &gamma in &GAMMAS {
            let (plate, g) = (Plate { nx, ny, gamma }, 2.0 * gamma);
            let (k0, s0) = (intercept(rows, plate, false), intercept(rows, plate, true));
            let (kt, kgt) = (bending_rigidity(g, k_c), saddle_splay_modulus(g, k_c));
            let kg0 = s0 - 2.0 * kt;
            let smallest = |sphere| {
                rows.iter()
                    .filter(|r| r.plate == plate && r.sphere == sphere)
                    .min_by(|a, b| a.c.total_cmp(&b.c))
            };
            let (ks, kgs) = (
                smallest(false).map_or(f64::NAN, |r| r.coefficient),
                smallest(true).map_or(f64::NAN, |r| kappa_g(r, k_c)),
            );
            println!(
                "Γ = {gamma:.1} {:>6}: k_c(this Γ) = {:.4}; κ0 = {k0:.4}, κ(c_min) = {ks:.4} vs {kt:.4} ({:+.2} %, {:+.2} %); \
                 κG0 = {kg0:.4}, κG(c_min) = {kgs:.4} vs {kgt:.4} (Δ {:+.4}, {:+.4}; {:+.1} %)",
                plate.size(), k0 / bending_rigidity(g, 1.0), percent(k0, kt), percent(ks, kt), kg0 - kgt, kgs - kgt, percent(kgs, kgt)
            );
        }
    }
}

/// A bulk modulus at one Γ: the smallest-c values of every plate size extrapolated in 1/√A.
pub(super) struct BulkModulus {
    pub(super) gamma: f64,
    /// κ_G (sphere) or κ (cylinder).
    pub(super) sphere: bool,
    pub(super) c: f64,
    /// With the k_c fitted by the same run (at Γ = 1 on the largest plate: at Γ = 1 the
    /// cylinder's agreement is then partly self-referenced).
    pub(super) theory: f64,
    pub(super) fit: Option<EdgeFit>,
    /// The k_c of `theory`.
    pub(super) k_c: f64,
    /// With the paper's k_c ≈ 1.26 ([`DEFAULT_K_C`]).
    pub(super) theory_paper: f64,
    /// The extrapolation with κ_G measured against κ(1.26) (the cylinder's: the same as `fit`).
    pub(super) fit_paper: Option<EdgeFit>,
}

fn bulk_moduli(rows: &[Row], k_c: f64, sizes: &[(u32, u32)]) -> Vec<BulkModulus> {
    let mut out = Vec::new();
    for &gamma in &GAMMAS {
        let g = 2.0 * gamma;
        for sphere in [false, true] {
            let smallest: Vec<&Row> = sizes
                .iter()
                .filter_map(|&(nx, ny)| {
                    let plate = Plate { nx, ny, gamma };
                    let mine = rows
                        .iter()
                        .filter(|r| r.plate == plate && r.sphere == sphere);
                    mine.min_by(|a, b| a.c.total_cmp(&b.c))
                })
                .collect();
            let modulus = |r: &Row, k: f64| {
                if sphere {
                    kappa_g(r, k)
                } else {
                    r.coefficient
                }
            };
            let points = |k: f64| -> Vec<(f64, f64)> {
                smallest.iter().map(|r| (r.area, modulus(r, k))).collect()
            };
            let theory = |k: f64| {
                if sphere {
                    saddle_splay_modulus(g, k)
                } else {
                    bending_rigidity(g, k)
                }
            };
            let c = smallest.iter().map(|r| r.c).fold(f64::NAN, f64::max);
            out.push(BulkModulus {
                gamma,
                sphere,
                c,
                theory: theory(k_c),
                fit: extrapolate(&points(k_c)),
                k_c,
                theory_paper: theory(DEFAULT_K_C),
                fit_paper: extrapolate(&points(DEFAULT_K_C)),
            });
        }
    }
    out
}

fn write_bulk_csv(rows: &[BulkModulus], path: &std::path::Path) -> Result<(), EpivmError> {
    let mut csv = Csv::new(&[
        "gamma",
        "modulus",
        "c",
        "sizes",
        "bulk",
        "edge_slope",
        "max_residual",
        "theory",
        "relative_error",
        "absolute_error",
        "k_c_fit",
        "bulk_kc_paper",
        "theory_kc_paper",
        "relative_error_kc_paper",
        "absolute_error_kc_paper",
    ]);
    for b in rows {
        let bulk_paper = b.fit_paper.map_or(f64::NAN, |f| f.bulk);
        let fit = |f: fn(&EdgeFit) -> f64| Cell::Num(b.fit.as_ref().map_or(f64::NAN, f));
        let bulk = b.fit.map_or(f64::NAN, |f| f.bulk);
        csv.push(vec![
            Cell::Num(b.gamma),
            Cell::Text(if b.sphere { "kappa_G" } else { "kappa" }.into()),
            Cell::Num(b.c),
            fit(|f| f.sizes as f64),
            Cell::Num(bulk),
            fit(|f| f.slope),
            fit(|f| f.max_residual),
            Cell::Num(b.theory),
            Cell::Num(bulk / b.theory - 1.0),
            Cell::Num(bulk - b.theory),
            Cell::Num(b.k_c),
            Cell::Num(bulk_paper),
            Cell::Num(b.theory_paper),
            Cell::Num(bulk_paper / b.theory_paper - 1.0),
            Cell::Num(bulk_paper - b.theory_paper),
        ]);
    }
    csv.write(path)
}

fn print_bulk(rows: &[BulkModulus]) {
    println!("\nbulk moduli (smallest-c values extrapolated in 1/√A over the plate sizes):");
    for b in rows {
        let name = if b.sphere { "κG" } else { "κ " };
        let Some(f) = b.fit else {
            println!(
                "Γ = {:.1} {name}: one plate size, no extrapolation",
                b.gamma
            );
            continue;
        };
        println!(
            "Γ = {:.1} {name} at c = {}: {:.4} vs {:.4} ({:+.2} %, Δ {:+.4}) with this run's k_c = {:.4}; \
             edge slope {:+.3}, largest residual {:.1e} over {} sizes",
            b.gamma,
            b.c,
            f.bulk,
            b.theory,
            percent(f.bulk, b.theory),
            f.bulk - b.theory,
            b.k_c,
            f.slope,
            f.max_residual,
            f.sizes
        );
        if let Some(p) = b.fit_paper {
            println!(
                "          with the paper's k_c = {DEFAULT_K_C}: {:.4} vs {:.4} ({:+.2} %, Δ {:+.4})",
                p.bulk,
                b.theory_paper,
                percent(p.bulk, b.theory_paper),
                p.bulk - b.theory_paper
            );
        }
    }
}

//! Fig. 2: stretched plates. Isotropic (σxx = σyy) and uniaxial (σyy = 0) `edge_stress` on
//! plates of Γ ∈ {0.7, 1.0, 1.3}; B = σxx/(2εxx) (the paper's "B = εxx/2σxx" is inverted),
//! Y = σxx/εxx and ν = −εyy/εxx against the linear theory (3/2 G, ν = 1/2), the paper's cubic
//! Y_nl, B_nl, ν_nl and the exact nonlinear energy's *stress secant* (the measured ratios are
//! stress secants; Y_nl and B_nl are energy secants, which differ at first order in ε).
//!
//! Stresses are chosen from the exact law for target strains 0.01 … 0.15 (isotropic: … 0.125).
//! Compression is left out: a free plate buckles (Euler: σ ≈ −π²κ/L_x² ≈ −0.03 for (10, 10) at
//! Γ = 1; σxx = −0.06 folds it). The mid-plane is held flat (`midplane_cylinder` with c = 0):
//! with κ_G > 0 a free flat plate is unstable to saddles, and at Γ = 1 the seeded noise does turn
//! an unloaded (10, 10) plate into a saddle; held flat, the in-plane response is that of the
//! symmetric flat equilibrium (where the constraint force vanishes), whose moduli the theory
//! predicts. Strains are measured from
//! `plate_strain`'s edge nodes relative to the relaxed unloaded plate (the `reference` point of
//! the same Γ and size), stresses are nominal (per unloaded edge length).
//!
//! `fig2_bulk.csv`: the free edges add a share ∝ 1/√A to every ratio (much more to the energy
//! secant, since the boundary cells' energy changes at first order in ε), so each ratio's
//! relative deviation from a law, at the same Γ, mode and target strain, is extrapolated over
//! the plate sizes to 1/√A = 0 ([`super::edge_extrapolation`]): the bulk deviation.

use epivm_core::error::EpivmError;
use epivm_plugins::theory::nonlinear::{biaxial, exact_poisson_ratio, uniaxial};
use epivm_plugins::theory::stretching::{
    bulk_modulus_cubic, poisson_ratio_cubic, young_modulus, young_modulus_cubic,
};

use super::edge_extrapolation::{extrapolate, EdgeFit};
use super::{fit_line, param, percent, plate_energy, plate_scene, point, value, Cell, Csv};
use super::{Options, Plate, GAMMAS};
use crate::sweep::PointResult;

/// One loaded point with its measurements.
pub(super) struct Row {
    pub(super) plate: Plate,
    pub(super) uniaxial: bool,
    pub(super) target: f64,
    pub(super) sigma: (f64, f64),
    pub(super) nominal: f64,
    pub(super) strain: (f64, f64),
    pub(super) modulus: f64,
    pub(super) energy_secant: f64,
    /// Mid-plane area of the relaxed unloaded plate.
    pub(super) area: f64,
    pub(super) result: PointResult,
}

impl Row {
    fn g(&self) -> f64 {
        2.0 * self.plate.gamma
    }
    /// (linear, cubic energy secant, exact stress secant, exact energy secant) at ε_xx.
    pub(super) fn theory(&self) -> [f64; 4] {
        let (g, e) = (self.g(), self.strain.0);
        if self.uniaxial {
            let law = uniaxial(g, e);
            [
                young_modulus(g),
                young_modulus_cubic(g, e),
                law.stress_secant,
                law.energy_secant,
            ]
        } else {
            let law = biaxial(g, e);
            [
                young_modulus(g),
                bulk_modulus_cubic(g, e),
                law.stress_secant,
                law.energy_secant,
            ]
        }
    }
    pub(super) fn poisson(&self) -> f64 {
        -self.strain.1 / self.strain.0
    }
}

fn setup(quick: bool) -> (Vec<(u32, u32)>, Vec<f64>) {
    if quick {
        (vec![(6, 6), (8, 8)], vec![0.01, 0.1])
    } else {
        let strains = vec![0.01, 0.025, 0.05, 0.075, 0.1, 0.125, 0.15];
        (vec![(10, 10), (16, 18), (24, 28)], strains)
    }
}

fn scene(plate: Plate, sxx: f64, syy: f64) -> String {
    let bcs = format!(
        "(name: \"midplane_cylinder\", params: (curvature: 0.0)), \
         (name: \"edge_stress\", params: (sigma_xx: {sxx:?}, sigma_yy: {syy:?}))"
    );
    plate_scene("fig2", plate, &bcs)
}

fn plates(sizes: &[(u32, u32)]) -> Vec<Plate> {
    let sizes = sizes.iter();
    GAMMAS
        .iter()
        .flat_map(|&gamma| sizes.clone().map(move |&(nx, ny)| Plate { nx, ny, gamma }))
        .collect()
}

/// Runs the sweep and writes fig2.csv, fig2.png and the table.
pub fn reproduce(options: &Options) -> Result<(), EpivmError> {
    let (sizes, strains) = setup(options.quick);
    let mut points = Vec::new();
    for plate in plates(&sizes) {
        let reference = [("mode", "reference".into()), ("strain", "0".into())];
        points.push(point(plate, &reference, scene(plate, 0.0, 0.0)));
        for (mode, uni) in [("isotropic", false), ("uniaxial", true)] {
            // Isotropic tension of 0.15 relaxes slowly (20000 L-BFGS steps on a (16, 18) plate).
            for &eps in strains.iter().filter(|&&e| uni || e < 0.14) {
                let g = 2.0 * plate.gamma;
                let s = if uni {
                    uniaxial(g, eps).stress
                } else {
                    biaxial(g, eps).stress
                };
                let text = scene(plate, s, if uni { 0.0 } else { s });
                let extra = [("mode", mode.into()), ("strain", format!("{eps:?}"))];
                points.push(point(plate, &extra, text));
            }
        }
    }
    let results = super::run_points(points, options)?;
    let rows = measure(&results, &plates(&sizes));
    write_csv(&rows, &options.out.join("fig2.csv"))?;
    print_table(&rows);
    let bulk = bulk_rows(&rows);
    write_bulk_csv(&bulk, &options.out.join("fig2_bulk.csv"))?;
    print_bulk(&bulk);
    super::panels::fig2(&rows, &sizes, &options.out.join("fig2.png"))
}

fn measure(results: &[PointResult], plates: &[Plate]) -> Vec<Row> {
    let mut rows = Vec::new();
    for &plate in plates {
        let gamma = format!("{:?}", plate.gamma);
        let mine =
            |r: &&PointResult| param(r, "gamma") == gamma && param(r, "size") == plate.size();
        let Some(reference) = results
            .iter()
            .filter(mine)
            .find(|r| param(r, "mode") == "reference")
        else {
            continue;
        };
        let get = |r: &PointResult, k: &str| value(r, k).unwrap_or(f64::NAN);
        let (lx, ly) = (get(reference, "length_x"), get(reference, "length_y"));
        let area = get(reference, "midplane_area");
        for r in results
            .iter()
            .filter(mine)
            .filter(|r| param(r, "mode") != "reference")
        {
            let uniaxial = param(r, "mode") == "uniaxial";
            let target: f64 = param(r, "strain").parse().unwrap_or(f64::NAN);
            let g = 2.0 * plate.gamma;
            let sxx = if uniaxial {
                self::uniaxial(g, target).stress
            } else {
                biaxial(g, target).stress
            };
            let sigma = (sxx, if uniaxial { 0.0 } else { sxx });
            // edge_stress's total force is σ·L of the generated plate: per unloaded length.
            let nominal = sxx / (1.0 + get(reference, "strain_yy"));
            let strain = (get(r, "length_x") / lx - 1.0, get(r, "length_y") / ly - 1.0);
            let e = (plate_energy(r) - plate_energy(reference)) / area;
            let (modulus, energy_secant) = if uniaxial {
                (nominal / strain.0, 2.0 * e / strain.0.powi(2))
            } else {
                (nominal / (2.0 * strain.0), e / (2.0 * strain.0.powi(2)))
            };
            rows.push(Row {
                plate,
                uniaxial,
                target,
                sigma,
                nominal,
                strain,
                modulus,
                energy_secant,
                area,
                result: r.clone(),
            });
        }
    }
    rows
}

fn write_csv(rows: &[Row], path: &std::path::Path) -> Result<(), EpivmError> {
    let mut csv = Csv::new(&[
        "gamma",
        "nx",
        "ny",
        "mode",
        "target_strain",
        "sigma_xx",
        "sigma_yy",
        "sigma_xx_nominal",
        "strain_xx",
        "strain_yy",
        "measured_stress_secant",
        "measured_energy_secant",
        "measured_poisson",
        "theory_linear",
        "theory_paper_cubic_energy_secant",
        "theory_exact_stress_secant",
        "theory_exact_energy_secant",
        "theory_poisson_cubic",
        "theory_poisson_exact",
        "converged",
        "max_force",
        "steps",
        "wall_seconds",
    ]);
    for row in rows {
        let [linear, cubic, exact, exact_energy] = row.theory();
        let uni = row.uniaxial;
        let get = |k: &str| Cell::Num(value(&row.result, k).unwrap_or(f64::NAN));
        let num = Cell::Num;
        let if_uni = |v: f64| num(if uni { v } else { f64::NAN });
        csv.push(vec![
            num(row.plate.gamma),
            num(row.plate.nx.into()),
            num(row.plate.ny.into()),
            Cell::Text(if uni { "uniaxial (Y)" } else { "isotropic (B)" }.into()),
            num(row.target),
            num(row.sigma.0),
            num(row.sigma.1),
            num(row.nominal),
            num(row.strain.0),
            num(row.strain.1),
            num(row.modulus),
            num(row.energy_secant),
            if_uni(row.poisson()),
            num(linear),
            num(cubic),
            num(exact),
            num(exact_energy),
            if_uni(poisson_ratio_cubic(row.strain.0)),
            if_uni(exact_poisson_ratio(row.strain.0)),
            get("converged"),
            get("max_force"),
            get("steps"),
            get("wall_seconds"),
        ]);
    }
    csv.write(path)
}

fn print_table(rows: &[Row]) {
    println!("Fig. 2: measured stress secants (B = σxx/2εxx, Y = σxx/εxx, ν = −εyy/εxx) vs theory");
    println!(
        "{:>5} {:>6} {:>4} {:>7} {:>8} {:>8} {:>7} {:>7} {:>7} {:>6} {:>7} {:>6} {:>6}",
        "Γ",
        "size",
        "mode",
        "εxx",
        "εyy",
        "meas.",
        "linear",
        "cubic",
        "exact",
        "Δex%",
        "e-sec",
        "ν",
        "ν_ex"
    );
    for r in rows {
        let [linear, cubic, exact, _] = r.theory();
        let (nu, nu_exact) = match r.uniaxial {
            true => (
                format!("{:.3}", r.poisson()),
                format!("{:.3}", exact_poisson_ratio(r.strain.0)),
            ),
            false => (String::new(), String::new()),
        };
        println!(
            "{:>5.1} {:>6} {:>4} {:>7.4} {:>8.4} {:>8.4} {:>7.3} {:>7.3} {:>7.3} {:>6.2} {:>7.3} {:>6} {:>6}",
            r.plate.gamma, r.plate.size(), if r.uniaxial { "Y" } else { "B" }, r.strain.0,
            r.strain.1, r.modulus, linear, cubic, exact, percent(r.modulus, exact),
            r.energy_secant, nu, nu_exact
        );
    }
    println!("\nsmall strain (line through εxx ≤ 0.05, at εxx = 0) and at the target strain 0.1:");
    let mut groups: Vec<(Plate, bool)> = rows.iter().map(|r| (r.plate, r.uniaxial)).collect();
    groups.dedup();
    for (plate, uni) in groups {
        let group: Vec<&Row> = rows
            .iter()
            .filter(|r| r.plate == plate && r.uniaxial == uni)
            .collect();
        let small: Vec<&&Row> = group.iter().filter(|r| r.target <= 0.05).collect();
        let (m0, _) = fit_line(
            &small
                .iter()
                .map(|r| (r.strain.0, r.modulus))
                .collect::<Vec<_>>(),
        );
        let g = 2.0 * plate.gamma;
        let mut line = format!(
            "Γ = {:.1} {:>6} {}: {} = {:.4} vs 3/2 G = {:.4} ({:+.2} %)",
            plate.gamma,
            plate.size(),
            if uni { "uniaxial " } else { "isotropic" },
            if uni { "Y0" } else { "B0" },
            m0,
            young_modulus(g),
            percent(m0, young_modulus(g))
        );
        if uni {
            let (nu0, _) = fit_line(
                &small
                    .iter()
                    .map(|r| (r.strain.0, r.poisson()))
                    .collect::<Vec<_>>(),
            );
            line += &format!(", ν0 = {nu0:.4} (Δ {:+.4})", nu0 - 0.5);
        }
        if let Some(r) = group.iter().find(|r| (r.target - 0.1).abs() < 1e-9) {
            let [_, cubic, exact, _] = r.theory();
            line += &format!(
                "; at εxx = {:.4}: {:.4} vs cubic {:.4} ({:+.2} %), exact stress secant {:.4} ({:+.2} %)",
                r.strain.0, r.modulus, cubic, percent(r.modulus, cubic), exact, percent(r.modulus, exact)
            );
        }
        println!("{line}");
    }
}

/// Relative deviations (measured/law − 1) of one row: the stress secant against the exact
/// stress secant and the paper's cubic (energy-secant) Y_nl or B_nl, the energy secant against
/// that cubic and the exact energy secant.
fn deviations(row: &Row) -> [f64; 4] {
    let [_, cubic, exact, exact_energy] = row.theory();
    [
        row.modulus / exact - 1.0,
        row.modulus / cubic - 1.0,
        row.energy_secant / cubic - 1.0,
        row.energy_secant / exact_energy - 1.0,
    ]
}

/// The bulk deviations of one (Γ, mode, target strain) over the plate sizes.
pub(super) struct BulkRow {
    pub(super) gamma: f64,
    pub(super) uniaxial: bool,
    pub(super) target: f64,
    pub(super) fits: [Option<EdgeFit>; 4],
}

fn bulk_rows(rows: &[Row]) -> Vec<BulkRow> {
    let mut keys: Vec<(f64, bool, f64)> = Vec::new();
    for r in rows {
        let key = (r.plate.gamma, r.uniaxial, r.target);
        if !keys.contains(&key) {
            keys.push(key);
        }
    }
    keys.into_iter()
        .map(|(gamma, uniaxial, target)| {
            let group: Vec<&Row> = rows
                .iter()
                .filter(|r| r.plate.gamma == gamma && r.uniaxial == uniaxial && r.target == target)
                .collect();
            let fits = std::array::from_fn(|k| {
                let points: Vec<(f64, f64)> =
                    group.iter().map(|r| (r.area, deviations(r)[k])).collect();
                extrapolate(&points)
            });
            BulkRow {
                gamma,
                uniaxial,
                target,
                fits,
            }
        })
        .filter(|b| b.fits.iter().any(Option::is_some))
        .collect()
}

fn write_bulk_csv(rows: &[BulkRow], path: &std::path::Path) -> Result<(), EpivmError> {
    let mut csv = Csv::new(&[
        "gamma",
        "mode",
        "target_strain",
        "sizes",
        "bulk_stress_secant_vs_exact",
        "max_residual_stress_secant_vs_exact",
        "bulk_stress_secant_vs_paper_cubic",
        "max_residual_stress_secant_vs_paper_cubic",
        "bulk_energy_secant_vs_paper_cubic",
        "max_residual_energy_secant_vs_paper_cubic",
        "bulk_energy_secant_vs_exact",
        "max_residual_energy_secant_vs_exact",
    ]);
    for b in rows {
        let sizes = b.fits.iter().flatten().map(|f| f.sizes).max().unwrap_or(0);
        let mut row = vec![
            Cell::Num(b.gamma),
            Cell::Text(
                if b.uniaxial {
                    "uniaxial (Y)"
                } else {
                    "isotropic (B)"
                }
                .into(),
            ),
            Cell::Num(b.target),
            Cell::Num(sizes as f64),
        ];
        for fit in &b.fits {
            row.push(Cell::Num(fit.map_or(f64::NAN, |f| f.bulk)));
            row.push(Cell::Num(fit.map_or(f64::NAN, |f| f.max_residual)));
        }
        csv.push(row);
    }
    csv.write(path)
}

fn print_bulk(rows: &[BulkRow]) {
    println!(
        "\nbulk deviations (each ratio's measured/law − 1, extrapolated in 1/√A to an infinite plate; \
         largest residual of the line in brackets):"
    );
    println!(
        "{:>5} {:>4} {:>6} {:>5} {:>24} {:>24} {:>24} {:>24}",
        "Γ",
        "mode",
        "ε",
        "sizes",
        "σ-secant vs exact",
        "σ-secant vs paper cubic",
        "E-secant vs paper cubic",
        "E-secant vs exact"
    );
    for b in rows {
        let cell = |f: &Option<EdgeFit>| {
            f.map_or("-".to_owned(), |f| {
                format!("{:+.2} % [{:.2} %]", 100.0 * f.bulk, 100.0 * f.max_residual)
            })
        };
        let sizes = b.fits.iter().flatten().map(|f| f.sizes).max().unwrap_or(0);
        println!(
            "{:>5.1} {:>4} {:>6.3} {:>5} {:>24} {:>24} {:>24} {:>24}",
            b.gamma,
            if b.uniaxial { "Y" } else { "B" },
            b.target,
            sizes,
            cell(&b.fits[0]),
            cell(&b.fits[1]),
            cell(&b.fits[2]),
            cell(&b.fits[3])
        );
    }
}

//! The compressed-plate sweep behind Fig. 4 and Table S1 (one sweep, shared by both commands:
//! the second reuses the first's points through the sweep runner's resume).
//!
//! A (27, 31) `hex_plate` (quick: (12, 13)) at Γa = Γb = Γ under the uniaxial compression
//! σxx < 0 of `edge_stress`, `simply_supported` on all four sides (the supplement's half-wave
//! mode vanishes on every edge; holding only the loaded x-edges lets the plate fold completely)
//! and `straight_edges` (a movable rigid frame). The flat plate is an equilibrium at every load,
//! stable below σ_crit and a saddle above; the symmetric random noise does not reliably leave
//! it, so the generator's half-wave `deflection` of 0.1 h seeds the bifurcation towards +z (A > 0,
//! the apical side). Below σ_crit the seed relaxes away. The amplitude A is `plate_buckling`'s
//! least-squares coefficient of the half-wave mode (see its docs), e = −strain_xx from
//! `plate_strain`'s edge nodes relative to the generated plate (an exact equilibrium at s_min),
//! σ the applied stress per generated edge length.
//!
//! The stresses are fractions of Timoshenko's σ_crit: the first three (quick: two) below it for
//! the pre-buckling slope, the last four (quick: two) well above it for the post-buckling one
//! (supplement, Fig. S3), one in between. L-BFGS stops at a projected force of 1e-7: near
//! σ_crit the soft mode relaxes slowly (critical slowing down), so no point is put there.

use epivm_core::error::EpivmError;
use epivm_plugins::theory::bifurcation::minimise_post_buckling;
use epivm_plugins::theory::buckling::plate_critical_stress;
use epivm_plugins::theory::post_buckling::PostBucklingParams;
use epivm_plugins::theory::stretching::young_modulus;
use epivm_plugins::theory::DEFAULT_K_C;

use super::{fit_line, param, point, value, Options, Plate, GAMMAS};
use crate::sweep::PointResult;

/// Paper, Table S1: (Γ, pre-buckling slope, post-buckling slope, k_Y).
pub const TABLE_S1: [(f64, f64, f64, f64); 3] = [
    (0.7, 2.144, 1.029, 0.480),
    (1.0, 3.073, 1.485, 0.483),
    (1.3, 3.994, 1.942, 0.486),
];

/// The point of Fig. 4(b) (Γ = 0.7, σxx = 0.03): the only one that writes VTK.
pub const VTK_POINT: (f64, f64) = (0.7, 0.03);

/// Sizes and load fractions σ/σ_crit of a run, and how many points each fit takes.
pub struct Setup {
    pub nx: u32,
    pub ny: u32,
    pub fractions: Vec<f64>,
    pub pre: usize,
    pub post: usize,
    /// L-BFGS step limit of a point.
    pub max_steps: usize,
    /// Load fractions σ/σ_crit of the flat plates whose Hessian spectrum brackets σ_crit.
    pub stability_fractions: Vec<f64>,
    /// Further flat-plate sizes, each with its load fractions, for the threshold's size
    /// dependence (the excess over Timoshenko shrinks as the plate grows).
    pub threshold_sizes: Vec<((u32, u32), Vec<f64>)>,
}

pub fn setup(quick: bool) -> Setup {
    if quick {
        Setup {
            nx: 12,
            ny: 13,
            fractions: vec![0.3, 0.6, 1.4, 1.8],
            pre: 2,
            post: 2,
            max_steps: 5000,
            stability_fractions: vec![0.8, 1.2],
            threshold_sizes: Vec::new(),
        }
    } else {
        Setup {
            nx: 27,
            ny: 31,
            fractions: vec![0.3, 0.55, 0.8, 1.2, 1.45, 1.7, 2.0, 2.4],
            pre: 3,
            post: 4,
            max_steps: 30000,
            stability_fractions: vec![0.85, 0.95, 1.05, 1.15],
            // Brackets for excesses up to ≈ +50%, +35% and +20% (Γ = 1.3 the largest).
            threshold_sizes: vec![
                ((12, 13), vec![0.95, 1.15, 1.35, 1.55]),
                ((20, 23), vec![0.95, 1.1, 1.25, 1.4]),
                ((40, 46), vec![0.95, 1.1, 1.25]),
            ],
        }
    }
}

/// Timoshenko's σ_crit of the reference plate.
pub fn sigma_crit(plate: Plate) -> f64 {
    plate_critical_stress(2.0 * plate.gamma, DEFAULT_K_C, plate.nx, plate.ny).sigma
}

/// The supplement-VI amplitude at compression `sigma` with Y_post = k_Y Y.
pub fn theory_amplitude(plate: Plate, sigma: f64, k_y: f64) -> f64 {
    let p = PostBucklingParams::vm_plate(
        2.0 * plate.gamma,
        DEFAULT_K_C,
        k_y,
        plate.nx,
        plate.ny,
        sigma,
    );
    minimise_post_buckling(&p).map_or(f64::NAN, |s| s.amplitude)
}

/// The compressions of one plate: fractions of σ_crit, the nearest one moved onto the VTK point.
fn stresses(plate: Plate, fractions: &[f64], full: bool) -> Vec<f64> {
    let sc = sigma_crit(plate);
    // Rounded to the 6 decimals of the point's id, so the id and the scene agree.
    let mut sigmas: Vec<f64> = fractions
        .iter()
        .map(|f| (f * sc * 1e6).round() / 1e6)
        .collect();
    if full && plate.gamma == VTK_POINT.0 {
        let nearest = (0..sigmas.len())
            .min_by(|&a, &b| {
                let d = |i: usize| (sigmas[i] - VTK_POINT.1).abs();
                d(a).total_cmp(&d(b))
            })
            .expect("fractions");
        sigmas[nearest] = VTK_POINT.1;
    }
    sigmas
}

/// A sweep point: the seeded plate (noise 0.02, half-wave deflection 0.1 h) relaxed under
/// `sigma` to 1e-7 with the buckling observables.
fn scene(plate: Plate, sigma: f64, max_steps: usize, vtk: bool) -> String {
    let modifiers = r#"modifiers: [(name: "plate_strain"), (name: "plate_buckling")],"#;
    let tail = format!(
        "{modifiers}\n    solver: (name: \"lbfgs\", stop: (max_force: 1e-7, max_steps: {max_steps})),"
    );
    compressed_plate(
        "buckling",
        plate,
        ", noise: 0.02, deflection: 0.1",
        sigma,
        &tail,
        vtk,
    )
}

/// A flat plate (no seed, no noise: the mirror symmetry z → h − z keeps it flat at any load)
/// relaxed under `sigma`, then the lowest eigenvalues of its constrained Hessian; the modes go
/// to VTK when `vtk`.
fn flat_scene(plate: Plate, sigma: f64, max_steps: usize, vtk: bool) -> String {
    let tail = format!(
        "solver: (name: \"lbfgs\", stop: (max_force: 1e-9, max_steps: {max_steps})),\n    stability: Some((modes: 2, tolerance: 1e-9)),"
    );
    compressed_plate("buckling_stability", plate, "", sigma, &tail, vtk)
}

/// The scene text both share: a `hex_plate` under the uniaxial compression `sigma`, simply
/// supported on all four sides with straight edges; `generator_extra` adds generator params,
/// `tail` the modifiers, solver and analysis.
fn compressed_plate(
    name: &str,
    plate: Plate,
    generator_extra: &str,
    sigma: f64,
    tail: &str,
    vtk: bool,
) -> String {
    let Plate { nx, ny, gamma } = plate;
    let writers = if vtk {
        r#"writers: [(name: "vtk", every: 0)],"#
    } else {
        ""
    };
    format!(
        r#"Scene(
    name: "{name}",
    seed: 1,
    generator: (name: "hex_plate", params: (nx: {nx}, ny: {ny}, gamma_apical: {gamma:?}, gamma_basal: {gamma:?}{generator_extra})),
    forces: [(name: "surface_tension")],
    constraints: [(name: "volume_constraint")],
    boundary_conditions: [
        (name: "orthogonal_boundary"),
        (name: "edge_stress", params: (sigma_xx: {s:?})),
        (name: "simply_supported", params: (sides: "all")),
        (name: "straight_edges", params: (sides: "all")),
    ],
    {tail}
    {writers}
)"#,
        s = -sigma
    )
}

/// The lowest two eigenvalues of the flat plate's constrained Hessian at one load.
#[derive(Clone, Debug)]
pub struct FlatSpectrum {
    pub plate: Plate,
    pub sigma: f64,
    pub lowest: [f64; 2],
    pub converged: bool,
}

/// The load where the flat plate's lowest eigenvalue crosses zero: interpolated linearly
/// between the two loads that bracket the sign change, else a line through all (σ, λ1).
pub fn hessian_zero_crossing(spectra: &[FlatSpectrum], plate: Plate) -> f64 {
    let mut points: Vec<(f64, f64)> = spectra
        .iter()
        .filter(|s| s.plate == plate && s.converged)
        .map(|s| (s.sigma, s.lowest[0]))
        .collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    if let Some(w) = points.windows(2).find(|w| w[0].1 > 0.0 && w[1].1 <= 0.0) {
        let ((s0, l0), (s1, l1)) = (w[0], w[1]);
        return s0 + (s1 - s0) * l0 / (l0 - l1);
    }
    let (a, b) = fit_line(&points);
    if points.len() < 2 || b >= 0.0 {
        return f64::NAN;
    }
    -a / b
}

/// One measured point.
#[derive(Clone, Debug)]
pub struct Row {
    pub plate: Plate,
    /// Compressive stress |σxx|.
    pub sigma: f64,
    /// Compressive strain e = −ε_xx.
    pub strain: f64,
    pub amplitude: f64,
    pub result: PointResult,
}

impl Row {
    pub fn get(&self, key: &str) -> f64 {
        value(&self.result, key).unwrap_or(f64::NAN)
    }
}

/// The fits of one Γ: σ = a + b e through the first `pre` and the last `post` points.
#[derive(Clone, Copy, Debug)]
pub struct Fit {
    pub plate: Plate,
    pub pre: (f64, f64),
    pub post: (f64, f64),
}

impl Fit {
    pub fn k_y(&self) -> f64 {
        self.post.1 / self.pre.1
    }
    /// Y = 3/2 (Γa + Γb) of the linear theory.
    pub fn young(&self) -> f64 {
        young_modulus(2.0 * self.plate.gamma)
    }
}

/// The sweep's measurements and fits.
pub struct Sweep {
    pub setup: Setup,
    pub rows: Vec<Row>,
    pub fits: Vec<Fit>,
    /// The flat plates' Hessian spectra around σ_crit.
    pub spectra: Vec<FlatSpectrum>,
}

impl Sweep {
    pub fn fit(&self, plate: Plate) -> Option<&Fit> {
        self.fits.iter().find(|f| f.plate == plate)
    }
}

/// The plates of a run.
pub fn plates(setup: &Setup) -> Vec<Plate> {
    GAMMAS
        .iter()
        .map(|&gamma| Plate {
            nx: setup.nx,
            ny: setup.ny,
            gamma,
        })
        .collect()
}

/// The flat plates of [`Setup::threshold_sizes`], every Γ.
pub fn threshold_plates(setup: &Setup) -> Vec<Plate> {
    let sizes = setup.threshold_sizes.iter().map(|(size, _)| *size);
    sizes
        .flat_map(|(nx, ny)| GAMMAS.iter().map(move |&gamma| Plate { nx, ny, gamma }))
        .collect()
}

/// Runs (or resumes) the sweep and fits the slopes.
pub fn run(options: &Options) -> Result<Sweep, EpivmError> {
    let setup = setup(options.quick);
    let mut points = Vec::new();
    for plate in plates(&setup) {
        for sigma in stresses(plate, &setup.fractions, !options.quick) {
            let vtk = !options.quick && (plate.gamma, sigma) == VTK_POINT;
            let extra = [("sigma", format!("{sigma:.6}"))];
            points.push(point(
                plate,
                &extra,
                scene(plate, sigma, setup.max_steps, vtk),
            ));
        }
        for (k, &f) in setup.stability_fractions.iter().enumerate() {
            let sigma = (f * sigma_crit(plate) * 1e6).round() / 1e6;
            // The modes of the first point above σ_crit at Γ = 0.7 go to VTK.
            let vtk = plate.gamma == VTK_POINT.0
                && f > 1.0
                && setup.stability_fractions[..k].iter().all(|&g| g < 1.0);
            let extra = [
                ("sigma", format!("{sigma:.6}")),
                ("analysis", "hessian".to_owned()),
            ];
            let text = flat_scene(plate, sigma, setup.max_steps, vtk);
            points.push(point(plate, &extra, text));
        }
    }
    for plate in threshold_plates(&setup) {
        let fractions = &setup
            .threshold_sizes
            .iter()
            .find(|(size, _)| *size == (plate.nx, plate.ny));
        for &f in fractions.map_or(&[][..], |(_, f)| &f[..]) {
            let sigma = (f * sigma_crit(plate) * 1e6).round() / 1e6;
            let extra = [
                ("sigma", format!("{sigma:.6}")),
                ("analysis", "hessian".to_owned()),
            ];
            let text = flat_scene(plate, sigma, setup.max_steps, false);
            points.push(point(plate, &extra, text));
        }
    }
    let mut results = super::run_points(points, options)?;
    let all_plates: Vec<Plate> = plates(&setup)
        .into_iter()
        .chain(threshold_plates(&setup))
        .collect();
    let spectra = results
        .iter()
        .filter(|r| param(r, "analysis") == "hessian")
        .filter_map(|r| {
            let plate = *all_plates.iter().find(|p| {
                format!("{:?}", p.gamma) == param(r, "gamma") && p.size() == param(r, "size")
            })?;
            let eigen = r
                .summary
                .as_ref()?
                .get("lowest_eigenvalues")?
                .as_array()?
                .clone();
            let at = |k: usize| eigen.get(k).and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
            Some(FlatSpectrum {
                plate,
                sigma: param(r, "sigma").parse().unwrap_or(f64::NAN),
                lowest: [at(0), at(1)],
                converged: value(r, "eigenvalues_converged") == Some(1.0),
            })
        })
        .collect();
    results.retain(|r| param(r, "analysis").is_empty());
    let mut rows = Vec::new();
    for plate in plates(&setup) {
        let gamma = format!("{:?}", plate.gamma);
        let mut mine: Vec<Row> = results
            .iter()
            .filter(|r| param(r, "gamma") == gamma)
            .map(|r| Row {
                plate,
                sigma: param(r, "sigma").parse().unwrap_or(f64::NAN),
                strain: -value(r, "strain_xx").unwrap_or(f64::NAN),
                amplitude: value(r, "deflection_amplitude").unwrap_or(f64::NAN),
                result: r.clone(),
            })
            .collect();
        mine.sort_by(|a, b| a.sigma.total_cmp(&b.sigma));
        rows.extend(mine);
    }
    let fits = plates(&setup)
        .into_iter()
        .map(|plate| {
            let line = |rows: &[&Row]| {
                fit_line(&rows.iter().map(|r| (r.strain, r.sigma)).collect::<Vec<_>>())
            };
            let mine: Vec<&Row> = rows.iter().filter(|r| r.plate == plate).collect();
            let n = mine.len();
            Fit {
                plate,
                pre: line(&mine[..setup.pre.min(n)]),
                post: line(&mine[n.saturating_sub(setup.post)..]),
            }
        })
        .collect();
    Ok(Sweep {
        setup,
        rows,
        fits,
        spectra,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scenes_parse_and_the_vtk_point_is_in_the_sweep() {
        let plate = Plate {
            nx: 27,
            ny: 31,
            gamma: 0.7,
        };
        let s = setup(false);
        let sigmas = stresses(plate, &s.fractions, true);
        assert!(sigmas.contains(&VTK_POINT.1));
        let sc = sigma_crit(plate);
        // Table S1's fits need clean pre- and post-buckling points on either side of σ_crit.
        assert!(sigmas[..s.pre].iter().all(|&x| x < 0.85 * sc));
        assert!(sigmas[sigmas.len() - s.post..]
            .iter()
            .all(|&x| x > 1.4 * sc));
        let text = scene(plate, VTK_POINT.1, 100, true);
        let parsed = epivm_core::scene::Scene::from_ron(&text, "t").unwrap();
        assert_eq!(parsed.boundary_conditions.len(), 4);
        assert_eq!(parsed.writers.len(), 1);
        // The theory is flat below σ_crit and buckled above it.
        assert_eq!(theory_amplitude(plate, 0.9 * sc, 0.48), 0.0);
        assert!(theory_amplitude(plate, 1.5 * sc, 0.48) > 0.0);
    }

    #[test]
    fn the_zero_crossing_interpolates_the_bracketing_pair() {
        let plate = Plate {
            nx: 12,
            ny: 13,
            gamma: 1.0,
        };
        // λ1 curves in σ; only the two loads around the sign change decide the crossing.
        let spectrum = |sigma: f64, l: f64| FlatSpectrum {
            plate,
            sigma,
            lowest: [l, 1.0],
            converged: true,
        };
        let spectra = [
            spectrum(0.3, 9.0),
            spectrum(1.0, 2.0),
            spectrum(1.2, -2.0),
            spectrum(2.0, -50.0),
        ];
        assert!((hessian_zero_crossing(&spectra, plate) - 1.1).abs() < 1e-12);
        // Without a sign change, a line through all points (here: its zero at 0.5).
        let unbracketed = [spectrum(0.1, 0.8), spectrum(0.3, 0.4)];
        assert!((hessian_zero_crossing(&unbracketed, plate) - 0.5).abs() < 1e-12);
    }
}

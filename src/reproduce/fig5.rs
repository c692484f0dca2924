//! Fig. 5: closed Caspar–Klug shells (`caspar_klug`, apical side inside) relaxed by `lbfgs` to a
//! projected force of 1e-7 (α then agrees with a 1e-9 run to 1e-5 relative on (8, 0) and
//! (12, 0)), with `shell_observables` and `collapse_detector`. Four sets of points, one sweep:
//! * `faceting` (a): Γa = Γb = Γ ∈ {0.7, 1.0, 1.3}, (h, 0) for h = 2 … 23 and chiral shells;
//!   α against γ_VM = Y⟨R⟩²/κ (`fvk_number`: Y = 3/2 G, κ of main-text Eq. (5) with k_c = 1.26,
//!   ⟨R⟩ = mean distance of the cell centres of mass from the shell centre, i.e. the mid-plane
//!   radius up to O(h²/R));
//! * `reference`: the continuum shell of `epivm_plugins::elastic_shell` (harmonic springs and
//!   dihedral bending on the Caspar–Klug triangulation) over γ ∈ [10, 10⁴] at three sizes, α
//!   against its own relaxed γ = Y⟨R⟩²/κ;
//! * `patterning` (d): (5, 0) at Γ = 1.1 with ΔΓ = Γa − Γb on the defects and their nearest
//!   neighbours (`defect_patterning`, ring_depth 1);
//! * `collapse` (c): large Γ and size, VTK frames written (first and last), events recorded;
//! * `stability`: (h, 0) shells of each Γ relaxed to 1e-9, then the lowest eigenvalue of the
//!   constrained Hessian with the rigid motions deflated (the threshold from stability, not
//!   sweeps: a shell that lost its stability would show λ1 < 0; see [`super::fig5_stability`]).
//!
//! k_ico (see [`super::fig5_fit`]) lays the VM points onto the reference curve of the largest
//! reference size, fitted over the points of the rule [`in_fit`].

use epivm_core::error::EpivmError;
use epivm_plugins::elastic_shell::reference_scene;
use epivm_plugins::theory::shells::ICOSAHEDRAL_FVK_THRESHOLD;

use epivm_plugins::modifiers::shell_observables::CellCentre;

use super::fig5_kico::fit;
use super::fig5_protocol::{combinations, Combination, Protocol};
use super::{param, value, Options, GAMMAS};
use crate::sweep::{PointResult, SweepPoint};

/// Which part of the figure a point belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Set {
    Faceting,
    Reference,
    Patterning,
    Collapse,
    Stability,
}

impl Set {
    pub(super) fn label(self) -> &'static str {
        match self {
            Set::Faceting => "faceting",
            Set::Reference => "reference",
            Set::Patterning => "patterning",
            Set::Collapse => "collapse",
            Set::Stability => "stability",
        }
    }
}

/// One shell: Γ (VM) or the target γ (reference), Caspar–Klug (h, k), ΔΓ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Shell {
    pub(super) set: Set,
    pub(super) gamma: f64,
    pub(super) h: u32,
    pub(super) k: u32,
    pub(super) delta_gamma: f64,
    /// The protocol and T1 setting (faceting set; the default elsewhere).
    pub(super) combo: Combination,
}

impl Shell {
    /// Triangulation number T = h² + hk + k² (10T + 2 cells).
    pub(super) fn t(&self) -> u32 {
        self.h * self.h + self.h * self.k + self.k * self.k
    }

    pub(super) fn model(&self) -> &'static str {
        if self.set == Set::Reference {
            "reference"
        } else {
            "vm"
        }
    }

    fn point(&self) -> SweepPoint {
        let params = [
            ("model", self.model().to_owned()),
            ("set", self.set.label().to_owned()),
            ("gamma", format!("{:?}", self.gamma)),
            ("h", self.h.to_string()),
            ("k", self.k.to_string()),
            ("delta_gamma", format!("{:?}", self.delta_gamma)),
        ];
        let scene = match self.set {
            Set::Reference => reference_scene(self.h, self.k, self.gamma, 1),
            _ => vm_scene(self),
        };
        let mut params: Vec<(String, String)> = params.map(|(k, v)| (k.to_owned(), v)).to_vec();
        params.extend(
            self.combo
                .params()
                .into_iter()
                .map(|(k, v)| (k.to_owned(), v)),
        );
        SweepPoint { params, scene }
    }
}

fn vm_scene(s: &Shell) -> String {
    let Shell { h, k, gamma, .. } = *s;
    let patterning = if s.set == Set::Patterning {
        format!(
            "(name: \"defect_patterning\", params: (delta_gamma: {:?}, ring_depth: 1)), ",
            s.delta_gamma
        )
    } else {
        String::new()
    };
    // `every: 0` writes the first and the final frame: the collapse panel's VTK. A collapsing
    // shell has no equilibrium to converge to: its steps are capped.
    let (writers, max_steps) = if s.set == Set::Collapse {
        (r#"(name: "vtk", every: 0)"#, 1000)
    } else {
        ("", 20000)
    };
    // The Hessian's spectrum means stability only at an equilibrium: relax further first.
    let (max_force, stability) = if s.set == Set::Stability {
        (1e-9, "\n    stability: Some((modes: 1, tolerance: 1e-9)),")
    } else {
        (1e-7, "")
    };
    let combo = s.combo;
    let (start, t1, solver) = (
        combo.generator_params(),
        combo.modifiers(),
        combo.solver(max_force, max_steps),
    );
    format!(
        r#"Scene(
    name: "fig5_{h}_{k}",
    seed: 1,
    generator: (name: "caspar_klug", params: (h: {h}, k: {k}, gamma_apical: {gamma:?}, gamma_basal: {gamma:?}{start})),
    forces: [(name: "surface_tension")],
    constraints: [(name: "volume_constraint")],
    modifiers: [{patterning}{t1}(name: "shell_observables", params: (cell_centre: "vertex_mean")), (name: "collapse_detector")],
    solver: {solver},
    writers: [{writers}],{stability}
)"#
    )
}

/// The sizes and parameters of a sweep.
struct Plan {
    gammas: Vec<f64>,
    sizes: Vec<u32>,
    chiral: Vec<(u32, u32)>,
    deltas: Vec<f64>,
    collapse: Vec<(f64, u32)>,
    stability_sizes: Vec<u32>,
    ref_sizes: Vec<(u32, u32)>,
    ref_gammas: Vec<f64>,
}

fn plan(quick: bool, options: &Fig5Options) -> Plan {
    let mut plan = full_or_quick_plan(quick);
    if let Some(gammas) = &options.gammas {
        plan.gammas = gammas.clone();
    }
    if let Some(max_h) = options.max_h {
        let t_max = max_h * max_h;
        plan.sizes.retain(|&h| h <= max_h);
        plan.chiral.retain(|&(h, k)| h * h + h * k + k * k <= t_max);
        plan.stability_sizes.retain(|&h| h <= max_h);
        plan.ref_sizes.retain(|&(h, _)| h <= 2 * max_h);
    }
    plan
}

fn full_or_quick_plan(quick: bool) -> Plan {
    if quick {
        return Plan {
            gammas: vec![1.0],
            sizes: vec![3, 10],
            chiral: vec![(2, 1)],
            deltas: vec![-0.3, 0.0, 0.3],
            // (5, 0): cells of Γ = 3 (h_min 3.46) are too tall to close a (4, 0) shell.
            collapse: vec![(3.0, 5)],
            stability_sizes: vec![3],
            ref_sizes: vec![(4, 0)],
            ref_gammas: vec![30.0, 300.0, 3000.0],
        };
    }
    Plan {
        gammas: GAMMAS.to_vec(),
        sizes: (2..=23).collect(),
        chiral: vec![(2, 1), (3, 2), (4, 2), (6, 3), (8, 4), (10, 5)],
        // |ΔΓ| ≥ 0.45 drives edges of the patterned cells towards zero (a T1 the model does
        // not perform) and lbfgs stalls at max force ~1 after 20 000 steps: stay within 0.3.
        deltas: (-4..=4).map(|i| f64::from(75 * i) / 1000.0).collect(),
        collapse: vec![(2.0, 12), (3.0, 12)],
        stability_sizes: vec![3, 5, 8, 12],
        ref_sizes: vec![(8, 0), (16, 0), (32, 0)],
        ref_gammas: (0..=12)
            .map(|i| 10f64.powf(1.0 + 0.25 * f64::from(i)))
            .collect(),
    }
}

/// What `reproduce fig5` runs beyond the default (`--protocol`, `--t1`, `--gammas`, `--max-h`).
#[derive(Clone, Debug)]
pub struct Fig5Options {
    /// The protocols of the faceting and stability sets (default: relaxed).
    pub protocols: Vec<Protocol>,
    /// T1 transitions off and/or on (default: off).
    pub t1: Vec<bool>,
    /// Only these Γ (default: 0.7, 1.0, 1.3; the quick sweep: 1.0).
    pub gammas: Option<Vec<f64>>,
    /// Only shells (h, 0) with h ≤ this, chiral ones with T ≤ h², references with h ≤ 2·this.
    pub max_h: Option<u32>,
}

impl Default for Fig5Options {
    fn default() -> Self {
        Self {
            protocols: vec![Protocol::Relaxed],
            t1: vec![false],
            gammas: None,
            max_h: None,
        }
    }
}

/// The shells of the full or the quick sweep.
fn shells(quick: bool, options: &Fig5Options) -> Vec<Shell> {
    let combos = combinations(&options.protocols, &options.t1);
    let Plan {
        gammas,
        sizes,
        chiral,
        deltas,
        collapse,
        stability_sizes,
        ref_sizes,
        ref_gammas,
    } = plan(quick, options);
    let shell = |set, gamma, h, k, delta_gamma| Shell {
        set,
        gamma,
        h,
        k,
        delta_gamma,
        combo: Combination::default(),
    };
    let mut out = Vec::new();
    for &combo in &combos {
        for &g in &gammas {
            let all = sizes.iter().map(|&h| (h, 0)).chain(chiral.iter().copied());
            let with = |(h, k)| Shell {
                combo,
                ..shell(Set::Faceting, g, h, k, 0.0)
            };
            out.extend(all.map(with));
        }
    }
    for &(h, k) in &ref_sizes {
        out.extend(
            ref_gammas
                .iter()
                .map(|&g| shell(Set::Reference, g, h, k, 0.0)),
        );
    }
    out.extend(deltas.iter().map(|&d| shell(Set::Patterning, 1.1, 5, 0, d)));
    out.extend(
        collapse
            .iter()
            .map(|&(g, h)| shell(Set::Collapse, g, h, 0, 0.0)),
    );
    // The stability set is the fully relaxed shells' (issue 14): one set whatever the
    // combinations, shared by all of them.
    for &g in &gammas {
        out.extend(
            stability_sizes
                .iter()
                .map(|&h| shell(Set::Stability, g, h, 0, 0.0)),
        );
    }
    out
}

/// A finished point with its shell, read with the cell centre `centre`.
#[derive(Clone)]
pub(super) struct Row {
    pub(super) shell: Shell,
    pub(super) result: PointResult,
    pub(super) centre: CellCentre,
}

impl Row {
    pub(super) fn get(&self, key: &str) -> f64 {
        value(&self.result, key).unwrap_or(f64::NAN)
    }
    /// A shell observable under the row's centre (the reference shell has one definition).
    pub(super) fn observable(&self, key: &str) -> f64 {
        if self.shell.set == Set::Reference {
            return self.get(key);
        }
        self.get(&format!("{key}_{}", self.centre.label()))
    }
    pub(super) fn alpha(&self) -> f64 {
        self.observable("asphericity")
    }
    pub(super) fn fvk(&self) -> f64 {
        self.observable("fvk_number")
    }
    pub(super) fn mean_radius(&self) -> f64 {
        self.observable("mean_radius")
    }
    /// The same point read with another centre.
    pub(super) fn with_centre(&self, centre: CellCentre) -> Row {
        Row {
            centre,
            ..self.clone()
        }
    }
}

/// The cell centre of the main fit, the table and the plots: the paper's code's.
pub(super) const MAIN_CENTRE: CellCentre = CellCentre::VertexMean;

/// Runs the sweep and writes fig5.csv, fig5.png and the table.
pub fn reproduce(options: &Options) -> Result<(), EpivmError> {
    let shells = shells(options.quick, &options.fig5);
    let points = shells.iter().map(Shell::point).collect();
    let results = super::run_points(points, options)?;
    let all: Vec<Row> = shells
        .into_iter()
        .zip(results)
        .map(|(shell, result)| Row {
            shell,
            result,
            centre: MAIN_CENTRE,
        })
        .collect();
    debug_assert!(all
        .iter()
        .all(|r| param(&r.result, "h") == r.shell.h.to_string()));
    let combos = combinations(&options.fig5.protocols, &options.fig5.t1);
    let fits = super::fig5_combos::fit_all(&all, &combos);
    let main = super::fig5_combos::rows_of(&all, combos[0], MAIN_CENTRE);
    let k_ico = fit(&main);
    super::fig5_csv::write_csv(&all, &fits, &options.out)?;
    super::fig5_combos::write_csv(&all, &fits, &options.out.join("fig5_kico.csv"))?;
    super::fig5_table::print(&main, &k_ico);
    super::fig5_stability::print(&main);
    super::fig5_combos::print(&all, &fits);
    super::fig5_plots::write(&main, &k_ico, &options.out.join("fig5.png"))
}

/// The literature threshold k_ico γ ≈ 154 (dotted line of panel (a)).
pub(super) const THRESHOLD: f64 = ICOSAHEDRAL_FVK_THRESHOLD;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_scene_parses_and_point_ids_are_unique() {
        let all = Fig5Options {
            protocols: vec![Protocol::Relaxed, Protocol::Paper],
            t1: vec![false, true],
            ..Default::default()
        };
        for (quick, options) in [
            (true, &all),
            (false, &Fig5Options::default()),
            (false, &all),
        ] {
            let shells = shells(quick, options);
            let mut ids: Vec<String> = shells.iter().map(|s| s.point().id()).collect();
            for s in &shells {
                let text = s.point().scene;
                epivm_core::scene::Scene::from_ron(&text, "t").unwrap();
            }
            let n = ids.len();
            ids.sort();
            ids.dedup();
            assert_eq!(ids.len(), n, "duplicate point ids");
        }
        let full = shells(false, &Fig5Options::default());
        let faceting = full.iter().filter(|s| s.set == Set::Faceting);
        assert_eq!(faceting.clone().filter(|s| s.k == 0).count(), 3 * 22);
        assert!(faceting.clone().any(|s| (s.h, s.k) == (23, 0)));
        let chiral = Shell {
            set: Set::Faceting,
            gamma: 1.0,
            h: 3,
            k: 2,
            delta_gamma: 0.0,
            combo: Combination::default(),
        };
        assert_eq!(10 * chiral.t() + 2, 192);
    }
}

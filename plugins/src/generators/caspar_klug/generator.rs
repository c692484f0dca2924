//! `caspar_klug`: a closed spherical monolayer from the (h, k) Caspar–Klug network.
//!
//! The Voronoi network on the unit sphere is lifted to two concentric sheets: the apical sheet
//! is luminal (inside, radius R_a) and the basal one outside (R_b = R_a + h), h being the
//! reference height h_min(Γa+Γb) of a flat sheet. R_a is chosen so the shell's volume is one per
//! cell, (4π/3)(R_b³ − R_a³) = N, so every cell starts near V = 1; the volume constraint makes
//! each exactly 1 before the first step.

use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::Deserialize;

use super::caspar_klug_network;
use crate::generators::prism_layer::{build_prism_layer, validate_tensions, PolygonNetwork};
use crate::theory::reference::h_min;

/// Largest triangulation number accepted from a scene: 10T + 2 ≈ 4·10⁵ cells, about 0.7 GB for
/// `epivm check`. Verified to build up to (230, 0), T = 52 900; from (250, 0) the hull's
/// orientation predicates meet near-coplanar points ("numerical inconsistency").
const MAX_SCENE_T: u64 = 40_000;

/// The indices (h, k) of a scene checked: non-negative, not both zero, and T = h² + hk + k² at
/// most `max_t`, computed without overflow whatever the numbers given (i64 products of large
/// indices used to wrap past the limit, and `check` then spun or aborted on the allocation).
pub(crate) fn checked_indices(
    params: &Params,
    h: i64,
    k: i64,
    max_t: u64,
) -> Result<(u32, u32), ConfigError> {
    let mut indices = [0u32; 2];
    for (slot, (name, n)) in indices.iter_mut().zip([("h", h), ("k", k)]) {
        if n < 0 {
            return Err(params.error(name, format!("must be non-negative, got {n}")));
        }
        *slot = u32::try_from(n).map_err(|_| {
            params.error(
                name,
                format!("{n} is far beyond the supported T <= {max_t}"),
            )
        })?;
    }
    let [h, k] = indices;
    if h == 0 && k == 0 {
        return Err(params.error("h", "h and k cannot both be 0"));
    }
    // Exact in u128 for any u32 indices.
    let (h128, k128) = (u128::from(h), u128::from(k));
    let t = h128 * h128 + h128 * k128 + k128 * k128;
    if t > u128::from(max_t) {
        return Err(params.error(
            "h",
            format!("T = h² + hk + k² = {t} exceeds the supported {max_t}"),
        ));
    }
    Ok((h, k))
}

#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CasparKlug {
    /// Caspar-Klug index h.
    #[schemars(example = 3)]
    pub h: i64,
    /// Caspar-Klug index k.
    #[schemars(example = 0)]
    pub k: i64,
    /// Apical (luminal) tension Gamma_a.
    #[serde(default = "one")]
    pub gamma_apical: f64,
    /// Basal (outer) tension Gamma_b.
    #[serde(default = "one")]
    pub gamma_basal: f64,
    /// Lateral tension Gamma_l.
    #[serde(default = "one")]
    pub gamma_lateral: f64,
}

fn one() -> f64 {
    1.0
}

impl CasparKlug {
    /// Triangulation number T = h² + hk + k².
    pub fn triangulation_number(&self) -> i64 {
        self.h * self.h + self.h * self.k + self.k * self.k
    }

    /// Inner (apical) and outer (basal) radii for `cells` cells.
    pub fn radii(&self, cells: usize) -> (f64, f64) {
        let height = h_min((self.gamma_apical + self.gamma_basal) / self.gamma_lateral);
        // 3R²h + 3Rh² + h³ = 3N/(4π), the positive root in R.
        let rhs = 3.0 * cells as f64 / (4.0 * std::f64::consts::PI) - height.powi(3);
        let (a, b) = (3.0 * height, 3.0 * height * height);
        let inner = (-b + (b * b + 4.0 * a * rhs).sqrt()) / (2.0 * a);
        (inner, inner + height)
    }

    /// Refuses tensions whose cells are too tall to close a shell of `cells` cells (the
    /// inner radius `inner` would be negative, or is not a number): the message names the
    /// tensions and the largest height that fits.
    fn check_fits(&self, cells: usize, inner: f64) -> Result<(), ConfigError> {
        if inner.is_finite() && inner > 0.0 {
            return Ok(());
        }
        let g = (self.gamma_apical + self.gamma_basal) / self.gamma_lateral;
        // The height at which the inner radius reaches 0: h³ = 3N/(4π).
        let fits = (3.0 * cells as f64 / (4.0 * std::f64::consts::PI)).cbrt();
        Err(ConfigError::new(
            "generator.params.gamma_apical",
            format!(
                "(gamma_apical + gamma_basal) / gamma_lateral = {g:.3e} makes cells {:.3e} tall \
                 (h_min), too tall to close a ({}, {}) shell of {cells} cells (its cells must be \
                 under {fits:.3} tall): lower gamma_apical and gamma_basal, raise \
                 gamma_lateral, or choose a larger shell (h, k)",
                h_min(g),
                self.h,
                self.k
            ),
        ))
    }

    fn validate(&self, params: &Params) -> Result<(), ConfigError> {
        checked_indices(params, self.h, self.k, MAX_SCENE_T)?;
        validate_tensions(
            params,
            [self.gamma_apical, self.gamma_basal, self.gamma_lateral],
        )?;
        Ok(())
    }
}

impl Generator for CasparKlug {
    fn generate(&self, _seed: u64) -> Result<Population, ConfigError> {
        let network = caspar_klug_network(self.h as u32, self.k as u32)
            .map_err(|e| ConfigError::new("generator.params", e.to_string()))?;
        let (inner, outer) = self.radii(network.cells.len());
        self.check_fits(network.cells.len(), inner)?;
        // Polygons are counter-clockwise seen from outside; the apical side is inside.
        let polygons = network
            .cells
            .iter()
            .map(|c| c.iter().rev().copied().collect())
            .collect();
        let layer = build_prism_layer(&PolygonNetwork {
            apical: network.vertices.iter().map(|v| v * inner).collect(),
            basal: network.vertices.iter().map(|v| v * outer).collect(),
            polygons,
        });
        Ok(layer.into_population([self.gamma_apical, self.gamma_basal, self.gamma_lateral]))
    }
}

impl FromParams for CasparKlug {
    type Params = Self;
    fn from_params(p: Self, at: &Params) -> Result<Self, ConfigError> {
        p.validate(at)?;
        Ok(p)
    }
}

epivm_core::register!(Generator, CasparKlug, "caspar_klug", "closed icosahedral shell from the Caspar-Klug (h, k) construction, 10T+2 cells with 12 pentagons, apical side inside");

#[cfg(test)]
mod tests {
    use super::*;
    use epivm_core::geometry::{cell_centre_of_mass, cell_volume};
    use epivm_core::mesh::validate;

    fn shell(h: i64, k: i64) -> CasparKlug {
        CasparKlug {
            h,
            k,
            gamma_apical: 1.0,
            gamma_basal: 1.0,
            gamma_lateral: 1.0,
        }
    }

    #[test]
    fn a_1_0_shell_at_gamma_1_is_refused_its_cells_are_too_tall_to_close_it() {
        // 12 cells of volume 1 and height h close a shell only if 4π/3·h³ < 12 (inner radius
        // > 0): h < 1.420, and h_min(2) = 1.665. The radii say so too: the inner one is < 0.
        let g = shell(1, 0);
        assert!(g.radii(12).0 < 0.0);
        let err = g.generate(0).unwrap_err();
        assert_eq!(err.field, "generator.params.gamma_apical");
        assert!(err.message.contains("under 1.420 tall"), "{err}");
    }

    #[test]
    fn shells_have_the_caspar_klug_counts_and_are_valid() {
        for (h, k) in [
            (1, 0),
            (2, 0),
            (1, 1),
            (3, 1),
            (5, 0),
            (12, 0),
            (19, 12),
            (23, 0),
        ] {
            let mut g = shell(h, k);
            if (h, k) == (1, 0) {
                // Cells of Γ = 1 are too tall for 12 cells (see the test below): Γ = 0.7 fits.
                (g.gamma_apical, g.gamma_basal) = (0.7, 0.7);
            }
            let t = g.triangulation_number() as usize;
            let population = g.generate(0).unwrap();
            let index = MeshIndex::build(&population.mesh);
            let x = index.gather_positions(&population.mesh);
            assert_eq!(index.cell_count(), 10 * t + 2, "({h},{k}) cells");
            assert_eq!(index.vertex_count(), 40 * t, "({h},{k}) vertices");
            assert_eq!(index.face_count(), 50 * t + 4, "({h},{k}) faces");
            // Euler characteristic of the apical sheet: V − E + F = 2 with E = lateral faces.
            let laterals = (0..index.face_count())
                .filter(|&f| index.face_kind[f] == FaceKind::Lateral)
                .count();
            assert_eq!(20 * t as i64 - laterals as i64 + (10 * t + 2) as i64, 2);
            let sides: Vec<usize> = (0..index.cell_count())
                .map(|c| {
                    index
                        .cell_faces(c)
                        .filter(|&(f, _)| index.face_kind[f] == FaceKind::Lateral)
                        .count()
                })
                .collect();
            assert_eq!(sides.iter().filter(|&&s| s == 5).count(), 12);
            assert_eq!(sides.iter().filter(|&&s| s == 6).count(), 10 * t - 10);
            validate(&index, &x).unwrap_or_else(|e| panic!("({h},{k}): {e}"));
        }
    }

    #[test]
    fn defects_are_relative_to_the_regular_coordination_given() {
        // (2, 0): T = 4, 10T + 2 = 42 cells, 12 pentagons and 30 hexagons.
        let population = shell(2, 0).generate(0).unwrap();
        let index = MeshIndex::build(&population.mesh);
        let sides = epivm_core::mesh::cell_sides(&index);
        let pentagons = epivm_core::mesh::defect_cells(&index, 6);
        assert_eq!(pentagons.len(), 12);
        assert!(pentagons.iter().all(|&c| sides[c] == 5));
        // Relative to five-fold coordination the hexagons are the defects.
        let hexagons = epivm_core::mesh::defect_cells(&index, 5);
        assert_eq!(hexagons.len(), 30);
        assert!(hexagons.iter().all(|&c| sides[c] == 6));
    }

    #[test]
    fn pentagon_centres_of_the_generated_mesh_form_a_regular_icosahedron() {
        for (h, k) in [(2, 0), (3, 1), (5, 0), (4, 3)] {
            let population = shell(h, k).generate(0).unwrap();
            let index = MeshIndex::build(&population.mesh);
            let x = index.gather_positions(&population.mesh);
            let pentagons: Vec<Vector3<f64>> = epivm_core::mesh::defect_cells(&index, 6)
                .into_iter()
                .map(|c| cell_centre_of_mass(&index, &x, c))
                .collect();
            assert_eq!(pentagons.len(), 12);
            let mut nearest = Vec::new();
            for (i, p) in pentagons.iter().enumerate() {
                let mut d: Vec<f64> = pentagons
                    .iter()
                    .enumerate()
                    .filter(|&(j, _)| j != i)
                    .map(|(_, q)| (p - q).norm())
                    .collect();
                d.sort_by(f64::total_cmp);
                // An icosahedron vertex has 5 nearest neighbours at the edge length, then 5 at the
                // golden ratio times it: the sixth distance is clearly larger.
                assert!(d[5] > 1.5 * d[4]);
                nearest.extend_from_slice(&d[..5]);
            }
            let (lo, hi) = nearest
                .iter()
                .fold((f64::MAX, 0.0f64), |(l, h), &d| (l.min(d), h.max(d)));
            assert!(
                (hi - lo) / lo < 1e-9,
                "({h},{k}): nearest distances spread {:.2e}",
                (hi - lo) / lo
            );
        }
    }

    #[test]
    fn apical_side_is_inside_and_volumes_start_near_one_and_restore_to_exactly_one() {
        use crate::vertex_model::volume_constraint::VolumeConstraint;
        let population = shell(5, 0).generate(0).unwrap();
        let index = MeshIndex::build(&population.mesh);
        let mut x = index.gather_positions(&population.mesh);
        let mut total = 0.0;
        for c in 0..index.cell_count() {
            let (fa, _) = index.cell_face_of_kind(c, FaceKind::Apical).unwrap();
            let (fb, _) = index.cell_face_of_kind(c, FaceKind::Basal).unwrap();
            let radius = |f: usize| {
                index
                    .face_vertices(f)
                    .iter()
                    .map(|&v| x[v as usize].norm())
                    .sum::<f64>()
            };
            assert!(radius(fa) < radius(fb));
            let v = cell_volume(&index, &x, c);
            // Pentagons cover less of the sphere than hexagons (≈ 0.7 vs ≈ 1.0 here).
            assert!((0.6..1.2).contains(&v), "cell {c}: V = {v}");
            total += v;
            assert!(cell_centre_of_mass(&index, &x, c).norm() > 0.0);
        }
        // The radii make the total volume one per cell, up to the polyhedral-vs-spherical
        // difference of the faces (a few per cent for 252 cells).
        let mean = total / index.cell_count() as f64;
        assert!((mean - 1.0).abs() < 0.03, "mean volume {mean}");
        let mut constraint = VolumeConstraint::with_default_tolerance();
        constraint.setup(&population, &index, &x).unwrap();
        let mut system = System::new(index.clone(), vec![], vec![Box::new(constraint)]);
        system.restore(&mut x, 0).unwrap();
        for c in 0..index.cell_count() {
            assert!((cell_volume(&index, &x, c) - 1.0).abs() < 1e-12);
        }
        validate(&index, &x).unwrap();
    }
}

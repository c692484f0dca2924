//! `dihedral_bending`: E = κ̃ Σ_hinges (1 − n_I·n_J) = (κ̃/2) Σ |n_I − n_J|² over the pairs of
//! triangles sharing an edge (unit outward normals). The hinge constant is the mean `rigidity` of
//! the two triangles' cells. Gradient: with w_I = Σ_{J~I} κ̃_IJ n_J, dE = −Σ_I w_I·dn_I, and
//! ∂(w·n̂) comes from the core's exact unit-normal kernel.

use epivm_core::geometry::face::{unit_normal, unit_normal_directional_gradient};
use epivm_core::prelude::*;

use super::topology::{hinges, outward_triangles};
use super::{property, RIGIDITY};

type V3 = Vector3<f64>;

/// Dihedral bending on a triangulated surface (built empty, filled by `setup`).
#[derive(Debug, Clone, Default)]
pub struct DihedralBending {
    pub triangles: Vec<[u32; 3]>,
    pub hinges: Vec<[usize; 2]>,
    pub rigidity: Vec<f64>,
}

/// κ̃ Σ (1 − n_I·n_J) over `hinges` (pairs of indices into `triangles`); adds the gradient.
/// Serial and in a fixed order: bitwise independent of the thread count.
pub fn bending_energy(
    triangles: &[[u32; 3]],
    hinges: &[[usize; 2]],
    rigidity: &[f64],
    x: &[V3],
    gradient: &mut [V3],
) -> f64 {
    let points = |t: &[u32; 3]| t.map(|v| x[v as usize]);
    let normals: Vec<V3> = triangles.iter().map(|t| unit_normal(&points(t))).collect();
    let mut w = vec![V3::zeros(); triangles.len()];
    let mut energy = 0.0;
    for (&[i, j], &k) in hinges.iter().zip(rigidity) {
        energy += k * (1.0 - normals[i].dot(&normals[j]));
        w[i] += k * normals[j];
        w[j] += k * normals[i];
    }
    let mut local = [V3::zeros(); 3];
    for (t, tri) in triangles.iter().enumerate() {
        unit_normal_directional_gradient(&points(tri), &w[t], &mut local);
        for (v, g) in tri.iter().zip(&local) {
            gradient[*v as usize] -= g;
        }
    }
    energy
}

impl Force for DihedralBending {
    /// Only on surface meshes: it bends the hinges of a triangulated surface.
    fn requires(&self) -> &'static [MeshShape] {
        MeshShape::SURFACE
    }

    fn setup(&mut self, population: &Population, index: &MeshIndex) -> Result<(), ConfigError> {
        let (triangles, cells) = outward_triangles(index).map_err(|f| {
            ConfigError::new(
                "generator",
                format!(
                    "dihedral_bending needs a triangulated surface; face {f} is not a triangle"
                ),
            )
        })?;
        let hinges = hinges(&triangles).map_err(|[a, b]| {
            ConfigError::new(
                "generator",
                format!("edge ({a}, {b}) is shared by more than two triangles"),
            )
        })?;
        let rigidity = property(population, index, RIGIDITY, "dihedral_bending")?;
        self.rigidity = hinges
            .iter()
            .map(|&[i, j]| 0.5 * (rigidity[cells[i]] + rigidity[cells[j]]))
            .collect();
        self.triangles = triangles;
        self.hinges = hinges;
        Ok(())
    }

    fn energy_and_gradient(&self, config: &Configuration, gradient: &mut [V3]) -> f64 {
        bending_energy(
            &self.triangles,
            &self.hinges,
            &self.rigidity,
            config.positions,
            gradient,
        )
    }
}

impl FromParams for DihedralBending {
    type Params = NoParams;
    fn from_params(_: NoParams, _: &Params) -> Result<Self, ConfigError> {
        Ok(Self::default())
    }
}

epivm_core::register!(Force, DihedralBending, "dihedral_bending", "dihedral bending rigidity * sum (1 - n_I . n_J) over pairs of triangles sharing an edge (Seung-Nelson)");

#[cfg(test)]
mod tests {
    use super::super::generator::TriangulatedShell;
    use super::*;
    use epivm_core::testing::check_gradient;

    fn shell(h: u32, k: u32, rigidity: f64, noise: f64) -> (DihedralBending, Vec<V3>) {
        let population = TriangulatedShell::new(h, k, 1.0, rigidity, noise)
            .generate(3)
            .unwrap();
        let index = MeshIndex::build(&population.mesh);
        let mut bending = DihedralBending::default();
        bending.setup(&population, &index).unwrap();
        let x = index.gather_positions(&population.mesh);
        (bending, x)
    }

    fn energy(b: &DihedralBending, x: &[V3]) -> f64 {
        let mut g = vec![V3::zeros(); x.len()];
        bending_energy(&b.triangles, &b.hinges, &b.rigidity, x, &mut g)
    }

    #[test]
    fn gradient_matches_finite_differences_on_a_perturbed_shell() {
        let (b, x) = shell(2, 1, 1.3, 0.1);
        check_gradient(
            &x,
            |y| energy(&b, y),
            |y, g| {
                bending_energy(&b.triangles, &b.hinges, &b.rigidity, y, g);
            },
        );
    }

    #[test]
    fn regular_icosahedron_has_the_closed_form_energy() {
        // 30 edges, adjacent face normals at cos θ = √5/3.
        let (b, x) = shell(1, 0, 2.0, 0.0);
        assert_eq!(b.hinges.len(), 30);
        let expected = 30.0 * 2.0 * (1.0 - 5f64.sqrt() / 3.0);
        assert!(
            (energy(&b, &x) - expected).abs() < 1e-12,
            "{}",
            energy(&b, &x)
        );
    }

    /// A sphere's discrete energy, measured: 7.3257 κ̃ at (5, 0), 7.3173 κ̃ at (10, 0), close to
    /// 4πκ̃/√3 = 7.2552 (the regular icosahedron, 30(1 − √5/3) = 7.64, is within 6 %). That is
    /// 8πκ + 4πκ_G with κ = √3κ̃/2 (the cylinder below) and κ_G = −4κ/3: a sphere's discrete
    /// energy is one third of the Helfrich 8πκ (the Gaussian term is topological on a closed
    /// shell and does not affect shapes). Estimate: inscribed near-equilateral triangles have
    /// normals along their centroids, so each of the 30T hinges has θ ≈ (a/√3)/R, and 20T
    /// triangles of area √3a²/4 cover 4πR²: E ≈ 30T·κ̃θ²/2 = 4πκ̃/√3, up to the CK lattice's
    /// edge-length spread; 2 % is allowed for it.
    #[test]
    fn sphere_energy_approaches_the_continuum_limit() {
        let limit = 4.0 * std::f64::consts::PI / 3f64.sqrt();
        for (h, k) in [(5, 0), (10, 0)] {
            let (b, x) = shell(h, k, 1.0, 0.0);
            let e = energy(&b, &x);
            eprintln!(
                "({h},{k}): E/κ̃ = {e:.5}, 4π/√3 = {limit:.5}, ratio {:.5}",
                e / limit
            );
            assert!((e / limit - 1.0).abs() < 0.02, "({h},{k}): {e}");
        }
    }

    /// A flat lattice of unit spacing wrapped on a cylinder (one edge family around it, n sites
    /// around, vertices on the surface): bending energy per unit area → κ/(2R²) with
    /// κ = √3κ̃/2, Seung & Nelson's value. (Not κ̃/√3 as tangent-plane normals at the centroids
    /// would give: the inscribed triangles alternately tilt along the axis by ±a/(4√3R), which
    /// adds a²/(12R²) to every |n_I − n_J|², the same order as the curvature term.)
    #[test]
    fn cylinder_bending_rigidity_is_root_three_halves_rigidity() {
        // Energy of a strip `rows` rows high with n sites around (unit chords).
        let strip = |n: usize, rows: usize| {
            let radius = 0.5 / (std::f64::consts::PI / n as f64).sin();
            let point = |i: usize, j: usize| {
                let phi = std::f64::consts::TAU * (i as f64 + 0.5 * j as f64) / n as f64;
                V3::new(
                    radius * phi.cos(),
                    radius * phi.sin(),
                    j as f64 * 0.75f64.sqrt(),
                )
            };
            let x: Vec<V3> = (0..=rows)
                .flat_map(|j| (0..n).map(move |i| point(i, j)))
                .collect();
            let id = |i: usize, j: usize| (j * n + i % n) as u32;
            let mut tris = Vec::new();
            for j in 0..rows {
                for i in 0..n {
                    tris.push([id(i, j), id(i + 1, j), id(i, j + 1)]);
                    tris.push([id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)]);
                }
            }
            let hinges = hinges(&tris).unwrap();
            let mut g = vec![V3::zeros(); x.len()];
            let e = bending_energy(&tris, &hinges, &vec![1.0; hinges.len()], &x, &mut g);
            (e, radius)
        };
        let expected = super::super::bending_rigidity(1.0);
        let mut errors = Vec::new();
        for n in [40usize, 80] {
            // Two strips with the same open ends differ by 2n whole unit cells of area √3/2.
            let ((e6, radius), (e8, _)) = (strip(n, 6), strip(n, 8));
            let kappa = 2.0 * radius * radius * (e8 - e6) / (2.0 * n as f64 * 0.75f64.sqrt());
            eprintln!("n = {n}: R = {radius:.3}, κ/κ̃ = {kappa:.6}, √3/2 = {expected:.6}");
            errors.push((kappa / expected - 1.0).abs());
        }
        // Corrections are O((a/R)²) ((a/R)² = 2.5 % at n = 40) with a small prefactor (measured
        // 0.15 % and 0.04 %); the tangent-plane value κ̃/√3 would be 33 % off.
        assert!(errors[0] < 0.01 && errors[1] < 0.003, "{errors:?}");
        assert!(
            errors[1] < errors[0] / 3.0,
            "not converging quadratically: {errors:?}"
        );
    }
}

//! `harmonic_springs`: E = (ε/2) Σ_edges (|r_i − r_j| − a)² over the unique edges of the faces,
//! with one rest length a for the whole shell (the spacing of a flat triangular lattice, as in
//! Lidmar, Mirny & Nelson 2003). ε is the `stiffness` of the edge's first cell; a is the
//! `rest_length` property when the generator set one, else the mean initial edge length.

use epivm_core::prelude::*;

use super::topology::{edges, outward_triangles};
use super::{property, REST_LENGTH, STIFFNESS};

type V3 = Vector3<f64>;

/// Springs on the edges of a triangulated surface (built empty, filled by `setup`).
#[derive(Debug, Clone, Default)]
pub struct HarmonicSprings {
    pub edges: Vec<[u32; 2]>,
    pub stiffness: Vec<f64>,
    pub rest_length: f64,
}

/// Σ (ε_e/2)(|r_i − r_j| − a)²; adds the gradient. Serial: bitwise independent of threads.
pub fn spring_energy(
    edges: &[[u32; 2]],
    stiffness: &[f64],
    rest: f64,
    x: &[V3],
    gradient: &mut [V3],
) -> f64 {
    let mut energy = 0.0;
    for (&[i, j], &k) in edges.iter().zip(stiffness) {
        let d = x[i as usize] - x[j as usize];
        let length = d.norm();
        let stretch = length - rest;
        energy += 0.5 * k * stretch * stretch;
        if length > 0.0 {
            let g = d * (k * stretch / length);
            gradient[i as usize] += g;
            gradient[j as usize] -= g;
        }
    }
    energy
}

impl Force for HarmonicSprings {
    /// Only on surface meshes: it puts springs on the edges of a triangulated surface.
    fn requires(&self) -> &'static [MeshShape] {
        MeshShape::SURFACE
    }

    fn setup(&mut self, population: &Population, index: &MeshIndex) -> Result<(), ConfigError> {
        let (triangles, cells) = outward_triangles(index).map_err(|f| {
            ConfigError::new(
                "generator",
                format!(
                    "harmonic_springs needs a triangulated surface; face {f} is not a triangle"
                ),
            )
        })?;
        let stiffness = property(population, index, STIFFNESS, "harmonic_springs")?;
        let list = edges(&triangles);
        self.edges = list.iter().map(|(e, _)| *e).collect();
        self.stiffness = list.iter().map(|(_, t)| stiffness[cells[*t]]).collect();
        let x = index.gather_positions(&population.mesh);
        self.rest_length = match population
            .properties
            .get(REST_LENGTH, index.cell_handles[0])
        {
            Some(a) => a,
            None => {
                let total: f64 = self
                    .edges
                    .iter()
                    .map(|&[i, j]| (x[i as usize] - x[j as usize]).norm())
                    .sum();
                total / self.edges.len().max(1) as f64
            }
        };
        Ok(())
    }

    fn energy_and_gradient(&self, config: &Configuration, gradient: &mut [V3]) -> f64 {
        spring_energy(
            &self.edges,
            &self.stiffness,
            self.rest_length,
            config.positions,
            gradient,
        )
    }
}

impl FromParams for HarmonicSprings {
    type Params = NoParams;
    fn from_params(_: NoParams, _: &Params) -> Result<Self, ConfigError> {
        Ok(Self::default())
    }
}

epivm_core::register!(Force, HarmonicSprings, "harmonic_springs", "harmonic springs (stiffness/2)(|r_i - r_j| - a)^2 on every edge of a triangulated surface, one rest length a");

#[cfg(test)]
mod tests {
    use super::super::generator::TriangulatedShell;
    use super::*;
    use epivm_core::testing::check_gradient;

    fn shell(noise: f64) -> (HarmonicSprings, MeshIndex, Vec<V3>) {
        let population = TriangulatedShell::new(3, 1, 2.5, 1.0, noise)
            .generate(7)
            .unwrap();
        let index = MeshIndex::build(&population.mesh);
        let mut springs = HarmonicSprings::default();
        springs.setup(&population, &index).unwrap();
        let x = index.gather_positions(&population.mesh);
        (springs, index, x)
    }

    #[test]
    fn gradient_matches_finite_differences_on_a_perturbed_shell() {
        let (springs, _, x) = shell(0.1);
        let energy = |y: &[V3]| {
            let mut g = vec![V3::zeros(); y.len()];
            spring_energy(&springs.edges, &springs.stiffness, 1.0, y, &mut g)
        };
        check_gradient(&x, energy, |y, g| {
            spring_energy(&springs.edges, &springs.stiffness, 1.0, y, g);
        });
    }

    #[test]
    fn scaled_shell_energy_is_the_closed_form_over_its_edges() {
        let (springs, index, x) = shell(0.0);
        assert_eq!(springs.rest_length, 1.0);
        // Edges counted independently from the faces: 30T for an icosadeltahedron (T = 13).
        let mut pairs: Vec<(u32, u32)> = (0..index.face_count())
            .flat_map(|f| {
                let v = index.face_vertices(f).to_vec();
                (0..3).map(move |e| (v[e].min(v[(e + 1) % 3]), v[e].max(v[(e + 1) % 3])))
            })
            .collect();
        pairs.sort_unstable();
        pairs.dedup();
        assert_eq!(pairs.len(), 30 * 13);
        for s in [0.9, 1.0, 1.3] {
            let y: Vec<V3> = x.iter().map(|p| p * s).collect();
            let config = Configuration {
                index: &index,
                positions: &y,
            };
            let expected: f64 = pairs
                .iter()
                .map(|&(i, j)| {
                    let l = (x[i as usize] - x[j as usize]).norm();
                    0.5 * 2.5 * (s * l - 1.0).powi(2)
                })
                .sum();
            let e = springs.energy(&config);
            assert!(
                (e - expected).abs() <= 1e-12 * expected.max(1.0),
                "{s}: {e} {expected}"
            );
        }
    }

    /// Y = 2ε/√3: affine strains of one unit cell of the flat lattice (a Bravais lattice with
    /// central springs has no internal relaxation) give μ from pure shear and B = λ + μ from
    /// isotropic strain; Y = 4Bμ/(B + μ).
    #[test]
    fn youngs_modulus_of_the_flat_lattice_is_two_epsilon_over_root_three() {
        let eps = 1.7;
        let cell_area = 3f64.sqrt() / 2.0;
        let cell = [
            V3::x(),
            V3::new(0.5, 0.75f64.sqrt(), 0.0),
            V3::new(-0.5, 0.75f64.sqrt(), 0.0),
        ];
        let energy_density = |strain: [[f64; 2]; 2]| {
            let mut x = vec![V3::zeros()];
            for e in cell {
                x.push(V3::new(
                    e.x + strain[0][0] * e.x + strain[0][1] * e.y,
                    e.y + strain[1][0] * e.x + strain[1][1] * e.y,
                    0.0,
                ));
            }
            let mut g = vec![V3::zeros(); 4];
            spring_energy(&[[0, 1], [0, 2], [0, 3]], &[eps; 3], 1.0, &x, &mut g) / cell_area
        };
        let u = 1e-5;
        // Isotropic: f = 2B u²; pure shear u_xx = −u_yy = u: f = 2μ u².
        let bulk = energy_density([[u, 0.0], [0.0, u]]) / (2.0 * u * u);
        let shear = energy_density([[u, 0.0], [0.0, -u]]) / (2.0 * u * u);
        let young = 4.0 * bulk * shear / (bulk + shear);
        // Relative corrections are O(u) = 1e-5.
        assert!(
            (young - super::super::youngs_modulus(eps)).abs() < 1e-4 * young,
            "{young}"
        );
        assert!((young - 2.0 * eps / 3f64.sqrt()).abs() < 1e-4 * young);
    }
}

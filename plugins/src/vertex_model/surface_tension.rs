//! `surface_tension`: E = Σ_cells (Γa·Aa + Γb·Ab + ½ Σ_lateral Γl·Al) (paper, Eq. 1).
//!
//! Evaluated face by face: an apical (basal) face carries its cell's Γa (Γb); a lateral face
//! carries ½ Γl of each cell it bounds, so an inner one carries ½(Γl + Γl') and one on the free
//! boundary keeps ½ Γl (the paper's choice: the boundary membrane is not shared).

use epivm_core::geometry::face::area_with_gradient;
use epivm_core::geometry::face_hessian::area_hessian;
use epivm_core::parallel::{sum_ordered, Scatter};
use epivm_core::prelude::*;

use super::properties::{GAMMA_APICAL, GAMMA_BASAL, GAMMA_LATERAL};

/// The surface-tension Hamiltonian with per-cell tensions.
#[derive(Debug, Default)]
pub struct SurfaceTension {
    face_tension: Vec<f64>,
    /// Where each face's gradient entries go (built in `setup` for the topology).
    scatter: Scatter,
}

impl SurfaceTension {
    /// Tension of each face in index order.
    pub fn face_tensions(&self) -> &[f64] {
        &self.face_tension
    }
}

fn column(
    population: &Population,
    index: &MeshIndex,
    name: &str,
    default: Option<f64>,
) -> Result<Vec<f64>, ConfigError> {
    if default.is_none() && !population.properties.contains(name) {
        return Err(ConfigError::new(
            format!("cell property {name}"),
            "missing: the generator (or a modifier) must set it for surface_tension",
        ));
    }
    let values = population.property_column(name, index, default.unwrap_or(f64::NAN));
    if let Some((c, v)) = values
        .iter()
        .enumerate()
        .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
    {
        return Err(ConfigError::new(
            format!("cell property {name}"),
            format!("cell {c} has tension {v}; tensions must be finite and non-negative"),
        ));
    }
    Ok(values)
}

impl Force for SurfaceTension {
    fn setup(&mut self, population: &Population, index: &MeshIndex) -> Result<(), ConfigError> {
        let apical = column(population, index, GAMMA_APICAL, None)?;
        let basal = column(population, index, GAMMA_BASAL, None)?;
        let lateral = column(population, index, GAMMA_LATERAL, Some(1.0))?;
        self.face_tension = (0..index.face_count())
            .map(|f| {
                let cells = index.face_cells[f].iter().filter(|&&c| c != NO_CELL);
                match index.face_kind[f] {
                    FaceKind::Apical => cells.map(|&c| apical[c as usize]).sum(),
                    FaceKind::Basal => cells.map(|&c| basal[c as usize]).sum(),
                    FaceKind::Lateral => cells.map(|&c| 0.5 * lateral[c as usize]).sum(),
                }
            })
            .collect();
        self.scatter = face_scatter(index);
        Ok(())
    }

    fn energy_and_gradient(&self, config: &Configuration, gradient: &mut [Vector3<f64>]) -> f64 {
        let index = config.index;
        let kernel = |f: usize, points: &mut Vec<Vector3<f64>>, out: &mut [Vector3<f64>]| {
            index.face_points(f, config.positions, points);
            let tension = self.face_tension[f];
            let area = area_with_gradient(points, out);
            out.iter_mut().for_each(|g| *g *= tension);
            tension * area
        };
        let version = index.topology_version;
        if self
            .scatter
            .fits(version, index.face_count(), index.vertex_count())
        {
            self.scatter.accumulate(gradient, kernel)
        } else {
            face_scatter(index).accumulate(gradient, kernel)
        }
    }

    /// Σ_f Γ_f ∇²A_f, face by face in index order (closed-form fan-triangle blocks).
    fn add_hessian(&self, config: &Configuration, scale: f64, hessian: &mut SparseHessian) -> bool {
        let index = config.index;
        let (mut points, mut table) = (Vec::new(), Vec::new());
        for f in 0..index.face_count() {
            index.face_points(f, config.positions, &mut points);
            area_hessian(&points, &mut table);
            hessian.add_dense(index.face_vertices(f), &table, scale * self.face_tension[f]);
        }
        true
    }

    fn energy(&self, config: &Configuration) -> f64 {
        let index = config.index;
        sum_ordered(index.face_count(), |f, points| {
            index.face_points(f, config.positions, points);
            self.face_tension[f] * epivm_core::geometry::area(points)
        })
    }
}

/// Faces' gradient entries go to their vertices.
fn face_scatter(index: &MeshIndex) -> Scatter {
    Scatter::new(
        index.topology_version,
        index.vertex_count(),
        index.face_count(),
        |f| index.face_vertices(f),
    )
}

impl FromParams for SurfaceTension {
    type Params = NoParams;
    fn from_params(_: NoParams, _: &Params) -> Result<Self, ConfigError> {
        Ok(Self::default())
    }
}

epivm_core::register!(Force, SurfaceTension, "surface_tension", "3D vertex model Hamiltonian: apical, basal and (halved) lateral surface tensions from per-cell gamma_apical/gamma_basal/gamma_lateral");

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generators::hex_plate::{HexPlate, ZETA};
    use crate::vertex_model::volume_constraint::VolumeConstraint;
    use epivm_core::testing::{check_gradient, SplitMix64};

    fn plate(nx: i64, ny: i64, gamma: f64) -> (Population, MeshIndex, Vec<Vector3<f64>>) {
        let plate = HexPlate::new(nx, ny, gamma);
        let population = plate.generate(0).unwrap();
        let index = MeshIndex::build(&population.mesh);
        let x = index.gather_positions(&population.mesh);
        (population, index, x)
    }

    fn system(population: &Population, index: &MeshIndex, x: &[Vector3<f64>]) -> System {
        let constraint = VolumeConstraint::with_default_tolerance();
        let mut system = System::new(
            index.clone(),
            vec![Box::new(SurfaceTension::default())],
            vec![Box::new(constraint)],
        );
        system.setup(population, x).unwrap();
        system
    }

    /// E = 3ζ(2/9)^(2/3) G^(1/3) for a lone regular prism at s_min (paper, supplement I).
    fn reference_energy(g: f64) -> f64 {
        3.0 * ZETA * (2.0f64 / 9.0).powf(2.0 / 3.0) * g.cbrt()
    }

    #[test]
    fn regular_prism_is_an_exact_constrained_equilibrium() {
        assert!((reference_energy(2.0) - 3.602_810_87).abs() < 1e-8);
        for gamma in [0.7, 1.0, 1.3] {
            let (population, index, x) = plate(1, 1, gamma);
            let mut system = system(&population, &index, &x);
            let eval = system.evaluate(&x);
            let relative = (eval.energy - reference_energy(2.0 * gamma)).abs() / eval.energy;
            assert!(
                relative < 1e-12,
                "Γ = {gamma}: E = {} vs {}",
                eval.energy,
                reference_energy(2.0 * gamma)
            );
            let force = system.projected_force(&x, &eval.gradient).unwrap();
            assert!(
                max_norm(&force) < 1e-12,
                "Γ = {gamma}: projected force {}",
                max_norm(&force)
            );
        }
    }

    #[test]
    fn other_edge_lengths_at_the_same_volume_cost_energy_and_feel_a_force() {
        let (population, index, x) = plate(1, 1, 1.0);
        let mut system = system(&population, &index, &x);
        let e0 = system.evaluate(&x).energy;
        for stretch in [0.9, 1.1] {
            // Scale the hexagon by `stretch` in-plane and the height by 1/stretch² (V unchanged).
            let y: Vec<Vector3<f64>> = x
                .iter()
                .map(|p| Vector3::new(p.x * stretch, p.y * stretch, p.z / (stretch * stretch)))
                .collect();
            assert!(system.worst_residual(&y).unwrap().residual.abs() < 1e-13);
            let eval = system.evaluate(&y);
            assert!(
                eval.energy > e0 + 1e-4,
                "stretch {stretch}: {} <= {e0}",
                eval.energy
            );
            let force = system.projected_force(&y, &eval.gradient).unwrap();
            assert!(max_norm(&force) > 1e-2);
        }
    }

    #[test]
    fn energy_gradient_matches_finite_differences_on_perturbed_plates() {
        for (seed, gamma) in [(1u64, 0.7), (2, 1.0), (3, 1.3)] {
            let (mut population, index, x) = plate(4, 3, gamma);
            // Heterogeneous tensions exercise the per-cell lookup and the lateral averaging.
            let mut rng = SplitMix64::new(seed);
            for &c in &index.cell_handles {
                population
                    .properties
                    .set(GAMMA_APICAL, c, gamma + rng.symmetric(0.3));
                population
                    .properties
                    .set(GAMMA_LATERAL, c, 1.0 + rng.symmetric(0.3));
            }
            let mut force = SurfaceTension::default();
            force.setup(&population, &index).unwrap();
            let y: Vec<Vector3<f64>> = x.iter().map(|p| p + rng.vector(0.1)).collect();
            check_gradient(
                &y,
                |p| {
                    force.energy(&Configuration {
                        index: &index,
                        positions: p,
                    })
                },
                |p, g| {
                    g.fill(Vector3::zeros());
                    force.energy_and_gradient(
                        &Configuration {
                            index: &index,
                            positions: p,
                        },
                        g,
                    );
                },
            );
        }
    }

    #[test]
    fn boundary_lateral_faces_keep_half_tension_inner_ones_sum_two_halves() {
        let (population, index, _) = plate(3, 3, 1.0);
        let mut force = SurfaceTension::default();
        force.setup(&population, &index).unwrap();
        for f in 0..index.face_count() {
            if index.face_kind[f] == FaceKind::Lateral {
                let expected = 0.5 * index.face_cell_count(f) as f64;
                assert_eq!(force.face_tensions()[f], expected);
            }
        }
    }

    /// Regression: the face layout was reused when only the counts matched. Two square prisms
    /// whose loops start at different corners have equal face and vertex counts but other face
    /// loops, as after a T1; the force set up on one must not scatter the other's gradient with
    /// the first one's layout.
    #[test]
    fn stale_scatter_layout_with_equal_counts_is_not_reused() {
        use crate::generators::prism_layer::{build_prism_layer, perturb, PolygonNetwork};
        let layer = |polygon: Vec<u32>| {
            let square = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)];
            let mut network = PolygonNetwork {
                apical: square
                    .iter()
                    .map(|&(x, y)| Vector3::new(x, y, 1.0))
                    .collect(),
                basal: square
                    .iter()
                    .map(|&(x, y)| Vector3::new(x, y, 0.0))
                    .collect(),
                polygons: vec![polygon],
            };
            perturb(&mut network, 0.1, 7);
            let population = build_prism_layer(&network).into_population([1.3, 0.8, 1.0]);
            let index = MeshIndex::build(&population.mesh);
            let x = index.gather_positions(&population.mesh);
            (population, index, x)
        };
        let (first, first_index, _) = layer(vec![0, 1, 2, 3]);
        let (second, index, x) = layer(vec![2, 3, 0, 1]);
        assert_eq!(
            (first_index.face_count(), first_index.vertex_count()),
            (index.face_count(), index.vertex_count())
        );
        assert_ne!(first_index.face_vertices(0), index.face_vertices(0));
        let mut stale = SurfaceTension::default();
        stale.setup(&first, &first_index).unwrap();
        let mut fresh = SurfaceTension::default();
        fresh.setup(&second, &index).unwrap();
        assert_eq!(stale.face_tensions(), fresh.face_tensions());
        let config = Configuration {
            index: &index,
            positions: &x,
        };
        let gradient = |force: &SurfaceTension| {
            let mut g = vec![Vector3::zeros(); x.len()];
            let e = force.energy_and_gradient(&config, &mut g);
            (e, g)
        };
        assert_eq!(gradient(&stale), gradient(&fresh));
    }
}

//! `edge_stress`: a uniaxial, isotropic or general biaxial edge stress (σxx, σyy) on the
//! rectangular plate (paper, supplement IV, "Edge forces and boundary conditions").
//!
//! The total force on an x-edge is σxx·L_y, on a y-edge σyy·L_x (L from the initial plate, see
//! [`crate::plate_edges`]); it is shared equally by the edge nodes (lateral edges) that have an
//! opposing partner, each node's share applied half to its apical and half to its basal vertex.
//! Positive stresses pull the edges apart.
//!
//! Direction: the paper applies the loads normal to the edge and then makes the directions at
//! opposite edges parallel so that there is no net force. Here each pair of partners (low, high)
//! carries one common direction, the unit chord n̂ between their lateral-edge centres: high gets
//! +f n̂, low −f n̂. At the initial plate the chord is the edge normal (partners face each other
//! across the plate), the pair forces are equal and opposite and collinear, so the load exerts
//! neither net force nor net torque in any configuration, and it rotates with the plate instead
//! of turning a compressed plate out of alignment (a dead load along fixed ±x would make in-plane
//! rotation unstable under compression). The load is conservative with the exact potential
//!
//!   E = −Σ_pairs f·(|p_high − p_low| − |p_high − p_low|₀),
//!
//! i.e. minus the work done since the initial geometry; its gradient is exact.

use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::Deserialize;

use crate::plate_edges::{plate_error, LateralEdge};
use crate::tracked_plate_edges::TrackedPlateEdges;

type V3 = Vector3<f64>;

/// One pair of opposing edge nodes pulled apart by `force` along their chord.
#[derive(Clone, Copy, Debug)]
pub struct Load {
    pub low: LateralEdge,
    pub high: LateralEdge,
    pub force: f64,
    /// Chord length at set-up (the zero of the work potential).
    pub rest: f64,
}

impl Load {
    fn chord(&self, x: &[V3]) -> V3 {
        self.high.centre(x) - self.low.centre(x)
    }
}

/// Edge stresses σxx (on the x-edges) and σyy (on the y-edges).
#[derive(Debug, Default)]
pub struct EdgeStress {
    pub sigma_xx: f64,
    pub sigma_yy: f64,
    loads: Vec<Load>,
    extents: (f64, f64),
    /// The plate's edges, kept through topology changes (see [`TrackedPlateEdges`]).
    plate: TrackedPlateEdges,
}

/// The parameters of `edge_stress`.
#[derive(Deserialize, Default, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct StressParams {
    /// Stress on the x-edges (total force sigma_xx L_y); positive = tension.
    sigma_xx: f64,
    /// Stress on the y-edges (total force sigma_yy L_x); positive = tension.
    sigma_yy: f64,
}

impl EdgeStress {
    pub fn new(sigma_xx: f64, sigma_yy: f64) -> Self {
        Self {
            sigma_xx,
            sigma_yy,
            ..Default::default()
        }
    }

    /// The loaded pairs (after set-up).
    pub fn loads(&self) -> &[Load] {
        &self.loads
    }

    /// The plate extents (L_x, L_y) the total forces were computed from.
    pub fn extents(&self) -> (f64, f64) {
        self.extents
    }

    /// Finds the loaded pairs at the initial geometry `x` (after a topology change: the same
    /// pairs on the new index).
    pub fn prepare(&mut self, index: &MeshIndex, x: &[V3]) -> Result<(), ConfigError> {
        let plate = (self.plate)
            .analyse(index, x)
            .map_err(|e| plate_error("edge_stress", e))?;
        self.extents = (plate.length_x, plate.length_y);
        self.loads.clear();
        for (pairs, total) in [
            (&plate.x_pairs, self.sigma_xx * plate.length_y),
            (&plate.y_pairs, self.sigma_yy * plate.length_x),
        ] {
            if total == 0.0 {
                continue;
            }
            let force = total / pairs.len() as f64;
            self.loads.extend(pairs.iter().map(|&(low, high)| {
                let mut load = Load {
                    low,
                    high,
                    force,
                    rest: 0.0,
                };
                load.rest = load.chord(x).norm();
                load
            }));
        }
        Ok(())
    }
}

impl Force for EdgeStress {
    /// Only on plate meshes: it loads the free edges of a plate.
    fn requires(&self) -> &'static [MeshShape] {
        MeshShape::PLATE
    }

    /// Its plate edges are found once and followed by vertex ([`TrackedPlateEdges`]).
    fn follows_free_boundary(&self) -> bool {
        true
    }

    fn setup(&mut self, population: &Population, index: &MeshIndex) -> Result<(), ConfigError> {
        self.prepare(index, &index.gather_positions(&population.mesh))
    }

    fn energy_and_gradient(&self, config: &Configuration, gradient: &mut [V3]) -> f64 {
        let x = config.positions;
        let mut energy = 0.0;
        for load in &self.loads {
            let chord = load.chord(x);
            let length = chord.norm();
            energy -= load.force * (length - load.rest);
            // ∂|c|/∂p_high = n̂, each centre is ½(apical + basal).
            let g = chord * (-0.5 * load.force / length);
            for (edge, sign) in [(load.high, 1.0), (load.low, -1.0)] {
                gradient[edge.apical as usize] += g * sign;
                gradient[edge.basal as usize] += g * sign;
            }
        }
        energy
    }
}

impl FromParams for EdgeStress {
    type Params = StressParams;
    fn from_params(p: StressParams, at: &Params) -> Result<Self, ConfigError> {
        for (name, value) in [("sigma_xx", p.sigma_xx), ("sigma_yy", p.sigma_yy)] {
            if !value.is_finite() {
                return Err(at.error(name, format!("must be finite, got {value}")));
            }
        }
        Ok(EdgeStress::new(p.sigma_xx, p.sigma_yy))
    }
}

epivm_core::register!(BoundaryCondition::Force, EdgeStress, "edge_stress", "edge stresses sigma_xx, sigma_yy on the rectangular plate: total sigma*L shared by the paired edge nodes, equal and opposite along each pair's chord (conservative)");

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::support::{constraint, plate, relax, surface_tension, volumes};
    use epivm_core::testing::check_gradient;
    use epivm_plugins::prelude::HexPlate;

    fn prepared(
        nx: i64,
        ny: i64,
        noise: f64,
        sxx: f64,
        syy: f64,
    ) -> (MeshIndex, Vec<V3>, EdgeStress) {
        let (_, index, x) = plate(nx, ny, noise, 3);
        let mut load = EdgeStress::new(sxx, syy);
        load.prepare(&index, &x).unwrap();
        (index, x, load)
    }

    /// Σ F and Σ r × F of the load alone.
    fn net_force_and_torque(index: &MeshIndex, x: &[V3], load: &EdgeStress) -> (V3, V3) {
        let mut g = vec![V3::zeros(); x.len()];
        load.energy_and_gradient(
            &Configuration {
                index,
                positions: x,
            },
            &mut g,
        );
        let force = g.iter().map(|g| -g).sum();
        let torque = x.iter().zip(&g).map(|(r, g)| r.cross(&-g)).sum();
        (force, torque)
    }

    #[test]
    fn total_edge_forces_are_stress_times_the_papers_edge_lengths() {
        for (nx, ny) in [(3, 3), (4, 2), (5, 4)] {
            let (_, _, load) = prepared(nx, ny, 0.0, 0.03, -0.02);
            let (lx, ly) = HexPlate::new(nx, ny, 1.0).extents();
            let (mx, my) = load.extents();
            assert!((mx - lx).abs() < 1e-12 && (my - ly).abs() < 1e-12);
            let total = |sign: f64| {
                load.loads
                    .iter()
                    .filter(|l| l.force * sign > 0.0)
                    .map(|l| l.force)
                    .sum::<f64>()
            };
            assert!((total(1.0) - 0.03 * ly).abs() < 1e-12);
            assert!((total(-1.0) + 0.02 * lx).abs() < 1e-12);
            let x_pairs = 2 * ny as usize;
            let y_pairs = 2 * nx as usize + (ny % 2) as usize;
            assert_eq!(load.loads.len(), x_pairs + y_pairs);
        }
    }

    #[test]
    fn gradient_is_exact_and_the_load_has_no_net_force_or_torque() {
        for seed in 0..3 {
            let (_, index, x) = plate(3, 4, 0.1, seed);
            let mut load = EdgeStress::new(0.05, 0.02);
            load.prepare(&index, &x).unwrap();
            let energy = |p: &[V3]| {
                load.energy(&Configuration {
                    index: &index,
                    positions: p,
                })
            };
            check_gradient(&x, energy, |p, g| {
                g.fill(V3::zeros());
                load.energy_and_gradient(
                    &Configuration {
                        index: &index,
                        positions: p,
                    },
                    g,
                );
            });
            let (force, torque) = net_force_and_torque(&index, &x, &load);
            assert!(
                force.norm() < 1e-13 && torque.norm() < 1e-12,
                "{force} {torque}"
            );
        }
    }

    #[test]
    fn uniaxial_and_isotropic_tension_stretch_a_plate_at_constant_volume() {
        for (sxx, syy) in [(0.05, 0.0), (0.05, 0.05)] {
            let (population, index, x0) = plate(4, 4, 0.05, 1);
            let mut load = EdgeStress::new(sxx, syy);
            load.prepare(&index, &x0).unwrap();
            let frozen = EdgeStress {
                loads: load.loads.clone(),
                ..Default::default()
            };
            let relaxed = relax(
                &population,
                vec![surface_tension(), Box::new(load)],
                vec![constraint("orthogonal_boundary", "()")],
                600,
            );
            volumes(&relaxed.system, &relaxed.x);
            assert!(
                relaxed
                    .system
                    .worst_residual(&relaxed.x)
                    .unwrap()
                    .residual
                    .abs()
                    < 1e-10
            );
            relaxed.assert_relaxed();
            let (force, torque) = net_force_and_torque(&index, &relaxed.x, &frozen);
            assert!(
                force.norm() < 1e-10 && torque.norm() < 1e-10,
                "{force} {torque}"
            );
            // Mean strain of the chords between partners across the plate.
            let plate = crate::plate_edges::PlateEdges::analyse(&index, &x0).unwrap();
            let strain = |pairs: &[(LateralEdge, LateralEdge)]| {
                let length = |x: &[V3]| {
                    pairs
                        .iter()
                        .map(|(a, b)| (b.centre(x) - a.centre(x)).norm())
                        .sum::<f64>()
                };
                length(&relaxed.x) / length(&x0) - 1.0
            };
            let (exx, eyy) = (strain(&plate.x_pairs), strain(&plate.y_pairs));
            // Linear elasticity (Y = 3, ν ≈ 1/2 for Γ = 1) up to finite-size effects.
            if syy == 0.0 {
                assert!(
                    exx > 0.5 * sxx / 3.0 && exx < 2.0 * sxx / 3.0,
                    "ε_xx = {exx}"
                );
                assert!(eyy < -0.2 * exx, "ε_yy = {eyy}, ε_xx = {exx}");
            } else {
                assert!(exx > 0.005 && eyy > 0.005, "ε = ({exx}, {eyy})");
            }
        }
    }
}

//! `clamped_stretch`: the two x-edges of the rectangular plate clamped at a prescribed stretch
//! λ along x (a displacement-controlled test, where `edge_stress` is load-controlled).
//!
//! At set-up (on the generated plate) every edge node of the x-min and x-max sides (both
//! lateral edges of every x-edge face, see [`crate::plate_edges`]) gets a target x: its centre's
//! x stretched by λ about the plate centre. The constraint holds each node's centre
//! ½(a + b) at that x; y and z stay free, and so do the y-edges, so the plate contracts across
//! the stretch as it likes. Before the first restoration the whole plate is mapped by the
//! area-preserving affine stretch (x, y) → (λx, y/λ) about its centre, which keeps every cell
//! volume exactly (the map has determinant 1 and maps face centroids to face centroids) and
//! puts the clamped nodes on their targets.
//!
//! Under a fixed stretch the energy is bounded below, so a plate whose edges rearrange (T1
//! transitions) relaxes to a state of lower energy than the same plate without them: the stress
//! relaxation of a foam after a step strain, where a load-controlled plate past its yield stress
//! would flow without end.

use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::Deserialize;

use crate::plate_edges::{plate_centre, plate_error, LateralEdge, X_MAX, X_MIN};
use crate::tracked_plate_edges::TrackedPlateEdges;

type V3 = Vector3<f64>;

/// Holds the x-edge nodes of a plate at x stretched by λ about the plate centre.
#[derive(Debug)]
pub struct ClampedStretch {
    stretch: f64,
    tolerance: f64,
    /// Each clamped lateral edge with the x its centre is held at.
    clamped: Vec<(LateralEdge, f64)>,
    /// The centre of the generated plate the stretch is taken about.
    centre: V3,
    plate: TrackedPlateEdges,
}

/// The parameters of `clamped_stretch`.
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct ClampedParams {
    /// Stretch λ of the plate along x (1: unstretched; > 1 pulls the x-edges apart).
    stretch: f64,
    /// Largest |residual| accepted after correction.
    tolerance: f64,
}

impl Default for ClampedParams {
    fn default() -> Self {
        Self {
            stretch: 1.0,
            tolerance: 1e-12,
        }
    }
}

impl ClampedStretch {
    /// Clamps the x-edges at stretch λ = `stretch`.
    pub fn new(stretch: f64) -> Self {
        Self {
            stretch,
            tolerance: 1e-12,
            clamped: Vec::new(),
            centre: V3::zeros(),
            plate: TrackedPlateEdges::default(),
        }
    }

    /// The clamped lateral edges and their target x (after set-up).
    pub fn clamped(&self) -> &[(LateralEdge, f64)] {
        &self.clamped
    }

    /// The area-preserving stretch (x, y) → (λx, y/λ) about the plate centre.
    fn map(&self, p: V3) -> V3 {
        let d = p - self.centre;
        V3::new(
            self.centre.x + self.stretch * d.x,
            self.centre.y + d.y / self.stretch,
            p.z,
        )
    }
}

impl Constraint for ClampedStretch {
    /// Only on plate meshes: it clamps the sides of a plate.
    fn requires(&self) -> &'static [MeshShape] {
        MeshShape::PLATE
    }

    /// Its plate edges are found once and followed by vertex ([`TrackedPlateEdges`]).
    fn follows_free_boundary(&self) -> bool {
        true
    }

    fn setup(&mut self, _: &Population, index: &MeshIndex, x: &[V3]) -> Result<(), ConfigError> {
        let plate = (self.plate)
            .analyse(index, x)
            .map_err(|e| plate_error("clamped_stretch", e))?;
        // Set-up always sees the reference (generated) geometry, so the centre and the targets
        // are the same at every re-set-up after a topology change.
        self.centre = plate_centre(x);
        self.clamped = [X_MIN, X_MAX]
            .iter()
            .flat_map(|&side| plate.nodes[side].iter().copied())
            .map(|e| (e, self.map(e.centre(x)).x))
            .collect();
        Ok(())
    }

    fn initial_positions(&self, _: &MeshIndex, positions: &mut [V3]) {
        for p in positions.iter_mut() {
            *p = self.map(*p);
        }
    }

    fn evaluate(&self, config: &Configuration, rows: &mut ConstraintRows) {
        for (edge, target) in &self.clamped {
            rows.push(
                edge.centre(config.positions).x - target,
                edge.gradient(V3::x()),
            );
        }
    }

    fn tolerance(&self) -> f64 {
        self.tolerance
    }
}

impl FromParams for ClampedStretch {
    type Params = ClampedParams;
    fn from_params(p: ClampedParams, at: &Params) -> Result<Self, ConfigError> {
        at.require_positive("stretch", p.stretch)?;
        at.require_positive("tolerance", p.tolerance)?;
        Ok(ClampedStretch {
            tolerance: p.tolerance,
            ..ClampedStretch::new(p.stretch)
        })
    }
}

epivm_core::register!(BoundaryCondition::Constraint, ClampedStretch, "clamped_stretch", "x-edge nodes of the plate clamped at x stretched by a factor about the plate centre (displacement control, exact); the plate starts from the area-preserving affine stretch");

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::support::{check_rows, plate, relax, surface_tension, volumes};
    use epivm_core::geometry::cell_volume;

    /// The rows' gradients match finite differences; the affine start keeps every volume and
    /// satisfies every row; relaxed under the clamp, the x-extent of the clamped nodes is λ
    /// times the generated one and the volumes are exact.
    #[test]
    fn clamped_nodes_hold_the_stretch_and_the_affine_start_keeps_volumes() {
        let (population, index, x0) = plate(4, 4, 0.05, 2);
        let mut bc = ClampedStretch::new(1.3);
        bc.setup(&population, &index, &x0).unwrap();
        assert_eq!(
            bc.clamped.len(),
            2 * 2 * 4,
            "2 nodes per x-edge face, 4 faces per side"
        );
        check_rows(&bc, &index, &x0);
        let mut x = x0.clone();
        bc.initial_positions(&index, &mut x);
        for c in 0..index.cell_count() {
            let (before, after) = (cell_volume(&index, &x0, c), cell_volume(&index, &x, c));
            assert!(
                (before - after).abs() < 1e-12,
                "cell {c}: {before} -> {after}"
            );
        }
        let mut rows = ConstraintRows::default();
        bc.evaluate(
            &Configuration {
                index: &index,
                positions: &x,
            },
            &mut rows,
        );
        assert!(rows.residuals.iter().all(|r| r.abs() < 1e-12));

        let clamped: Vec<LateralEdge> = bc.clamped.iter().map(|(e, _)| *e).collect();
        let extent = |x: &[V3]| {
            let xs: Vec<f64> = clamped.iter().map(|e| e.centre(x).x).collect();
            xs.iter().copied().fold(f64::MIN, f64::max)
                - xs.iter().copied().fold(f64::MAX, f64::min)
        };
        let relaxed = relax(
            &population,
            vec![surface_tension()],
            vec![Box::new(bc)],
            800,
        );
        volumes(&relaxed.system, &relaxed.x);
        let ratio = extent(&relaxed.x) / extent(&x0);
        assert!((ratio - 1.3).abs() < 1e-9, "stretch {ratio}");
    }
}

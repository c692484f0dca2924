//! `volume_constraint`: every cell keeps its target volume exactly.
//!
//! One constraint row per cell, g_c = V_c − V_c⁰ with gradient ∇V_c. Core projects forces onto
//! the subspace orthogonal to all ∇V_c (sparse SPD Gram system, cells × cells, solved by sparse
//! Cholesky, or from 1000 rows by conjugate gradients) and removes volume drift by Newton steps
//! along the gradients (paper, supplement IV).

use epivm_core::geometry::face_hessian::volume_term_hessian;
use epivm_core::geometry::{cell_volume, cell_volume_with_gradient_from, cell_volumes, FaceTerms};
use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::Deserialize;

use super::properties::TARGET_VOLUME;

/// Exact conservation of each cell's volume at `target_volume` (default 1).
#[derive(Debug)]
pub struct VolumeConstraint {
    targets: Vec<f64>,
    tolerance: f64,
}

/// The parameters of `volume_constraint`.
#[derive(Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct VolumeParams {
    /// Largest |V - V0| accepted after each correction.
    tolerance: f64,
}

impl Default for VolumeParams {
    fn default() -> Self {
        Self { tolerance: 1e-12 }
    }
}

impl Constraint for VolumeConstraint {
    fn setup(
        &mut self,
        population: &Population,
        index: &MeshIndex,
        _: &[Vector3<f64>],
    ) -> Result<(), ConfigError> {
        self.targets = population.property_column(TARGET_VOLUME, index, 1.0);
        if let Some((c, v)) = self
            .targets
            .iter()
            .enumerate()
            .find(|(_, v)| !(v.is_finite() && **v > 0.0))
        {
            return Err(ConfigError::new(
                format!("cell property {TARGET_VOLUME}"),
                format!("cell {c} has target volume {v}; it must be positive"),
            ));
        }
        Ok(())
    }

    /// The volumes and their gradients, bitwise `cell_volume_with_gradient`'s: each face's
    /// centroid, vector area and neighbour differences are computed once ([`FaceTerms`]), then
    /// each cell's row is written in place, in parallel chunks (no per-cell allocation or copy).
    fn evaluate(&self, config: &Configuration, rows: &mut ConstraintRows) {
        let index = config.index;
        let terms = FaceTerms::with_differences(index, config.positions);
        let lengths = (0..index.cell_count()).map(|c| index.cell_vertices(c).len());
        rows.push_rows_parallel(lengths, |c, scratch, out| {
            let volume =
                cell_volume_with_gradient_from(&terms, index, config.positions, c, scratch);
            for ((entry, &v), g) in out
                .iter_mut()
                .zip(index.cell_vertices(c))
                .zip(scratch.iter())
            {
                *entry = (v, *g);
            }
            volume - self.targets[c]
        });
    }

    /// The volumes alone ([`cell_volumes`]: each face's centroid and vector area once, faces
    /// and cells in parallel; bitwise [`cell_volume`]'s for any thread count).
    fn residuals(&self, config: &Configuration, residuals: &mut Vec<f64>) {
        let volumes = cell_volumes(config.index, config.positions);
        residuals.extend(volumes.iter().zip(&self.targets).map(|(v, t)| v - t));
    }

    /// Σ_c w_c ∇²V_c: each face's volume term (trilinear in vertex, vertex and centroid) taken
    /// about the cell's first vertex held fixed (V does not depend on that point: Σ_f S_f = 0).
    fn add_hessian(
        &self,
        config: &Configuration,
        weights: &[f64],
        hessian: &mut SparseHessian,
    ) -> bool {
        let index = config.index;
        let (mut points, mut table) = (Vec::new(), Vec::new());
        for (c, &weight) in weights.iter().enumerate() {
            let Some(&first) = index.cell_vertices(c).first() else {
                continue;
            };
            let origin = config.positions[first as usize];
            for (f, reversed) in index.cell_faces(c) {
                index.face_points(f, config.positions, &mut points);
                volume_term_hessian(&points, &origin, &mut table);
                let sign = if reversed { -1.0 } else { 1.0 };
                hessian.add_dense(index.face_vertices(f), &table, sign * weight);
            }
        }
        true
    }

    fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// `max_volume_error`: the largest |V − V_target| over cells (a `summary.json` contract).
    fn observables(&self, config: &Configuration) -> Vec<(String, serde_json::Value)> {
        let error = self.max_volume_error(config.index, config.positions);
        vec![("max_volume_error".into(), error.into())]
    }
}

impl FromParams for VolumeConstraint {
    type Params = VolumeParams;
    fn from_params(p: VolumeParams, at: &Params) -> Result<Self, ConfigError> {
        at.require_positive("tolerance", p.tolerance)?;
        Ok(VolumeConstraint {
            targets: Vec::new(),
            tolerance: p.tolerance,
        })
    }
}

epivm_core::register!(Constraint, VolumeConstraint, "volume_constraint", "exact per-cell volume conservation at target_volume (force projection + Newton drift correction)");

impl VolumeConstraint {
    /// The largest |V − V_target| over cells (targets read by `setup`).
    pub fn max_volume_error(&self, index: &MeshIndex, positions: &[Vector3<f64>]) -> f64 {
        (0..index.cell_count())
            .map(|c| (cell_volume(index, positions, c) - self.targets[c]).abs())
            .fold(0.0, f64::max)
    }

    /// A constraint with the default tolerance (what the registry builds from empty params).
    pub fn with_default_tolerance() -> Self {
        Self {
            targets: Vec::new(),
            tolerance: VolumeParams::default().tolerance,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::generators::hex_plate::HexPlate;
    use epivm_core::geometry::cell_volume_with_gradient;
    use epivm_core::testing::SplitMix64;

    #[test]
    fn generated_plates_have_unit_volumes_and_newton_restores_them_after_perturbation() {
        let plate = HexPlate::new(5, 4, 1.3);
        let population = plate.generate(0).unwrap();
        let index = MeshIndex::build(&population.mesh);
        let mut x = index.gather_positions(&population.mesh);
        let mut constraint = VolumeConstraint::with_default_tolerance();
        constraint.setup(&population, &index, &x).unwrap();
        let mut system = System::new(index.clone(), vec![], vec![Box::new(constraint)]);
        // The generator's geometry is exact: V = ζ s² h = 1 to round-off.
        assert!(system.worst_residual(&x).unwrap().residual.abs() < 1e-13);
        let mut rng = SplitMix64::new(7);
        for p in &mut x {
            *p += rng.vector(0.05);
        }
        assert!(system.worst_residual(&x).unwrap().residual.abs() > 1e-3);
        system.restore(&mut x, 0).unwrap();
        for c in 0..index.cell_count() {
            let v = epivm_core::geometry::cell_volume(&index, &x, c);
            assert!((v - 1.0).abs() < 1e-12, "cell {c}: V = {v}");
        }
    }

    /// The residuals come from `cell_volumes` and the rows from `cell_volume_with_gradient_from`
    /// (each face's terms once); they must be bitwise the per-cell `cell_volume` sums and
    /// `cell_volume_with_gradient` rows, on the serial path (fewer than 256 faces and cells)
    /// and on the parallel one. (That they do not depend on the thread count is
    /// `restore_tests::residuals_alone_equal_the_rows_residuals_and_do_not_depend_on_the_thread_count`.)
    #[test]
    fn residuals_and_rows_are_bitwise_the_per_cell_volumes_and_gradients() {
        for (nx, ny) in [(2, 2), (18, 16)] {
            let population = HexPlate::new(nx, ny, 1.0).generate(0).unwrap();
            let index = MeshIndex::build(&population.mesh);
            let mut rng = SplitMix64::new(3);
            let x: Vec<_> = index
                .gather_positions(&population.mesh)
                .iter()
                .map(|p| p + rng.vector(0.05))
                .collect();
            let mut constraint = VolumeConstraint::with_default_tolerance();
            constraint.setup(&population, &index, &x).unwrap();
            let config = Configuration {
                index: &index,
                positions: &x,
            };
            let expected: Vec<u64> = (0..index.cell_count())
                .map(|c| (cell_volume(&index, &x, c) - constraint.targets[c]).to_bits())
                .collect();
            let mut residuals = Vec::new();
            constraint.residuals(&config, &mut residuals);
            let bits: Vec<u64> = residuals.iter().map(|r| r.to_bits()).collect();
            assert_eq!(bits, expected, "({nx}, {ny}) plate");
            assert!(residuals.iter().any(|r| r.abs() > 1e-6), "no perturbation");
            // The rows (from the shared face terms): bitwise the per-cell volume and gradient.
            let mut rows = ConstraintRows::new();
            constraint.evaluate(&config, &mut rows);
            let row_bits: Vec<u64> = rows.residuals.iter().map(|r| r.to_bits()).collect();
            assert_eq!(row_bits, expected, "({nx}, {ny}) plate rows");
            for c in 0..index.cell_count() {
                let mut gradient = Vec::new();
                cell_volume_with_gradient(&index, &x, c, &mut gradient);
                let expected: Vec<_> = index
                    .cell_vertices(c)
                    .iter()
                    .copied()
                    .zip(gradient)
                    .collect();
                assert_eq!(
                    rows.row(c),
                    &expected[..],
                    "cell {c} of the ({nx}, {ny}) plate"
                );
            }
        }
    }
}

//! The assembled Hessian of the Lagrangian L = E − λᵀg from the forces' and constraints'
//! [`add_hessian`](crate::force::Force::add_hessian) hooks.

use std::ops::Range;

use nalgebra::Vector3;

use super::System;
use crate::sparse_hessian::SparseHessian;

impl System {
    /// Assembles ∇²L = ∇²E − Σ_r λ_r ∇²g_r at `x` into `hessian` (cleared first); `lambda` holds
    /// one multiplier per constraint row and `ranges` each constraint's rows (as returned by
    /// [`System::constraint_rows`]). Fails with the name of the first force or constraint that
    /// provides no analytic Hessian, so a solver can refuse the scene saying which one.
    pub fn lagrangian_hessian(
        &self,
        x: &[Vector3<f64>],
        lambda: &[f64],
        ranges: &[Range<usize>],
        hessian: &mut SparseHessian,
    ) -> Result<(), String> {
        hessian.clear();
        let config = self.config(x);
        for force in &self.forces {
            if !force.add_hessian(&config, 1.0, hessian) {
                return Err(format!("force `{}`", force.name()));
            }
        }
        for (constraint, range) in self.constraints.iter().zip(ranges) {
            let weights: Vec<f64> = lambda[range.clone()].iter().map(|l| -l).collect();
            if !constraint.add_hessian(&config, &weights, hessian) {
                return Err(format!("constraint `{}`", constraint.name()));
            }
        }
        Ok(())
    }
}

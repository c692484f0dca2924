//! Stability of an equilibrium: the lowest eigenvalues of the constrained Hessian P∇²L P.
//!
//! Rigid-body motions that the constraints allow (tangent translations and rotations) are exact
//! zero modes of any frame-invariant energy; they are deflated so the reported spectrum starts
//! at the first deformation mode. A rigid motion counts as allowed when the projector keeps
//! its norm to 1e-8 relative (the volume constraint keeps all six; a simply supported plate
//! keeps the in-plane ones only). The modes come back as unit vertex fields.

use nalgebra::Vector3;
use serde::Deserialize;

use crate::analysis::{Analysis, AnalysisContext, AnalysisReport};
use crate::error::{ConfigError, Diagnosis};
use crate::hessian::TangentHessian;
use crate::lanczos::{lowest_eigenpairs, Eigenpairs, LanczosOptions};
use crate::mesh::MeshIndex;
use crate::modifier::CellValues;
use crate::params::Params;
use crate::register::FromParams;
use crate::system::System;

type V3 = Vector3<f64>;

/// The lowest deformation modes at one configuration.
#[derive(Clone, Debug)]
pub struct Stability {
    /// The lowest eigenpairs of P∇²L P.
    pub eigenpairs: Eigenpairs,
    /// Rigid-body motions deflated (0–6).
    pub rigid_modes: usize,
    /// Gradient evaluations used.
    pub gradient_evaluations: usize,
    /// Largest vertex norm of P∇E: the eigenvalues mean stability only near zero.
    pub max_projected_gradient: f64,
}

impl Stability {
    /// Whether the lowest eigenvalue is above −`tolerance`·scale.
    pub fn is_stable(&self, tolerance: f64) -> bool {
        let pairs = &self.eigenpairs;
        pairs
            .values
            .first()
            .is_none_or(|&v| v >= -tolerance * pairs.scale)
    }
}

impl Stability {
    /// The `summary.json` entries of the analysis (a contract: keep the keys).
    pub fn summary_entries(&self) -> Vec<(String, serde_json::Value)> {
        use serde_json::json;
        let pairs = &self.eigenpairs;
        vec![
            ("lowest_eigenvalues".into(), json!(pairs.values)),
            ("eigenvalue_residuals".into(), json!(pairs.residuals)),
            ("eigenvalues_converged".into(), json!(pairs.converged)),
            ("stable".into(), json!(self.is_stable(1e-8))),
            ("rigid_modes_deflated".into(), json!(self.rigid_modes)),
            ("lanczos_iterations".into(), json!(pairs.iterations)),
            (
                "stability_gradient_evaluations".into(),
                json!(self.gradient_evaluations),
            ),
        ]
    }

    /// Mode `k` as one vector per cell: the mean over the cell's vertices.
    pub fn cell_mode(&self, index: &MeshIndex, k: usize) -> Vec<[f64; 3]> {
        let mode = &self.eigenpairs.vectors[k];
        (0..index.cell_count())
            .map(|c| {
                let vertices = index.cell_vertices(c);
                let mean = vertices.iter().map(|&v| mode[v as usize]).sum::<V3>()
                    / vertices.len().max(1) as f64;
                [mean.x, mean.y, mean.z]
            })
            .collect()
    }
}

/// The summary entries of an analysis, or of its failure (`stability_error`).
pub fn summary_entries(result: &Result<Stability, Diagnosis>) -> Vec<(String, serde_json::Value)> {
    match result {
        Ok(s) => s.summary_entries(),
        Err(d) => vec![("stability_error".into(), serde_json::json!(d.to_string()))],
    }
}

/// Translations along x, y, z and rotations about the axes through the centroid.
pub fn rigid_motions(x: &[V3]) -> Vec<Vec<V3>> {
    let centre = x.iter().sum::<V3>() / x.len().max(1) as f64;
    let mut motions: Vec<Vec<V3>> = (0..3).map(|k| vec![V3::ith(k, 1.0); x.len()]).collect();
    for k in 0..3 {
        let axis = V3::ith(k, 1.0);
        motions.push(x.iter().map(|p| axis.cross(&(p - centre))).collect());
    }
    motions
}

/// An orthonormal basis of the rigid motions that the projector leaves (almost) unchanged.
fn allowed_rigid_basis(hessian: &TangentHessian) -> Vec<Vec<V3>> {
    let dot = |a: &[V3], b: &[V3]| -> f64 { a.iter().zip(b).map(|(p, q)| p.dot(q)).sum() };
    let mut basis: Vec<Vec<V3>> = Vec::new();
    for motion in rigid_motions(hessian.position()) {
        let norm = dot(&motion, &motion);
        let mut projected = motion.clone();
        hessian.project(&mut projected);
        if norm == 0.0 || dot(&projected, &projected) < (1.0 - 1e-8) * norm {
            continue;
        }
        for q in &basis {
            let c = dot(q, &projected);
            projected.iter_mut().zip(q).for_each(|(p, q)| *p -= q * c);
        }
        let n = dot(&projected, &projected).sqrt();
        if n > 1e-6 * norm.sqrt() {
            projected.iter_mut().for_each(|p| *p /= n);
            basis.push(projected);
        }
    }
    basis
}

/// The `options.count` lowest eigenpairs of P∇²L P at `x`, rigid motions deflated.
pub fn lowest_modes(
    system: &mut System,
    x: &[V3],
    options: &LanczosOptions,
) -> Result<Stability, Diagnosis> {
    let before = system.gradient_evaluations;
    let hessian = TangentHessian::at(system, x)?;
    let rigid = allowed_rigid_basis(&hessian);
    let max_projected_gradient = crate::system::max_norm(hessian.gradient());
    // `apply` needs the operator mutably (its counter), `restrict` only to read it.
    let hessian = std::cell::RefCell::new(hessian);
    let eigenpairs = lowest_eigenpairs(
        x.len(),
        |v| hessian.borrow_mut().apply(system, v),
        |v| hessian.borrow().project(v),
        &rigid,
        options,
    );
    Ok(Stability {
        eigenpairs,
        rigid_modes: rigid.len(),
        gradient_evaluations: system.gradient_evaluations - before,
        max_projected_gradient,
    })
}

/// The parameters of the `stability` analysis; also the scene's `stability: Some((...))`
/// shorthand for `analyses: [(name: "stability", params: (...))]`.
#[derive(Clone, Debug, Deserialize, serde::Serialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct StabilitySpec {
    /// Number of lowest eigenvalues.
    pub modes: usize,
    /// Lanczos residual bound relative to the spectrum's scale.
    pub tolerance: f64,
    /// Most Lanczos vectors (one Hessian product, two gradient evaluations each).
    pub max_iterations: usize,
    /// Add the modes to the final VTK frame as cell vectors `mode_1`, `mode_2`, … (the mean
    /// displacement of each cell's vertices).
    pub write_modes: bool,
}

impl Default for StabilitySpec {
    fn default() -> Self {
        Self {
            modes: 3,
            tolerance: 1e-8,
            max_iterations: 1500,
            write_modes: true,
        }
    }
}

impl StabilitySpec {
    /// Checks ranges; errors name the field below `params` (`stability.modes`, ...).
    pub fn validate(&self, params: &Params) -> Result<(), ConfigError> {
        if self.modes == 0 {
            return Err(params.error("modes", "must be at least 1"));
        }
        params.require_positive("tolerance", self.tolerance)?;
        if self.max_iterations == 0 {
            return Err(params.error("max_iterations", "must be at least 1"));
        }
        Ok(())
    }
}

/// The `stability` analysis: the lowest eigenpairs of P∇²L P at the final state.
#[derive(Clone, Debug)]
pub struct StabilityAnalysis {
    spec: StabilitySpec,
}

impl StabilityAnalysis {
    /// The analysis with these (validated) parameters.
    pub fn new(spec: StabilitySpec) -> Self {
        Self { spec }
    }
}

impl Analysis for StabilityAnalysis {
    fn analyse(&mut self, context: AnalysisContext) -> AnalysisReport {
        let spec = &self.spec;
        let options = LanczosOptions {
            count: spec.modes,
            max_iterations: spec.max_iterations,
            tolerance: spec.tolerance,
            seed: context.seed,
        };
        let result = lowest_modes(context.system, context.positions, &options);
        let mut cell_data = Vec::new();
        if let (Ok(stability), true) = (&result, spec.write_modes) {
            for k in 0..stability.eigenpairs.vectors.len() {
                let mode = stability.cell_mode(&context.system.index, k);
                cell_data.push((format!("mode_{}", k + 1), CellValues::Vector(mode)));
            }
        }
        AnalysisReport {
            summary: summary_entries(&result),
            cell_data,
        }
    }
}

impl FromParams for StabilityAnalysis {
    type Params = StabilitySpec;
    fn from_params(spec: StabilitySpec, at: &Params) -> Result<Self, ConfigError> {
        spec.validate(at)?;
        Ok(StabilityAnalysis::new(spec))
    }
}

crate::register!(Analysis, StabilityAnalysis, "stability", "lowest eigenvalues of the constrained Hessian at the final state (Lanczos, rigid motions deflated); the modes as cell vectors mode_k");

//! What the minimisers keep of an accepted state (energy, projected force, inversion flag), the
//! vector-field algebra over all vertices, and a parameter bound check they share.

use epivm_core::geometry::quality::first_inverted_face;
use epivm_core::prelude::*;

type V3 = Vector3<f64>;

/// Energy, its terms and the projected force −P∇E at one constraint-satisfying state.
pub struct Measured {
    /// Total energy.
    pub energy: f64,
    /// Energy of each force, by name.
    pub terms: Vec<(String, f64)>,
    /// The projected force −P∇E per vertex.
    pub force: Vec<V3>,
    /// Whether the state already had an inverted face (then new ones are not rejected).
    pub inverted: bool,
}

impl Measured {
    /// One gradient evaluation and projection at `x`; non-finite values are a diagnosis.
    pub fn at(system: &mut System, x: &[V3], step: usize) -> Result<Self, Diagnosis> {
        let eval = system.evaluate(x);
        Self::from_evaluation(system, x, eval, None, step)
    }

    /// The measurement at `x` from an evaluation already made there: projects its gradient.
    /// `inverted` is whether `x` has an inverted face, when the caller already checked
    /// (`None`: check here).
    pub fn from_evaluation(
        system: &mut System,
        x: &[V3],
        eval: Evaluation,
        inverted: Option<bool>,
        step: usize,
    ) -> Result<Self, Diagnosis> {
        let force = system.projected_force(x, &eval.gradient)?;
        if !eval.energy.is_finite() || !force.iter().all(|f| f.iter().all(|c| c.is_finite())) {
            return Err(Diagnosis::NonFinite {
                what: "energy or projected force",
                step,
            });
        }
        let inverted = inverted.unwrap_or_else(|| first_inverted_face(&system.index, x).is_some());
        Ok(Self {
            energy: eval.energy,
            terms: eval.terms,
            force,
            inverted,
        })
    }

    /// The report of a step that ended here after `rejected` rejected trials (its inner
    /// iterations: the trials, `rejected` + 1).
    pub fn report(&self, dt: f64, rejected: usize) -> StepReport {
        StepReport {
            energy: self.energy,
            energy_terms: self.terms.clone(),
            max_force: max_norm(&self.force),
            dt,
            rejected,
            iterations: rejected + 1,
        }
    }
}

/// Σ_v a_v · b_v.
pub fn dot(a: &[V3], b: &[V3]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x.dot(y)).sum()
}

/// a ← a + s·b.
pub fn axpy(a: &mut [V3], s: f64, b: &[V3]) {
    for (x, y) in a.iter_mut().zip(b) {
        *x += y * s;
    }
}

/// a − b.
pub fn difference(a: &[V3], b: &[V3]) -> Vec<V3> {
    a.iter().zip(b).map(|(x, y)| x - y).collect()
}

/// Checks `value` < `bound.1` (≤ when `inclusive`); the error names the field and the bound.
pub fn require_below(
    params: &Params,
    name: &str,
    value: f64,
    bound: (&str, f64),
    inclusive: bool,
) -> Result<(), ConfigError> {
    if value < bound.1 || (inclusive && value == bound.1) {
        return Ok(());
    }
    let relation = if inclusive { "at most" } else { "below" };
    let (label, b) = bound;
    let bound = if label.is_empty() {
        format!("{b}")
    } else {
        format!("{label} = {b}")
    };
    Err(params.error(name, format!("must be {relation} {bound}, got {value}")))
}

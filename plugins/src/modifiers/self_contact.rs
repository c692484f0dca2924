//! `self_contact`: stops a run (or reports) when faces of the tissue interpenetrate.
//!
//! Nothing in the model keeps distant parts of a sheet apart: a compressed free plate curls
//! until its opposite edges pass through each other and still "converges" (σxx = −0.2 on a
//! (10, 10) plate: εxx = −99 %). Every `every` steps, and on the final state, the centroid-fan
//! triangles of all faces go through [`crate::contact`]'s R-tree broad phase and exact
//! triangle test; pairs of triangles with a common vertex are skipped (they meet by
//! construction). `action: "stop"` (default) ends the run with a diagnosis naming two cells in
//! contact; `"continue"` only reports. Summary: `self_contact_pairs` (at the last check),
//! `first_self_contact_step` (absent if none), `self_contact_checks`.

use epivm_core::checkpoint::load_value;
use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::contact::{fan_triangles, intersecting_pairs};

/// What a contact does to the run, written as a string in scenes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
// Variants without doc comments: schemars then lists the names as a plain string enum.
pub enum ContactAction {
    // Report in the summary, keep running.
    Continue,
    // End the run with a diagnosis.
    Stop,
}

/// The parameters of `self_contact`.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct SelfContactParams {
    /// Check every this many steps (and always on the final state).
    every: usize,
    /// What a detected contact does to the run.
    #[serde(deserialize_with = "epivm_core::params::named")]
    action: ContactAction,
}

impl Default for SelfContactParams {
    fn default() -> Self {
        Self {
            every: 10,
            action: ContactAction::Stop,
        }
    }
}

/// Watches for interpenetrating faces.
pub struct SelfContact {
    params: SelfContactParams,
    checks: usize,
    last_pairs: usize,
    first_step: Option<usize>,
}

impl SelfContact {
    /// Checks the configuration; the two cells of the first pair in contact, if any.
    fn check(&mut self, context: &StepContext) -> Option<(usize, usize, usize)> {
        let (index, x) = (context.index, context.positions);
        let triangles = fan_triangles(index, x);
        let pairs = intersecting_pairs(index, &triangles);
        self.checks += 1;
        self.last_pairs = pairs.len();
        let &(a, b) = pairs.first()?;
        self.first_step.get_or_insert(context.step);
        let cell = |t: usize| index.face_cells[triangles[t].face][0] as usize;
        Some((cell(a), cell(b), pairs.len()))
    }
}

impl Modifier for SelfContact {
    fn after_step(&mut self, context: &StepContext) -> Result<(), Diagnosis> {
        if context.step % self.params.every != 0 {
            return Ok(());
        }
        match (self.check(context), self.params.action) {
            (Some((a, b, pairs)), ContactAction::Stop) => Err(Diagnosis::Stopped {
                by: "self_contact".into(),
                reason: format!(
                    "faces of cells {a} and {b} interpenetrate ({pairs} pairs of face triangles \
                     in contact): the tissue passes through itself"
                ),
                step: context.step,
            }),
            _ => Ok(()),
        }
    }

    fn save_state(&self) -> serde_json::Value {
        serde_json::json!([self.checks, self.last_pairs, self.first_step])
    }

    fn restore_state(&mut self, saved: serde_json::Value) -> Result<(), String> {
        (self.checks, self.last_pairs, self.first_step) = load_value(saved)?;
        Ok(())
    }

    fn at_end(&mut self, context: &StepContext, summary: &mut Summary) {
        self.check(context);
        let entries = [
            ("self_contact_pairs", Some(self.last_pairs)),
            ("first_self_contact_step", self.first_step),
            ("self_contact_checks", Some(self.checks)),
        ];
        for (key, value) in entries {
            if let Some(v) = value {
                summary.observables.insert(key.into(), v.into());
            }
        }
    }
}

impl FromParams for SelfContact {
    type Params = SelfContactParams;
    fn from_params(params: SelfContactParams, at: &Params) -> Result<Self, ConfigError> {
        if params.every == 0 {
            return Err(at.error("every", "must be at least 1"));
        }
        Ok(Self {
            params,
            checks: 0,
            last_pairs: 0,
            first_step: None,
        })
    }
}

epivm_core::register!(Modifier, SelfContact, "self_contact", "stops the run (or reports) when faces interpenetrate: centroid-fan triangles in an R-tree broad phase, exact triangle tests");

//! Analyses: computations on the final state of a run (e.g. the stability of the equilibrium),
//! named by the scene (`analyses: [...]`, or the `stability` shorthand). Nothing unnamed runs.

use nalgebra::Vector3;

use crate::modifier::CellData;
use crate::population::Population;
use crate::system::System;

/// What an analysis gets: the assembled system and the final state of a run that did not diverge.
pub struct AnalysisContext<'a> {
    /// The forces and constraints of the run (mutable: evaluations are counted).
    pub system: &'a mut System,
    /// The population the run evolved (per-cell properties).
    pub population: &'a Population,
    /// Final vertex positions, in index order, on the constraint manifold.
    pub positions: &'a [Vector3<f64>],
    /// The scene's seed, for analyses that draw random start vectors.
    pub seed: u64,
}

/// The results of one analysis.
#[derive(Clone, Debug, Default)]
pub struct AnalysisReport {
    /// Entries added to `summary.json` (their keys are the analysis' contract).
    pub summary: Vec<(String, serde_json::Value)>,
    /// Per-cell arrays added to the final output frame.
    pub cell_data: CellData,
}

/// An end-of-run analysis of the final state.
pub trait Analysis: Send {
    /// The registered plugin name.
    fn name(&self) -> &str;

    /// Analyses the final state; failures belong in the report (a summary entry), not a panic.
    fn analyse(&mut self, context: AnalysisContext) -> AnalysisReport;
}

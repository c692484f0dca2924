//! Simulation modifiers: hooks at set-up, after each step, at output steps and at the end.

use nalgebra::Vector3;

use crate::compatibility::MeshShape;
use crate::error::{ConfigError, Diagnosis};
use crate::mesh::MeshIndex;
use crate::population::Population;
use crate::register::Named;
use crate::summary::Summary;

/// Read-only view of the simulation handed to modifier hooks.
pub struct StepContext<'a> {
    /// Steps taken so far.
    pub step: usize,
    /// Simulated time (iterations for minimisers).
    pub time: f64,
    /// The cells and their properties (positions in the mesh may be stale: use `positions`).
    pub population: &'a Population,
    /// The dense topology.
    pub index: &'a MeshIndex,
    /// Current vertex positions in index order.
    pub positions: &'a [Vector3<f64>],
}

/// Values of one per-cell array, in index order.
#[derive(Clone, Debug)]
pub enum CellValues {
    /// One number per cell.
    Scalar(Vec<f64>),
    /// One 3-vector per cell.
    Vector(Vec<[f64; 3]>),
}

/// Extra per-cell arrays a modifier offers to writers.
pub type CellData = Vec<(String, CellValues)>;

/// A hook into the simulation loop (patterning, observables, event detection, ...).
pub trait Modifier: Named + Send {
    /// Before forces read their parameters: may change per-cell properties.
    fn setup(&mut self, _population: &mut Population) -> Result<(), ConfigError> {
        Ok(())
    }

    /// After every accepted step; an error stops the run with that diagnosis.
    fn after_step(&mut self, _context: &StepContext) -> Result<(), Diagnosis> {
        Ok(())
    }

    /// Per-cell arrays for the writers at an output step.
    fn cell_data(&self, _context: &StepContext) -> CellData {
        Vec::new()
    }

    /// At the end: add observables to the summary.
    fn at_end(&mut self, _context: &StepContext, _summary: &mut Summary) {}

    /// The meshes this works on ([`MeshShape::ANY`] unless overridden); a scene pairing it
    /// with a generator of another shape is refused before anything runs.
    fn requires(&self) -> &'static [MeshShape] {
        MeshShape::ANY
    }
}

//! Writers turn output steps into files.

use std::path::Path;

use nalgebra::Vector3;

use crate::error::EpivmError;
use crate::mesh::MeshIndex;
use crate::modifier::CellValues;
use crate::population::Population;
use crate::register::Named;

/// One output step.
pub struct Frame<'a> {
    /// Steps taken so far.
    pub step: usize,
    /// Simulated time.
    pub time: f64,
    /// The cells and their properties.
    pub population: &'a Population,
    /// The dense topology.
    pub index: &'a MeshIndex,
    /// Vertex positions in index order.
    pub positions: &'a [Vector3<f64>],
    /// Arrays offered by modifiers, index order.
    pub extra_cell_data: &'a [(String, CellValues)],
}

/// An output format.
pub trait Writer: Named + Send {
    /// Creates what the writer needs in the output folder.
    fn setup(&mut self, output_dir: &Path) -> Result<(), EpivmError>;
    /// Writes one frame; a finished frame must survive a later crash (write atomically).
    fn write_frame(&mut self, frame: &Frame) -> Result<(), EpivmError>;
    /// Completes the output (e.g. the `.pvd` collection) after the last frame.
    fn finish(&mut self) -> Result<(), EpivmError> {
        Ok(())
    }
}

//! Writers turn output steps into files.

use std::path::Path;

use nalgebra::Vector3;

use crate::error::{ConfigError, EpivmError};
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

    /// The files this writer owns in the output folder, each with the parameter that names it
    /// (e.g. `("prefix", "tissue.pvd")`); a scene whose writers would write the same file is
    /// refused before anything runs. Default: none declared.
    fn output_files(&self) -> Vec<(&'static str, String)> {
        Vec::new()
    }

    /// What this writer keeps between frames (e.g. the frames listed in a collection file), for
    /// a checkpoint. Default: nothing.
    fn save_state(&self) -> serde_json::Value {
        serde_json::Value::Null
    }

    /// Continues from a checkpoint with what [`Self::save_state`] returned, after `setup` on
    /// the same output folder. Default: nothing to restore.
    fn restore_state(&mut self, _saved: serde_json::Value) -> Result<(), EpivmError> {
        Ok(())
    }
}

/// Refuses two writers of one scene writing the same file ([`Writer::output_files`]): the error
/// names the later writer's parameter, `writers[i].params.<field>`.
pub fn check_output_files<'a>(
    writers: impl IntoIterator<Item = &'a dyn Writer>,
) -> Result<(), ConfigError> {
    let mut owners: Vec<(String, usize)> = Vec::new();
    for (i, writer) in writers.into_iter().enumerate() {
        for (field, file) in writer.output_files() {
            if let Some((_, j)) = owners.iter().find(|(f, j)| *f == file && *j != i) {
                return Err(ConfigError::new(
                    format!("writers[{i}].params.{field}"),
                    format!(
                        "writers[{i}] would write `{file}` as writers[{j}] does, and they would \
                         overwrite each other's output: give each writer its own {field}"
                    ),
                ));
            }
            owners.push((file, i));
        }
    }
    Ok(())
}

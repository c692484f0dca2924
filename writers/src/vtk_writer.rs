//! The `vtk` writer plugin: one polyhedral frame per output step plus a time-series collection.
//!
//! Default format `vtu`: VTK XML unstructured grids with `faces`/`faceoffsets`, collected in a
//! `.pvd` file. ParaView's PVD reader only opens XML datasets, and vtkio's XML writer cannot
//! express polyhedron faces, so `.vtu` is written by this crate (see `vtu`). Format `legacy`
//! writes legacy `.vtk` through vtkio (big-endian binary, polyhedra supported) with ParaView's
//! `.vtk.series` collection. Points and floating-point data are 64-bit in both.

use std::path::{Path, PathBuf};

use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::frame::polyhedral_frame;
use crate::pvd::{Entry, TimeSeries};
use crate::vtk_legacy::{write_legacy, LegacyOptions};
use crate::vtu::write_vtu;

/// Written as a string in scenes (`"vtu"`), read by `epivm_core::params::named`: RON's untyped
/// values lose bare enum names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize, JsonSchema)]
// The names in scenes, in the schema and in `Serialize` (the shown default).
#[serde(rename_all = "lowercase")]
pub enum VtkFormat {
    Vtu,
    Legacy,
}

/// The parameters of `vtk`.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct VtkParams {
    /// XML .vtu frames with a .pvd, or legacy .vtk frames with a .vtk.series.
    #[serde(deserialize_with = "epivm_core::params::named")]
    format: VtkFormat,
    /// File name prefix.
    prefix: String,
    /// Legacy format only: ASCII instead of big-endian binary.
    ascii: bool,
}

impl Default for VtkParams {
    fn default() -> Self {
        Self {
            format: VtkFormat::Vtu,
            prefix: "tissue".into(),
            ascii: false,
        }
    }
}

/// Writes polyhedral VTK frames and keeps their collection file current.
pub struct VtkWriter {
    params: VtkParams,
    folder: PathBuf,
    series: Option<TimeSeries>,
    last_step: Option<usize>,
}

impl VtkWriter {
    fn file_name(&self, step: usize) -> String {
        let extension = match self.params.format {
            VtkFormat::Vtu => "vtu",
            VtkFormat::Legacy => "vtk",
        };
        format!("{}_{step:07}.{extension}", self.params.prefix)
    }

    /// The collection file (`tissue.pvd` or `tissue.vtk.series`).
    pub fn collection_path(&self) -> PathBuf {
        match self.params.format {
            VtkFormat::Vtu => self.folder.join(format!("{}.pvd", self.params.prefix)),
            VtkFormat::Legacy => self
                .folder
                .join(format!("{}.vtk.series", self.params.prefix)),
        }
    }
}

fn io(path: &Path, e: impl std::fmt::Display) -> EpivmError {
    EpivmError::io(path, e)
}

impl Writer for VtkWriter {
    fn setup(&mut self, output_dir: &Path) -> Result<(), EpivmError> {
        self.folder = output_dir.to_path_buf();
        let path = self.collection_path();
        self.series = Some(TimeSeries::new(&path).map_err(|e| io(&path, e))?);
        Ok(())
    }

    fn write_frame(&mut self, frame: &Frame) -> Result<(), EpivmError> {
        if self.last_step == Some(frame.step) {
            return Ok(()); // the final state coincides with the last output step
        }
        let name = self.file_name(frame.step);
        let path = self.folder.join(&name);
        let polyhedra = polyhedral_frame(frame);
        match self.params.format {
            VtkFormat::Vtu => write_vtu(&path, &polyhedra).map_err(|e| io(&path, e))?,
            VtkFormat::Legacy => {
                let options = if self.params.ascii {
                    LegacyOptions::ascii()
                } else {
                    LegacyOptions::default()
                };
                write_legacy(&path, &polyhedra, &options).map_err(|e| io(&path, e))?
            }
        }
        let series = self.series.as_mut().expect("setup() runs first");
        series.add(frame.time, &name).map_err(|e| io(&path, e))?;
        self.last_step = Some(frame.step);
        Ok(())
    }

    fn output_files(&self) -> Vec<(&'static str, String)> {
        let collection = self.collection_path();
        let name = collection
            .file_name()
            .map(|n| n.to_string_lossy().into_owned());
        let frames = self.file_name(0).replace("0000000", "*");
        vec![("prefix", name.unwrap_or_default()), ("prefix", frames)]
    }

    fn save_state(&self) -> serde_json::Value {
        let entries = self.series.as_ref().map_or(&[][..], |s| s.entries());
        let entries = entries.iter().map(|e| (e.time.to_bits(), e.file.clone()));
        serde_json::json!({
            "entries": entries.collect::<Vec<_>>(),
            "last_step": self.last_step,
        })
    }

    fn restore_state(&mut self, saved: serde_json::Value) -> Result<(), EpivmError> {
        let path = self.collection_path();
        let bad = |e: serde_json::Error| io(&path, format!("checkpoint of the vtk writer: {e}"));
        let entries: Vec<(u64, String)> =
            serde_json::from_value(saved["entries"].clone()).map_err(bad)?;
        self.last_step = serde_json::from_value(saved["last_step"].clone()).map_err(bad)?;
        let entries = entries.into_iter().map(|(time, file)| Entry {
            time: f64::from_bits(time),
            file,
        });
        let series = self.series.as_mut().expect("setup() runs first");
        series.resume_with(entries.collect());
        Ok(())
    }
}

impl FromParams for VtkWriter {
    type Params = VtkParams;
    fn from_params(p: VtkParams, at: &Params) -> Result<Self, ConfigError> {
        if p.prefix.is_empty() || p.prefix.contains(['/', '\\']) {
            return Err(at.error(
                "prefix",
                format!("`{}` must be a plain, non-empty file name", p.prefix),
            ));
        }
        Ok(VtkWriter {
            params: p,
            folder: PathBuf::new(),
            series: None,
            last_step: None,
        })
    }
}

epivm_core::register!(Writer, VtkWriter, "vtk", "polyhedral VTK frames for ParaView (vtu + .pvd by default, or legacy .vtk + .vtk.series), 64-bit, written atomically");

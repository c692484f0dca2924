//! `apical_perimeter_csv`: a CSV of every cell's apical perimeter at each output step.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use epivm_core::prelude::*;
use schemars::JsonSchema;
use serde::Deserialize;

use crate::apical_line_tension::ApicalLineTension;

/// The parameters of `apical_perimeter_csv`.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct PerimeterCsvParams {
    /// File name in the output folder.
    pub file: String,
}

impl Default for PerimeterCsvParams {
    fn default() -> Self {
        Self {
            file: "apical_perimeter.csv".into(),
        }
    }
}

/// Rows `step,time,cell,apical_perimeter`, one per cell (index order) and output step; the
/// whole file is replaced atomically at each step, so a killed run keeps every finished step.
#[derive(Debug)]
pub struct PerimeterCsv {
    file: String,
    path: PathBuf,
    text: String,
}

impl FromParams for PerimeterCsv {
    type Params = PerimeterCsvParams;
    fn from_params(p: PerimeterCsvParams, at: &Params) -> Result<Self, ConfigError> {
        if p.file.is_empty() || p.file.contains(['/', '\\']) {
            let message = format!("`{}` must be a plain, non-empty file name", p.file);
            return Err(at.error("file", message));
        }
        Ok(Self {
            file: p.file,
            path: PathBuf::new(),
            text: String::new(),
        })
    }
}

impl PerimeterCsv {
    fn save(&self) -> Result<(), EpivmError> {
        epivm_writers::write_atomically(&self.path, |w| w.write_all(self.text.as_bytes()))
            .map_err(|e| EpivmError::io(&self.path, e))
    }
}

impl Writer for PerimeterCsv {
    fn setup(&mut self, output_dir: &Path) -> Result<(), EpivmError> {
        self.path = output_dir.join(&self.file);
        self.text = "step,time,cell,apical_perimeter\n".into();
        self.save()
    }

    fn write_frame(&mut self, frame: &Frame) -> Result<(), EpivmError> {
        let mut points = Vec::new();
        for c in 0..frame.index.cell_count() {
            let Some((face, _)) = frame.index.cell_face_of_kind(c, FaceKind::Apical) else {
                continue;
            };
            ApicalLineTension::points(frame.index, face, frame.positions, &mut points);
            let perimeter = ApicalLineTension::perimeter(&points);
            // `{:e}` prints the shortest text that reads back to the same f64.
            let row = format!("{},{:e},{c},{perimeter:e}", frame.step, frame.time);
            writeln!(self.text, "{row}").expect("writing to a String");
        }
        self.save()
    }
}

epivm_core::register!(Writer, PerimeterCsv, "apical_perimeter_csv", "CSV of every cell's apical perimeter (step, time, cell, apical_perimeter) at each output step, replaced atomically");

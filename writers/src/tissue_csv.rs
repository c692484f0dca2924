//! `tissue_csv`: one row per output frame of a growing tissue, in `tissue.csv` (rewritten
//! atomically after every frame, so a killed run keeps every row it wrote).
//!
//! Columns: `step`, `time`, `cells`, `sides_3` … `sides_9` (fractions of cells whose apical
//! face has that many sides; `sides_9` counts 9 or more), `mean_sides`, and for a closed shell
//! `lumen_volume` (the volume its apical sheet encloses) and `asphericity` (empty otherwise).
//! `epivm run` draws the side fractions against the cell count in `tissue_sides.png`.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use epivm_core::geometry::enclosed::{asphericity, enclosed_volume, is_closed};
use epivm_core::mesh::neighbours::{side_fractions, SIDES};
use epivm_core::prelude::*;

use crate::atomic::write_atomically;

/// The file name of the table.
pub const TISSUE_CSV: &str = "tissue.csv";

/// The header of `tissue.csv`.
pub fn header() -> String {
    let sides: Vec<String> = SIDES.map(|n| format!("sides_{n}")).collect();
    format!(
        "step,time,cells,{},mean_sides,lumen_volume,asphericity",
        sides.join(",")
    )
}

/// The row of one frame.
pub fn row(step: usize, time: f64, index: &MeshIndex, positions: &[Vector3<f64>]) -> String {
    let (fractions, mean) = side_fractions(index);
    let fractions: Vec<String> = fractions.iter().map(|f| format!("{f}")).collect();
    let (lumen, alpha) = if is_closed(index) {
        (
            format!("{}", enclosed_volume(index, positions, FaceKind::Apical)),
            format!("{}", asphericity(index, positions)),
        )
    } else {
        (String::new(), String::new())
    };
    format!(
        "{step},{time},{},{},{mean},{lumen},{alpha}",
        index.cell_count(),
        fractions.join(",")
    )
}

/// Writes `tissue.csv` (see the module documentation).
#[derive(Debug, Default)]
pub struct TissueCsv {
    path: PathBuf,
    rows: Vec<String>,
    last_step: Option<usize>,
}

impl Writer for TissueCsv {
    fn setup(&mut self, output_dir: &Path) -> Result<(), EpivmError> {
        self.path = output_dir.join(TISSUE_CSV);
        self.rows.clear();
        Ok(())
    }

    fn write_frame(&mut self, frame: &Frame) -> Result<(), EpivmError> {
        if self.last_step == Some(frame.step) {
            return Ok(()); // the final state coincides with the last output step
        }
        self.last_step = Some(frame.step);
        (self.rows).push(row(frame.step, frame.time, frame.index, frame.positions));
        let rows = &self.rows;
        write_atomically(&self.path, |out| {
            writeln!(out, "{}", header())?;
            rows.iter().try_for_each(|r| writeln!(out, "{r}"))
        })
        .map_err(|e| EpivmError::io(&self.path, e))
    }

    fn finish(&mut self) -> Result<(), EpivmError> {
        Ok(())
    }

    fn output_files(&self) -> Vec<(&'static str, String)> {
        vec![("name", TISSUE_CSV.to_owned())]
    }

    /// The rows written so far: a resumed run rewrites the table with them and goes on.
    fn save_state(&self) -> serde_json::Value {
        serde_json::json!({ "rows": self.rows, "last_step": self.last_step })
    }

    fn restore_state(&mut self, saved: serde_json::Value) -> Result<(), EpivmError> {
        let bad = |why: String| EpivmError::from(ConfigError::new("tissue_csv", why));
        let rows = saved.get("rows").cloned().unwrap_or_default();
        self.rows = serde_json::from_value(rows).map_err(|e| bad(format!("saved rows: {e}")))?;
        let last = saved.get("last_step").cloned().unwrap_or_default();
        self.last_step =
            serde_json::from_value(last).map_err(|e| bad(format!("saved last step: {e}")))?;
        Ok(())
    }
}

impl FromParams for TissueCsv {
    type Params = NoParams;
    fn from_params(_: NoParams, _: &Params) -> Result<Self, ConfigError> {
        Ok(Self::default())
    }
}

epivm_core::register!(Writer, TissueCsv, "tissue_csv", "per-frame table of a growing tissue (tissue.csv): cell count, apical polygon-side fractions, lumen volume and asphericity of shells");

//! # epivm-writers
//!
//! Model-independent output layer of epivm.
//!
//! The 3D vertex model represents every cell of an epithelium as a closed
//! polyhedron (apical, basal and lateral polygonal faces). This crate turns a
//! snapshot of such a tissue, a [`PolyhedralFrame`], into files that ParaView
//! opens directly:
//!
//! * [`vtk_legacy`] writes one frame as a legacy VTK unstructured grid whose
//!   cells are `VTK_POLYHEDRON` (type 42) with their complete face lists, all
//!   coordinates and floating-point arrays in 64-bit doubles, big-endian binary
//!   by default or ASCII on request.
//! * [`vtu`] writes one frame as a VTK XML unstructured grid (`.vtu`) with the
//!   same polyhedra (`faces`/`faceoffsets`), Float64 points and arrays,
//!   base64 binary little-endian; written by hand since vtkio cannot.
//! * [`pvd`] keeps a time-series collection file up to date after each frame:
//!   a `.pvd` collection of `.vtu` frames (ParaView's PVD reader opens only
//!   XML datasets), or ParaView's JSON `NAME.vtk.series` meta-file for legacy
//!   `.vtk` frames (or `NAME.vtu.series` for `.vtu` ones).
//! * [`atomic`] makes every file appear all at once: data goes to a temporary
//!   file in the target folder, is synced to disk and is then renamed, so a
//!   crash never leaves a truncated frame or collection behind.
//!
//! ```no_run
//! use epivm_writers::{CellArray, LegacyOptions, PolyhedralFrame, TimeSeries};
//!
//! # fn main() -> Result<(), epivm_writers::Error> {
//! let frame = PolyhedralFrame {
//!     points: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
//!     cells: vec![vec![vec![0, 2, 1], vec![0, 1, 3], vec![0, 3, 2], vec![1, 2, 3]]],
//!     cell_data: vec![("pressure".into(), CellArray::Scalar(vec![0.5]))],
//!     point_data: vec![],
//! };
//! let mut series = TimeSeries::new("out/tissue.pvd")?;
//! series.write_frame(0.0, "tissue_000000.vtu", &frame, &LegacyOptions::default())?;
//! let mut legacy = TimeSeries::new("out/tissue.vtk.series")?;
//! legacy.write_frame(0.0, "tissue_000000.vtk", &frame, &LegacyOptions::default())?;
//! # Ok(())
//! # }
//! ```

use std::path::PathBuf;

/// Atomic file replacement: temporary file in the same folder, fsync, rename.
pub mod atomic;
/// Conversion of a simulation frame into a polyhedral frame with cell data.
pub mod frame;
/// Temporary files of killed writes, removed when their process is gone.
pub mod leftovers;
/// The model-independent snapshot type (`PolyhedralFrame`) and its validation.
pub mod polyhedra;
/// ParaView time-series collections (`.series` JSON and `.pvd` XML), rewritten atomically.
pub mod pvd;
/// Atomic `summary.json` output.
pub mod summary;
/// Legacy VTK writer for polyhedral unstructured grids (binary big-endian or ASCII).
pub mod vtk_legacy;
/// The registered `vtk` writer plugin.
pub mod vtk_writer;
/// VTK XML (`.vtu`) writer for polyhedral unstructured grids (base64 binary, little-endian).
pub mod vtu;
mod xml;

pub use atomic::write_atomically;
pub use polyhedra::{CellArray, FrameError, PolyhedralFrame};
pub use pvd::{CollectionFormat, Entry, TimeSeries};
pub use vtk_legacy::{encode_legacy, write_legacy, Encoding, LegacyOptions};
pub use vtu::{encode_vtu, write_vtu};

/// Every error this crate returns. Each one names the file it concerns.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An operating-system call failed while writing `path`.
    #[error("{op} failed for {}: {source}", path.display())]
    Io {
        /// The file being written (or read, for an existing collection).
        path: PathBuf,
        /// What was being done, e.g. "create temporary file" or "rename".
        op: &'static str,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The frame cannot be written as a valid VTK file; nothing was written.
    #[error("invalid frame for {}: {source}", path.display())]
    InvalidFrame {
        /// The file that would have been written.
        path: PathBuf,
        /// What is wrong with the frame.
        #[source]
        source: FrameError,
    },
    /// A time-series collection request was invalid or its file unreadable.
    #[error("time-series collection {}: {reason}", path.display())]
    Collection {
        /// The collection file.
        path: PathBuf,
        /// What went wrong.
        reason: String,
    },
}

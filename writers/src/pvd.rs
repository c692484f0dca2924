//! Time-series collections that ParaView opens as one animated dataset.
//!
//! A [`TimeSeries`] lists `(time, file)` pairs, with files given relative to
//! the collection's own folder, and rewrites the collection file atomically
//! after every frame. A frame file is always complete on disk *before* the
//! collection names it, so a crash at any point loses no finished frame and
//! never leaves the collection pointing at a partial file.
//!
//! Two formats are available ([`CollectionFormat`]):
//!
//! * **`.pvd`**: the XML `Collection` file. ParaView's `vtkPVDReader` (a
//!   `vtkXMLCollectionReader`) picks each dataset's reader from a fixed table
//!   of XML extensions (`vtu`, `vtp`, `vtm`, `pvtu`, …); `.vtk` is not in it,
//!   so a `.pvd` listing legacy files fails to load in ParaView ("Could not
//!   determine the data type for the first dataset"). **Use it with the
//!   `.vtu` frames of [`crate::vtu`]**; [`TimeSeries::write_frame`] refuses
//!   legacy frames for it.
//! * **`.series`** (e.g. `tissue.vtk.series`): ParaView's JSON file-series
//!   meta-file, `{"file-series-version": "1.0", "files": [{"name", "time"}]}`.
//!   ParaView chooses the reader from the extension before `.series`, so
//!   `NAME.vtk.series` lists legacy `.vtk` frames (ParaView's own legacy
//!   `DataSetWriter` writes one with `WriteSeriesMetaFile`) and
//!   `NAME.vtu.series` lists `.vtu` frames; `write_frame` enforces the match.

use std::io::Write;
use std::path::{Component, Path, PathBuf};

use crate::atomic::write_atomically;
use crate::polyhedra::PolyhedralFrame;
use crate::vtk_legacy::{write_legacy, LegacyOptions};
use crate::vtu::write_vtu;
use crate::{xml, Error};

mod render;

/// The on-disk format of a [`TimeSeries`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CollectionFormat {
    /// ParaView's JSON file-series meta-file (`NAME.vtk.series` for `.vtk`
    /// frames, `NAME.vtu.series` for `.vtu` frames).
    JsonSeries,
    /// ParaView's XML collection (`*.pvd`); works only with XML datasets
    /// such as `.vtu`.
    Pvd,
}

impl CollectionFormat {
    /// The format implied by a file name: `*.series` or `*.pvd`.
    pub fn from_path(path: &Path) -> Option<Self> {
        match path.extension()?.to_str()? {
            "series" => Some(CollectionFormat::JsonSeries),
            "pvd" => Some(CollectionFormat::Pvd),
            _ => None,
        }
    }
}

/// One listed dataset.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    /// Simulation time of the frame.
    pub time: f64,
    /// The file, relative to the collection's folder, with `/` separators.
    pub file: String,
}

/// A collection file kept up to date frame by frame.
#[derive(Clone, Debug)]
pub struct TimeSeries {
    path: PathBuf,
    format: CollectionFormat,
    entries: Vec<Entry>,
}

impl TimeSeries {
    /// Starts an empty collection at `path`, in the format its extension
    /// names (`.series` or `.pvd`), creating its folder if needed. Nothing is
    /// written until the first entry; an existing file at `path` is then
    /// replaced.
    pub fn new(path: impl AsRef<Path>) -> Result<Self, Error> {
        let path = path.as_ref();
        let format = CollectionFormat::from_path(path).ok_or_else(|| Error::Collection {
            path: path.to_path_buf(),
            reason: "the file name must end in .series (e.g. run.vtk.series) or .pvd".into(),
        })?;
        Self::with_format(path, format)
    }

    /// Like [`TimeSeries::new`] with an explicit format, whatever the name.
    pub fn with_format(path: impl AsRef<Path>, format: CollectionFormat) -> Result<Self, Error> {
        let path = path.as_ref().to_path_buf();
        let series = TimeSeries {
            path,
            format,
            entries: Vec::new(),
        };
        std::fs::create_dir_all(series.folder()).map_err(|source| Error::Io {
            path: series.path.clone(),
            op: "create folder of",
            source,
        })?;
        Ok(series)
    }

    /// The collection file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Its format.
    pub fn format(&self) -> CollectionFormat {
        self.format
    }

    /// The datasets listed so far, in order.
    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }

    /// Continues a collection whose datasets so far are `entries` (a resumed run's, from its
    /// checkpoint); the file is rewritten with the next entry.
    pub fn resume_with(&mut self, entries: Vec<Entry>) {
        self.entries = entries;
    }

    /// The folder that listed files are relative to.
    pub fn folder(&self) -> &Path {
        match self.path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        }
    }

    /// Lists an already written `file` at `time` and rewrites the collection
    /// atomically. `file` is relative to the collection's folder, or an
    /// absolute path inside it. Times must be finite and increasing.
    pub fn add(&mut self, time: f64, file: impl AsRef<Path>) -> Result<(), Error> {
        self.check_time(time)?;
        let file = self.relative_name(file.as_ref())?;
        self.entries.push(Entry { time, file });
        let result = self.rewrite();
        if result.is_err() {
            // Keep memory in step with what is on disk.
            self.entries.pop();
        }
        result
    }

    /// Writes `frame` to `file` (relative to the collection's folder),
    /// atomically, then lists it at `time`. The extension of `file` picks the
    /// writer: `.vtu` ([`write_vtu`]; `options` are not used) or `.vtk`
    /// ([`write_legacy`] with `options`).
    ///
    /// A `.pvd` takes only `.vtu` frames (ParaView cannot open legacy files
    /// through it), and a `.series` only frames of the extension its name
    /// ends with (`run.vtk.series`: `.vtk`). Anything else returns an error
    /// and writes nothing. If the frame is written but the collection cannot
    /// be rewritten, the frame file stays on disk, unlisted.
    pub fn write_frame(
        &mut self,
        time: f64,
        file: impl AsRef<Path>,
        frame: &PolyhedralFrame,
        options: &LegacyOptions,
    ) -> Result<(), Error> {
        self.check_time(time)?;
        let name = self.relative_name(file.as_ref())?;
        let path = self.folder().join(&name);
        if self.frame_extension(&name)? == "vtu" {
            write_vtu(path, frame)?;
        } else {
            write_legacy(path, frame, options)?;
        }
        self.add(time, name)
    }

    /// `vtk` or `vtu`, if this collection can list a frame named `name`.
    fn frame_extension(&self, name: &str) -> Result<&'static str, Error> {
        let ext = match Path::new(name).extension().and_then(|e| e.to_str()) {
            Some("vtk") => "vtk",
            Some("vtu") => "vtu",
            _ => {
                return Err(self.error(format!(
                    "frame file {name} must end in .vtu (XML) or .vtk (legacy)"
                )))
            }
        };
        match self.format {
            CollectionFormat::Pvd if ext == "vtk" => Err(self.error(
                "ParaView's PVD reader only opens XML datasets (.vtu, .vtp, ...), not legacy \
                 .vtk files; write .vtu frames, or use a .vtk.series collection",
            )),
            CollectionFormat::Pvd => Ok(ext),
            CollectionFormat::JsonSeries => {
                let stem = self.path.file_stem().map(Path::new);
                if stem.and_then(Path::extension).and_then(|e| e.to_str()) == Some(ext) {
                    Ok(ext)
                } else {
                    Err(self.error(format!(
                        "ParaView picks a .series collection's reader from the extension \
                         before .series; for .{ext} frames name it NAME.{ext}.series"
                    )))
                }
            }
        }
    }

    fn error(&self, reason: impl Into<String>) -> Error {
        Error::Collection {
            path: self.path.clone(),
            reason: reason.into(),
        }
    }

    fn check_time(&self, time: f64) -> Result<(), Error> {
        if !time.is_finite() {
            return Err(self.error(format!("time {time} is not finite")));
        }
        match self.entries.last() {
            Some(last) if time <= last.time => Err(self.error(format!(
                "time {time:?} is not after the previous frame's time {:?}",
                last.time
            ))),
            _ => Ok(()),
        }
    }

    /// Turns `file` into a `/`-separated name relative to the folder.
    fn relative_name(&self, file: &Path) -> Result<String, Error> {
        let rel = if file.is_absolute() {
            let folder = std::path::absolute(self.folder()).map_err(|source| Error::Io {
                path: self.path.clone(),
                op: "resolve folder of",
                source,
            })?;
            file.strip_prefix(&folder).map_err(|_| {
                self.error(format!(
                    "{} is not inside the collection's folder {}",
                    file.display(),
                    folder.display()
                ))
            })?
        } else {
            file
        };
        let mut parts = Vec::new();
        for c in rel.components() {
            match c {
                Component::Normal(s) => match s.to_str() {
                    Some(s) if s.chars().all(|c| !c.is_control() && xml::is_xml_char(c)) => {
                        parts.push(s)
                    }
                    _ => return Err(self.error(format!("unusable file name {}", file.display()))),
                },
                Component::ParentDir => parts.push(".."),
                Component::CurDir => {}
                Component::RootDir | Component::Prefix(_) => {
                    return Err(self.error(format!("unusable file name {}", file.display())))
                }
            }
        }
        if parts.is_empty() {
            return Err(self.error(format!("{} names no file", file.display())));
        }
        Ok(parts.join("/"))
    }

    fn rewrite(&self) -> Result<(), Error> {
        let text = match self.format {
            CollectionFormat::JsonSeries => render::series(&self.entries),
            CollectionFormat::Pvd => render::pvd(&self.entries),
        };
        write_atomically(&self.path, |w| w.write_all(text.as_bytes()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_is_rewritten_after_each_entry() {
        let dir = tempfile::tempdir().unwrap();
        let mut s = TimeSeries::new(dir.path().join("run.vtk.series")).unwrap();
        assert_eq!(s.format(), CollectionFormat::JsonSeries);
        s.add(0.0, "f/a \"0\".vtk").unwrap();
        s.add(1e-7, dir.path().join("f").join("b.vtk")).unwrap();
        let text = std::fs::read_to_string(s.path()).unwrap();
        assert_eq!(
            text,
            "{\n  \"file-series-version\": \"1.0\",\n  \"files\": [\n    \
             { \"name\": \"f/a \\\"0\\\".vtk\", \"time\": 0.0 },\n    \
             { \"name\": \"f/b.vtk\", \"time\": 1e-7 }\n  ]\n}\n"
        );
    }

    #[test]
    fn pvd_lists_escaped_relative_files() {
        let dir = tempfile::tempdir().unwrap();
        let mut s = TimeSeries::new(dir.path().join("sub/run.pvd")).unwrap();
        s.add(0.5, "./a&b.vtu").unwrap();
        let text = std::fs::read_to_string(s.path()).unwrap();
        assert!(
            text.contains("<DataSet timestep=\"0.5\" part=\"0\" file=\"a&amp;b.vtu\"/>"),
            "{text}"
        );
        assert!(text.starts_with("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\""));
    }

    #[test]
    fn bad_requests_are_refused_and_leave_the_file_alone() {
        let dir = tempfile::tempdir().unwrap();
        assert!(TimeSeries::new(dir.path().join("run.txt")).is_err());
        let mut s = TimeSeries::new(dir.path().join("run.vtk.series")).unwrap();
        s.add(1.0, "a.vtk").unwrap();
        let before = std::fs::read(s.path()).unwrap();
        for (t, f) in [
            (1.0, "b.vtk"),
            (f64::NAN, "b.vtk"),
            (2.0, "/elsewhere/b.vtk"),
            (2.0, "."),
            (2.0, "b\u{FFFF}.vtk"),
        ] {
            let err = s.add(t, f).unwrap_err();
            assert!(err.to_string().contains("run.vtk.series"), "{err}");
        }
        assert_eq!(std::fs::read(s.path()).unwrap(), before);
        assert_eq!(s.entries().len(), 1);
    }

    #[test]
    fn failed_rewrite_does_not_record_the_entry() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("gone/run.vtk.series");
        let mut s = TimeSeries::new(&path).unwrap();
        std::fs::remove_dir(dir.path().join("gone")).unwrap();
        assert!(matches!(s.add(0.0, "a.vtk"), Err(Error::Io { .. })));
        assert!(s.entries().is_empty());
    }

    #[test]
    fn frames_must_suit_the_collection() {
        let dir = tempfile::tempdir().unwrap();
        let frame = PolyhedralFrame::default();
        let options = LegacyOptions::default();
        for (collection, file, hint) in [
            ("run.pvd", "a.vtk", ".vtu frames"),
            ("run.pvd", "a.txt", "must end in .vtu"),
            ("run.vtk.series", "a.vtu", "NAME.vtu.series"),
            ("run.vtu.series", "a.vtk", "NAME.vtk.series"),
            ("run.series", "a.vtk", "NAME.vtk.series"),
        ] {
            let mut s = TimeSeries::new(dir.path().join(collection)).unwrap();
            let err = s.write_frame(0.0, file, &frame, &options).unwrap_err();
            let msg = err.to_string();
            assert!(msg.contains(collection) && msg.contains(hint), "{msg}");
        }
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
        for (collection, file) in [("run.pvd", "a.vtu"), ("run.vtu.series", "b.vtu")] {
            let mut s = TimeSeries::new(dir.path().join(collection)).unwrap();
            s.write_frame(0.0, file, &frame, &options).unwrap();
            let xml = std::fs::read_to_string(dir.path().join(file)).unwrap();
            assert!(xml.contains("<VTKFile type=\"UnstructuredGrid\""));
            assert!(std::fs::read_to_string(s.path()).unwrap().contains(file));
        }
    }
}

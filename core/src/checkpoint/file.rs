//! `checkpoint.json` on disk: replaced atomically, read with exact numbers.

use std::io::Write;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

use super::{Checkpoint, FORMAT};
use crate::error::{ConfigError, EpivmError};

/// The checkpoint's file name in a run's output folder.
pub const FILE_NAME: &str = "checkpoint.json";

/// Replaces `dir/checkpoint.json`: the text goes to `.checkpoint.json.tmp-<pid>-<n>` (the
/// writers' naming, so leftovers of a killed write are recognised), is synced, renamed over the
/// old checkpoint and the folder synced: a kill leaves the old checkpoint or the new one.
pub fn write_checkpoint(dir: &Path, checkpoint: &Checkpoint) -> Result<(), EpivmError> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let path = dir.join(FILE_NAME);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let tmp = dir.join(format!(".{FILE_NAME}.tmp-{}-{n}", std::process::id()));
    let text = serde_json::to_vec(checkpoint).map_err(|e| EpivmError::io(&path, e))?;
    let written = std::fs::File::create(&tmp)
        .and_then(|mut f| f.write_all(&text).and_then(|()| f.sync_all()))
        .and_then(|()| std::fs::rename(&tmp, &path));
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(EpivmError::io(&path, e));
    }
    // The rename itself survives a power cut once the folder is synced.
    std::fs::File::open(dir)
        .and_then(|d| d.sync_all())
        .map_err(|e| EpivmError::io(dir, e))
}

/// Reads `dir/checkpoint.json`; a missing, unreadable or foreign file is a `ConfigError` on
/// `field` (the flag that named the folder).
pub fn read_checkpoint(dir: &Path, field: &str) -> Result<Checkpoint, ConfigError> {
    let path = dir.join(FILE_NAME);
    let refuse = |why: String| ConfigError::new(field, why);
    if !dir.is_dir() {
        return Err(refuse(format!("{} is not a folder", dir.display())));
    }
    let text = std::fs::read(&path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => refuse(format!(
            "{} has no checkpoint ({FILE_NAME}): only a run whose scene sets `checkpoint: \
             (every: N)` can be resumed, once it has completed N steps",
            dir.display()
        )),
        _ => refuse(format!("cannot read {}: {e}", path.display())),
    })?;
    let checkpoint: Checkpoint = serde_json::from_slice(&text)
        .map_err(|e| refuse(format!("{} is not a valid checkpoint: {e}", path.display())))?;
    if checkpoint.format != FORMAT {
        return Err(refuse(format!(
            "{} has checkpoint format {} (epivm {}), this epivm reads format {FORMAT}",
            path.display(),
            checkpoint.format,
            checkpoint.epivm_version
        )));
    }
    Ok(checkpoint)
}

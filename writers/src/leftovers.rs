//! Leftovers of killed writes: the temporary files `.<name>.tmp-<pid>-<n>` that
//! [`write_atomically`](crate::write_atomically) (and the checkpoint writer) leave behind when
//! their process is killed between creating and renaming them.
//!
//! A run or resume into a folder removes those whose process is gone. A file whose process
//! still lives is kept: it may be a concurrent writer's file, about to be renamed. (On a folder
//! shared between machines a pid says nothing about another machine's processes: there, only
//! run one writer per folder at a time.)

use std::io;
use std::path::{Path, PathBuf};

/// The pid in a temporary file's name `.<name>.tmp-<pid>-<n>`, if it is one.
pub fn temporary_pid(file_name: &str) -> Option<u32> {
    let rest = file_name.strip_prefix('.')?;
    let (_, tail) = rest.rsplit_once(".tmp-")?;
    let (pid, n) = tail.split_once('-')?;
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    (digits(pid) && digits(n))
        .then(|| pid.parse().ok())
        .flatten()
}

/// Whether process `pid` may still be running: this process, or one listed in `/proc`
/// (where there is no `/proc`, every process is taken as running and nothing is removed).
fn may_be_running(pid: u32) -> bool {
    pid == std::process::id()
        || !Path::new("/proc/self").exists()
        || Path::new("/proc").join(pid.to_string()).exists()
}

/// Removes the temporary files of killed writes in `dir` (not in its subfolders) and returns
/// their paths, sorted; files of live processes stay.
pub fn remove_stale_temporaries(dir: &Path) -> io::Result<Vec<PathBuf>> {
    let mut removed = Vec::new();
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        let name = entry.file_name();
        let Some(pid) = name.to_str().and_then(temporary_pid) else {
            continue;
        };
        if entry.file_type()?.is_file() && !may_be_running(pid) {
            match std::fs::remove_file(entry.path()) {
                Ok(()) => removed.push(entry.path()),
                // Renamed or removed meanwhile by its writer: nothing left to do.
                Err(e) if e.kind() == io::ErrorKind::NotFound => {}
                Err(e) => return Err(e),
            }
        }
    }
    removed.sort();
    Ok(removed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temporary_names_are_recognised_with_their_pid() {
        assert_eq!(
            temporary_pid(".tissue_0000160.vtu.tmp-13247-32"),
            Some(13247)
        );
        assert_eq!(temporary_pid(".tissue.pvd.tmp-1-0"), Some(1));
        assert_eq!(temporary_pid(".checkpoint.json.tmp-77-3"), Some(77));
        for name in [
            "tissue.pvd",
            ".tissue.pvd",
            ".x.tmp-12",
            ".x.tmp-a-1",
            "x.tmp-1-2",
        ] {
            assert_eq!(temporary_pid(name), None, "{name}");
        }
    }
}

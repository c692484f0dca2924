//! Slurm array jobs for sharded sweeps: one array task per shard, then one merge job.
//!
//! `epivm sweep SWEEP --slurm --shards N` writes `OUT/slurm/sweep.sbatch` (the array: task I runs
//! `epivm sweep SWEEP --shard I/N`), `OUT/slurm/merge.sbatch` (runs `epivm sweep SWEEP --merge`)
//! and `OUT/slurm/submit.sh`, which submits the array and the merge with
//! `--dependency=afterany:` on it, so the merge also reports the points of a failed task.
//! Paths in the scripts are absolute: a task starts in whatever folder Slurm gives it.

use std::path::{Path, PathBuf};

/// Resources of one array task, as `sbatch` options.
#[derive(Debug, Clone)]
pub struct SlurmOptions {
    /// Number of shards (array tasks).
    pub shards: usize,
    /// `--cpus-per-task` (also the points a task runs at once).
    pub cpus_per_task: usize,
    /// `--time` per task, Slurm's format (`HH:MM:SS`, `D-HH:MM:SS`).
    pub time: String,
    /// `--mem` per task (e.g. `4G`).
    pub mem: String,
    /// `--partition`, when the cluster needs one.
    pub partition: Option<String>,
}

/// The three files written, in order: array script, merge script, submit script.
pub struct SlurmFiles {
    /// The array job.
    pub array: PathBuf,
    /// The merge job.
    pub merge: PathBuf,
    /// Submits both.
    pub submit: PathBuf,
}

/// A shell word in single quotes (paths with spaces survive).
fn quote(path: &Path) -> String {
    format!("'{}'", path.display().to_string().replace('\'', r"'\''"))
}

fn header(name: &str, options: &SlurmOptions, log: &Path, cpus: usize) -> String {
    let mut text = format!(
        "#!/bin/bash\n#SBATCH --job-name={name}\n#SBATCH --cpus-per-task={cpus}\n\
         #SBATCH --time={}\n#SBATCH --mem={}\n#SBATCH --output={}\n",
        options.time,
        options.mem,
        log.display()
    );
    if let Some(p) = &options.partition {
        text += &format!("#SBATCH --partition={p}\n");
    }
    text
}

/// What the scripts run: the `epivm` binary, the sweep file and its output folder (absolute).
pub struct SweepJob<'a> {
    /// The `epivm` binary the tasks run.
    pub epivm: &'a Path,
    /// The sweep file.
    pub sweep: &'a Path,
    /// The output folder every shard writes into.
    pub out: &'a Path,
    /// The sweep's name (job names `epivm-NAME`, `epivm-NAME-merge`).
    pub name: &'a str,
}

impl SweepJob<'_> {
    /// A job script: the header, any extra `#SBATCH` lines, then `epivm sweep SWEEP --out OUT`
    /// with `arguments`.
    fn script(
        &self,
        job: &str,
        log: &str,
        cpus: usize,
        extra: &str,
        arguments: &str,
        options: &SlurmOptions,
    ) -> String {
        let log = self.out.join("slurm").join(log);
        let mut text = header(job, options, &log, cpus);
        text += extra;
        text += &format!(
            "set -euo pipefail\nexec {} sweep {} --out {} {arguments}\n",
            quote(self.epivm),
            quote(self.sweep),
            quote(self.out)
        );
        text
    }

    /// The array script's text: task `$SLURM_ARRAY_TASK_ID` runs its shard.
    pub fn array_script(&self, options: &SlurmOptions) -> String {
        self.script(
            &format!("epivm-{}", self.name),
            "shard_%a.log",
            options.cpus_per_task,
            &format!("#SBATCH --array=0-{}\n", options.shards - 1),
            &format!(
                "--shard \"$SLURM_ARRAY_TASK_ID/{}\" --jobs \"${{SLURM_CPUS_PER_TASK:-1}}\" --quiet",
                options.shards
            ),
            options,
        )
    }

    /// The merge script's text.
    pub fn merge_script(&self, options: &SlurmOptions) -> String {
        self.script(
            &format!("epivm-{}-merge", self.name),
            "merge.log",
            1,
            "",
            "--merge",
            options,
        )
    }
}

/// Writes the scripts under `out/slurm/`.
pub fn write_scripts(job: &SweepJob, options: &SlurmOptions) -> std::io::Result<SlurmFiles> {
    let out = job.out;
    let dir = out.join("slurm");
    std::fs::create_dir_all(&dir)?;
    let files = SlurmFiles {
        array: dir.join("sweep.sbatch"),
        merge: dir.join("merge.sbatch"),
        submit: dir.join("submit.sh"),
    };
    let submit = format!(
        "#!/bin/bash\n# Submits the array, then the merge once every task has ended.\n\
         set -euo pipefail\narray=$(sbatch --parsable {})\n\
         merge=$(sbatch --parsable --dependency=afterany:\"${{array%%;*}}\" {})\n\
         echo \"array job $array, merge job $merge\"\n",
        quote(&files.array),
        quote(&files.merge)
    );
    for (path, text) in [
        (&files.array, job.array_script(options)),
        (&files.merge, job.merge_script(options)),
        (&files.submit, submit),
    ] {
        epivm_writers::atomic::write_atomically(path, |w| {
            std::io::Write::write_all(w, text.as_bytes())
        })
        .map_err(std::io::Error::other)?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755))?;
        }
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_array_script_runs_one_shard_per_task_with_the_requested_resources() {
        let options = SlurmOptions {
            shards: 4,
            cpus_per_task: 2,
            time: "01:00:00".into(),
            mem: "2G".into(),
            partition: Some("short".into()),
        };
        let job = SweepJob {
            epivm: Path::new("/opt/epivm"),
            sweep: Path::new("/data/my sweep.ron"),
            out: Path::new("/data/out"),
            name: "scan",
        };
        let text = job.array_script(&options);
        for line in [
            "#SBATCH --array=0-3",
            "#SBATCH --cpus-per-task=2",
            "#SBATCH --time=01:00:00",
            "#SBATCH --mem=2G",
            "#SBATCH --partition=short",
            "--shard \"$SLURM_ARRAY_TASK_ID/4\"",
            "'/data/my sweep.ron'",
        ] {
            assert!(text.contains(line), "missing `{line}` in\n{text}");
        }
        assert!(text.starts_with("#!/bin/bash\n"));
    }
}

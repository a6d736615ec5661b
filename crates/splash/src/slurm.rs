//! A sharded table build as a Slurm job array plus a dependent merge job.
//!
//! [`Job::write`] writes, into the job directory:
//!
//! * `config.toml`: the resolved config every shard loads (so that the
//!   shards and a later serial build have the same provenance);
//! * `shards.sbatch`: a job array `--array=0-(N-1)`; task `K` runs
//!   `aeolian table --shard K/N --resume` into its own cell store
//!   ([`crate::default_cells_dir`]), so that a preempted or requeued task
//!   continues where it stopped;
//! * `merge.sbatch`: `aeolian table merge` of the N stores into the table;
//! * `submit.sh`: submits the array, then the merge with
//!   `--dependency=afterok:<array job id>` (it starts only when every task
//!   succeeded; `--kill-on-invalid-dep=yes` cancels it when a task failed).
//!
//! [`submit`] does what `submit.sh` does and returns both job ids.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::error::{Result, SplashError};
use crate::shard::{MAX_SHARDS, Shard, default_cells_dir};

/// A Slurm job of a sharded table build.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    /// The `aeolian` binary the tasks run (an absolute path).
    pub aeolian: PathBuf,
    /// The resolved config (TOML) the shards load.
    pub config_toml: String,
    /// Number of shards (array tasks), in `[1, MAX_SHARDS]`.
    pub shards: usize,
    /// The table file the merge writes (absolute).
    pub out: PathBuf,
    /// Where the scripts, the config and the logs go (absolute).
    pub dir: PathBuf,
    /// `--partition`.
    pub partition: Option<String>,
    /// `--time` of every task and of the merge (Slurm's formats, e.g.
    /// `90`, `4:00:00`, `1-12:00:00`).
    pub time: Option<String>,
    /// `--cpus-per-task` (threads of each shard), >= 1.
    pub cpus_per_task: usize,
    /// `--mem` per task (e.g. `2G`).
    pub mem: Option<String>,
}

/// Paths of the files [`Job::write`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct Written {
    pub config: PathBuf,
    pub shards: PathBuf,
    pub merge: PathBuf,
    pub submit: PathBuf,
}

/// Quote `s` for a POSIX shell (single quotes).
pub fn shell_quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

fn utf8<'a>(what: &str, p: &'a Path) -> Result<&'a str> {
    p.to_str()
        .ok_or_else(|| SplashError::Invalid(format!("{what} {} is not UTF-8", p.display())))
}

/// A value for an `#SBATCH` line: non-empty, from `allowed` characters.
fn sbatch_value(option: &str, v: &str, allowed: fn(char) -> bool, example: &str) -> Result<()> {
    if v.is_empty() || !v.chars().all(allowed) {
        return Err(aeolian_core::ConfigError::new(
            format!("--{option}"),
            format!("{v:?}"),
            format!("a Slurm value, e.g. {example}"),
        )
        .into());
    }
    Ok(())
}

/// Largest `--cpus-per-task`: far beyond the cores of today's compute nodes
/// (a few hundred); a larger value is a typo, not a node.
pub const MAX_CPUS_PER_TASK: usize = 1024;

impl Job {
    /// Check every option before anything is written.
    pub fn validate(&self) -> Result<()> {
        aeolian_core::validate::count("--shards", self.shards, 1, MAX_SHARDS)?;
        aeolian_core::validate::count("--cpus-per-task", self.cpus_per_task, 1, MAX_CPUS_PER_TASK)?;
        if let Some(p) = &self.partition {
            sbatch_value(
                "partition",
                p,
                |c| c.is_ascii_alphanumeric() || "_-.,".contains(c),
                "compute",
            )?;
        }
        if let Some(t) = &self.time {
            sbatch_value(
                "time",
                t,
                |c| c.is_ascii_digit() || c == ':' || c == '-',
                "4:00:00 or 1-12:00:00",
            )?;
        }
        if let Some(m) = &self.mem {
            sbatch_value(
                "mem",
                m,
                |c| c.is_ascii_digit() || "KMGTkmgt".contains(c),
                "2G",
            )?;
        }
        for (what, p) in [
            ("the aeolian binary", &self.aeolian),
            ("--out", &self.out),
            ("the job directory", &self.dir),
        ] {
            let s = utf8(what, p)?;
            if !p.is_absolute() {
                return Err(SplashError::Invalid(format!(
                    "{what} {s} must be an absolute path (the tasks run elsewhere)"
                )));
            }
        }
        // #SBATCH lines are not shell-parsed: no blanks or '%' in the log paths.
        let d = utf8("the job directory", &self.dir)?;
        if d.chars().any(|c| c.is_whitespace() || c == '%') {
            return Err(SplashError::Invalid(format!(
                "job directory {d:?}: Slurm's #SBATCH --output cannot hold blanks or '%'"
            )));
        }
        Ok(())
    }

    fn header(&self, name: &str, out: &str) -> String {
        let mut s = String::from("#!/bin/bash\n");
        let mut line = |l: String| writeln!(s, "#SBATCH {l}").expect("writing to a String");
        line(format!("--job-name={name}"));
        line("--ntasks=1".into());
        if let Some(p) = &self.partition {
            line(format!("--partition={p}"));
        }
        if let Some(t) = &self.time {
            line(format!("--time={t}"));
        }
        if let Some(m) = &self.mem {
            line(format!("--mem={m}"));
        }
        line(format!("--output={}/{out}", self.dir.display()));
        line("--open-mode=append".into());
        s
    }

    /// The text of `shards.sbatch`.
    pub fn shards_script(&self) -> Result<String> {
        self.validate()?;
        let n = self.shards;
        let mut s = self.header("aeolian-table", "shard-%a.log");
        writeln!(s, "#SBATCH --array=0-{}", n - 1).expect("String");
        writeln!(s, "#SBATCH --cpus-per-task={}", self.cpus_per_task).expect("String");
        s.push_str("#SBATCH --requeue\n");
        write!(
            s,
            "# Generated by `aeolian table slurm`. Array task K builds shard K/{n} of the
# splash table into its cell store {out}.shard-K-of-{n}.cells; --resume makes a
# preempted or requeued task continue where it stopped.
set -euo pipefail
export RAYON_NUM_THREADS=\"${{SLURM_CPUS_PER_TASK:-1}}\"
exec {bin} table --config {cfg} --out {outq} --shard \"${{SLURM_ARRAY_TASK_ID}}/{n}\" --resume
",
            out = self.out.display(),
            bin = shell_quote(utf8("the aeolian binary", &self.aeolian)?),
            cfg = shell_quote(utf8("the config", &self.config_path())?),
            outq = shell_quote(utf8("--out", &self.out)?),
        )
        .expect("String");
        Ok(s)
    }

    /// The cell stores of the shards, in shard order.
    pub fn stores(&self) -> Vec<PathBuf> {
        (0..self.shards)
            .map(|k| default_cells_dir(&self.out, Some(Shard::new(k, self.shards).expect("k < n"))))
            .collect()
    }

    /// The text of `merge.sbatch`.
    pub fn merge_script(&self) -> Result<String> {
        self.validate()?;
        let mut s = self.header("aeolian-table-merge", "merge.log");
        s.push_str("#SBATCH --cpus-per-task=1\n");
        write!(
            s,
            "# Generated by `aeolian table slurm`: merges the {n} shards' cell stores
# into the table (byte for byte the file of a one-machine build). Submitted
# with --dependency=afterok on the array job.
set -euo pipefail
exec {bin} table merge --out {out}",
            n = self.shards,
            bin = shell_quote(utf8("the aeolian binary", &self.aeolian)?),
            out = shell_quote(utf8("--out", &self.out)?),
        )
        .expect("String");
        for st in self.stores() {
            write!(s, " \\\n  {}", shell_quote(utf8("a cell store", &st)?)).expect("String");
        }
        s.push('\n');
        Ok(s)
    }

    /// The text of `submit.sh`.
    pub fn submit_script(&self) -> Result<String> {
        let d = utf8("the job directory", &self.dir)?;
        Ok(format!(
            "#!/bin/bash
# Generated by `aeolian table slurm`: submits the shards, then the merge.
set -euo pipefail
array=$(sbatch --parsable {shards})
array=${{array%%;*}}
merge=$(sbatch --parsable --dependency=afterok:\"$array\" --kill-on-invalid-dep=yes {merge})
echo \"array job $array, merge job ${{merge%%;*}}\"
",
            shards = shell_quote(&format!("{d}/shards.sbatch")),
            merge = shell_quote(&format!("{d}/merge.sbatch")),
        ))
    }

    /// Path of the config the shards load.
    pub fn config_path(&self) -> PathBuf {
        self.dir.join("config.toml")
    }

    /// Write the config and the three scripts into the job directory.
    pub fn write(&self) -> Result<Written> {
        self.validate()?;
        let (shards, merge, submit) = (
            self.shards_script()?,
            self.merge_script()?,
            self.submit_script()?,
        );
        std::fs::create_dir_all(&self.dir).map_err(|error| SplashError::IoAt {
            path: self.dir.clone(),
            error,
        })?;
        let w = Written {
            config: self.config_path(),
            shards: self.dir.join("shards.sbatch"),
            merge: self.dir.join("merge.sbatch"),
            submit: self.dir.join("submit.sh"),
        };
        for (path, text) in [
            (&w.config, self.config_toml.as_str()),
            (&w.shards, &shards),
            (&w.merge, &merge),
            (&w.submit, &submit),
        ] {
            aeolian_core::output::write_text_atomically(path, text).map_err(|error| {
                SplashError::IoAt {
                    path: path.clone(),
                    error,
                }
            })?;
        }
        Ok(w)
    }
}

/// Job ids of a submitted build.
#[derive(Debug, Clone, PartialEq)]
pub struct Submitted {
    pub array: String,
    pub merge: String,
}

/// Run `sbatch --parsable ARGS`; the job id it prints.
fn sbatch(args: &[&str]) -> Result<String> {
    let out = Command::new("sbatch")
        .arg("--parsable")
        .args(args)
        .output()
        .map_err(|e| {
            SplashError::Invalid(format!(
                "cannot run sbatch ({e}): is Slurm installed and on PATH?"
            ))
        })?;
    if !out.status.success() {
        return Err(SplashError::Invalid(format!(
            "sbatch {} failed ({}): {}",
            args.join(" "),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        )));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    // `--parsable` prints `jobid` or `jobid;cluster`.
    let id = text.trim().split(';').next().unwrap_or("").to_string();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        return Err(SplashError::Invalid(format!(
            "sbatch printed {:?}, not a job id",
            text.trim()
        )));
    }
    Ok(id)
}

/// Submit the scripts `written` (the array, then the merge depending on it).
pub fn submit(written: &Written) -> Result<Submitted> {
    let s = |p: &Path| utf8("a script", p).map(str::to_string);
    let array = sbatch(&[&s(&written.shards)?])?;
    // --kill-on-invalid-dep: a failed shard cancels the merge instead of
    // leaving it pending forever
    let merge = sbatch(&[
        &format!("--dependency=afterok:{array}"),
        "--kill-on-invalid-dep=yes",
        &s(&written.merge)?,
    ])?;
    Ok(Submitted { array, merge })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn job() -> Job {
        Job {
            aeolian: "/opt/aeolian/bin/aeolian".into(),
            config_toml: "seed = 7\n".into(),
            shards: 4,
            out: "/scratch/it's/table.h5".into(),
            dir: "/scratch/job".into(),
            partition: Some("compute".into()),
            time: Some("2:00:00".into()),
            cpus_per_task: 8,
            mem: Some("2G".into()),
        }
    }

    fn sbatch_lines(s: &str) -> Vec<&str> {
        s.lines()
            .filter_map(|l| l.strip_prefix("#SBATCH "))
            .collect()
    }

    #[test]
    fn shard_script_carries_the_resources() {
        let s = job().shards_script().unwrap();
        let l = sbatch_lines(&s);
        for want in [
            "--array=0-3",
            "--cpus-per-task=8",
            "--partition=compute",
            "--time=2:00:00",
            "--mem=2G",
            "--output=/scratch/job/shard-%a.log",
        ] {
            assert!(l.contains(&want), "{want} missing in\n{s}");
        }
        assert!(
            s.contains("--shard \"${SLURM_ARRAY_TASK_ID}/4\" --resume"),
            "{s}"
        );
        assert!(s.contains(r"'/scratch/it'\''s/table.h5'"), "{s}");
        // #SBATCH lines come before the first command (sbatch stops reading them there)
        let first_cmd = s.lines().position(|l| l.starts_with("set ")).unwrap();
        let lines: Vec<&str> = s.lines().collect();
        let last_sbatch = lines
            .iter()
            .rposition(|l| l.starts_with("#SBATCH"))
            .unwrap();
        assert!(last_sbatch < first_cmd);
    }

    #[test]
    fn merge_script_lists_every_store() {
        let s = job().merge_script().unwrap();
        for k in 0..4 {
            assert!(
                s.contains(&format!("table.h5.shard-{k}-of-4.cells")),
                "store {k} missing in\n{s}"
            );
        }
        assert!(!s.contains("--array"));
        let sub = job().submit_script().unwrap();
        assert!(sub.contains("--dependency=afterok:\"$array\""), "{sub}");
    }

    #[test]
    fn bad_options_are_refused_before_writing() {
        let bad = |f: fn(&mut Job), what: &str| {
            let mut j = job();
            f(&mut j);
            let e = j.shards_script().unwrap_err().to_string();
            assert!(e.contains(what), "{what}: {e}");
        };
        bad(|j| j.shards = 0, "--shards");
        bad(|j| j.cpus_per_task = 0, "--cpus-per-task");
        bad(|j| j.cpus_per_task = 100_000, "[1, 1024]");
        // named as a flag with its range, not as "invalid splash data"
        let mut j = job();
        j.shards = 0;
        let e = j.shards_script().unwrap_err().to_string();
        assert!(e.starts_with("invalid value for `--shards`"), "{e}");
        bad(|j| j.time = Some("2h\n#SBATCH --x".into()), "--time");
        bad(|j| j.partition = Some("a b".into()), "--partition");
        bad(|j| j.mem = Some("lots".into()), "--mem");
        bad(|j| j.out = "table.h5".into(), "absolute");
        bad(|j| j.dir = "/scr atch".into(), "blanks");
    }
}

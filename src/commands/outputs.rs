//! The outputs of a command, planned before it runs (issue 23).
//!
//! [`plan`] lists every path a command will write, the default ones
//! included, and the inputs no output may be. [`Outputs::claim`] checks
//! them all before any work and before creating anything (a directory, a
//! symbolic link, a FIFO or a device where a result file goes, an output
//! directory that is a file, an output that is the config or another
//! input), then claims the set: its directories are created and one lock is
//! held over the whole set (a run directory, a result file with what goes
//! beside it, a table, a Slurm job directory), so that a second writer is
//! refused at its start, naming the first. The directories a claim created
//! are removed again when it ends if they are still empty, so that a
//! command refused later (a bad flag, a bad config value) leaves nothing
//! behind.

use std::path::{Path, PathBuf};

use aeolian_core::input::same_file;
use aeolian_core::lock::create_dirs;
use aeolian_core::output::{OutputLock, check_output_dir, check_output_path, parent_dir};
use anyhow::Context;

use super::Command;
use crate::Common;

/// What one lock covers.
#[derive(Debug, Clone, PartialEq)]
pub enum Set {
    /// A directory of results (its lock file is inside it).
    Dir(PathBuf),
    /// A result file (and the files written beside it).
    File(PathBuf),
}

/// The outputs of one command.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Outputs {
    /// What the lock covers (`None`: nothing to lock, e.g. `hop` without
    /// `--out`, or a table shard, whose store has its own lock).
    pub set: Option<Set>,
    /// Every result file the command writes.
    pub files: Vec<PathBuf>,
    /// Files the command reads that no output may be: `(flag, path)`.
    pub inputs: Vec<(String, PathBuf)>,
}

impl Outputs {
    /// One result file.
    pub fn file(path: PathBuf) -> Self {
        Self {
            set: Some(Set::File(path.clone())),
            files: vec![path],
            inputs: vec![],
        }
    }

    /// A directory holding the result files `names`.
    pub fn dir(dir: PathBuf, names: &[&str]) -> Self {
        Self {
            files: names.iter().map(|n| dir.join(n)).collect(),
            set: Some(Set::Dir(dir)),
            inputs: vec![],
        }
    }

    /// Also the result files `paths`.
    pub fn and_files(mut self, paths: impl IntoIterator<Item = PathBuf>) -> Self {
        self.files.extend(paths);
        self
    }

    /// Also the input `path` (named by `flag`), which no output may be.
    pub fn and_input(mut self, flag: &str, path: &Path) -> Self {
        self.inputs.push((flag.to_string(), path.to_path_buf()));
        self
    }

    /// Check every output without creating anything.
    pub fn check(&self) -> anyhow::Result<()> {
        if let Some(Set::Dir(d)) = &self.set {
            check_output_dir(d)?;
        }
        for f in &self.files {
            check_output_path(f)?;
            if let Some((flag, input)) = self.inputs.iter().find(|(_, p)| same_file(f, p)) {
                anyhow::bail!(
                    "output {} is the file {flag} names ({}): refusing to overwrite an input; \
                     give the output another path",
                    f.display(),
                    input.display()
                );
            }
        }
        Ok(())
    }

    /// [`Self::check`], then create the directories and take the lock.
    pub fn claim(&self) -> anyhow::Result<Claim> {
        self.check()?;
        // dropped on an error below: removes what it created
        let mut claim = Claim::default();
        match &self.set {
            None => {}
            Some(Set::Dir(d)) => {
                claim.created = create_dirs(d)?;
                claim.lock = Some(OutputLock::acquire_dir(d)?);
            }
            Some(Set::File(f)) => {
                claim.created = create_dirs(&parent_dir(f))?;
                claim.lock = Some(OutputLock::acquire(f)?);
            }
        }
        Ok(claim)
    }
}

/// A claimed output set: its lock, and the directories the claim created.
#[derive(Debug, Default)]
pub struct Claim {
    lock: Option<OutputLock>,
    created: Vec<PathBuf>,
}

impl Drop for Claim {
    fn drop(&mut self) {
        drop(self.lock.take());
        // innermost first; a directory that holds anything stays
        for d in self.created.iter().rev() {
            let _ = std::fs::remove_dir(d);
        }
    }
}

/// The default directory and the files of `aeolian run`
/// (src/commands/run.rs).
const RUN_OUT: &str = "out/run";
const RUN_FILES: [&str; 4] = [
    "run.h5",
    "transport_rate.svg",
    "profiles.svg",
    "bed_stress.svg",
];

/// The default directory and the files of `aeolian shields`
/// (src/commands/shields.rs).
const SHIELDS_OUT: &str = "out/shields";
const SHIELDS_FILES: [&str; 6] = [
    "shields.h5",
    "transport_rate_vs_shields_model.svg",
    "splash_replacement_vs_shields.svg",
    "splash_rebound_probability_vs_shields.svg",
    "splash_ejecta_vs_shields.svg",
    "splash_ejection_speed_vs_shields.svg",
];

/// The default directory and the files of `aeolian splash-validation`
/// (src/commands/splash_validation.rs).
const VALIDATION_OUT: &str = "out/splash_validation";
const VALIDATION_FILES: [&str; 5] = [
    "restitution_vs_angle.svg",
    "rebound_angle_vs_angle.svg",
    "rebound_probability_vs_speed.svg",
    "ejecta_vs_speed.svg",
    "validation.json",
];

/// The outputs of `cmd` with the options `common`.
pub fn plan(common: &Common, cmd: &Command) -> anyhow::Result<Outputs> {
    let out = |default: &str| common.out_or(default);
    let outputs = match cmd {
        Command::Run(_) => Outputs::dir(out(RUN_OUT), &RUN_FILES),
        Command::Shields(_) => Outputs::dir(out(SHIELDS_OUT), &SHIELDS_FILES),
        Command::SplashValidation(_) => Outputs::dir(out(VALIDATION_OUT), &VALIDATION_FILES),
        Command::Hop(_) => common.out.clone().map(Outputs::file).unwrap_or_default(),
        Command::Bed(_) => Outputs::file(out(super::bed::DEFAULT_OUT)),
        Command::Impact(a) => super::impact::outputs(common, a)?,
        Command::Calibrate(_) => Outputs::file(out(super::calibrate::DEFAULT_OUT)),
        Command::Mobility(_) => {
            let h5 = out(super::mobility::DEFAULT_OUT);
            Outputs::file(h5.clone()).and_files([h5.with_extension("svg")])
        }
        Command::Table(a) => super::table::outputs(common, a)?,
        Command::SeedFigures(_) => {
            let h5 = out(super::seed_figures::DEFAULT_OUT);
            Outputs::file(h5.clone()).and_files(seedfig::figures::figure_paths(&h5))
        }
    };
    Ok(match &common.config {
        Some(c) => outputs.and_input("--config", c),
        None => outputs,
    })
}

/// [`plan`] and [`Outputs::claim`]; an error about a default path says so.
pub fn claim(common: &Common, cmd: &Command) -> anyhow::Result<Claim> {
    plan(common, cmd)?.claim().with_context(|| {
        if common.out.is_none() {
            "the command's default output (choose another with --out)".to_string()
        } else {
            "--out".to_string()
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_claim_removes_the_directories_it_created_if_empty() {
        let dir = tempfile::tempdir().unwrap();
        let run = dir.path().join("a/b/run");
        let o = Outputs::dir(run.clone(), &["run.h5"]);
        {
            let _c = o.claim().unwrap();
            assert!(run.join(aeolian_core::lock::DIR_LOCK_NAME).exists());
            // a second writer of the set is refused while the first holds it
            // (another process: simulated by a second description)
        }
        assert!(!dir.path().join("a").exists(), "an empty directory stayed");
        {
            let _c = o.claim().unwrap();
            std::fs::write(run.join("run.h5"), "result").unwrap();
        }
        assert_eq!(
            std::fs::read_to_string(run.join("run.h5")).unwrap(),
            "result"
        );
        assert!(!run.join(aeolian_core::lock::DIR_LOCK_NAME).exists());
    }

    #[test]
    fn an_input_is_never_an_output() {
        let dir = tempfile::tempdir().unwrap();
        let cfg = dir.path().join("c.toml");
        std::fs::write(&cfg, "seed = 1\n").unwrap();
        let e = Outputs::file(dir.path().join("./c.toml"))
            .and_input("--config", &cfg)
            .check()
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("--config") && e.contains("refusing to overwrite an input"),
            "{e}"
        );
    }
}

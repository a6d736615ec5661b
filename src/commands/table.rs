//! `aeolian table`: build the splash-function table with the DEM, on one
//! machine or in shards (e.g. a Slurm job array), and merge the shards.
//!
//! The build itself is [`splash::build`]: every cell of `[table]` gets
//! `table.realizations` impacts; each finished cell is written to a cell
//! store at once, `--resume` skips the cells already there, and the same
//! config and seed give the same table bits, interrupted or not, sharded or
//! not, for any thread count.
//!
//! * `aeolian table [--resume] [--cells-dir DIR]`: every cell, into
//!   `<out>.cells/` (a `--cells-dir` must be new, empty or a cell store: a
//!   directory of other files is refused untouched), then the table at
//!   `--out` (atomically); then the store's files are removed, and the
//!   directory if that empties it.
//! * `aeolian table --shard K/N [--resume]`: only the cells `c % N == K`, into
//!   the store `<out>.shard-K-of-N.cells/` (kept).
//! * `aeolian table merge --out FILE [--stores-from LIST] STORE...`: the
//!   table from the stores of the shards (given, or listed in LIST, one a
//!   line), byte for byte the one-machine build's file; a missing cell or a
//!   cell of another build is refused and named.
//! * `aeolian table status STORE...`: which cells are done, across the stores.
//! * `aeolian table fit --table FILE (--out FILE | --in-place) [--plots
//!   DIR]`: the splash law fitted across the table's cells, stored with the
//!   table in a new file, or in the table's own file with `--in-place`
//!   (`table_fit.rs`).
//! * `aeolian table slurm --shards N [--submit] [--partition P] [--time T]
//!   [--cpus-per-task K] [--mem M]`: the job array plus merge job
//!   ([`splash::slurm`]; docs/cluster.md).
//!
//! JSON keys: build: `cells`, `impacts`, `impacts_per_second`, `seconds`,
//! `file` (null for a shard), `store` (null once removed), `shard` (`"K/N"`),
//! `resumed_cells`; merge: `file`, `cells`, `impacts`, `stores`; status:
//! `cells`, `done`, `missing` (cell indices), `stores` (each `path`, `shard`,
//! `cells`, `done`); slurm: `config`, `shards_script`, `merge_script`,
//! `submit_script`, `stores_list`, `array_job`, `merge_job` (null without
//! `--submit`).

use std::path::{Path, PathBuf};

use aeolian_core::input::{is_within, same_file};
use clap::{Args, Subcommand};
use serde_json::json;
use splash::Shard;
use splash::build::{Inputs, Plan, Target};

use super::outputs::Outputs;
use crate::Common;
use crate::config::Config;

#[derive(Debug, Clone, Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct TableArgs {
    #[command(subcommand)]
    pub action: Option<TableAction>,
    #[command(flatten)]
    pub build: BuildArgs,
}

#[derive(Debug, Clone, Args)]
pub struct BuildArgs {
    /// Resume an interrupted build: keep the finished cells in the cell directory.
    #[arg(long)]
    pub resume: bool,
    /// Directory of the per-cell files (default: `<out>.cells`, or
    /// `<out>.shard-K-of-N.cells` with --shard).
    #[arg(long)]
    pub cells_dir: Option<PathBuf>,
    /// Build only shard K of N (the cells c with c % N == K, 0 <= K < N) into
    /// its cell store; `aeolian table merge` writes the table.
    #[arg(long, value_name = "K/N", value_parser = parse_shard)]
    pub shard: Option<Shard>,
}

fn parse_shard(s: &str) -> Result<Shard, String> {
    Shard::parse(s).map_err(|e| e.to_string())
}

#[derive(Debug, Clone, Subcommand)]
pub enum TableAction {
    /// Write the table from the cell stores of a sharded build (the file of a
    /// one-machine build, byte for byte).
    Merge(StoresArgs),
    /// Which cells are done, across the cell stores of a sharded build.
    Status(StoresArgs),
    /// Write (with --submit: submit) a Slurm job array building the table in
    /// shards, plus the merge job that depends on it.
    Slurm(SlurmArgs),
    /// Fit the smooth splash law across the table's cells and store it in
    /// the table file (group /fit; `steady.splash = "fit"` uses it).
    Fit(super::table_fit::FitArgs),
}

#[derive(Debug, Clone, Args)]
pub struct StoresArgs {
    /// Cell stores (`<out>.shard-K-of-N.cells` directories).
    #[arg(required_unless_present = "stores_from", value_name = "STORE")]
    pub stores: Vec<PathBuf>,
    /// Also the stores listed in FILE, one a line (`#` lines skipped;
    /// relative paths from FILE's directory), as `table slurm` writes them
    /// (a command line holds only so many).
    #[arg(long, value_name = "FILE")]
    pub stores_from: Option<PathBuf>,
}

/// Largest `--stores-from` list read: a million stores of 250-byte paths.
const MAX_STORE_LIST_BYTES: u64 = 1 << 28;

impl StoresArgs {
    /// The stores of the command line, then those of `--stores-from`.
    pub fn list(&self) -> anyhow::Result<Vec<PathBuf>> {
        let mut all = self.stores.clone();
        if let Some(file) = &self.stores_from {
            let text = aeolian_core::input::read_text(file, "--stores-from", MAX_STORE_LIST_BYTES)?;
            let base = file.parent().unwrap_or(Path::new(""));
            all.extend(
                text.lines()
                    .map(str::trim)
                    .filter(|l| !l.is_empty() && !l.starts_with('#'))
                    .map(|l| base.join(l)),
            );
        }
        if all.len() > splash::MAX_SHARDS {
            anyhow::bail!(
                "{} cell stores given: at most {} (one per shard)",
                all.len(),
                splash::MAX_SHARDS
            );
        }
        Ok(all)
    }
}

#[derive(Debug, Clone, Args)]
pub struct SlurmArgs {
    /// Number of shards (array tasks).
    #[arg(long)]
    pub shards: usize,
    /// Submit with sbatch and print the job ids.
    #[arg(long)]
    pub submit: bool,
    /// Slurm partition.
    #[arg(long)]
    pub partition: Option<String>,
    /// Time limit of each task and of the merge (Slurm format, e.g. 4:00:00).
    #[arg(long)]
    pub time: Option<String>,
    /// CPUs (threads) of each task.
    #[arg(long, default_value_t = 1)]
    pub cpus_per_task: usize,
    /// Memory of each task (Slurm format, e.g. 2G).
    #[arg(long)]
    pub mem: Option<String>,
    /// Directory of the scripts, the config and the logs (default `<out>.slurm`).
    #[arg(long)]
    pub job_dir: Option<PathBuf>,
    /// The aeolian binary the tasks run (default: this one).
    #[arg(long)]
    pub aeolian: Option<PathBuf>,
}

const DEFAULT_OUT: &str = "out/splash_table.h5";

/// The build's plan: its target and its cell store.
fn plan(common: &Common, a: &BuildArgs) -> Plan {
    let out = common.out_or(DEFAULT_OUT);
    Plan {
        cells_dir: a
            .cells_dir
            .clone()
            .unwrap_or_else(|| splash::default_cells_dir(&out, a.shard)),
        target: match a.shard {
            None => Target::Table(out),
            Some(s) => Target::Shard(s),
        },
        resume: a.resume,
    }
}

/// The outputs of `aeolian table ...`, checked before any work: the table
/// of a build (its cell store checked too: see [`Plan::check`]; a shard
/// writes only its store, which has its own lock), of a merge (never inside
/// an input store), of a fit; the scripts of a Slurm job.
pub fn outputs(common: &Common, args: &TableArgs) -> anyhow::Result<Outputs> {
    match &args.action {
        None => {
            let plan = plan(common, &args.build);
            let outputs = match &plan.target {
                Target::Table(out) => Outputs::file(out.clone()),
                Target::Shard(_) => Outputs::default(),
            };
            outputs.check()?;
            plan.check()?;
            Ok(outputs)
        }
        Some(TableAction::Merge(a)) => merge_outputs(common, a),
        Some(TableAction::Status(_)) => Ok(Outputs::default()),
        Some(TableAction::Slurm(a)) => {
            let (_, dir) = slurm_paths(common, a)?;
            splash::slurm::check_job_dir(&dir)?;
            if let Some(bin) = &a.aeolian {
                check_executable(bin)?;
            }
            Ok(Outputs::dir(dir, &splash::slurm::FILES))
        }
        Some(TableAction::Fit(a)) => super::table_fit::outputs(common, a),
    }
}

/// A merge's table: not inside one of its input stores, which are given
/// once each.
fn merge_outputs(common: &Common, a: &StoresArgs) -> anyhow::Result<Outputs> {
    let out = common.out_or(DEFAULT_OUT);
    let stores = a.list()?;
    for (i, store) in stores.iter().enumerate() {
        if let Some(first) = stores[..i].iter().find(|s| same_file(s, store)) {
            anyhow::bail!(
                "the cell store {} is given twice (also as {}): give each shard's store once",
                store.display(),
                first.display()
            );
        }
        if is_within(&out, store) {
            anyhow::bail!(
                "--out {} lies inside the input cell store {}: a merge writes the table outside \
                 its stores",
                out.display(),
                store.display()
            );
        }
    }
    Ok(Outputs::file(out))
}

/// `--aeolian`: an executable regular file (the tasks would fail on
/// anything else, after waiting in the queue).
fn check_executable(bin: &Path) -> anyhow::Result<()> {
    use std::os::unix::fs::PermissionsExt;
    let meta = std::fs::metadata(bin);
    aeolian_core::input::regular_file(bin, "--aeolian")?;
    if meta.is_ok_and(|m| m.permissions().mode() & 0o111 == 0) {
        anyhow::bail!("--aeolian {} is not executable", bin.display());
    }
    Ok(())
}

fn build<const D: usize>(cfg: &Config, common: &Common, a: &BuildArgs) -> anyhow::Result<()> {
    let t = std::time::Instant::now();
    let plan = plan(common, a);
    let provenance = crate::provenance_fixed_time(cfg);
    let inputs = Inputs {
        dem: &cfg.dem,
        physics: &cfg.physics,
        table: &cfg.table,
        seed: cfg.seed,
        provenance: &provenance,
    };
    let bar = crate::progress::Bar(crate::progress::bar(0, "cells", common.json));
    let r = splash::build::build::<D>(&inputs, &plan, &bar)?;
    bar.0.finish_and_clear();
    let secs = t.elapsed().as_secs_f64();
    let rate = r.impacts_run as f64 / secs;
    let shard = a.shard.unwrap_or(Shard::WHOLE);
    if common.json {
        super::print_json(&json!({
            "cells": r.cells,
            "impacts": r.cells * cfg.table.realizations,
            "impacts_per_second": rate,
            "seconds": secs,
            "file": r.table.as_ref().map(|p| p.display().to_string()),
            "store": r.store.as_ref().map(|p| p.display().to_string()),
            "shard": shard.to_string(),
            "resumed_cells": r.resumed_cells,
        }));
    } else {
        let what = match a.shard {
            None => "splash table".to_string(),
            Some(s) => format!("shard {s} of the splash table"),
        };
        println!(
            "{what}: {} of {} cells x {} impacts ({} cells resumed) in {secs:.1} s ({rate:.2} impacts/s)",
            r.cells, r.grid_cells, cfg.table.realizations, r.resumed_cells
        );
        if let Some(d) = &r.kept_dir {
            println!(
                "cell store removed; its directory {} is kept for the other files it holds",
                d.display()
            );
        }
        match (&r.table, &r.store) {
            (Some(f), _) => println!("written to {}", f.display()),
            (None, Some(s)) => println!(
                "cells in {} (merge the shards with `aeolian table merge --out FILE STORE...`)",
                s.display()
            ),
            (None, None) => {}
        }
    }
    Ok(())
}

fn merge(common: &Common, a: &StoresArgs) -> anyhow::Result<()> {
    let out = common.out_or(DEFAULT_OUT);
    let stores = a.list()?;
    let table = splash::merge(&stores)?;
    table.write_hdf5(&out)?;
    if common.json {
        super::print_json(&json!({
            "file": out.display().to_string(),
            "cells": table.axes().len(),
            "impacts": table.n_impacts(),
            "stores": stores.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
        }));
    } else {
        println!(
            "merged {} cells ({} impacts) from {} stores into {}",
            table.axes().len(),
            table.n_impacts(),
            stores.len(),
            out.display()
        );
    }
    Ok(())
}

fn status(common: &Common, a: &StoresArgs) -> anyhow::Result<()> {
    let st = splash::status(&a.list()?)?;
    if common.json {
        super::print_json(&json!({
            "cells": st.axes.len(),
            "done": st.done(),
            "missing": st.missing,
            "stores": st.stores.iter().map(|s| json!({
                "path": s.path.display().to_string(),
                "shard": s.shard.to_string(),
                "cells": s.cells,
                "done": s.done,
            })).collect::<Vec<_>>(),
        }));
    } else {
        for s in &st.stores {
            println!(
                "shard {:>7}: {:>6} of {:>6} cells done  {}",
                s.shard.to_string(),
                s.done,
                s.cells,
                s.path.display()
            );
        }
        println!("all shards: {} of {} cells done", st.done(), st.axes.len());
        if !st.missing.is_empty() {
            println!(
                "not done: {}",
                splash::describe_cells(&st.missing, &st.axes)
            );
        }
    }
    Ok(())
}

fn absolute(p: &Path) -> anyhow::Result<PathBuf> {
    Ok(std::path::absolute(p)?)
}

/// The table a Slurm job writes and its job directory (absolute).
fn slurm_paths(common: &Common, a: &SlurmArgs) -> anyhow::Result<(PathBuf, PathBuf)> {
    let out = absolute(&common.out_or(DEFAULT_OUT))?;
    let dir = match &a.job_dir {
        Some(d) => absolute(d)?,
        None => {
            let mut s = out.as_os_str().to_owned();
            s.push(".slurm");
            PathBuf::from(s)
        }
    };
    Ok((out, dir))
}

fn slurm(common: &Common, a: &SlurmArgs) -> anyhow::Result<()> {
    let cfg = common.load_config()?;
    let (out, dir) = slurm_paths(common, a)?;
    let aeolian = match &a.aeolian {
        Some(p) => absolute(p)?,
        None => std::env::current_exe()?,
    };
    let job = splash::slurm::Job {
        aeolian,
        config_toml: cfg.to_toml(),
        shards: a.shards,
        cells: cfg.table.axes().len(),
        out,
        dir,
        partition: a.partition.clone(),
        time: a.time.clone(),
        cpus_per_task: a.cpus_per_task,
        mem: a.mem.clone(),
    };
    let w = job.write()?;
    let ids = if a.submit {
        Some(splash::slurm::submit(&w)?)
    } else {
        None
    };
    if common.json {
        super::print_json(&json!({
            "config": w.config.display().to_string(),
            "shards_script": w.shards.display().to_string(),
            "merge_script": w.merge.display().to_string(),
            "submit_script": w.submit.display().to_string(),
            "stores_list": w.stores.display().to_string(),
            "array_job": ids.as_ref().map(|i| i.array.clone()),
            "merge_job": ids.as_ref().map(|i| i.merge.clone()),
        }));
    } else {
        println!("config:       {}", w.config.display());
        println!("job array:    {}", w.shards.display());
        println!("merge job:    {}", w.merge.display());
        match &ids {
            Some(i) => println!(
                "submitted: array job {} ({} tasks), merge job {} (afterok)",
                i.array, a.shards, i.merge
            ),
            None => println!("submit with: bash {}", w.submit.display()),
        }
    }
    Ok(())
}

pub fn run(common: &Common, args: &TableArgs) -> anyhow::Result<()> {
    match &args.action {
        Some(TableAction::Merge(a)) => merge(common, a),
        Some(TableAction::Status(a)) => status(common, a),
        Some(TableAction::Slurm(a)) => slurm(common, a),
        Some(TableAction::Fit(a)) => super::table_fit::run(common, a),
        None => {
            let cfg = common.load_config()?;
            crate::with_dimension!(cfg.dem.dimension, build(&cfg, common, &args.build))
        }
    }
}

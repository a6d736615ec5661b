//! The table build (feature `build`): the DEM over every cell of the grid.
//!
//! Every cell of `[table]` (impact speed x angle x Shields number) gets
//! `table.realizations` impacts over `table.beds` independently prepared
//! beds (realization `r` uses bed `r % beds` and a random aim point from the
//! stream `(seed, cell, r)`, [`realization`]), in parallel over cells and
//! realizations. Each finished cell is written to a [`CellStore`] at once.
//!
//! [`build`] with [`Target::Table`] is the one-machine build: every cell,
//! then the table file (atomically), then the store's files are removed (and
//! the cell directory, if that empties it). With
//! [`Target::Shard`] it builds the cells of one shard into its store only;
//! [`crate::merge`] writes the table from the stores of all shards. Either
//! way a killed build resumes (`resume`) where it stopped, and the same
//! config and seed give the same table bits, interrupted or not, sharded or
//! not, for any thread count.

mod realize;

use std::path::PathBuf;

use aeolian_core::Physics;
use aeolian_core::input::same_file;
use aeolian_core::output::Provenance;
use dem::config::DemConfig;

use crate::config::TableConfig;
use crate::error::{Result, SplashError};
use crate::shard::Shard;
use crate::store::{CellStore, check_not_running};
use crate::storedir::{DirState, classify};

pub use realize::{Beds, STREAM_IMPACT, realization, to_record};

/// The configs a build reads.
#[derive(Debug, Clone, Copy)]
pub struct Inputs<'a> {
    pub dem: &'a DemConfig,
    pub physics: &'a Physics,
    pub table: &'a TableConfig,
    /// Master seed.
    pub seed: u64,
    /// Provenance of the table (config text, version, commit, seed; its
    /// creation time is kept as given: use a fixed one for bit-reproducible
    /// builds).
    pub provenance: &'a Provenance,
}

/// What a build produces.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// Every cell, then the table file at this path; the store's files are
    /// removed after the file is written ([`CellStore::remove`]).
    Table(PathBuf),
    /// The cells of this shard, into the store only.
    Shard(Shard),
}

/// Where and how to build.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    pub target: Target,
    /// The cell store (see [`crate::default_cells_dir`]).
    pub cells_dir: PathBuf,
    /// Continue the build in an existing store; without it an existing store
    /// is refused (it belongs to an earlier build).
    pub resume: bool,
}

/// Progress callbacks of a build (all optional).
pub trait Progress: Sync {
    /// The build's cells are known: `cells` to do in this run, `done` of them
    /// already finished (resumed).
    fn start(&self, _cells: usize, _done: usize) {}
    /// A stage begins (`preparing beds`, `impacts`).
    fn stage(&self, _what: &str) {}
    /// A cell was simulated and saved.
    fn cell_done(&self, _cell: usize) {}
}

/// No progress reporting.
pub struct Quiet;
impl Progress for Quiet {}

/// What a build did.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Cells of the whole grid.
    pub grid_cells: usize,
    /// Cells this build is responsible for (the shard's, or all).
    pub cells: usize,
    /// Of those, finished before this run (resumed).
    pub resumed_cells: usize,
    /// Impacts simulated in this run.
    pub impacts_run: usize,
    /// The table file written, if any.
    pub table: Option<PathBuf>,
    /// The store, if it remains (a shard's; the one-machine build removes it).
    pub store: Option<PathBuf>,
    /// The cell directory, if the one-machine build removed its store's
    /// files from it but kept it for the other files it holds.
    pub kept_dir: Option<PathBuf>,
}

impl Plan {
    /// Check the plan before any work, creating nothing: the cell directory
    /// must be new, empty or a cell store (a directory of other files is
    /// refused, see [`CellStore::open_shard`]); a store that a running build
    /// holds is refused naming that build; an earlier build's store needs
    /// `resume`; the table path must be neither a directory nor the cell
    /// directory.
    pub fn check(&self) -> Result<()> {
        if let Target::Table(out) = &self.target {
            if out.is_dir() {
                return Err(SplashError::Invalid(format!(
                    "table output {} is a directory: give a file path",
                    out.display()
                )));
            }
            if same_file(out, &self.cells_dir) {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::InvalidInput,
                    format!(
                        "the table output and the cell directory are the same path, {}: give \
                         --cells-dir another directory",
                        out.display()
                    ),
                )
                .into());
            }
        }
        let state = classify(&self.cells_dir)?;
        if state != DirState::Absent {
            check_not_running(&self.cells_dir)?;
        }
        if state == DirState::Store && !self.resume {
            return Err(SplashError::EarlierBuild {
                dir: self.cells_dir.clone(),
            });
        }
        Ok(())
    }
}

/// Run the build `plan` with `inputs` (dimension `D` of the DEM).
pub fn build<const D: usize>(
    inputs: &Inputs<'_>,
    plan: &Plan,
    progress: &dyn Progress,
) -> Result<Report> {
    inputs.table.validate()?;
    plan.check()?;
    let tc = inputs.table;
    let axes = tc.axes();
    let shard = match &plan.target {
        Target::Table(_) => Shard::WHOLE,
        Target::Shard(s) => *s,
    };
    let store = CellStore::open_shard(&plan.cells_dir, &axes, inputs.provenance.clone(), shard)?;
    let pending = store.pending();
    let cells = shard.cells(axes.len()).len();
    progress.start(cells, cells - pending.len());
    if !pending.is_empty() {
        progress.stage("preparing beds");
        let beds = Beds::<D>::prepare(
            inputs.dem,
            inputs.physics,
            inputs.seed,
            tc.beds,
            &tc.shields,
            tc.control_runs,
        )?;
        progress.stage("impacts");
        store.fill(
            tc.realizations,
            |cell, r| {
                let (speed, angle, shields) = axes.node(cell);
                realization(
                    &beds,
                    inputs.dem,
                    inputs.physics,
                    inputs.seed,
                    cell,
                    r,
                    speed,
                    angle,
                    shields,
                )
                .map(|(_, rec)| rec)
            },
            |cell| progress.cell_done(cell),
        )?;
    }
    let mut report = Report {
        grid_cells: axes.len(),
        cells,
        resumed_cells: cells - pending.len(),
        impacts_run: pending.len() * tc.realizations,
        table: None,
        store: Some(plan.cells_dir.clone()),
        kept_dir: None,
    };
    if let Target::Table(out) = &plan.target {
        store.assemble()?.write_hdf5(out)?;
        // only the store's files; the directory too if that empties it
        if !store.remove()? {
            report.kept_dir = Some(plan.cells_dir.clone());
        }
        report.table = Some(out.clone());
        report.store = None;
    }
    Ok(report)
}

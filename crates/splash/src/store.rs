//! Resumable table builds: one small file per finished cell plus a manifest.
//!
//! A cell store (build directory) holds `manifest.h5` (the build's
//! [`Provenance`], the grid and the [`Shard`] the store builds, written when
//! the build first starts), `cell_NNNNNN.h5` for every finished cell (written
//! atomically, so a file that exists is complete; it carries the build's
//! provenance too, so that a merge recognises a cell of another build) and
//! `lock`, which a writing build holds locked (an exclusive `flock`, released
//! by the kernel when the process ends, however it ends; the holder records
//! itself in it): a second writer is refused with [`SplashError::StoreBusy`],
//! naming the running build, instead of interleaving.
//!
//! A store adopts an existing directory only when it is empty or holds a
//! manifest, and removing a store ([`CellStore::remove`]) deletes only the
//! files a store writes, then the directory if it is empty.
//!
//! A resumed build ([`CellStore::open_shard`] on an existing directory) must
//! have the same config text, seed, crate version, git commit, grid and shard
//! as the stored manifest, and it *adopts the stored provenance*, including
//! its `created` time (the start of the first invocation). Since a cell's
//! records depend only on the seed and the cell (one RNG stream per cell and
//! realization), the assembled table — and therefore the final file, byte for
//! byte — is the same whether the build ran in one go, was killed and resumed
//! any number of times, or was split into shards ([`crate::merge`]).

use std::fs::File;
use std::path::{Path, PathBuf};

use aeolian_core::lock;
use aeolian_core::output::Provenance;
use fd_lock::RwLock;
use rayon::prelude::*;

use crate::axes::Axes;
use crate::error::{Result, SplashError};
pub use crate::hdf5io::Manifest;
use crate::hdf5io::{CellFile, read_manifest, write_manifest};
use crate::record::ImpactRecord;
use crate::shard::{ProvenanceDiff, Shard, describe_cell, describe_cells};
use crate::storedir::{DirState, classify, is_store_file};
use crate::table::SplashTable;

/// File name of the manifest inside a build directory.
pub const MANIFEST_NAME: &str = "manifest.h5";
/// File name of the lock file inside a build directory.
pub const LOCK_NAME: &str = "lock";

/// At most this many damaged cell files are named in a refusal.
const MAX_BAD_LISTED: usize = 8;

/// At most this many characters of what is wrong with one cell file.
const MAX_PROBLEM_CHARS: usize = 160;

/// The persisted cells of one table build (or of one shard of it).
#[derive(Debug)]
pub struct CellStore {
    dir: PathBuf,
    manifest: Manifest,
    resumed: bool,
    /// A writer's lock file, held exclusively until the store is dropped
    /// (closing the file releases the lock); `None` for a reader.
    _lock: Option<RwLock<File>>,
}

/// Attach the path to an I/O error.
fn at(path: &Path) -> impl FnOnce(std::io::Error) -> SplashError + '_ {
    move |error| SplashError::IoAt {
        path: path.to_path_buf(),
        error,
    }
}

/// Take the exclusive lock of the store `dir`, or refuse if another build
/// holds it (naming that build).
fn lock_exclusive(dir: &Path) -> Result<RwLock<File>> {
    let path = dir.join(LOCK_NAME);
    let file = File::options()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .map_err(at(&path))?;
    match lock::try_exclusive(file) {
        Ok(Some(lock)) => Ok(lock),
        Ok(None) => Err(busy(dir)),
        Err(e) => Err(SplashError::Invalid(format!(
            "cannot lock {} ({e}): the cell store's file system must support flock \
             (e.g. Lustre mounted with -o flock)",
            path.display()
        ))),
    }
}

/// The refusal of a store whose lock a running build holds.
fn busy(dir: &Path) -> SplashError {
    SplashError::StoreBusy {
        dir: dir.to_path_buf(),
        holder: lock::holder(&dir.join(LOCK_NAME)),
    }
}

/// Refuse (with [`SplashError::StoreBusy`], naming the holder) if a build
/// holds the lock of the store `dir` now.
pub(crate) fn check_not_running(dir: &Path) -> Result<()> {
    let path = dir.join(LOCK_NAME);
    match lock::is_held(&path) {
        Ok(false) => Ok(()),
        Ok(true) => Err(busy(dir)),
        Err(e) => Err(at(&path)(e)),
    }
}

impl CellStore {
    /// Open the build directory `dir` for a one-machine build (every cell)
    /// over `axes` with `provenance`; see [`Self::open_shard`].
    pub fn open(dir: &Path, axes: &Axes, provenance: Provenance) -> Result<Self> {
        Self::open_shard(dir, axes, provenance, Shard::WHOLE)
    }

    /// Open the build directory `dir` for writing the cells of `shard` of a
    /// build over `axes` with `provenance`, creating it (and its manifest) if
    /// needed, and lock it against a second writer. An existing directory is
    /// adopted only when it is empty or a cell store (see `storedir`); a
    /// directory of other files is refused untouched. If a manifest exists,
    /// the build resumes: its provenance (except `created`), grid and shard
    /// must match, every finished cell must be sound ([`Self::verify`]), and
    /// [`Self::provenance`] returns the stored provenance.
    pub fn open_shard(
        dir: &Path,
        axes: &Axes,
        provenance: Provenance,
        shard: Shard,
    ) -> Result<Self> {
        if classify(dir)? == DirState::Absent {
            std::fs::create_dir_all(dir).map_err(at(dir))?;
        }
        let lock = lock_exclusive(dir)?;
        let path = dir.join(MANIFEST_NAME);
        if !path.exists() {
            let manifest = Manifest {
                provenance,
                axes: axes.clone(),
                shard,
            };
            write_manifest(&path, &manifest)?;
            return Ok(Self {
                dir: dir.to_path_buf(),
                manifest,
                resumed: false,
                _lock: Some(lock),
            });
        }
        aeolian_core::input::regular_file(&path, "the manifest")?;
        let stored = read_manifest(&path)?;
        let mut diff = ProvenanceDiff::between(&stored.provenance, &provenance);
        if stored.axes != *axes {
            diff.entries.push((
                "grid (table.speeds/angles/shields)".into(),
                format!("{} cells", stored.axes.len()),
                format!("{} cells (or other node values)", axes.len()),
            ));
        }
        if stored.shard != shard {
            diff.entries
                .push(("shard".into(), stored.shard.to_string(), shard.to_string()));
        }
        if !diff.is_empty() {
            return Err(SplashError::ResumeMismatch {
                dir: dir.to_path_buf(),
                differences: diff.to_string(),
            });
        }
        let store = Self {
            dir: dir.to_path_buf(),
            manifest: stored,
            resumed: true,
            _lock: Some(lock),
        };
        store.verify()?;
        Ok(store)
    }

    /// Open an existing store for reading (a merge, a progress report); takes
    /// no lock, so that it works while the store's build runs.
    pub fn open_read(dir: &Path) -> Result<Self> {
        let path = dir.join(MANIFEST_NAME);
        if !path.exists() {
            return Err(SplashError::Invalid(format!(
                "{} is not a cell store (no {MANIFEST_NAME}; a table build creates one)",
                dir.display()
            )));
        }
        // HDF5 would block forever opening a FIFO
        aeolian_core::input::regular_file(&path, "the manifest")?;
        Ok(Self {
            dir: dir.to_path_buf(),
            manifest: read_manifest(&path)?,
            resumed: true,
            _lock: None,
        })
    }

    /// Refuse (with [`SplashError::StoreBusy`]) if a build is writing this
    /// store now (holds its lock). A writer's own store passes.
    pub fn check_not_written(&self) -> Result<()> {
        if self._lock.is_some() {
            return Ok(());
        }
        check_not_running(&self.dir)
    }

    /// Check every finished cell of the store's shard: its file opens, holds
    /// the cell it is named for, has impacts, and carries the store's
    /// provenance. A damaged file (e.g. truncated by a full disk or copied
    /// from another build) is refused here, naming it and the fix, instead of
    /// after the pending cells are simulated.
    pub fn verify(&self) -> Result<()> {
        let bad: Vec<String> = self
            .manifest
            .shard
            .cells(self.axes().len())
            .into_iter()
            .filter(|&c| self.is_done(c))
            .filter_map(|c| {
                let problem = match self.load_with_provenance(c) {
                    Err(e) => e.to_string(),
                    Ok((records, _)) if records.is_empty() => "no impacts".to_string(),
                    Ok((_, prov)) => {
                        let diff = ProvenanceDiff::between(self.provenance(), &prov);
                        if diff.is_empty() {
                            return None;
                        }
                        format!("of another build: {diff}")
                    }
                };
                let path = self.cell_path(c);
                let name = path.file_name().unwrap_or_default().to_string_lossy();
                Some(format!(
                    "{name}, {} ({})",
                    describe_cell(c, self.axes()),
                    aeolian_core::validate::shorten(&problem, MAX_PROBLEM_CHARS)
                ))
            })
            .collect();
        if bad.is_empty() {
            return Ok(());
        }
        let mut cells = bad
            .iter()
            .take(MAX_BAD_LISTED)
            .cloned()
            .collect::<Vec<_>>()
            .join("; ");
        if bad.len() > MAX_BAD_LISTED {
            cells.push_str(&format!("; and {} more", bad.len() - MAX_BAD_LISTED));
        }
        Err(SplashError::BadCells {
            dir: self.dir.clone(),
            count: bad.len(),
            cells,
        })
    }

    /// Remove the store: the files a store writes (cells, manifest, their
    /// temporary and lock files, then the lock, while still holding it),
    /// then the directory if that left it empty. Files of its own that a
    /// user put there are left, and with them the directory. Returns whether
    /// the directory went.
    pub fn remove(self) -> Result<bool> {
        let io = |error| SplashError::IoAt {
            path: self.dir.clone(),
            error,
        };
        for entry in std::fs::read_dir(&self.dir).map_err(io)? {
            let entry = entry.map_err(io)?;
            let name = entry.file_name().to_string_lossy().into_owned();
            if is_store_file(&name) && name != LOCK_NAME {
                std::fs::remove_file(entry.path()).map_err(at(&entry.path()))?;
            }
        }
        let lock = self.dir.join(LOCK_NAME);
        match std::fs::remove_file(&lock) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(at(&lock)(e)),
            _ => {}
        }
        let dir = self.dir.clone();
        drop(self); // releases the lock
        match std::fs::remove_dir(&dir) {
            Ok(()) => Ok(true),
            Err(e) if e.kind() == std::io::ErrorKind::DirectoryNotEmpty => Ok(false),
            Err(error) => Err(SplashError::IoAt { path: dir, error }),
        }
    }

    /// The provenance the final table must carry (the stored one on resume).
    pub fn provenance(&self) -> &Provenance {
        &self.manifest.provenance
    }

    /// The manifest (provenance, grid, shard).
    pub fn manifest(&self) -> &Manifest {
        &self.manifest
    }

    /// Did the store exist before (a resumed build, or a reader)?
    pub fn resumed(&self) -> bool {
        self.resumed
    }

    pub fn axes(&self) -> &Axes {
        &self.manifest.axes
    }

    /// The directory of the store.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Path of the file of `cell`.
    pub fn cell_path(&self, cell: usize) -> PathBuf {
        self.dir.join(format!("cell_{cell:06}.h5"))
    }

    /// Is `cell` finished (its file present)?
    pub fn is_done(&self, cell: usize) -> bool {
        self.cell_path(cell).exists()
    }

    /// Cells of this store's shard not finished yet, ascending.
    pub fn pending(&self) -> Vec<usize> {
        self.manifest
            .shard
            .cells(self.axes().len())
            .into_iter()
            .filter(|&c| !self.is_done(c))
            .collect()
    }

    /// Persist the records of a finished cell (atomically).
    pub fn save(&self, cell: usize, records: &[ImpactRecord]) -> Result<()> {
        CellFile {
            cell,
            node: self.axes().node(cell),
            records: records.to_vec(),
            provenance: self.provenance().clone(),
        }
        .write(&self.cell_path(cell))
    }

    /// Load the records of a finished cell, checking that the file is the
    /// cell's (index and node).
    pub fn load(&self, cell: usize) -> Result<Vec<ImpactRecord>> {
        Ok(self.load_with_provenance(cell)?.0)
    }

    /// [`Self::load`], with the provenance stored in the cell file.
    pub fn load_with_provenance(&self, cell: usize) -> Result<(Vec<ImpactRecord>, Provenance)> {
        let path = self.cell_path(cell);
        aeolian_core::input::regular_file(&path, "the cell file")?;
        let f = CellFile::read(&path)
            .map_err(|e| SplashError::Invalid(format!("cell file {}: {e}", path.display())))?;
        let node = self.axes().node(cell);
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
        if f.cell != cell
            || !(same(f.node.0, node.0) && same(f.node.1, node.1) && same(f.node.2, node.2))
        {
            return Err(SplashError::Invalid(format!(
                "{} holds cell {} at {:?}, expected cell {cell} at {node:?}",
                path.display(),
                f.cell,
                f.node
            )));
        }
        Ok((f.records, f.provenance))
    }

    /// Assemble the table from this store alone (it must hold every cell:
    /// a one-machine build). Shards are assembled with [`crate::merge`].
    pub fn assemble(&self) -> Result<SplashTable> {
        crate::shard::merge_stores(&[self])
    }

    /// Run every pending cell of the store's shard and persist it; returns
    /// the number of cells run.
    ///
    /// `impact(cell, realization)` simulates one impact; it must depend only
    /// on its arguments (draw its randomness from a stream derived from the
    /// seed, the cell and the realization, e.g. `aeolian_core::rng::stream`),
    /// which makes the table independent of the thread count, of
    /// interruptions and of sharding. Cells and the realizations within a
    /// cell run in parallel (rayon); `on_cell_done(cell)` is called after
    /// each cell is saved (e.g. to advance a progress bar).
    pub fn fill<F, P>(&self, realizations: usize, impact: F, on_cell_done: P) -> Result<usize>
    where
        F: Fn(usize, usize) -> Result<ImpactRecord> + Sync,
        P: Fn(usize) + Sync,
    {
        let pending = self.pending();
        pending.par_iter().try_for_each(|&cell| -> Result<()> {
            let records = (0..realizations)
                .into_par_iter()
                .map(|r| impact(cell, r))
                .collect::<Result<Vec<_>>>()?;
            self.save(cell, &records)?;
            on_cell_done(cell);
            Ok(())
        })?;
        Ok(pending.len())
    }

    /// Describe this store's unfinished cells (for messages).
    pub fn describe_pending(&self) -> String {
        describe_cells(&self.pending(), self.axes())
    }
}

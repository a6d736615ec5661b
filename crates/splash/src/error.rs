//! Errors of the splash crate.

use aeolian_core::ConfigError;

/// Anything that can go wrong building, reading or writing a splash table.
#[derive(Debug, thiserror::Error)]
pub enum SplashError {
    /// A file could not be read or written (the message names the path).
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// The HDF5 library reported an error.
    #[error(transparent)]
    Hdf5(#[from] hdf5::Error),
    /// An error reading or writing one file: the path, then what went wrong
    /// (the inner error is part of the message, not a separate source, so
    /// that `{:#}` does not print it twice).
    #[error("{}: {error}", path.display())]
    File {
        /// The file.
        path: std::path::PathBuf,
        /// What went wrong.
        error: Box<SplashError>,
    },
    /// A config value is unusable.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The data handed in (or read back) is inconsistent, e.g. a cell without
    /// impacts, a non-finite velocity, or datasets whose lengths disagree.
    #[error("invalid splash data: {0}")]
    Invalid(String),
    /// A resumed build does not match the build whose cells are on disk.
    /// The message lists only what differs (for the config: the keys).
    #[error(
        "cannot resume the cell store {}: it was built with other settings ({differences}; \
         stored vs this build); delete the directory to start afresh, or rerun with the stored settings",
        dir.display()
    )]
    ResumeMismatch {
        /// The cell store.
        dir: std::path::PathBuf,
        /// The keys that differ, with both values.
        differences: String,
    },
    /// A file or directory could not be read or written.
    /// (the I/O error is part of the message, not a separate source, so
    /// that `{:#}` does not print it twice)
    #[error("{}: {error}", path.display())]
    IoAt {
        path: std::path::PathBuf,
        error: std::io::Error,
    },
    /// Another build holds the lock of a cell store: it is running now.
    #[error(
        "the cell store {} is in use by another build, running now ({holder}; it holds {}/lock); \
         wait for that build to end or stop it, then retry",
        dir.display(),
        dir.display()
    )]
    StoreBusy {
        dir: std::path::PathBuf,
        /// The process holding the lock, as it recorded itself.
        holder: String,
    },
    /// A directory given as a cell store that a build may not adopt (it is
    /// not a directory, or it holds files of its own and no manifest).
    #[error(
        "cell directory {} is not a cell store: {what}; a build adopts only a new or empty \
         directory or a cell store, so nothing in it was touched: give --cells-dir a new or \
         empty directory",
        dir.display()
    )]
    ForeignDir {
        dir: std::path::PathBuf,
        /// What it is or holds.
        what: String,
    },
    /// A build without `--resume` found the store of an earlier build.
    #[error(
        "cell directory {} holds the cells of an earlier build that is not running (its \
         manifest.h5): pass --resume to continue it, or delete the directory to start afresh",
        dir.display()
    )]
    EarlierBuild { dir: std::path::PathBuf },
    /// Finished cell files of a store that cannot be used.
    #[error(
        "{count} finished cell files of the store {} cannot be used: {cells}; delete them, \
         and --resume simulates those cells again",
        dir.display()
    )]
    BadCells {
        dir: std::path::PathBuf,
        count: usize,
        /// The files, each with what is wrong (the first few).
        cells: String,
    },
    /// A merge found a store of another build.
    #[error(
        "cannot merge {}: it is a store of another build than {} ({differences}); \
         its {cells} do not belong to this table",
        store.display(),
        reference.display()
    )]
    ForeignStore {
        store: std::path::PathBuf,
        reference: std::path::PathBuf,
        /// The cells the foreign store holds or would hold.
        cells: String,
        differences: String,
    },
    /// A merge found a cell file of another build.
    #[error(
        "cannot merge: {cell} in {} was simulated by another build than {} ({differences})",
        file.display(),
        reference.display()
    )]
    ForeignCell {
        cell: String,
        file: std::path::PathBuf,
        reference: std::path::PathBuf,
        differences: String,
    },
    /// A merge found cells that no store holds.
    #[error(
        "cannot merge: {missing} of {total} cells are in none of the stores given: {cells}; \
         run (or resume) {owners}, or pass their stores"
    )]
    MissingCells {
        missing: usize,
        total: usize,
        cells: String,
        owners: String,
    },
    /// The DEM could not prepare a bed.
    #[cfg(feature = "build")]
    #[error(transparent)]
    Bed(#[from] dem::bed::BedError),
    /// A DEM impact (or its control run) failed.
    #[cfg(feature = "build")]
    #[error("{cell}, realization {realization}: {error}")]
    Impact {
        cell: String,
        realization: usize,
        error: dem::experiments::impact::ImpactError,
    },
    /// A DEM control run (the bed under the wind alone) failed.
    #[cfg(feature = "build")]
    #[error("control run of bed {bed} at tau* = {shields}: {error}")]
    Control {
        bed: usize,
        shields: f64,
        error: dem::experiments::impact::ImpactError,
    },
}

impl SplashError {
    /// This error, with the file it concerns (not wrapped twice).
    pub fn in_file(self, path: &std::path::Path) -> Self {
        match self {
            e @ SplashError::File { .. } => e,
            e => SplashError::File {
                path: path.to_path_buf(),
                error: Box::new(e),
            },
        }
    }
}

/// Result of the splash crate.
pub type Result<T> = std::result::Result<T, SplashError>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_errors_name_the_file_once() {
        let inner = SplashError::Invalid("bad".into());
        let e = inner.in_file(std::path::Path::new("/x/t.h5"));
        let e = e.in_file(std::path::Path::new("/x/t.h5"));
        assert_eq!(e.to_string(), "/x/t.h5: invalid splash data: bad");
        let io = SplashError::from(std::io::Error::other("disk full"));
        assert_eq!(io.to_string(), "disk full");
    }

    /// The errors that print an inner error in their message do not also
    /// return it as their `source()`: `aeolian` prints the chain (`{:#}`),
    /// which would repeat it (`/x: disk full: disk full`).
    #[test]
    fn an_inner_error_is_printed_once() {
        let e = SplashError::IoAt {
            path: "/x/cells".into(),
            error: std::io::Error::other("disk full"),
        };
        assert!(std::error::Error::source(&e).is_none());
        assert_eq!(e.to_string(), "/x/cells: disk full");
    }
}

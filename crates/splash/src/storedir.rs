//! Which directories a cell store may adopt, and which files in it are the
//! store's.
//!
//! A build adopts a directory only when it is absent, empty (but for files a
//! store writes: a killed build's `lock`, temporary and lock files of its
//! writes) or holds a store's `manifest.h5`; any other directory is refused
//! untouched ([`classify`]). When a build removes its store, it removes only
//! the files a store writes ([`is_store_file`]), then the directory if that
//! left it empty.

use std::path::Path;

use crate::error::{Result, SplashError};
use crate::store::{LOCK_NAME, MANIFEST_NAME};

/// What a directory given as a cell store is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum DirState {
    /// Nothing there yet.
    Absent,
    /// A directory without a manifest and without files of its own (empty,
    /// or what a build killed before its manifest left).
    Adoptable,
    /// A cell store (it holds `manifest.h5`).
    Store,
}

/// Names the cell files take: `cell_` and at least six digits, `.h5`.
fn is_cell_name(name: &str) -> bool {
    name.strip_prefix("cell_")
        .and_then(|n| n.strip_suffix(".h5"))
        .is_some_and(|d| d.len() >= 6 && d.bytes().all(|b| b.is_ascii_digit()))
}

/// Is `name` a file that a store writes: its manifest, its lock, a cell file,
/// or the hidden temporary file or lock of a manifest or cell being written?
pub(crate) fn is_store_file(name: &str) -> bool {
    let own = |n: &str| n == MANIFEST_NAME || is_cell_name(n);
    if name == LOCK_NAME || own(name) {
        return true;
    }
    let Some(hidden) = name.strip_prefix('.') else {
        return false;
    };
    if let Some(target) = hidden.strip_suffix(".lock") {
        return own(target);
    }
    // `.<name>.<random>.tmp`
    hidden
        .strip_suffix(".tmp")
        .and_then(|t| t.rsplit_once('.'))
        .is_some_and(|(target, _)| own(target))
}

/// A hidden lock or temporary file of another aeolian output written into
/// the directory (e.g. the table's lock when `--out` lies inside the cells
/// directory): not the user's, not the store's.
fn is_write_leftover(name: &str) -> bool {
    name.starts_with('.') && (name.ends_with(".lock") || name.ends_with(".tmp"))
}

/// At most this many of a directory's own entries are named in a refusal.
const NAMED_ENTRIES: usize = 4;

/// What `dir` is, or a refusal naming what it holds when a store may not
/// adopt it (it is not a directory, or it holds files of its own and no
/// manifest).
pub(crate) fn classify(dir: &Path) -> Result<DirState> {
    let io = |error| SplashError::IoAt {
        path: dir.to_path_buf(),
        error,
    };
    let meta = match std::fs::metadata(dir) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(DirState::Absent),
        Err(e) => return Err(io(e)),
    };
    if !meta.is_dir() {
        return Err(SplashError::ForeignDir {
            dir: dir.to_path_buf(),
            what: format!(
                "it is {}, not a directory",
                aeolian_core::input::describe(&meta)
            ),
        });
    }
    let mut manifest = false;
    let mut own: Vec<String> = vec![];
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let name = entry
            .map_err(io)?
            .file_name()
            .to_string_lossy()
            .into_owned();
        if name == MANIFEST_NAME {
            manifest = true;
        } else if !is_store_file(&name) && !is_write_leftover(&name) {
            own.push(name);
        }
    }
    if manifest {
        return Ok(DirState::Store);
    }
    if own.is_empty() {
        return Ok(DirState::Adoptable);
    }
    own.sort();
    let mut named = own
        .iter()
        .take(NAMED_ENTRIES)
        .cloned()
        .collect::<Vec<_>>()
        .join(", ");
    if own.len() > NAMED_ENTRIES {
        named.push_str(&format!(" and {} more", own.len() - NAMED_ENTRIES));
    }
    Err(SplashError::ForeignDir {
        dir: dir.to_path_buf(),
        what: format!(
            "it holds {} that {} not a cell store's ({named}) and no {MANIFEST_NAME}",
            match own.len() {
                1 => "1 entry".to_string(),
                n => format!("{n} entries"),
            },
            if own.len() == 1 { "is" } else { "are" }
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn store_files_are_recognised_by_name() {
        for name in [
            "lock",
            "manifest.h5",
            "cell_000012.h5",
            "cell_1234567.h5",
            ".cell_000012.h5.lock",
            ".cell_000012.h5.AbC123.tmp",
            ".manifest.h5.x1.tmp",
        ] {
            assert!(is_store_file(name), "{name}");
        }
        for name in [
            "thesis.tex",
            "cell_12.h5",
            "cell_00001x.h5",
            ".thesis.tex.lock",
            ".cell_000012.h5",
            "manifest.h5.bak",
            ".bashrc",
        ] {
            assert!(!is_store_file(name), "{name}");
        }
    }

    #[test]
    fn only_empty_directories_and_stores_are_adopted() {
        let root = tempfile::tempdir().unwrap();
        let d = root.path().join("d");
        assert_eq!(classify(&d).unwrap(), DirState::Absent);
        std::fs::create_dir(&d).unwrap();
        assert_eq!(classify(&d).unwrap(), DirState::Adoptable);
        std::fs::write(d.join(LOCK_NAME), "").unwrap();
        std::fs::write(d.join(".t.h5.lock"), "").unwrap();
        assert_eq!(classify(&d).unwrap(), DirState::Adoptable);
        std::fs::write(d.join("thesis.tex"), "mine").unwrap();
        let e = classify(&d).unwrap_err().to_string();
        assert!(
            e.contains("thesis.tex") && e.contains("not a cell store"),
            "{e}"
        );
        std::fs::write(d.join(MANIFEST_NAME), "").unwrap();
        assert_eq!(classify(&d).unwrap(), DirState::Store);
        let e = classify(&d.join("thesis.tex")).unwrap_err().to_string();
        assert!(e.contains("regular file, not a directory"), "{e}");
    }
}

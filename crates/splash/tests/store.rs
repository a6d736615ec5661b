//! The cell store touches only what it wrote (issue 23): a directory of
//! the user's files is never adopted, removing a store removes only the
//! store's files (and the directory if that empties it), a running writer is
//! named as running, and a damaged or foreign cell file is refused when the
//! store is opened, naming the file and the fix. Each case failed on main
//! 9e55760 (the build deleted the user's directory; a running build was
//! called "an earlier build"; a truncated cell passed until the merge).

mod common;

use std::path::Path;

use common::*;
use splash::{Axes, CellStore, ImpactRecord, Shard, SplashError};

const PER_CELL: usize = 3;

fn impact(axes: &Axes) -> impl Fn(usize, usize) -> splash::Result<ImpactRecord> + Sync + '_ {
    move |c, r| Ok(synthetic_impact(axes, 5, c, r))
}

/// A finished store of the small grid in `dir`.
fn finished(dir: &Path) {
    let axes = small_axes();
    let s = CellStore::open(dir, &axes, provenance("t0")).unwrap();
    s.fill(PER_CELL, impact(&axes), |_| {}).unwrap();
}

/// Every file below `dir` with its bytes.
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap_or_default(),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn a_directory_of_other_files_is_never_adopted() {
    let root = tempfile::tempdir().unwrap();
    let user = root.path().join("user");
    std::fs::create_dir(&user).unwrap();
    std::fs::write(user.join("thesis.tex"), "\\chapter{one}").unwrap();
    let before = snapshot(&user);
    let e = CellStore::open(&user, &small_axes(), provenance("t0")).unwrap_err();
    assert!(matches!(e, SplashError::ForeignDir { .. }), "{e:?}");
    let msg = e.to_string();
    assert!(
        msg.contains("thesis.tex") && msg.contains("not a cell store") && !msg.contains("--resume"),
        "{msg}"
    );
    assert_eq!(snapshot(&user), before, "the refusal changed the directory");
    // a file is not a directory to adopt either
    let e = CellStore::open(&user.join("thesis.tex"), &small_axes(), provenance("t0"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("regular file, not a directory"), "{e}");
}

#[test]
fn an_empty_directory_is_adopted_and_removed_only_when_empty() {
    let root = tempfile::tempdir().unwrap();
    let d = root.path().join("cells");
    std::fs::create_dir(&d).unwrap();
    finished(&d);
    let s = CellStore::open(&d, &small_axes(), provenance("t0")).unwrap();
    assert!(s.resumed() && s.pending().is_empty());
    assert!(s.remove().unwrap(), "an emptied store directory stays");
    assert!(!d.exists());

    // a file the user put into a store survives its removal, and so does
    // the directory
    finished(&d);
    std::fs::write(d.join("notes.txt"), "mine").unwrap();
    let s = CellStore::open(&d, &small_axes(), provenance("t0")).unwrap();
    assert!(!s.remove().unwrap());
    assert_eq!(snapshot(&d), vec![("notes.txt".into(), b"mine".to_vec())]);
}

#[test]
fn a_running_writer_is_named_as_running() {
    let root = tempfile::tempdir().unwrap();
    let d = root.path().join("cells");
    let _first = CellStore::open(&d, &small_axes(), provenance("t0")).unwrap();
    let e = CellStore::open(&d, &small_axes(), provenance("t0")).unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, SplashError::StoreBusy { .. }), "{e:?}");
    assert!(
        msg.contains("running now")
            && msg.contains(&format!("process {}", std::process::id()))
            && !msg.contains("--resume"),
        "{msg}"
    );
}

#[test]
fn damaged_and_foreign_cells_are_refused_when_the_store_opens() {
    let root = tempfile::tempdir().unwrap();
    let d = root.path().join("cells");
    finished(&d);
    // cell 2 truncated (a full disk, a copy cut short), cell 5 from another seed
    let cell2 = d.join("cell_000002.h5");
    let bytes = std::fs::read(&cell2).unwrap();
    std::fs::write(&cell2, &bytes[..bytes.len() / 3]).unwrap();
    let alien = root.path().join("alien");
    let axes = small_axes();
    let mut other = provenance("t0");
    other.seed = 99;
    let s = CellStore::open(&alien, &axes, other).unwrap();
    s.fill(PER_CELL, impact(&axes), |_| {}).unwrap();
    std::fs::copy(alien.join("cell_000005.h5"), d.join("cell_000005.h5")).unwrap();
    for e in [
        CellStore::open(&d, &axes, provenance("t0")).unwrap_err(),
        splash::status(std::slice::from_ref(&d)).unwrap_err(),
        splash::merge(std::slice::from_ref(&d)).unwrap_err(),
    ] {
        let msg = e.to_string();
        assert!(matches!(e, SplashError::BadCells { count: 2, .. }), "{e:?}");
        for want in [
            "cell_000002.h5",
            "cell_000005.h5, cell 5 (V = ",
            "(of another build: seed: 11 vs 99)",
            "delete them",
            "--resume",
        ] {
            assert!(msg.contains(want), "{want} missing: {msg}");
        }
    }
    // deleted as told, the store resumes and rebuilds exactly those cells
    std::fs::remove_file(&cell2).unwrap();
    std::fs::remove_file(d.join("cell_000005.h5")).unwrap();
    let s = CellStore::open_shard(&d, &axes, provenance("t0"), Shard::WHOLE).unwrap();
    assert_eq!(s.pending(), vec![2, 5]);
}

//! Sharded builds: any split of the grid, finished in any order, merges into
//! the bytes of the one-machine build; missing and foreign cells are refused
//! by name; a store has one writer at a time. (The same with the DEM, and in
//! a real Slurm, is tested at the binary: tests/table_cli.rs, tests/slurm.rs.)

mod common;

use std::path::{Path, PathBuf};

use common::*;
use splash::{Axes, CellStore, ImpactRecord, Shard, SplashError};

const PER_CELL: usize = 4;
const SEED: u64 = 3;

fn impact(axes: &Axes) -> impl Fn(usize, usize) -> splash::Result<ImpactRecord> + Sync + '_ {
    move |c, r| Ok(synthetic_impact(axes, SEED, c, r))
}

/// Build shard `shard` into `dir` (provenance `prov`).
fn build_shard(dir: &Path, axes: &Axes, prov: &aeolian_core::output::Provenance, shard: Shard) {
    let s = CellStore::open_shard(dir, axes, prov.clone(), shard).unwrap();
    s.fill(PER_CELL, impact(axes), |_| {}).unwrap();
}

fn serial_bytes(root: &Path, axes: &Axes) -> Vec<u8> {
    let s = CellStore::open(&root.join("serial.cells"), axes, provenance("t0")).unwrap();
    s.fill(PER_CELL, impact(axes), |_| {}).unwrap();
    let p = root.join("serial.h5");
    s.assemble().unwrap().write_hdf5(&p).unwrap();
    std::fs::read(p).unwrap()
}

fn stores(root: &Path, n: usize) -> Vec<PathBuf> {
    (0..n).map(|k| root.join(format!("n{n}-k{k}"))).collect()
}

#[test]
fn any_split_in_any_order_merges_to_the_serial_bytes() {
    let root = tempfile::tempdir().unwrap();
    let axes = small_axes(); // 18 cells
    let serial = serial_bytes(root.path(), &axes);
    // finishing orders: in order, reversed, and interleaved
    for (n, order) in [
        (1, vec![0]),
        (3, vec![2, 0, 1]),
        (4, vec![3, 1, 0, 2]),
        (7, (0..7).rev().collect()),
    ] {
        let dirs = stores(root.path(), n);
        for &k in &order {
            build_shard(
                &dirs[k],
                &axes,
                &provenance("t0"),
                Shard::new(k, n).unwrap(),
            );
        }
        // the stores can be given in any order too
        let mut given = dirs.clone();
        given.reverse();
        let out = root.path().join(format!("merged-{n}.h5"));
        splash::merge(&given).unwrap().write_hdf5(&out).unwrap();
        assert_eq!(
            std::fs::read(&out).unwrap(),
            serial,
            "N = {n}, order {order:?}: merged bytes differ from the serial build"
        );
    }
    // overlapping stores (every shard of N = 3 and of N = 4) agree cell by cell
    let mut both = stores(root.path(), 3);
    both.extend(stores(root.path(), 4));
    let out = root.path().join("merged-3+4.h5");
    splash::merge(&both).unwrap().write_hdf5(&out).unwrap();
    assert_eq!(std::fs::read(&out).unwrap(), serial);
}

#[test]
fn a_missing_cell_is_refused_by_name() {
    let root = tempfile::tempdir().unwrap();
    let axes = small_axes();
    let dirs = stores(root.path(), 4);
    for (k, d) in dirs.iter().enumerate().take(3) {
        build_shard(d, &axes, &provenance("t0"), Shard::new(k, 4).unwrap());
    }
    // shard 3/4 (cells 3, 7, 11, 15) was never run; and cell 5 of shard 1 was lost
    std::fs::remove_file(dirs[1].join("cell_000005.h5")).unwrap();
    let e = splash::merge(&dirs[..3]).unwrap_err();
    assert!(
        matches!(e, SplashError::MissingCells { missing: 5, .. }),
        "{e:?}"
    );
    let msg = e.to_string();
    let (v, a, t) = axes.node(5);
    assert!(
        msg.contains(&format!(
            "cell 5 (V = {v} sqrt(gD), alpha = {a} deg, tau* = {t})"
        )),
        "{msg}"
    );
    assert!(msg.contains("cell 3 ") && msg.contains("cell 15 "), "{msg}");
    assert!(msg.contains("shard 3/4 (no store given)"), "{msg}");
    assert!(msg.contains("shard 1/4 (store "), "{msg}");

    let st = splash::status(&dirs[..3]).unwrap();
    assert_eq!(st.missing, vec![3, 5, 7, 11, 15]);
    assert_eq!(st.done(), axes.len() - 5);
    assert_eq!((st.stores[1].cells, st.stores[1].done), (5, 4));
}

#[test]
fn a_store_of_another_build_is_refused_naming_its_cells_and_the_keys() {
    let root = tempfile::tempdir().unwrap();
    let axes = small_axes();
    let dirs = stores(root.path(), 2);
    build_shard(
        &dirs[0],
        &axes,
        &provenance("t0"),
        Shard::new(0, 2).unwrap(),
    );
    let mut other = provenance("t0");
    other.seed = 12;
    other.config_toml = "[table]\nrealizations = 5\n".into();
    build_shard(&dirs[1], &axes, &other, Shard::new(1, 2).unwrap());
    let e = splash::merge(&dirs).unwrap_err();
    assert!(matches!(e, SplashError::ForeignStore { .. }), "{e:?}");
    let msg = e.to_string();
    for want in [
        "table.realizations: 3 vs 5",
        "seed: 11 vs 12",
        "cell 1 (V = ",
    ] {
        assert!(msg.contains(want), "`{want}` missing: {msg}");
    }
}

#[test]
fn a_foreign_cell_file_is_refused_by_name() {
    let root = tempfile::tempdir().unwrap();
    let axes = small_axes();
    let dirs = stores(root.path(), 2);
    for (k, d) in dirs.iter().enumerate() {
        build_shard(d, &axes, &provenance("t0"), Shard::new(k, 2).unwrap());
    }
    // cell 4 replaced by the same cell of a build with another seed
    let mut other = provenance("t0");
    other.seed = 99;
    let alien = root.path().join("alien");
    build_shard(&alien, &axes, &other, Shard::WHOLE);
    std::fs::copy(alien.join("cell_000004.h5"), dirs[0].join("cell_000004.h5")).unwrap();
    // refused when the store is opened, before any cell is merged
    let e = splash::merge(&dirs).unwrap_err();
    assert!(matches!(e, SplashError::BadCells { count: 1, .. }), "{e:?}");
    let msg = e.to_string();
    assert!(
        msg.contains("cell 4 (V = ") && msg.contains("seed: 11 vs 99"),
        "{msg}"
    );
    assert!(msg.contains("cell_000004.h5"), "{msg}");
}

#[test]
fn a_second_writer_is_refused_and_a_merge_waits_for_the_writer() {
    let root = tempfile::tempdir().unwrap();
    let axes = small_axes();
    let dir = root.path().join("store");
    let first = CellStore::open_shard(&dir, &axes, provenance("t0"), Shard::WHOLE).unwrap();
    let e = CellStore::open_shard(&dir, &axes, provenance("t0"), Shard::WHOLE).unwrap_err();
    assert!(matches!(e, SplashError::StoreBusy { .. }), "{e:?}");
    assert!(e.to_string().contains("in use by another build"), "{e}");
    first.fill(PER_CELL, impact(&axes), |_| {}).unwrap();
    let e = splash::merge(std::slice::from_ref(&dir)).unwrap_err();
    assert!(matches!(e, SplashError::StoreBusy { .. }), "{e:?}");
    // progress can be read while the build runs
    assert_eq!(
        splash::status(std::slice::from_ref(&dir)).unwrap().done(),
        axes.len()
    );
    drop(first);
    let again = CellStore::open_shard(&dir, &axes, provenance("t1"), Shard::WHOLE).unwrap();
    assert!(again.resumed() && again.pending().is_empty());
    drop(again);
    assert_eq!(splash::merge(&[dir]).unwrap().axes(), &axes);
}

#[test]
fn resuming_a_store_as_another_shard_is_refused() {
    let root = tempfile::tempdir().unwrap();
    let axes = small_axes();
    let dir = root.path().join("s");
    drop(CellStore::open_shard(&dir, &axes, provenance("t0"), Shard::new(1, 3).unwrap()).unwrap());
    let e = CellStore::open_shard(&dir, &axes, provenance("t0"), Shard::new(1, 4).unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.contains("shard: 1/3 vs 1/4"), "{e}");
}

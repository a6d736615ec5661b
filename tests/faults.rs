//! Fault injection for table builds and runs (issue 23): a truncated or
//! foreign cell file, an output in a directory that cannot be written. Each
//! leaves every earlier result intact, and the next command either resumes
//! or says exactly what to delete. (Kill -9 and resume: tests/table_cli.rs.)
//! On main 9e55760 a truncated cell counted as done in `table status`, and
//! `--resume` simulated every pending cell before failing on it with a bare
//! HDF5 error.

mod common;

use std::path::Path;
use std::time::{Duration, Instant};

use common::*;

/// Shard 0/2 of the tiny build in `dir` (its store `t.h5.shard-0-of-2.cells`,
/// cells 0, 2, 4, 6), with `extra` arguments.
fn shard(dir: &Path, extra: &[&str]) -> std::process::Output {
    let config = table_test();
    let args = [
        "table", "--config", &config, "--out", "t.h5", "--shard", "0/2",
    ];
    run_in(dir, &[&args[..], extra].concat())
}

#[test]
fn a_truncated_or_foreign_cell_is_named_before_any_work() {
    let sandbox = tempfile::tempdir().unwrap();
    let s = sandbox.path();
    ok(&shard(s, &[]), "shard 0/2");
    let store = s.join("t.h5.shard-0-of-2.cells");
    // cell 2 cut short (a full disk, an interrupted copy); cell 4 from a
    // build with another seed; cell 6 deleted: pending
    let c2 = store.join("cell_000002.h5");
    let bytes = std::fs::read(&c2).unwrap();
    std::fs::write(&c2, &bytes[..bytes.len() / 2]).unwrap();
    let config = table_test();
    ok(
        &run_in(
            s,
            &[
                "table", "--config", &config, "--out", "o.h5", "--shard", "0/2", "--set", "seed=8",
            ],
        ),
        "a shard of another seed",
    );
    std::fs::copy(
        s.join("o.h5.shard-0-of-2.cells/cell_000004.h5"),
        store.join("cell_000004.h5"),
    )
    .unwrap();
    std::fs::remove_file(store.join("cell_000006.h5")).unwrap();
    // (the lock records who held it last: not a result)
    let results = || {
        let mut s = snapshot(&store);
        s.remove(Path::new("lock"));
        s
    };
    let before = results();
    let st = store.to_str().unwrap();
    let needles = [
        "cell_000002.h5",
        "cell_000004.h5",
        "of another build: seed: 7 vs 8",
        "delete them",
        "--resume",
    ];
    refused(&run_in(s, &["table", "status", st]), "status", &needles);
    let t = Instant::now();
    refused(&shard(s, &["--resume"]), "resume", &needles);
    assert!(
        t.elapsed() < Duration::from_secs(10),
        "refused only after {:?}",
        t.elapsed()
    );
    assert!(results() == before, "a refusal changed the store");
    // deleted as told, the build resumes, simulating exactly those cells
    std::fs::remove_file(&c2).unwrap();
    std::fs::remove_file(store.join("cell_000004.h5")).unwrap();
    let text = ok(&shard(s, &["--resume", "--json"]), "resume after deleting");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["resumed_cells"], 1, "{v}");
}

#[test]
fn an_output_in_a_directory_that_cannot_be_written_is_refused_first() {
    // /proc is read-only even for root; a read-only mount behaves the same
    let sandbox = tempfile::tempdir().unwrap();
    let s = sandbox.path();
    let config = table_test();
    for args in [
        &[
            "table",
            "--config",
            &config,
            "--out",
            "/proc/aeolian-test/t.h5",
        ][..],
        &[
            "run",
            "--out",
            "/proc/aeolian-test/run",
            "--set",
            "steady.splash=\"synthetic\"",
        ],
        &hop_with(&["--out", "/proc/x.csv"]),
    ] {
        let t = Instant::now();
        refused(
            &run_in(s, args),
            &format!("{args:?}"),
            &["/proc", "cannot write into"],
        );
        assert!(
            t.elapsed() < Duration::from_secs(10),
            "{args:?}: {:?}",
            t.elapsed()
        );
    }
    assert!(snapshot(s).is_empty());
}

//! A command never rewrites what it reads (issue 23, finding 4, and the
//! related item of issue 22): `table fit` writes a new file (`--out`) or
//! rewrites its table only with `--in-place`, and `--table` has no default
//! (it was the shipped data/splash_table.h5); `table slurm --job-dir .`
//! leaves the user's own config.toml; `table merge` refuses an --out inside
//! an input store and a store given twice; an --out that is the --config
//! file is refused. Each case failed on main 9e55760.

mod common;

use common::*;

#[test]
fn table_fit_rewrites_its_table_only_in_place() {
    let sandbox = tempfile::tempdir().unwrap();
    let s = sandbox.path();
    std::fs::copy(shipped_table(), s.join("copy.h5")).unwrap();
    let before = snapshot(s);
    refused(
        &run_in(s, &["table", "fit", "--table", "copy.h5"]),
        "fit without --out",
        &["--out FILE", "--in-place"],
    );
    refused(
        &run_in(
            s,
            &["table", "fit", "--table", "copy.h5", "--out", "./copy.h5"],
        ),
        "fit --out = --table",
        &["is the --table file", "--in-place"],
    );
    let o = run_in(s, &["table", "fit"]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "--table is required: {}",
        stderr(&o)
    );
    assert_eq!(snapshot(s), before, "the table was rewritten");

    ok(
        &run_in(
            s,
            &["table", "fit", "--table", "copy.h5", "--out", "fitted.h5"],
        ),
        "fit --out",
    );
    assert_eq!(
        std::fs::read(s.join("copy.h5")).unwrap(),
        std::fs::read(shipped_table()).unwrap()
    );
    let fitted = splash::SplashFit::read_hdf5(&s.join("fitted.h5")).unwrap();
    assert!(fitted.is_some(), "no fit in the new file");
    ok(
        &run_in(s, &["table", "fit", "--table", "copy.h5", "--in-place"]),
        "fit --in-place",
    );
    assert!(
        splash::SplashFit::read_hdf5(&s.join("copy.h5"))
            .unwrap()
            .is_some()
    );
}

#[test]
fn slurm_leaves_the_users_config_toml() {
    let sandbox = tempfile::tempdir().unwrap();
    let s = sandbox.path();
    std::fs::write(s.join("config.toml"), "# my own settings\nseed = 3\n").unwrap();
    let before = snapshot(s);
    refused(
        &run_in(s, &["table", "slurm", "--shards", "2", "--job-dir", "."]),
        "slurm --job-dir .",
        &["config.toml", "not written by `aeolian table slurm`"],
    );
    assert_eq!(snapshot(s), before);
    // a job directory of its own is rewritten as often as asked
    for _ in 0..2 {
        ok(
            &run_in(s, &["table", "slurm", "--shards", "2", "--job-dir", "job"]),
            "slurm --job-dir job",
        );
    }
    let o = run_in(
        s,
        &[
            "table",
            "slurm",
            "--shards",
            "2",
            "--job-dir",
            "j2",
            "--aeolian",
            "/nonexistent",
        ],
    );
    refused(&o, "--aeolian /nonexistent", &["--aeolian", "/nonexistent"]);
    assert!(!s.join("j2").exists());
}

#[test]
fn a_merge_never_writes_into_its_stores() {
    let sandbox = tempfile::tempdir().unwrap();
    let s = sandbox.path();
    let config = table_test();
    for k in 0..2 {
        let shard = format!("{k}/2");
        let args = [
            "table", "--config", &config, "--out", "t.h5", "--shard", &shard,
        ];
        ok(&run_in(s, &args), "a shard");
    }
    let (s0, s1) = ("t.h5.shard-0-of-2.cells", "t.h5.shard-1-of-2.cells");
    let before = snapshot(s);
    let manifest = format!("{s0}/manifest.h5");
    refused(
        &run_in(s, &["table", "merge", "--out", &manifest, s0, s1]),
        "merge into a store",
        &["inside the input cell store", s0],
    );
    let again = format!("./{s0}/");
    refused(
        &run_in(s, &["table", "merge", "--out", "m.h5", s0, s1, &again]),
        "a store twice",
        &["given twice", s0],
    );
    assert_eq!(snapshot(s), before);
    ok(
        &run_in(s, &["table", "merge", "--out", "m.h5", s0, s1]),
        "merge",
    );
}

#[test]
fn an_output_that_is_the_config_is_refused() {
    let sandbox = tempfile::tempdir().unwrap();
    let s = sandbox.path();
    std::fs::write(s.join("c.toml"), "seed = 3\n").unwrap();
    let before = snapshot(s);
    let o = run_in(s, &hop_with(&["--config", "c.toml", "--out", "./c.toml"]));
    refused(
        &o,
        "--out = --config",
        &["c.toml", "--config", "refusing to overwrite an input"],
    );
    assert_eq!(snapshot(s), before);
}

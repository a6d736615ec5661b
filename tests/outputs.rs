//! Outputs replace only regular files, and only those named as outputs
//! (issue 23, finding 2). On main 9e55760 the finished file was renamed
//! over whatever the path was: a symbolic link (the link went, its target
//! stayed stale), a FIFO, a device (`--out /dev/null` as root would have
//! replaced the system's /dev/null).

mod common;

use std::path::Path;

use common::*;

/// `hop --out PATH` (one short trajectory) in `cwd`.
fn hop_out(cwd: &Path, out: &Path) -> std::process::Output {
    let out = out.to_str().unwrap();
    run_in(cwd, &[&HOP[..], &["--out", out]].concat())
}

const SYNTHETIC: [&str; 6] = [
    "--set",
    "steady.splash=\"synthetic\"",
    "--set",
    "steady.samples=200",
    "--set",
    "steady.u_stars=[0.4]",
];

#[test]
fn links_fifos_and_devices_as_outputs_are_refused_untouched() {
    let sandbox = tempfile::tempdir().unwrap();
    let s = sandbox.path();
    std::fs::write(s.join("target.csv"), "mine").unwrap();
    std::os::unix::fs::symlink(s.join("target.csv"), s.join("link.csv")).unwrap();
    std::os::unix::fs::symlink(s.join("nowhere.csv"), s.join("dangling.csv")).unwrap();
    mkfifo(&s.join("fifo.csv"));
    let before = snapshot(s);
    for (name, kind) in [
        ("link.csv", "a symbolic link"),
        ("dangling.csv", "a symbolic link"),
        ("fifo.csv", "a FIFO"),
    ] {
        refused(
            &hop_out(s, &s.join(name)),
            name,
            &[name, kind, "refusing to replace it"],
        );
    }
    assert_eq!(snapshot(s), before);
    // (a device: `--out /dev/null` is refused by the same check, see
    // aeolian_core::output's unit tests; not run here, where a regression
    // would replace the machine's /dev/null)
}

#[test]
fn a_table_build_to_a_link_is_refused_before_any_cell() {
    let sandbox = tempfile::tempdir().unwrap();
    let s = sandbox.path();
    std::fs::write(s.join("old.h5"), "mine").unwrap();
    std::os::unix::fs::symlink(s.join("old.h5"), s.join("t.h5")).unwrap();
    let before = snapshot(s);
    let o = run_in(s, &["table", "--config", &table_test(), "--out", "t.h5"]);
    refused(&o, "table --out LINK", &["t.h5", "a symbolic link"]);
    assert_eq!(
        snapshot(s),
        before,
        "a cell store was started, or the link replaced"
    );
}

#[test]
fn files_of_a_run_directory_that_are_not_regular_are_refused() {
    let sandbox = tempfile::tempdir().unwrap();
    let s = sandbox.path();
    let out = s.join("out");
    std::fs::create_dir(&out).unwrap();
    std::fs::write(s.join("mine.h5"), "mine").unwrap();
    std::os::unix::fs::symlink(s.join("mine.h5"), out.join("run.h5")).unwrap();
    mkfifo(&out.join("profiles.svg"));
    let before = snapshot(s);
    let o = run_in(s, &[&["run", "--out", "out"][..], &SYNTHETIC].concat());
    refused(
        &o,
        "run --out DIR with a link and a FIFO",
        &["run.h5", "a symbolic link"],
    );
    assert_eq!(snapshot(s), before);
}

/// Expect a refusal within a few seconds (before the work, not after it).
fn refused_early(cwd: &Path, args: &[&str], needles: &[&str]) -> String {
    let t = std::time::Instant::now();
    let err = refused(&run_in(cwd, args), &format!("{args:?}"), needles);
    assert!(
        t.elapsed() < std::time::Duration::from_secs(20),
        "{args:?}: refused only after {:?}",
        t.elapsed()
    );
    err
}

#[test]
fn every_output_path_is_checked_before_the_work() {
    // finding 6: run wrote run.h5, then failed on a plot path that is a
    // directory; run, shields, impact and seed-figures without --out, where
    // `out` is a file, did the work, then failed naming no path; a table
    // whose --cells-dir is its --out failed after the whole build
    let sandbox = tempfile::tempdir().unwrap();
    let s = sandbox.path();
    std::fs::create_dir_all(s.join("r/profiles.svg")).unwrap();
    let before = snapshot(s);
    refused_early(
        s,
        &[&["run", "--out", "r"][..], &SYNTHETIC].concat(),
        &["r/profiles.svg", "existing directory"],
    );
    assert_eq!(snapshot(s), before, "run.h5 was written before the refusal");

    std::fs::write(s.join("out"), "a file where out/ would go").unwrap();
    let before = snapshot(s);
    for args in [
        &[&["run"][..], &SYNTHETIC].concat(),
        &[&["shields"][..], &SYNTHETIC].concat(),
        &[
            "impact", "--speed", "20", "--angle", "15", "--trace", "0.01",
        ][..],
        &["seed-figures", "--quick"][..],
        &["bed"][..],
    ] {
        refused_early(
            s,
            args,
            &[
                "default output",
                "--out",
                "out exists and is not a directory",
            ],
        );
    }
    let config = table_test();
    refused_early(
        s,
        &[
            "table",
            "--config",
            &config,
            "--out",
            "d/t.h5",
            "--cells-dir",
            "d/t.h5",
        ],
        &["d/t.h5", "same path"],
    );
    assert_eq!(snapshot(s), before);
}

#[test]
fn a_refused_command_leaves_no_directory_behind() {
    // finding 9: the --out directories were made before the refusal
    let sandbox = tempfile::tempdir().unwrap();
    let s = sandbox.path();
    for args in [
        &[
            "impact",
            "--speed",
            "0",
            "--angle",
            "15",
            "--trace",
            "0.1",
            "--out",
            "nd/sub/x.h5",
        ][..],
        &[
            "hop",
            "--u-star=nan",
            "--speed=1",
            "--angle=40",
            "--out",
            "nd/sub/x.csv",
        ],
        &["run", "--set", "steady.samples=-1", "--out", "nd/sub/run"],
        &["bed", "--set", "dem.bed.width=-1", "--out", "nd/sub/bed.h5"],
    ] {
        refused_early(s, args, &[]);
        let left: Vec<_> = snapshot(s).into_keys().collect();
        assert!(left.is_empty(), "{args:?} left {left:?}");
    }
}

#[test]
fn impact_out_without_a_trace_is_refused() {
    // finding 8: nothing was written and nothing was said
    let sandbox = tempfile::tempdir().unwrap();
    refused_early(
        sandbox.path(),
        &["impact", "--speed", "20", "--angle", "15", "--out", "x.h5"],
        &["--out x.h5", "only with --trace"],
    );
    assert!(snapshot(sandbox.path()).is_empty());
}

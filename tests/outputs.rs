//! Outputs replace only regular files, and only those named as outputs
//! (issue 23, finding 2). On main 9e55760 the finished file was renamed
//! over whatever the path was: a symbolic link (the link went, its target
//! stayed stale), a FIFO, a device (`--out /dev/null` as root would have
//! replaced the system's /dev/null).

mod common;

use std::path::Path;

use common::*;

const HOP: [&str; 7] = ["hop", "--u-star", "0.4", "--speed", "1", "--angle", "40"];

/// `hop --out PATH` (one short trajectory) in `cwd`.
fn hop_out(cwd: &Path, out: &Path) -> std::process::Output {
    let out = out.to_str().unwrap();
    run_in(cwd, &[&HOP[..], &["--out", out]].concat())
}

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
    let o = run_in(
        s,
        &[
            "run",
            "--out",
            "out",
            "--set",
            "steady.splash=\"synthetic\"",
            "--set",
            "steady.samples=200",
            "--set",
            "steady.u_stars=[0.4]",
        ],
    );
    refused(
        &o,
        "run --out DIR with a link and a FIFO",
        &["run.h5", "a symbolic link"],
    );
    assert_eq!(snapshot(s), before);
}

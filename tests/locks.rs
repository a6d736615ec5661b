//! One lock per output set (issue 23, finding 3): a run directory, a table
//! (whatever its cell directory), a Slurm job directory. A second writer is
//! refused while the first holds it, naming the first. On main 9e55760 two
//! `aeolian run --out DIR` at once both exited 0 (the later one replacing
//! the other's files), and so did two table builds to one --out with
//! different --cells-dir.

mod common;

use std::process::Child;

use common::*;

/// The second writer `o` was refused naming `first`, unless `first` had
/// already ended (then there was nothing to refuse).
fn refused_by(o: &std::process::Output, first: &mut Child, what: &str) {
    if first.try_wait().unwrap().is_some() && o.status.success() {
        eprintln!("{what}: the first writer ended before the second started");
        return;
    }
    refused(
        o,
        what,
        &[
            "being written by another process",
            &format!("process {}", first.id()),
        ],
    );
}

#[test]
fn a_second_run_into_one_directory_is_refused_naming_the_first() {
    let sandbox = tempfile::tempdir().unwrap();
    let s = sandbox.path();
    let args = [
        "run",
        "--out",
        "o/out",
        "--set",
        "steady.splash=\"synthetic\"",
        "--set",
        "steady.samples=800",
    ];
    let mut first = start(s, &args, &s.join("o/out/.aeolian.lock"));
    let second = run_in(s, &args);
    refused_by(&second, &mut first, "a second run into o/out");
    assert!(first.wait().unwrap().success());
    assert!(!s.join("o/out/.aeolian.lock").exists(), "the lock stayed");
}

#[test]
fn a_second_table_build_to_one_out_is_refused_whatever_its_cells_dir() {
    let sandbox = tempfile::tempdir().unwrap();
    let s = sandbox.path();
    let config = table_test();
    let build = |cells: &'static str| {
        vec![
            "table",
            "--config",
            &*config,
            "--out",
            "t.h5",
            "--cells-dir",
            cells,
        ]
    };
    let mut first = start(s, &build("a.cells"), &s.join("a.cells/manifest.h5"));
    let second = run_in(s, &build("b.cells"));
    refused_by(&second, &mut first, "a second build of t.h5");
    assert!(
        !s.join("b.cells").exists(),
        "the second build started a store"
    );
    first.kill().ok();
    first.wait().unwrap();
}

#[test]
fn a_slurm_job_directory_has_one_writer() {
    let sandbox = tempfile::tempdir().unwrap();
    let job = sandbox.path().join("job");
    std::fs::create_dir(&job).unwrap();
    // this test holds the job directory's lock, as a running writer would
    let lock = std::fs::File::create(job.join(aeolian_core::lock::DIR_LOCK_NAME)).unwrap();
    let _held = aeolian_core::lock::try_exclusive(lock).unwrap().unwrap();
    let o = aeolian()
        .args(["table", "slurm", "--shards", "2", "--out"])
        .arg(sandbox.path().join("t.h5"))
        .arg("--job-dir")
        .arg(&job)
        .output()
        .unwrap();
    refused(
        &o,
        "table slurm into a held job directory",
        &[
            "job",
            "being written by another process",
            &format!("process {}", std::process::id()),
        ],
    );
    let left: Vec<_> = snapshot(&job).into_keys().collect();
    assert_eq!(
        left,
        vec![std::path::PathBuf::from(aeolian_core::lock::DIR_LOCK_NAME)]
    );
}

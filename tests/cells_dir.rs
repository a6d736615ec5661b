//! `aeolian table --cells-dir` touches only what its store wrote (issue 23,
//! finding 1). On main 9e55760 a build removed its cell directory
//! recursively: `--cells-dir DIR --out DIR/t.h5` deleted the new table,
//! `--cells-dir .` the working directory, and a directory of the user's
//! files was called "an earlier build: pass --resume", advice that deleted
//! it. A running build was called an earlier one too.

mod common;

use common::*;

#[test]
fn a_build_into_a_fresh_directory_keeps_the_table_written_there() {
    let sandbox = tempfile::tempdir().unwrap();
    let dir = sandbox.path().join("DIR");
    std::fs::create_dir(&dir).unwrap();
    let out = dir.join("t.h5");
    let o = aeolian()
        .args(["table", "--config", &table_test(), "--resume", "--out"])
        .arg(&out)
        .arg("--cells-dir")
        .arg(&dir)
        .output()
        .unwrap();
    let text = ok(&o, "table into its own cell directory");
    assert!(
        text.contains("is kept for the other files it holds"),
        "{text}"
    );
    let left: Vec<_> = snapshot(&dir).into_keys().collect();
    assert_eq!(left, vec![std::path::PathBuf::from("t.h5")], "{left:?}");
    splash::SplashTable::read_hdf5(&out).expect("the table is there and whole");
}

#[test]
fn a_directory_of_the_users_files_is_refused_untouched() {
    let sandbox = tempfile::tempdir().unwrap();
    let user = sandbox.path().join("user");
    std::fs::create_dir(&user).unwrap();
    std::fs::write(user.join("thesis.tex"), "\\chapter{one}").unwrap();
    let before = snapshot(sandbox.path());
    let config = table_test();
    for resume in [false, true] {
        let mut args = vec!["table", "--config", &config, "--out", "t.h5"];
        args.extend(["--cells-dir", "user"]);
        if resume {
            args.push("--resume");
        }
        let err = refused(
            &run_in(sandbox.path(), &args),
            "a user's directory as --cells-dir",
            &[
                "user",
                "not a cell store",
                "thesis.tex",
                "nothing in it was touched",
            ],
        );
        assert!(!err.contains("pass --resume"), "{err}");
        assert_eq!(snapshot(sandbox.path()), before, "resume {resume}");
    }
}

#[test]
fn the_working_directory_as_cells_dir_is_refused_untouched() {
    let sandbox = tempfile::tempdir().unwrap();
    std::fs::write(sandbox.path().join("notes.md"), "mine").unwrap();
    std::fs::create_dir(sandbox.path().join("src")).unwrap();
    std::fs::write(sandbox.path().join("src/main.rs"), "fn main() {}").unwrap();
    let before = snapshot(sandbox.path());
    let config = table_test();
    let args = [
        "table",
        "--config",
        &config,
        "--out",
        "t.h5",
        "--cells-dir",
        ".",
        "--resume",
    ];
    let o = run_in(sandbox.path(), &args);
    refused(
        &o,
        "--cells-dir .",
        &["cell directory .", "notes.md", "src"],
    );
    assert_eq!(snapshot(sandbox.path()), before);
}

#[test]
fn a_running_build_is_named_not_called_an_earlier_one() {
    let sandbox = tempfile::tempdir().unwrap();
    let out = sandbox.path().join("t.h5");
    let cells = sandbox.path().join("t.h5.cells");
    let config = table_test();
    let out = out.to_str().unwrap();
    let mut first = start(
        sandbox.path(),
        &["table", "--config", &config, "--out", out],
        &cells.join("manifest.h5"),
    );
    for extra in [&[][..], &["--resume"]] {
        let o = aeolian()
            .args(["table", "--config", &table_test(), "--out"])
            .arg(out)
            .args(extra)
            .output()
            .unwrap();
        let done = first.try_wait().unwrap().is_some();
        if done {
            break; // the first build ended: nothing to refuse any more
        }
        let err = refused(
            &o,
            "a second build while the first runs",
            &[&format!("process {}", first.id())],
        );
        assert!(!err.contains("pass --resume"), "{extra:?}: {err}");
    }
    first.kill().ok();
    first.wait().unwrap();
}

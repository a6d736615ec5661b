//! Bad input and faults, as a new user would try them (issue 10): every one
//! is refused with exit code 1 (never a panic, rc 101, or an abort, rc 134)
//! and a message that names the flag, field, file or dataset, before any
//! work starts. Each case failed on the main branch this issue was filed
//! against.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn aeolian(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aeolian"))
        .args(args)
        .output()
        .expect("run aeolian")
}

/// Run `args`, expect a refusal (rc 1) whose stderr contains every one of
/// `needles`; return stderr.
fn refused(args: &[&str], needles: &[&str]) -> String {
    let o = aeolian(args);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(
        o.status.code(),
        Some(1),
        "{args:?}: rc {:?}, stderr: {err}",
        o.status.code()
    );
    for n in needles {
        assert!(err.contains(n), "{args:?}: stderr lacks {n:?}: {err}");
    }
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    err
}

/// The shipped splash table.
fn shipped_table() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data/splash_table.h5")
}

/// A copy of the shipped table in `dir`, changed by `edit`.
fn tampered_table(dir: &Path, edit: impl FnOnce(&hdf5::File)) -> PathBuf {
    let p = dir.join("table.h5");
    std::fs::copy(shipped_table(), &p).unwrap();
    let f = hdf5::File::open_rw(&p).unwrap();
    edit(&f);
    f.close().unwrap();
    p
}

const SYNTHETIC: &str = "steady.splash=\"synthetic\"";

/// `aeolian run` on `table` is refused, naming the table and each of `needles`.
fn run_on_table_refused(table: &Path, needles: &[&str]) {
    let set = format!("steady.table=\"{}\"", table.display());
    let mut all = vec![table.to_str().unwrap()];
    all.extend_from_slice(needles);
    refused(&["run", "--set", &set], &all);
}

#[test]
fn numeric_flags_are_validated_like_config_keys() {
    // defect 1: NaN ran the whole study, then panicked; the rest were clamped
    let cases: [(&[&str], &str); 15] = [
        (&["shields", "--speeds", "nan"], "--speeds[0]"),
        (&["shields", "--speeds=-5"], "--speeds[0]"),
        (&["shields", "--speeds", "10,1e9"], "--speeds[1]"),
        (&["shields", "--angle", "nan"], "--angle"),
        (&["shields", "--angle=-30"], "--angle"),
        (&["shields", "--angle", "1e9"], "--angle"),
        (&["shields", "--frozen", "nan"], "--frozen[0]"),
        (
            &["hop", "--u-star", "nan", "--speed", "1", "--angle", "40"],
            "--u-star",
        ),
        (
            &[
                "hop",
                "--u-star=0.4",
                "--speed=1",
                "--angle=40",
                "--spin=inf",
            ],
            "--spin",
        ),
        // the ensemble's angles, 5 +- 15 deg, reach below the bed
        (
            &[
                "hop",
                "--u-star=0.4",
                "--speed=1",
                "--angle=5",
                "--ensemble=10",
            ],
            "--angle",
        ),
        // 1e300 rad/s ended in a step-size underflow that named neither flag nor range
        (
            &[
                "hop",
                "--u-star=0.4",
                "--speed=1",
                "--angle=40",
                "--spin=1e300",
            ],
            "--spin",
        ),
        (
            &[
                "hop",
                "--u-star=0.4",
                "--speed=1",
                "--angle=40",
                "--ensemble=0",
            ],
            "--ensemble",
        ),
        (&["impact", "--speed", "nan", "--angle", "10"], "--speed"),
        // more beds than impacts: the extra beds were silently never prepared
        (
            &["impact", "--speed", "20", "--angle", "10", "--beds", "4"],
            "--beds",
        ),
        (
            &[
                "impact",
                "--speed",
                "20",
                "--angle",
                "10",
                "--shields",
                "nan",
            ],
            "--shields",
        ),
    ];
    for (args, flag) in cases {
        let mut a = args.to_vec();
        a.extend(["--set", SYNTHETIC]);
        let t = Instant::now();
        refused(&a, &[flag, "allowed"]);
        // refused before the work, not after the study
        assert!(
            t.elapsed() < Duration::from_secs(20),
            "{args:?} took {:?}",
            t.elapsed()
        );
    }
}

#[test]
fn trace_intervals_that_meant_every_step_are_refused() {
    // defect 4: 0, -1 and NaN traced every step (132 MB for a 30-grain bed)
    for t in ["--trace=0", "--trace=-1", "--trace=nan"] {
        refused(
            &["impact", "--speed", "26", "--angle", "10", t],
            &["--trace", "> 0"],
        );
    }
}

#[test]
fn a_grain_faster_than_any_table_speed_is_refused() {
    // defect 7: 1e6 sqrt(gD) passed through the bed and reported "rebound 0.000"
    refused(
        &["impact", "--speed", "1e6", "--angle", "10"],
        &["--speed", "(0, 1000]"],
    );
}

#[test]
fn unbounded_allocations_are_refused_with_the_estimate() {
    // defect 3: the bed aborted (rc 134), the trace used 24 GB
    refused(
        &[
            "bed",
            "--set",
            "dem.dimension=3",
            "--set",
            "dem.bed.width=1e4",
            "--set",
            "dem.bed.span=1e4",
            "--set",
            "dem.bed.layers=10",
        ],
        &[
            "dem.bed",
            "grains",
            "of memory",
            "available on this machine",
        ],
    );
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.h5");
    refused(
        &[
            "hop",
            "--u-star",
            "0.4",
            "--speed",
            "1",
            "--angle",
            "40",
            "--points-per-step",
            "100000000",
            "--out",
            out.to_str().unwrap(),
        ],
        &["--points-per-step", "100000000"],
    );
    // a table that declares 10^10 ejecta in 76 kB
    let table = tampered_table(dir.path(), |f| {
        let g = f.group("samples").unwrap();
        g.unlink("ejecta_velocity").unwrap();
        g.new_dataset::<f64>()
            .shape([10_000_000_000usize, 2])
            .create("ejecta_velocity")
            .unwrap();
    });
    run_on_table_refused(&table, &["samples/ejecta_velocity", "10000000000"]);
}

#[test]
fn a_table_with_nan_samples_is_refused_naming_file_and_dataset() {
    // defect 2: NaN velocities (with matching NaN stats) ran to "Converged"
    // with a wrong Q
    let dir = tempfile::tempdir().unwrap();
    let table = tampered_table(dir.path(), |f| {
        let ds = f.dataset("samples/ejecta_velocity").unwrap();
        let mut v: Vec<f64> = ds.read_raw().unwrap();
        v.iter_mut().for_each(|x| *x = f64::NAN);
        ds.write_raw(&v).unwrap();
    });
    run_on_table_refused(&table, &["samples/ejecta_velocity", "non-finite"]);
}

#[test]
fn a_tampered_ejecta_histogram_is_refused() {
    // defect 8: ejecta_histogram, n_rebounds and n_ejecta were not cross-checked
    let dir = tempfile::tempdir().unwrap();
    for name in ["ejecta_histogram", "n_rebounds", "n_ejecta"] {
        let table = tampered_table(dir.path(), |f| {
            let ds = f.dataset(&format!("stats/{name}")).unwrap();
            let mut v: Vec<u64> = ds.read_raw().unwrap();
            v[0] += 1;
            ds.write_raw(&v).unwrap();
        });
        run_on_table_refused(&table, &[&format!("stats/{name}"), "cell 0"]);
    }
}

#[test]
fn output_paths_are_checked_before_the_work() {
    // defect 6: errors without the path, after the computation
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a_file");
    std::fs::write(&file, "x").unwrap();
    let t = Instant::now();
    let f = file.to_str().unwrap();
    refused(
        &["run", "--out", f, "--set", SYNTHETIC],
        &[f, "not a directory"],
    );
    let sub = file.join("run.h5");
    refused(
        &[
            "hop",
            "--u-star",
            "0.4",
            "--speed",
            "1",
            "--angle",
            "40",
            "--out",
            sub.to_str().unwrap(),
        ],
        &[f],
    );
    // `table --out <existing dir>` built every cell first, then left `outdir.tmp`
    let d = dir.path().to_str().unwrap();
    refused(
        &["table", "--config", "configs/table_test.toml", "--out", d],
        &[d, "existing directory"],
    );
    assert!(t.elapsed() < Duration::from_secs(20), "{:?}", t.elapsed());
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, vec![std::ffi::OsString::from("a_file")], "{left:?}");
}

#[test]
fn a_table_for_other_physics_is_refused_unless_allowed() {
    // defect 7: a table built for other grains or dimension ran without a word
    let common = [
        "--set",
        "steady.u_stars=[0.3]",
        "--set",
        "steady.samples=200",
        "--json",
    ];
    let mut a = vec!["run", "--set", "physics.diameter=5e-4"];
    a.extend(common);
    refused(
        &a,
        &[
            "Galileo number",
            "this run 108.56",
            "allowed: [17.84, 77.68]",
            "--allow-table-mismatch",
        ],
    );
    let mut a = vec!["run", "--set", "dem.dimension=3"];
    a.extend(common);
    refused(&a, &["dem.dimension", "table 2, this run 3"]);
    let dir = tempfile::tempdir().unwrap();
    let mut a = vec![
        "run",
        "--set",
        "dem.dimension=3",
        "--allow-table-mismatch",
        "--out",
        dir.path().to_str().unwrap(),
    ];
    a.extend(common);
    let o = aeolian(&a);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("warning") && err.contains("dem.dimension"),
        "{err}"
    );
}

#[test]
fn a_bed_that_does_not_settle_says_the_limit_it_missed() {
    // defect 7: "max speed 9.426e-4 sqrt(gD) > dem.bed.settle_speed = 0.001"
    // (the fall stage asks for a tenth of it, and said otherwise)
    let err = refused(
        &[
            "impact",
            "--config",
            "configs/table_default.toml",
            "--speed",
            "26",
            "--angle",
            "10",
            "--set",
            "dem.friction=0.0",
        ],
        &["did not settle", "0.1 x dem.bed.settle_speed"],
    );
    // the printed speed exceeds the printed limit
    let speed = err
        .split("max speed ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .and_then(|w| w.parse::<f64>().ok())
        .expect("a max speed");
    let limit = err
        .split("> ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .and_then(|w| w.parse::<f64>().ok())
        .expect("a limit");
    assert!(speed > limit, "{speed} vs {limit}: {err}");
}

#[test]
fn shields_values_outside_the_table_axes_are_flagged() {
    // defect 7: a frozen tau* of 0.04 on a table whose axis ends at 0.02 gave
    // exactly the 0.02 curve, silently
    let dir = tempfile::tempdir().unwrap();
    let o = aeolian(&[
        "shields",
        "--json",
        "--frozen",
        "0.5",
        "--speeds",
        "500",
        "--out",
        dir.path().to_str().unwrap(),
        "--set",
        "steady.u_stars=[0.3]",
        "--set",
        "steady.samples=200",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("--frozen[0] = 0.5 is outside the table's Shields axis"),
        "{err}"
    );
    assert!(
        err.contains("--speeds[0] = 500 is outside the table's speed axis"),
        "{err}"
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["variants"][0]["frozen_outside_table_axis"], false);
    assert_eq!(v["variants"][1]["frozen_outside_table_axis"], true);
    let name = v["variants"][1]["name"].as_str().unwrap();
    assert!(name.contains("clamped"), "{name}");
}

/// Issue 23, finding 11: a sweep of more than 1000 friction velocities and
/// more than 50 frozen Shields numbers are refused before any work, naming
/// the key and the bound (30 001 points and 5001 values were accepted, the
/// latter with a warning line each).
#[test]
fn sweeps_and_frozen_lists_are_bounded() {
    let u: Vec<String> = (1..=1001)
        .map(|i| format!("{}", 0.1 + 1e-4 * i as f64))
        .collect();
    let set = format!("steady.u_stars=[{}]", u.join(", "));
    refused(
        &["run", "--set", &set],
        &["steady.u_stars (its number of points)", "1001", "1000"],
    );
    let frozen: Vec<String> = (0..51).map(|i| format!("{}", 1e-3 * i as f64)).collect();
    let err = refused(
        &["shields", "--frozen", &frozen.join(",")],
        &["--frozen (its number of values)", "51", "50"],
    );
    assert!(!err.contains("warning"), "{err}");
}

//! The general guarantees of issue 23, as a property of the binary: driven
//! with generated bad values, paths and files (every subcommand family, in
//! a fresh sandbox holding a user's files, a symbolic link, a dangling link,
//! a FIFO, a user's config and a table), under `ulimit -v`, `aeolian`
//!
//! * never panics, aborts or hangs: its exit status is 0, 1 or 2;
//! * changes nothing outside the outputs it was named (or defaults to):
//!   every other file of the sandbox keeps its bytes, and a link or FIFO
//!   stays what it was even where it was named as an output.
//!
//! A bounded number of cases (`CASES`), each one short run of the binary
//! (about 4 s in all on two cores).

mod common;

use std::path::{Path, PathBuf};

use common::*;
use proptest::prelude::*;
use proptest::sample::select;

/// Cases per run (each runs the binary once; all together well under a
/// minute on two cores).
const CASES: u32 = 128;

/// Values for numeric flags and config keys: out of range, not finite, not
/// numbers, overlong, and a few valid ones.
const VALUES: [&str; 16] = [
    "nan",
    "inf",
    "-inf",
    "-1",
    "0",
    "1e308",
    "-1e-308",
    "1e400",
    "18446744073709551616",
    "",
    "abc",
    "[]",
    "1",
    "0.4",
    "40",
    "2",
];

/// Friction velocities of `run`: bad ones and one valid (not `40` or `2`
/// of [`VALUES`]: valid too, but a steady state of seconds to minutes).
const U_STARS: [&str; 6] = ["nan", "-1", "0", "1e308", "[]", "0.4"];

/// Paths in the sandbox (relative to it) for outputs and inputs.
const PATHS: [&str; 15] = [
    "new.h5",
    "a/b/c/x.h5",
    "file.txt",
    "dir",
    "dir/sub",
    "link.h5",
    "dangling.h5",
    "fifo",
    "file.txt/x.h5",
    "config.toml",
    "table.h5",
    ".",
    "out",
    "t.h5.cells",
    "/proc/aeolian-property",
];

/// The sandbox's fixture: a user's files, links, a FIFO, a config, a table.
fn sandbox() -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap();
    let s = d.path();
    std::fs::write(s.join("file.txt"), "the user's notes").unwrap();
    std::fs::create_dir(s.join("dir")).unwrap();
    std::fs::write(s.join("dir/keep.txt"), "kept").unwrap();
    std::os::unix::fs::symlink(s.join("file.txt"), s.join("link.h5")).unwrap();
    std::os::unix::fs::symlink(s.join("nowhere"), s.join("dangling.h5")).unwrap();
    mkfifo(&s.join("fifo"));
    std::fs::write(s.join("config.toml"), "# mine\nseed = 3\n").unwrap();
    std::fs::copy(shipped_table(), s.join("table.h5")).unwrap();
    d
}

/// `--set` overrides of a tiny DEM (impacts and beds in a fraction of a
/// second) and a short synthetic steady state.
const FAST: [&str; 10] = [
    "--set",
    "dem.bed.width=10",
    "--set",
    "dem.bed.layers=2",
    "--set",
    "dem.impact.duration=0.5",
    "--set",
    "steady.splash=\"synthetic\"",
    "--set",
    "steady.samples=200",
];

/// One generated command: its arguments and the outputs it names (paths
/// relative to the sandbox, under which changes are allowed).
#[derive(Debug, Clone)]
struct Case {
    args: Vec<String>,
    outputs: Vec<String>,
}

fn case(args: &[&str], outputs: &[&str]) -> Case {
    Case {
        args: args.iter().map(|s| s.to_string()).collect(),
        outputs: outputs.iter().map(|s| s.to_string()).collect(),
    }
}

/// `--flag=value` (a value may start with `-`).
fn flag(name: &str, value: &str) -> String {
    format!("--{name}={value}")
}

/// Generated commands of every subcommand family.
fn cases() -> impl Strategy<Value = Case> {
    let v = || select(&VALUES[..]);
    let p = || select(&PATHS[..]);
    prop_oneof![
        (v(), v(), v(), p()).prop_map(|(u, s, a, o)| {
            let (u, s, a) = (flag("u-star", u), flag("speed", s), flag("angle", a));
            case(&["hop", &u, &s, &a, "--out", o], &[o])
        }),
        (v(), v(), p()).prop_map(|(s, a, c)| {
            let (s, a) = (flag("speed", s), flag("angle", a));
            case(&["hop", "--config", c, "--u-star=0.4", &s, &a], &[])
        }),
        (v(), v(), v(), p()).prop_map(|(s, a, t, o)| {
            let (s, a, t) = (flag("speed", s), flag("angle", a), flag("trace", t));
            let mut args = vec!["impact", &s, &a, &t, "--out", o];
            args.extend(FAST);
            case(&args, &[o])
        }),
        (select(&U_STARS[..]), p()).prop_map(|(s, o)| {
            let set = format!("steady.u_stars=[{s}]");
            let mut args = vec!["run", "--out", o, "--set", &set];
            args.extend(FAST);
            case(&args, &[o])
        }),
        (p(), p(), any::<bool>()).prop_map(|(t, o, in_place)| {
            if in_place {
                case(&["table", "fit", "--table", t, "--in-place"], &[t])
            } else {
                case(&["table", "fit", "--table", t, "--out", o], &[o])
            }
        }),
        (p(), p()).prop_map(|(a, b)| case(&["table", "status", a, b], &[])),
        (p(), p(), p()).prop_map(|(o, a, b)| case(&["table", "merge", "--out", o, a, b], &[o])),
        (v(), p(), p()).prop_map(|(n, j, bin)| {
            let n = flag("shards", n);
            case(
                &["table", "slurm", &n, "--job-dir", j, "--aeolian", bin],
                &[j],
            )
        }),
        (v(), p(), p(), any::<bool>()).prop_map(|(speed, o, cells, resume)| {
            let set = format!("table.speeds=[{speed}]");
            let config = table_test();
            let mut args = vec![
                "table",
                "--config",
                &config,
                "--out",
                o,
                "--cells-dir",
                cells,
            ];
            args.extend(["--set", &set, "--set", "table.realizations=1"]);
            args.extend(["--set", "table.beds=1"]);
            if resume {
                args.push("--resume");
            }
            case(&args, &[o, cells])
        }),
        (v(), p()).prop_map(|(w, o)| {
            let set = format!("dem.bed.width={w}");
            let mut args = vec!["bed", "--out", o];
            args.extend(FAST);
            args.extend(["--set", &set]);
            case(&args, &[o])
        }),
    ]
}

/// May `path` (relative) change: is it under one of the named outputs (or
/// the default output directory `out`), or, when the command succeeded, a
/// directory made for one?
fn named(path: &Path, outputs: &[String], succeeded: bool) -> bool {
    outputs
        .iter()
        .map(String::as_str)
        .chain(["out"])
        .filter(|o| !o.starts_with('/') && *o != ".")
        .any(|o| path.starts_with(o) || (succeeded && Path::new(o).starts_with(path)))
}

/// Run `c` in a fresh sandbox under `ulimit -v` and check the guarantees.
fn check(c: &Case) -> Result<(), TestCaseError> {
    let sb = sandbox();
    let s = sb.path();
    let before = snapshot(s);
    let mut sh = std::process::Command::new("sh");
    sh.current_dir(s)
        .args(["-c", "ulimit -v 8000000 && exec \"$0\" \"$@\""])
        .arg(aeolian().get_program())
        .args(&c.args);
    let o = command_within(sh, 120);
    let Some(o) = o else {
        return Err(TestCaseError::fail(format!("{:?} hung", c.args)));
    };
    let err = stderr(&o);
    prop_assert!(
        matches!(o.status.code(), Some(0..=2)) && !err.contains("panicked"),
        "{:?}: rc {:?}: {}",
        c.args,
        o.status.code(),
        err
    );
    let after = snapshot(s);
    let keys: std::collections::BTreeSet<&PathBuf> = before.keys().chain(after.keys()).collect();
    for k in keys {
        let (b, a) = (before.get(k), after.get(k));
        if b == a {
            continue;
        }
        let special = matches!(b, Some(Entry::Link(_) | Entry::Other));
        prop_assert!(
            named(k, &c.outputs, o.status.success()) && !special,
            "{:?} (rc {:?}) changed {} ({} -> {}): {err}",
            c.args,
            o.status.code(),
            k.display(),
            Entry::brief(b),
            Entry::brief(a)
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: CASES,
        max_shrink_iters: 32,
        ..ProptestConfig::default()
    })]

    #[test]
    fn bad_input_never_panics_and_changes_only_the_named_outputs(c in cases()) {
        check(&c)?;
    }
}

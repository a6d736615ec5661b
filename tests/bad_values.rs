//! Inputs that are not regular files, overlong values and hops below what
//! the integrator resolves (issue 23, findings 12, 13 and 14). On main
//! 9e55760 `run --config /dev/zero` read until memory ran out, a FIFO as
//! `steady.table` or `table fit --table` hung forever, a 100 000-digit
//! `--set` value gave a 200 kB error calling the number a "string", a table
//! velocity of 1e308 was echoed with 309 digits, and `hop --speed 1e-20`
//! exited 0 with flight time 0 and impact angle -40.

mod common;

use std::path::Path;

use common::*;

/// A refusal (within 20 s: no hang, no work) whose stderr holds `needles`
/// and stays short.
fn refused_quickly(cwd: &Path, args: &[&str], needles: &[&str]) -> String {
    // the arguments as a failure names them, each cut short
    let what: Vec<String> = args.iter().map(|a| a.chars().take(60).collect()).collect();
    let o = run_within(cwd, args, 20).unwrap_or_else(|| panic!("{what:?} hung"));
    let err = refused(&o, &format!("{what:?}"), needles);
    assert!(err.len() < 2000, "{what:?}: a {} byte message", err.len());
    err
}

#[test]
fn inputs_that_are_not_regular_files_are_refused_not_read() {
    let sandbox = tempfile::tempdir().unwrap();
    let s = sandbox.path();
    refused_quickly(
        s,
        &["run", "--config", "/dev/zero"],
        &["--config /dev/zero", "character device"],
    );
    std::fs::write(s.join("huge.toml"), "#".repeat(2 << 20)).unwrap();
    refused_quickly(
        s,
        &["bed", "--config", "huge.toml"],
        &["huge.toml", "larger than"],
    );
    mkfifo(&s.join("fifo.h5"));
    let table = format!("steady.table=\"{}\"", s.join("fifo.h5").display());
    refused_quickly(s, &["run", "--set", &table], &["steady.table", "FIFO"]);
    refused_quickly(
        s,
        &["table", "fit", "--table", "fifo.h5", "--out", "x.h5"],
        &["--table fifo.h5", "FIFO"],
    );
    // a store whose manifest or a cell file is a FIFO
    let config = table_test();
    ok(
        &run_in(
            s,
            &[
                "table", "--config", &config, "--out", "t.h5", "--shard", "0/2",
            ],
        ),
        "a shard",
    );
    let store = s.join("t.h5.shard-0-of-2.cells");
    std::fs::remove_file(store.join("cell_000002.h5")).unwrap();
    mkfifo(&store.join("cell_000002.h5"));
    let st = store.to_str().unwrap();
    refused_quickly(s, &["table", "status", st], &["cell_000002.h5", "FIFO"]);
    std::fs::remove_file(store.join("manifest.h5")).unwrap();
    mkfifo(&store.join("manifest.h5"));
    refused_quickly(s, &["table", "status", st], &["manifest.h5", "FIFO"]);
}

#[test]
fn overlong_values_are_echoed_short_with_the_type_expected() {
    let sandbox = tempfile::tempdir().unwrap();
    let s = sandbox.path();
    let digits = format!("steady.samples={}", "9".repeat(100_000));
    for set in [digits.as_str(), "steady.samples=18446744073709551615"] {
        let err = refused_quickly(
            s,
            &hop_with(&["--set", set]),
            &["--set steady.samples=", "not a number TOML holds", "64-bit"],
        );
        assert!(!err.contains("string"), "{err}");
    }
    refused_quickly(
        s,
        &hop_with(&["--set", "steady.samples=abc"]),
        &["steady.samples", "expected usize (a whole number >= 0)"],
    );
}

#[test]
fn a_table_velocity_of_1e308_is_named_in_a_few_digits() {
    let sandbox = tempfile::tempdir().unwrap();
    let p = tampered_table(sandbox.path(), |f| {
        let ds = f.dataset("samples/ejecta_velocity").unwrap();
        let mut v: Vec<f64> = ds.read_raw().unwrap();
        v[0] = 1e308;
        ds.write_raw(&v).unwrap();
    });
    let set = format!("steady.table=\"{}\"", p.display());
    let err = refused_quickly(sandbox.path(), &["run", "--set", &set], &["table.h5"]);
    assert!(!err.contains("unable to lock"), "{err}");
    assert!(
        !err.contains(&"0".repeat(30)),
        "a number spelt out in hundreds of digits: {err}"
    );
}

#[test]
fn a_hop_below_what_the_integrator_resolves_is_refused() {
    let sandbox = tempfile::tempdir().unwrap();
    for (speed, angle) in [("1e-20", "40"), ("1", "1e-18"), ("1e-7", "90")] {
        refused_quickly(
            sandbox.path(),
            &[
                "hop",
                "--u-star=0.4",
                "--speed",
                speed,
                "--angle",
                angle,
                "--json",
            ],
            &["--speed x sin(--angle)", ">= 1e-6 m/s", "integrator"],
        );
    }
    ok(
        &run_in(
            sandbox.path(),
            &[
                "hop",
                "--u-star=0.4",
                "--speed=1e-5",
                "--angle=40",
                "--json",
            ],
        ),
        "a slow hop above the bound",
    );
}

#[test]
fn a_large_allocation_under_ulimit_v_is_refused_not_aborted() {
    // finding 10: the guard read only MemAvailable; a table declaring 6e8
    // ejecta (9.6 GB) under `ulimit -v 8000000` aborted with rc 134
    let sandbox = tempfile::tempdir().unwrap();
    let p = tampered_table(sandbox.path(), |f| {
        let g = f.group("samples").unwrap();
        g.unlink("ejecta_velocity").unwrap();
        g.new_dataset::<f64>()
            .shape([600_000_000usize, 2])
            .create("ejecta_velocity")
            .unwrap();
        // the offsets agree: the last impact holds the 6e8 ejecta
        let offsets = g.dataset("ejecta_offsets").unwrap();
        let mut o: Vec<u64> = offsets.read_raw().unwrap();
        *o.last_mut().unwrap() = 600_000_000;
        offsets.write_raw(&o).unwrap();
    });
    let set = format!("steady.table=\"{}\"", p.display());
    let bin = aeolian().get_program().to_owned();
    let o = std::process::Command::new("sh")
        .args(["-c", "ulimit -v 8000000 && exec \"$0\" \"$@\""])
        .arg(bin)
        .args(["run", "--set", &set])
        .current_dir(sandbox.path())
        .output()
        .unwrap();
    refused(
        &o,
        "a 9.6 GB table under ulimit -v 8000000",
        &["samples/ejecta_velocity", "RLIMIT_AS"],
    );
}

//! Bounded totals (issue 23, finding 11): on main 9e55760 seed-figures and
//! splash-validation bounded each count but not their product (1.3e10
//! impacts were accepted and started), `--force-window 1e300` grew to 2.7
//! GB, `seed-figures --quick` silently ignored the grid and count options
//! (`--quick --angles nan` exited 0), and a 40 001-node table axis was
//! accepted. Each is refused before any work, naming the bound and how to
//! raise it.

mod common;

use common::*;

fn refused_now(args: &[&str], needles: &[&str]) {
    let sandbox = tempfile::tempdir().unwrap();
    let t = std::time::Instant::now();
    let o = run_within(sandbox.path(), args, 30).expect("no hang");
    let what = format!("{:?}", &args[..args.len().min(4)]);
    let err = stderr(&o);
    assert!(
        matches!(o.status.code(), Some(1 | 2)),
        "{what}: rc {:?}: {err}",
        o.status.code()
    );
    for n in needles {
        assert!(err.contains(n), "{what}: stderr lacks {n:?}: {err}");
    }
    assert!(
        t.elapsed().as_secs() < 20,
        "{what}: refused after {:?}",
        t.elapsed()
    );
    assert!(snapshot(sandbox.path()).is_empty(), "{what} wrote files");
}

#[test]
fn products_of_counts_are_bounded_with_an_option_to_raise_them() {
    refused_now(
        &["seed-figures", "--realizations", "100000"],
        &["--max-impacts", "6600012 impacts", "--realizations 100000"],
    );
    refused_now(
        &["splash-validation", "--impacts", "100000"],
        &["--max-impacts", "1100000 impacts", "(5 angles + 6 speeds)"],
    );
    refused_now(
        &["seed-figures", "--max-impacts", "nan"],
        &["--max-impacts"],
    );
}

#[test]
fn windows_quick_runs_and_axes_are_bounded() {
    refused_now(
        &["seed-figures", "--force-window", "1e300"],
        &["--force-window", "1e305 snapshots", "at most"],
    );
    refused_now(
        &["seed-figures", "--quick", "--angles", "nan"],
        &["--quick", "cannot be used with", "--angles"],
    );
    let speeds: Vec<String> = (1..=1001).map(|i| format!("{}", i as f64 * 0.5)).collect();
    let set = format!("table.speeds=[{}]", speeds.join(","));
    refused_now(
        &["table", "--set", &set],
        &["table.speeds (its number of nodes)", "1001", "[1, 1000]"],
    );
}

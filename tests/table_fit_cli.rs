//! `aeolian table fit`: the fitted splash law of the shipped table, printed
//! and stored in the table file; bad input refused by name.

use std::path::{Path, PathBuf};
use std::process::Command;

fn aeolian() -> Command {
    Command::new(env!("CARGO_BIN_EXE_aeolian"))
}

fn shipped() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data/splash_table.h5")
}

#[test]
fn fit_prints_every_law_and_stores_it_beside_the_table() {
    let before = std::fs::read(shipped()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("fitted.h5");
    let plots = dir.path().join("plots");
    let o = aeolian()
        .args(["table", "fit", "--json", "--table"])
        .arg(shipped())
        .arg("--out")
        .arg(&out)
        .arg("--plots")
        .arg(&plots)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let laws = j["laws"].as_array().unwrap();
    assert_eq!(laws.len(), 11);
    for l in laws {
        for k in [
            "quantity",
            "form",
            "formula",
            "citation",
            "parameters",
            "errors",
            "fixed",
            "chi2_per_dof",
            "dof",
            "cells_used",
            "cells_skipped",
        ] {
            assert!(!l[k].is_null(), "{k} missing in {l}");
        }
        assert!(l["chi2_per_dof"].as_f64().unwrap().is_finite());
    }
    assert_eq!(j["file"], out.display().to_string());
    // the stored fit is the printed one; the input table is untouched
    let fit = splash::SplashFit::read_hdf5(&out)
        .unwrap()
        .expect("a fit group");
    let p = &laws[0]["parameters"]["P_inf"];
    assert_eq!(
        fit.law(splash::Quantity::ReboundProbability).params[0],
        p.as_f64().unwrap()
    );
    assert!(
        std::fs::read(shipped()).unwrap() == before,
        "the input table was rewritten"
    );
    // (SplashTable's equality counts NaN statistics as equal)
    let (a, b) = (
        splash::SplashTable::read_hdf5(&out).unwrap(),
        splash::SplashTable::read_hdf5(&shipped()).unwrap(),
    );
    assert!(a == b, "the table part changed");
    for f in [
        "rebound_probability_vs_speed.svg",
        "restitution_vs_angle.svg",
        "rebound_angle_vs_angle.svg",
        "ejecta_vs_speed.svg",
    ] {
        assert!(
            std::fs::metadata(plots.join(f)).unwrap().len() > 1000,
            "{f}"
        );
    }
    // the human summary names every quantity with chi2/dof (the table
    // rewritten with its fit: --in-place)
    let o = aeolian()
        .args(["table", "fit", "--in-place", "--table"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    for q in splash::fit::QUANTITIES {
        assert!(text.contains(q.name()), "{q:?} not in {text}");
    }
    assert!(text.contains("chi2/dof"), "{text}");
}

#[test]
fn a_missing_or_foreign_table_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope.h5");
    let o = aeolian()
        .args(["table", "fit", "--table"])
        .arg(&missing)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("nope.h5") && err.contains("--table"), "{err}");
    let text = dir.path().join("text.h5");
    std::fs::write(&text, "not hdf5").unwrap();
    let o = aeolian()
        .args(["table", "fit", "--table"])
        .arg(&text)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("text.h5"));
}

/// `aeolian run` with `steady.splash = "fit"` on a table without a fit stops
/// before any work and says what to run.
#[test]
fn run_on_a_table_without_a_fit_says_to_fit_it_first() {
    // the shipped table carries its fit: a copy without it
    let dir = tempfile::tempdir().unwrap();
    let bare = dir.path().join("splash_table.h5");
    splash::SplashTable::read_hdf5(&shipped())
        .unwrap()
        .write_hdf5(&bare)
        .unwrap();
    let o = aeolian()
        .args(["run", "--set", "steady.splash=fit", "--set"])
        .arg(format!("steady.table={}", bare.display()))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("splash_table.h5") && err.contains("aeolian table fit"),
        "{err}"
    );
}

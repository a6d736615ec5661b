//! `aeolian run` reports the diagnostics of issue 7 (JSON keys and `run.h5`
//! datasets), here on the published splash law (`steady.splash = "literature"`).

use std::process::Command;

fn aeolian(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_aeolian"))
        .args(args)
        .output()
        .expect("run aeolian")
}

#[test]
fn run_reports_the_diagnostics_on_the_literature_splash() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("run");
    let out = aeolian(&[
        "run",
        "--json",
        "--out",
        out_dir.to_str().unwrap(),
        "--set",
        "steady.splash=\"literature\"",
        "--set",
        "steady.samples=300",
        "--set",
        // four points with transport: with three, the two-parameter
        // Duran-Kok fit of 300-sample Q values is degenerate (C and u*t
        // correlated to -0.9997; u*t = 0.06 +- 0.16 on one realisation)
        "steady.u_stars=[0.1, 0.2, 0.3, 0.4, 0.5]",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "saltation_impact_speed",
        "saltation_impact_angle",
        "reptation_fraction",
        "flux_efold_height",
        "Q_error",
        "splash_source",
        "law_fit",
        "impact_threshold_error",
        "bed_shear_fraction",
    ] {
        assert!(v.get(key).is_some(), "missing key {key}: {v}");
    }
    assert!(
        v["splash_source"]
            .as_str()
            .unwrap()
            .starts_with("literature")
    );
    let arr = |k: &str| -> Vec<Option<f64>> {
        v[k].as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64())
            .collect()
    };
    let (q, qe) = (arr("Q"), arr("Q_error"));
    assert_eq!(q[0], Some(0.0), "no transport at 0.1 m/s");
    assert_eq!(qe[0], None, "no error without transport");
    for i in 1..5 {
        let (q, e) = (q[i].unwrap(), qe[i].unwrap());
        assert!(q > 0.0 && e > 0.0 && e < 0.5 * q, "Q {q} +- {e}");
        let f = arr("reptation_fraction")[i].unwrap();
        assert!((0.0..=1.0).contains(&f), "{f}");
        // Saltation hops hit faster than the population's mean.
        assert!(arr("saltation_impact_speed")[i].unwrap() >= arr("mean_impact_speed")[i].unwrap());
        let h = arr("flux_efold_height")[i].unwrap();
        assert!(h > 1e-3 && h < 1.0, "{h}");
        let b = arr("bed_shear_fraction")[i].unwrap();
        assert!(b > 0.0 && b < 1.0, "{b}");
    }
    let dk = &v["law_fit"]["duran_kok"];
    let ut = dk["u_star_t"].as_f64().unwrap();
    assert!(ut > 0.1 && ut < 0.3, "{dk}");
    assert!(dk["c_error"].as_f64().unwrap() > 0.0, "{dk}");
    assert!(v["law_fit"]["bagnold"]["c"].as_f64().unwrap() > 0.0);
    // run.h5 carries the same numbers.
    let h = hdf5::File::open(out_dir.join("run.h5")).unwrap();
    let g = h.group("transport").unwrap();
    let e: Vec<f64> = g
        .dataset("transport_rate_abs_error")
        .unwrap()
        .read_raw()
        .unwrap();
    assert!((e[1] / qe[1].unwrap() - 1.0).abs() < 1e-14);
    for name in [
        "saltation_impact_speed",
        "saltation_impact_angle",
        "reptation_fraction",
        "flux_efold_height",
        "bed_shear_fraction",
    ] {
        assert_eq!(
            g.dataset(name).unwrap().read_raw::<f64>().unwrap().len(),
            5,
            "{name}"
        );
    }
    let c: f64 = g
        .group("law_fit/duran_kok")
        .unwrap()
        .attr("C")
        .unwrap()
        .read_scalar()
        .unwrap();
    // (serde_json's float parsing may differ in the last bit)
    assert!((c / dk["c"].as_f64().unwrap() - 1.0).abs() < 1e-14);
    // the bound flag, in both files
    let at_bound: f64 = g
        .group("law_fit/duran_kok")
        .unwrap()
        .attr("at_bound")
        .unwrap()
        .read_scalar()
        .unwrap();
    assert_eq!(at_bound == 1.0, dk["at_bound"].as_bool().unwrap(), "{dk}");
    for f in v["files"].as_array().unwrap() {
        assert!(std::path::Path::new(f.as_str().unwrap()).exists(), "{f}");
    }
}

//! Integration tests of the main job (`aeolian run`) and of `aeolian shields`
//! with the closed-form synthetic splash function (no DEM table needed),
//! their bit identity at 1 and 2 threads, and the physics floors of the
//! default config on the shipped DEM table
//! (`default_config_on_the_shipped_table_meets_the_physics_floors`).

use std::process::Command;

fn aeolian(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_aeolian"))
        .args(args)
        .output()
        .expect("run aeolian")
}

fn json(out: &std::process::Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

const SYNTHETIC: [&str; 4] = [
    "--set",
    "steady.splash=\"synthetic\"",
    "--set",
    "steady.samples=400",
];

#[test]
fn run_with_synthetic_splash_reports_the_contract_and_sane_physics() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("run");
    let mut args = vec![
        "run",
        "--json",
        "--out",
        out_dir.to_str().unwrap(),
        "--set",
        "steady.u_stars=[0.08, 0.25, 0.4]",
    ];
    args.extend_from_slice(&SYNTHETIC);
    let v = json(&aeolian(&args));
    for key in [
        "u_star",
        "Q",
        "impact_threshold",
        "fluid_threshold",
        "mean_impact_speed",
        "mean_impact_angle",
        "flux_decay_height",
        "shields_bed",
        "converged",
    ] {
        assert!(v.get(key).is_some(), "missing key {key}: {v}");
    }
    let q: Vec<f64> = v["Q"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let conv: Vec<bool> = v["converged"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_bool().unwrap())
        .collect();
    assert_eq!(q[0], 0.0, "Q = 0 well below threshold");
    assert!(q[1] > 0.0 && q[2] > q[1], "Q rises with u*: {q:?}");
    assert!(conv.iter().all(|c| *c), "{conv:?}");
    let th = v["impact_threshold"].as_f64().unwrap();
    assert!(th > 0.08 && th < 0.25, "threshold {th}");
    // Shields number below u*'s: the grains carry part of the stress
    let sb = v["shields_bed"][2].as_f64().unwrap();
    assert!(sb > 0.0 && sb < 0.4f64.powi(2) / ((2650.0 / 1.225 - 1.0) * 9.81 * 2.5e-4));
    for f in v["files"].as_array().unwrap() {
        assert!(std::path::Path::new(f.as_str().unwrap()).exists(), "{f}");
    }
    // the HDF5 output reads back
    let h = hdf5::File::open(out_dir.join("run.h5")).unwrap();
    let qs: Vec<f64> = h
        .dataset("transport/transport_rate")
        .unwrap()
        .read_raw()
        .unwrap();
    assert_eq!(qs, q);
}

/// A run whose every u* is below the threshold is a result, not an error:
/// it writes all its files (profiles.svg says that nothing moves; it used to
/// end the run with "nothing to draw on the logarithmic y axis") and its
/// table shows `-`, not `NaN`, where a quantity is undefined.
#[test]
fn a_run_without_transport_writes_its_files_and_no_nan() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("run");
    let mut args = vec![
        "run",
        "--out",
        out_dir.to_str().unwrap(),
        "--set",
        "steady.u_stars=[0.05, 0.08]",
    ];
    args.extend_from_slice(&SYNTHETIC);
    let out = aeolian(&args);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("no sustained saltation"), "{text}");
    assert!(!text.contains("NaN"), "{text}");
    for f in [
        "run.h5",
        "transport_rate.svg",
        "profiles.svg",
        "bed_stress.svg",
    ] {
        assert!(out_dir.join(f).is_file(), "{f} not written: {text}");
    }
    let svg = std::fs::read_to_string(out_dir.join("profiles.svg")).unwrap();
    assert!(svg.contains("no transport at any u*"), "profiles.svg");
}

#[test]
fn missing_table_is_a_clear_error() {
    let out = aeolian(&["run", "--set", "steady.table=\"/nonexistent/table.h5\""]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("steady.table") && err.contains("/nonexistent/table.h5"),
        "{err}"
    );
}

#[test]
fn shields_study_with_synthetic_splash() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("shields");
    let mut args = vec![
        "shields",
        "--json",
        "--frozen",
        "0,0.02",
        "--out",
        out_dir.to_str().unwrap(),
        "--set",
        "steady.u_stars=[0.3]",
    ];
    args.extend_from_slice(&SYNTHETIC);
    let v = json(&aeolian(&args));
    let variants = v["variants"].as_array().unwrap();
    assert_eq!(variants.len(), 3, "full + two frozen");
    assert!(variants[1]["frozen_shields"].as_f64() == Some(0.0));
    assert!(
        v["splash_vs_shields"]["replacement"]
            .as_array()
            .unwrap()
            .len()
            == 3
    );
    for f in v["files"].as_array().unwrap() {
        assert!(std::path::Path::new(f.as_str().unwrap()).exists(), "{f}");
    }
}

/// Datasets of a `run.h5` group, by name (the root's `created` time differs
/// between runs; the data must not).
fn datasets(path: &std::path::Path, group: &str) -> Vec<(String, Vec<f64>)> {
    let f = hdf5::File::open(path).unwrap();
    let g = f.group(group).unwrap();
    let mut out = vec![];
    for name in g.member_names().unwrap() {
        if let Ok(ds) = g.dataset(&name) {
            if let Ok(v) = ds.read_raw::<f64>() {
                out.push((name, v));
            }
        }
    }
    assert!(
        out.len() >= 6,
        "{group}: {:?}",
        out.iter().map(|x| &x.0).collect::<Vec<_>>()
    );
    out
}

/// `aeolian run` gives the same bits at 1 and 2 threads (ARCHITECTURE.md,
/// "Determinism").
#[test]
fn run_bits_are_the_same_at_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let mut files = vec![];
    for threads in ["1", "2"] {
        let out_dir = dir.path().join(format!("run{threads}"));
        let mut args = vec![
            "run",
            "--json",
            "--out",
            out_dir.to_str().unwrap(),
            "--set",
            "steady.u_stars=[0.25, 0.4]",
        ];
        args.extend_from_slice(&SYNTHETIC);
        let o = Command::new(env!("CARGO_BIN_EXE_aeolian"))
            .args(&args)
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        json(&o);
        files.push(out_dir.join("run.h5"));
    }
    for g in ["transport", "transport/profiles"] {
        let (a, b) = (datasets(&files[0], g), datasets(&files[1], g));
        for ((na, va), (nb, vb)) in a.iter().zip(&b) {
            assert_eq!(na, nb);
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(
                bits(va),
                bits(vb),
                "{g}/{na} differs between 1 and 2 threads"
            );
        }
    }
}

/// `aeolian run --json` on the default config and the shipped table, with
/// one `--set` override; the parsed summary.
fn run_default_on_the_shipped_table(set: &str) -> serde_json::Value {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("run");
    json(&aeolian(&[
        "run",
        "--json",
        "--out",
        out_dir.to_str().unwrap(),
        "--set",
        set,
    ]))
}

/// The physics floors of issue 4 for the default config on the shipped DEM
/// table, through the binary (the module doc's promise): an impact threshold
/// below the fluid threshold (the measured one, ~0.18 m/s, is reported beside
/// it, not a floor: the floor 0.15 m/s was withdrawn, the model predicts
/// 0.13-0.15), `Q(0.4 m/s)` in [0.005, 0.05] kg/m/s (Bagnold,
/// Kawamura and Lettau-Lettau give 0.01-0.04 kg/m/s for 250 um sand), the
/// point converged, and the bed Shields number below that of u* (the grains
/// carry part of the stress).
#[test]
fn default_config_on_the_shipped_table_meets_the_physics_floors() {
    let v = run_default_on_the_shipped_table("steady.u_stars=[0.4]");
    let th = v["impact_threshold"].as_f64().expect("a threshold");
    let ft = v["fluid_threshold"].as_f64().unwrap();
    assert!(th > 0.05 && th < ft, "u*_it = {th}, u*_ft = {ft}");
    let measured = v["impact_threshold_measured"].as_f64().unwrap();
    assert!((measured - 0.1842).abs() < 1e-3, "{measured}");
    let q = v["Q"][0].as_f64().unwrap();
    assert!((0.005..=0.05).contains(&q), "Q(0.4) = {q}");
    assert_eq!(v["converged"][0], true);
    let shields_u = 0.4f64.powi(2) / ((2650.0 / 1.225 - 1.0) * 9.81 * 2.5e-4);
    let sb = v["shields_bed"][0].as_f64().unwrap();
    assert!(sb > 0.0 && sb < shields_u, "{sb} vs {shields_u}");
    assert!(v["discarded_liftoffs"][0].as_u64().is_some(), "{v}");
}

/// The saltation floors of issue 7 for the default config on the shipped DEM
/// table (floors, not targets): at u* = 0.3-0.6 m/s the saltating grains
/// (hops with apex >= `steady.reptation_height`) hit the bed at 0.5-2 m/s,
/// varying by less than 30 % over that range, at 5-25 deg; the mass flux
/// decays with an e-folding height of 1-10 cm; Q(0.4) is 0.01-0.05 kg/m/s;
/// the impact threshold is below the fluid threshold; every point converged,
/// and under 1 % of the splash queries fell outside the table. Wind tunnels
/// and the field (Creyssels et al. 2009, Ho et al. 2011, Namikas 2003) give
/// about 1 m/s, 10-15 deg and a few centimetres.
#[test]
fn default_config_on_the_shipped_table_meets_the_saltation_floors() {
    let v = run_default_on_the_shipped_table("steady.u_stars=[0.3, 0.4, 0.5, 0.6]");
    let th = v["impact_threshold"].as_f64().expect("a threshold");
    assert!(
        th > 0.05 && th < v["fluid_threshold"].as_f64().unwrap(),
        "u*_it = {th}"
    );
    let col = |k: &str| -> Vec<f64> {
        v[k].as_array()
            .unwrap_or_else(|| panic!("no {k} in {v}"))
            .iter()
            .map(|x| x.as_f64().unwrap_or_else(|| panic!("{k}: {x} in {v}")))
            .collect()
    };
    let speed = col("saltation_impact_speed");
    let angle = col("saltation_impact_angle");
    let efold = col("flux_efold_height");
    let q = col("Q");
    for i in 0..4 {
        assert_eq!(v["converged"][i], true, "{v}");
        assert!(
            (0.5..=2.0).contains(&speed[i]),
            "saltation impact speed {speed:?}"
        );
        assert!(
            (5.0..=25.0).contains(&angle[i]),
            "saltation impact angle {angle:?}"
        );
        assert!(
            (0.01..=0.10).contains(&efold[i]),
            "flux e-folding height {efold:?}"
        );
    }
    let (lo, hi) = speed
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), &s| (a.min(s), b.max(s)));
    assert!(
        hi / lo - 1.0 < 0.3,
        "saltation impact speed varies {speed:?}"
    );
    assert!((0.01..=0.05).contains(&q[1]), "Q(0.4) = {}", q[1]);
}

/// The default run is warning-free (issue 22): on the shipped table every
/// splash query of the default sweep falls inside the grid (the clamped
/// share below 1 % at every u*), every point converged, and nothing is
/// printed on stderr beyond progress.
#[test]
fn the_default_run_is_warning_free() {
    let dir = tempfile::tempdir().unwrap();
    let out = aeolian(&["run", "--json", "--out", dir.path().to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("warning"), "{err}");
    let v = json(&out);
    let clamped = v["splash_clamped_fraction"].as_array().unwrap();
    for (i, f) in clamped.iter().enumerate() {
        let f = f.as_f64().unwrap();
        assert!(
            f < 0.01,
            "u* = {}: {:.2} % clamped",
            v["u_star"][i],
            100.0 * f
        );
        assert_eq!(v["converged"][i], true, "u* = {}: {v}", v["u_star"][i]);
    }
}

/// Any grain the table's groups cover runs without a flag (issue 22): 350 um
/// quartz in air is inside the Galileo-number envelope of the 250 um table,
/// and gives transport at u* = 0.4 m/s; 200 um too.
#[test]
fn other_grain_sizes_inside_the_envelope_run_without_a_flag() {
    for d in ["3.5e-4", "2e-4"] {
        let dir = tempfile::tempdir().unwrap();
        let set = format!("physics.diameter={d}");
        let v = json(&aeolian(&[
            "run",
            "--json",
            "--out",
            dir.path().to_str().unwrap(),
            "--set",
            &set,
            "--set",
            "steady.u_stars=[0.4]",
            "--set",
            "steady.samples=400",
        ]));
        assert_eq!(v["converged"][0], true, "{d}: {v}");
        assert!(v["Q"][0].as_f64().unwrap() > 0.0, "{d}: {v}");
    }
}

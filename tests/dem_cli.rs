//! The DEM subcommands of the `aeolian` binary on a tiny config: `bed`,
//! `mobility`, `impact` and `calibrate` with `--json` keep their JSON
//! contracts and give sane values and files; bad input exits non-zero with
//! a message naming the field.

use std::path::Path;
use std::process::{Command, Output};

use serde_json::Value;

/// `--set` overrides of a tiny, fast bed (10 D long, 2 layers).
const TINY: &[&str] = &[
    "dem.bed.width=10",
    "dem.bed.layers=2",
    "dem.impact.duration=0.5",
    "dem.mobility.shields=[0.0,0.1]",
    "dem.mobility.duration=1.5",
    "dem.mobility.beds=2",
    "dem.calibrate.impacts=6",
];

fn aeolian(args: &[&str], sets: &[&str]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_aeolian"));
    cmd.args(args);
    for s in sets {
        cmd.arg("--set").arg(s);
    }
    cmd.output().expect("the aeolian binary runs")
}

/// Run with `--json`, the tiny overrides and `extra` ones (later `--set`s
/// win); the parsed JSON object.
fn json(args: &[&str], out: &Path, extra: &[&str]) -> Value {
    let mut a = args.to_vec();
    let out = out.to_str().unwrap();
    a.extend(["--json", "--out", out]);
    let sets: Vec<&str> = TINY.iter().chain(extra).cloned().collect();
    let o = aeolian(&a, &sets);
    assert!(
        o.status.success(),
        "aeolian {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| {
        panic!(
            "aeolian {args:?}: stdout is not JSON ({e}): {}",
            String::from_utf8_lossy(&o.stdout)
        )
    })
}

fn num(v: &Value, key: &str) -> f64 {
    v.get(key)
        .unwrap_or_else(|| panic!("missing key `{key}` in {v}"))
        .as_f64()
        .unwrap_or_else(|| panic!("`{key}` is not a number in {v}"))
}

#[test]
fn bed_json_contract() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bed.h5");
    // four layers: the packing fraction is measured in the slab from 1 D
    // above the floor to 1 D below the surface (null for thinner beds)
    let v = json(&["bed"], &out, &["dem.bed.layers=4"]);
    assert_eq!(num(&v, "grains"), 40.0);
    assert!((num(&v, "layers") - 4.0).abs() < 1e-12);
    let phi = num(&v, "packing_fraction");
    assert!((0.7..0.88).contains(&phi), "{v}");
    let h = num(&v, "surface_height");
    assert!(h > 4.0 && h < 7.0, "{v}");
    assert!(num(&v, "max_speed") < 1e-3, "{v}");
    assert!(num(&v, "seconds") > 0.0);
    assert!(out.exists());
}

#[test]
fn mobility_json_contract_and_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("mob.h5");
    let v = json(&["mobility"], &out, &[]);
    let shields: Vec<f64> = v["shields"]
        .as_array()
        .unwrap_or_else(|| panic!("`shields` is not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(shields, vec![0.0, 0.1]);
    let p: Vec<f64> = v["probability"]
        .as_array()
        .unwrap_or_else(|| panic!("`probability` is not an array: {v}"))
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(p.len(), 2);
    assert_eq!(p[0], 0.0, "grains move without wind: {v}");
    assert!(p[1] > 0.0, "nothing moves at tau* = 0.1: {v}");
    // critical_shields: the lowest swept tau* with P > 0
    let c = v
        .get("critical_shields")
        .unwrap_or_else(|| panic!("missing `critical_shields`: {v}"));
    assert_eq!(c.as_f64(), Some(0.1), "{v}");
    let f = hdf5::File::open(&out).unwrap();
    // (serde_json's default float parser may be one ulp off)
    let stored: Vec<f64> = f.dataset("probability").unwrap().read_raw().unwrap();
    assert_eq!(stored.len(), 2);
    for (a, b) in stored.iter().zip(&p) {
        assert!((a - b).abs() <= 1e-15 * b.abs(), "{stored:?} vs {p:?}");
    }
    let stored: Vec<f64> = f.dataset("shields").unwrap().read_raw().unwrap();
    assert_eq!(stored, shields);
    let crit: f64 = f.attr("critical_shields").unwrap().read_scalar().unwrap();
    assert_eq!(crit, 0.1);
    let svg = std::fs::read_to_string(out.with_extension("svg")).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.contains("Shields"),
        "bad SVG"
    );
}

#[test]
fn impact_json_contract() {
    let dir = tempfile::tempdir().unwrap();
    let v = json(
        &[
            "impact",
            "--speed",
            "20",
            "--angle",
            "20",
            "--impacts",
            "2",
            "--beds",
            "2",
            // --out is the trace's: written only with --trace
            "--trace",
            "0.1",
        ],
        &dir.path().join("impact.h5"),
        &[],
    );
    assert_eq!(num(&v, "impacts"), 2.0);
    let pr = num(&v, "rebound_probability");
    assert!((0.0..=1.0).contains(&pr), "{v}");
    let ej = num(&v, "ejecta_mean");
    assert!((0.0..50.0).contains(&ej), "{v}");
    for key in [
        "restitution_mean",
        "rebound_angle_mean",
        "ejecta_speed_mean",
        "ejecta_speed_var",
        "ejecta_angle_mean",
        "ejecta_angle_var",
        "wind_mobilized",
        "particle_steps_per_second",
        "seconds",
    ] {
        assert!(v.get(key).is_some(), "missing key `{key}` in {v}");
    }
    if pr > 0.0 {
        let e = num(&v, "restitution_mean");
        assert!(e > 0.0 && e < 1.0, "{v}");
    }
}

/// One impact has no variance: the table says so instead of printing
/// `NaN` (it printed `restitution 0.569 (var NaN)`).
#[test]
fn one_impact_prints_no_nan() {
    let o = aeolian(
        &["impact", "--speed", "20", "--angle", "20", "--impacts", "1"],
        TINY,
    );
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(text.contains("ejecta per impact"), "{text}");
    assert!(!text.contains("NaN"), "{text}");
    assert!(text.contains("undefined"), "{text}");
}

#[test]
fn calibrate_json_contract_and_snippet() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("calibration.toml");
    let v = json(&["calibrate"], &out, &[]);
    let e = num(&v, "binary_restitution");
    assert!(e > 0.2 && e < 1.0, "{v}");
    let fixed = num(&v, "fixed_bed_restitution");
    assert!((fixed - 0.8).abs() <= 2e-3, "{v}");
    let gamma = num(&v, "damping");
    assert!(gamma > 0.0 && gamma.is_finite(), "{v}");
    // the snippet is a config file by itself and carries the value
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("[dem]"), "{text}");
    let parsed: toml::Table = text.parse().unwrap();
    assert_eq!(parsed["dem"]["restitution"].as_float(), Some(e), "{text}");
    let bed_out = dir.path().join("bed.h5");
    let o = aeolian(
        &[
            "bed",
            "--json",
            "--config",
            out.to_str().unwrap(),
            "--out",
            bed_out.to_str().unwrap(),
        ],
        &["dem.bed.width=10", "dem.bed.layers=2"],
    );
    assert!(
        o.status.success(),
        "the snippet does not load as --config: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let set = v["set"].as_str().unwrap();
    assert_eq!(set, format!("--set dem.restitution={e}"));
}

#[test]
fn bad_input_names_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bed.h5");
    let out = out.to_str().unwrap();
    for (set, field) in [
        ("dem.friction=-1", "dem.friction"),
        ("dem.restitution=1.5", "dem.restitution"),
        ("physics.diameter=-2.5e-4", "physics.diameter"),
        ("dem.time_step=1e-3", "dem.time_step"),
        ("dem.frictoin=0.3", "frictoin"),
    ] {
        let o = aeolian(&["bed", "--json", "--out", out], &[set]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "--set {set} was accepted");
        assert!(err.contains(field), "--set {set}: {err}");
    }
    assert!(!Path::new(out).exists());
}

/// `splash-validation` on the tiny bed: its JSON contract, the impact
/// velocity the DEM meets at the first contact is the one asked for (the
/// contact placement; the seed's straight release from 1.5 D would meet
/// 3 sqrt(gD) at 10 deg at about 27 deg), and its plots.
#[test]
fn splash_validation_meets_the_requested_impact_velocity() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("val");
    let v = json(
        &[
            "splash-validation",
            "--angles",
            "40",
            "--speeds",
            "3",
            "--impacts",
            "2",
            "--beds",
            "1",
        ],
        &out,
        &[],
    );
    assert_eq!(num(&v, "impacts"), 2.0);
    let rows: Vec<&Value> = ["angle_sweep", "speed_sweep"]
        .iter()
        .flat_map(|k| v[*k].as_array().unwrap_or_else(|| panic!("no {k} in {v}")))
        .collect();
    assert_eq!(rows.len(), 2);
    for r in rows {
        let (speed, angle) = (num(r, "speed"), num(r, "angle"));
        // met at the step before the first contact: within a step's worth
        // of gravity and drag (relative 1e-3 is far above that, far below
        // the straight release's error)
        assert!(
            (num(r, "impact_speed_met") / speed - 1.0).abs() < 1e-3,
            "{r}"
        );
        assert!((num(r, "impact_angle_met") - angle).abs() < 0.05, "{r}");
        let p = num(r, "rebound_probability");
        assert!((0.0..=1.0).contains(&p), "{r}");
        for k in [
            "rebound_probability_se",
            "ejecta_mean",
            "first_bounce_restitution",
            "first_bounce_angle",
        ] {
            assert!(r.get(k).is_some(), "missing {k} in {r}");
        }
        let refs = &r["reference"];
        assert!(
            (num(refs, "beladjine2007_restitution") - (0.87 - 0.72 * angle.to_radians().sin()))
                .abs()
                < 1e-12
        );
    }
    for f in [
        "validation.json",
        "restitution_vs_angle.svg",
        "rebound_angle_vs_angle.svg",
        "rebound_probability_vs_speed.svg",
        "ejecta_vs_speed.svg",
    ] {
        assert!(out.join(f).is_file(), "{f} not written");
    }
}

#[test]
fn splash_validation_bad_angles_are_named() {
    let o = aeolian(&["splash-validation", "--angles", "0"], &[]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--angles") && err.contains("(0, 90]"), "{err}");
}

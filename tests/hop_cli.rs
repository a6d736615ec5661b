//! `aeolian hop --json` end to end (issue 3).

use std::process::Command;

fn hop(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_aeolian"))
        .arg("hop")
        .args(args)
        .output()
        .expect("run aeolian")
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = hop(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

#[test]
fn one_hop_json_has_the_documented_keys_and_physical_values() {
    let v = json(&["--u-star", "0.4", "--speed", "1", "--angle", "40", "--json"]);
    for key in [
        "hop_length",
        "hop_height",
        "flight_time",
        "impact_speed",
        "impact_angle",
    ] {
        assert!(v[key].as_f64().is_some_and(f64::is_finite), "{key}: {v}");
    }
    let (l, h, t) = (
        v["hop_length"].as_f64().unwrap(),
        v["hop_height"].as_f64().unwrap(),
        v["flight_time"].as_f64().unwrap(),
    );
    // 250 um sand at u* = 0.4 m/s in the clean log law: decimetres long, ~1 cm high, ~0.1 s
    assert!(
        l > 0.05 && l < 1.0 && h > 0.005 && h < 0.05 && t > 0.05 && t < 0.2,
        "{v}"
    );
    // the drag-free parabola through --set: exact values
    let v = json(&[
        "--u-star",
        "0.4",
        "--speed",
        "1",
        "--angle",
        "30",
        "--json",
        "--set",
        "trajectory.drag_law=\"constant\"",
        "--set",
        "trajectory.drag_coefficient=0",
    ]);
    let p = aeolian_core::Physics::default();
    let a = p.reduced_gravity() / p.added_mass_factor();
    let (vx, vz) = (30f64.to_radians().cos(), 30f64.to_radians().sin());
    let l = v["hop_length"].as_f64().unwrap();
    assert!((l / (2.0 * vx * vz / a) - 1.0).abs() < 1e-9, "{l}");
    assert!((v["impact_angle"].as_f64().unwrap() - 30.0).abs() < 1e-6);
}

#[test]
fn ensemble_prints_means() {
    let v = json(&[
        "--u-star",
        "0.4",
        "--speed",
        "1",
        "--angle",
        "40",
        "--ensemble",
        "200",
        "--json",
    ]);
    assert_eq!(v["hops"].as_u64(), Some(200));
    assert!(
        v["hop_length"].as_f64().unwrap() > 0.0 && v["impact_speed"].as_f64().unwrap() > 0.0,
        "{v}"
    );
}

#[test]
fn bad_input_is_a_clear_error() {
    for (args, word) in [
        (
            vec!["--u-star", "-0.4", "--speed", "1", "--angle", "40"],
            "--u-star",
        ),
        (
            vec!["--u-star", "0.4", "--speed", "nan", "--angle", "40"],
            "--speed",
        ),
        (
            vec!["--u-star", "0.4", "--speed", "1", "--angle", "180"],
            "--angle",
        ),
        (
            vec!["--u-star", "0.4", "--speed", "1", "--angle", "0"],
            "--angle",
        ),
        (
            vec![
                "--u-star",
                "0.4",
                "--speed",
                "1",
                "--angle",
                "40",
                "--set",
                "trajectory.rtol=0",
            ],
            "trajectory.rtol",
        ),
    ] {
        let out = hop(&args);
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(word), "{args:?}: {err}");
    }
}

/// The lift-off of the hops below: u* = 0.4 m/s, 1 m/s at 40 deg.
const BASE: [&str; 6] = ["--u-star", "0.4", "--speed", "1", "--angle", "40"];

/// A fast but possible spin (2000 rev/s) flies with Magnus lift; a spin
/// beyond any grain's is refused (tests/bad_input.rs).
#[test]
fn a_fast_spin_flies() {
    let extra = [
        "--spin",
        "12566",
        "--set",
        "trajectory.magnus=true",
        "--json",
    ];
    json(&[&BASE[..], &extra].concat());
}

/// A hop of an ensemble that fails is reported once, with its sample: the
/// wrapping error holds the inner one in its message only, so that the
/// chain printed by `aeolian` does not repeat it (it did: "lift-off sample
/// 0: no landing after ...; raise trajectory.max_steps: no landing after ...").
#[test]
fn a_failed_ensemble_hop_is_reported_once() {
    // a grain barely denser than the fluid sinks for minutes: the step limit ends it
    let extra = [
        "--ensemble",
        "2",
        "--set",
        "physics.fluid_density=2000",
        "--set",
        "physics.grain_density=2001",
        "--set",
        "trajectory.max_steps=10",
    ];
    let out = hop(&[&BASE[..], &extra].concat());
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("lift-off sample 0"), "{err}");
    assert_eq!(err.matches("no landing after").count(), 1, "{err}");
}

#[test]
fn trajectory_is_written_as_csv() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("hop.csv");
    let v = json(&[
        "--u-star",
        "0.4",
        "--speed",
        "1",
        "--angle",
        "40",
        "--json",
        "--out",
        path.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&path).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(2)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert!(rows.len() > 10);
    let last = rows.last().unwrap();
    assert!((last[1] / v["hop_length"].as_f64().unwrap() - 1.0).abs() < 1e-12 && last[2] == 0.0);
}

/// A reader that closes the pipe before the JSON is written
/// (`aeolian hop --json | head -c 0`) ends the program quietly, by SIGPIPE as
/// it ends `cat`, not with a panic ("failed printing to stdout") and exit
/// code 101.
#[cfg(unix)]
#[test]
fn a_closed_stdout_pipe_is_not_a_panic() {
    use std::os::unix::process::ExitStatusExt;
    use std::process::Stdio;
    let out_dir = tempfile::tempdir().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_aeolian"))
        .args([
            "hop", "--u-star", "0.4", "--speed", "1", "--angle", "40", "--json", "--out",
        ])
        .arg(out_dir.path().join("hop.h5"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run aeolian");
    drop(child.stdout.take()); // the reader goes away before any output
    let out = child.wait_with_output().expect("wait for aeolian");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(
        out.status.signal(),
        Some(libc::SIGPIPE),
        "{:?}: {stderr}",
        out.status
    );
}

//! The README's figures come from a run and cannot go stale: the block
//! between [`BEGIN`] and [`END`] in README.md must be what the main job on
//! the built-in default config prints now, formatted by [`results_block`].
//! `UPDATE_README=1 cargo test --release --test readme` rewrites the block
//! and the figure `docs/figures/readme/transport_rate.svg` from the run.

use std::path::{Path, PathBuf};
use std::process::Command;

const BEGIN: &str = "<!-- results: generated from `aeolian run --json` by tests/readme.rs (UPDATE_README=1 cargo test --release --test readme); do not edit by hand -->";
const END: &str = "<!-- end of results -->";

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `x` with `digits` decimals, or `-` where undefined (null or NaN).
fn cell(x: &serde_json::Value, scale: f64, digits: usize) -> String {
    match x.as_f64() {
        Some(v) if v.is_finite() => format!("{:.digits$}", v * scale),
        _ => "-".into(),
    }
}

/// The README's results: the impact threshold beside the measured one, and
/// per `u*` the transport rate with its standard error, the saltation impact
/// speed and angle and the flux e-folding height, from the JSON of
/// `aeolian run`.
fn results_block(v: &serde_json::Value) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "Impact threshold `u*_it` = {} +- {} m/s: this model's prediction, beside the measured {} m/s (Bagnold 1941, `A = 0.08`). Fluid threshold {} m/s.\n\n",
        cell(&v["impact_threshold"], 1.0, 3),
        cell(&v["impact_threshold_error"], 1.0, 3),
        cell(&v["impact_threshold_measured"], 1.0, 3),
        cell(&v["fluid_threshold"], 1.0, 3),
    ));
    s.push_str("| u* [m/s] | Q [g/m/s] | saltation impact speed [m/s] | impact angle [deg] | flux e-folding height [cm] |\n");
    s.push_str("|---|---|---|---|---|\n");
    let n = v["u_star"].as_array().expect("u_star").len();
    for i in 0..n {
        let q = &v["Q"][i];
        let q_text = if q.as_f64() == Some(0.0) {
            "0 (no sustained saltation)".to_string()
        } else {
            format!("{} +- {}", cell(q, 1e3, 2), cell(&v["Q_error"][i], 1e3, 2))
        };
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} |\n",
            cell(&v["u_star"][i], 1.0, 2),
            q_text,
            cell(&v["saltation_impact_speed"][i], 1.0, 2),
            cell(&v["saltation_impact_angle"][i], 1.0, 1),
            cell(&v["flux_efold_height"][i], 1e2, 1),
        ));
    }
    s
}

/// The text between the markers, and the README around it.
fn split(readme: &str) -> (&str, &str, &str) {
    let b = readme
        .find(BEGIN)
        .expect("README.md has the results' begin marker");
    let e = readme
        .find(END)
        .expect("README.md has the results' end marker");
    let body = b + BEGIN.len();
    (
        &readme[..body],
        readme[body..e].trim_matches('\n'),
        &readme[e..],
    )
}

fn default_run(out: &Path) -> serde_json::Value {
    let o = Command::new(env!("CARGO_BIN_EXE_aeolian"))
        .args(["run", "--json", "--out", out.to_str().unwrap()])
        .output()
        .expect("run aeolian");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("JSON on stdout")
}

#[test]
fn the_readme_results_are_those_of_the_default_run() {
    let path = repo().join("README.md");
    let readme = std::fs::read_to_string(&path).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let v = default_run(dir.path());
    let want = results_block(&v);
    let (head, have, tail) = split(&readme);
    if std::env::var_os("UPDATE_README").is_some() {
        std::fs::write(&path, format!("{head}\n{want}{tail}")).unwrap();
        let fig = repo().join("docs/figures/readme");
        std::fs::create_dir_all(&fig).unwrap();
        std::fs::copy(
            dir.path().join("transport_rate.svg"),
            fig.join("transport_rate.svg"),
        )
        .unwrap();
        return;
    }
    assert_eq!(
        have,
        want.trim_matches('\n'),
        "README.md's results are stale: rerun with UPDATE_README=1"
    );
    assert!(
        repo()
            .join("docs/figures/readme/transport_rate.svg")
            .is_file()
    );
}

/// The formatting by hand: an undefined value is `-`, no transport says so.
#[test]
fn the_results_block_formats_by_hand() {
    let v = serde_json::json!({
        "impact_threshold": 0.1404, "impact_threshold_error": 0.0021,
        "impact_threshold_measured": 0.1842, "fluid_threshold": 0.399,
        "u_star": [0.1, 0.4], "Q": [0.0, 0.019183], "Q_error": [null, 0.00109],
        "saltation_impact_speed": [null, 1.196], "saltation_impact_angle": [null, 18.5],
        "flux_efold_height": [null, 0.0132],
    });
    let b = results_block(&v);
    assert!(
        b.starts_with("Impact threshold `u*_it` = 0.140 +- 0.002 m/s"),
        "{b}"
    );
    assert!(
        b.contains("| 0.10 | 0 (no sustained saltation) | - | - | - |"),
        "{b}"
    );
    assert!(
        b.contains("| 0.40 | 19.18 +- 1.09 | 1.20 | 18.5 | 1.3 |"),
        "{b}"
    );
}

//! The 3D alternative in one line, `aeolian run --config
//! configs/default_3d.toml`: the config loads (its sections parse and
//! validate, its DEM is the one the shipped 3D table
//! `data/splash_table_3d_wide.h5` was built with, and the table serves its
//! grains: the dimensionless groups `aeolian run` checks), and the run on it
//! succeeds with the physics floors of the default's.

use std::path::Path;
use std::process::Command;

use aeolian_core::Physics;

const CONFIG: &str = "configs/default_3d.toml";
const TABLE: &str = "data/splash_table_3d_wide.h5";

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn config() -> toml::Table {
    std::fs::read_to_string(root().join(CONFIG))
        .unwrap()
        .parse()
        .unwrap()
}

/// The config's sections parse (unknown keys refused) and validate; it sets
/// only the seed, `[dem]` and `[steady]`, and in `[steady]` only the table
/// (the rest is the built-in default's); its `[dem]` is the shipped 3D
/// table's stored one (and `configs/table_3d_wide.toml`'s), and the table
/// serves the run: no mismatch of the dimensionless groups (DEM dimension,
/// density ratio, Galileo number).
#[test]
fn the_3d_config_loads_and_is_the_3d_tables() {
    let mut doc = config();
    let mut keys: Vec<&str> = doc.keys().map(String::as_str).collect();
    keys.sort_unstable();
    assert_eq!(keys, ["dem", "seed", "steady"], "{keys:?}");
    assert_eq!(doc["seed"].as_integer(), Some(1));
    let physics = Physics::default();
    let dem: dem::DemConfig = doc.remove("dem").unwrap().try_into().unwrap();
    dem.validate(&physics).unwrap();
    assert_eq!(dem.dimension, 3);
    let st: steady::SteadyConfig = doc.remove("steady").unwrap().try_into().unwrap();
    st.validate().unwrap();
    assert_eq!(
        st,
        steady::SteadyConfig {
            table: TABLE.into(),
            ..steady::SteadyConfig::default()
        }
    );

    let table = splash::SplashTable::read_hdf5(&root().join(TABLE)).unwrap();
    let prov = table.provenance();
    let mut stored: toml::Table = prov.config_toml.parse().unwrap();
    let built: dem::DemConfig = stored.remove("dem").unwrap().try_into().unwrap();
    assert_eq!(dem, built, "[dem] of {CONFIG} against {TABLE}'s provenance");
    let recipe: dem::DemConfig = std::fs::read_to_string(root().join("configs/table_3d_wide.toml"))
        .unwrap()
        .parse::<toml::Table>()
        .unwrap()
        .remove("dem")
        .unwrap()
        .try_into()
        .unwrap();
    assert_eq!(
        dem, recipe,
        "[dem] of {CONFIG} against configs/table_3d_wide.toml"
    );

    let groups = splash::groups::Groups::of_provenance(prov).unwrap();
    let run = splash::groups::Groups::new(&physics, dem.dimension as u64, groups.drag_coefficient);
    assert_eq!(groups.mismatches(&run), Vec::<String>::new());
    // what its header states: 16 impacts per cell, Shields axis to 0.05
    let s = table.samples();
    assert!((0..s.cells()).all(|c| s.impacts_in(c) == 16));
    assert_eq!(table.axes().shields.last(), Some(&0.05));
}

/// `aeolian run --config configs/default_3d.toml` at one u* with few samples
/// (about 10 s): it runs on the 3D table, converges, and meets the floors the
/// default's run meets on the 2D table (`tests/run_cli.rs`): `u*_it` below the
/// fluid threshold, `Q(0.4 m/s)` in [0.005, 0.05] kg/m/s, the bed Shields
/// number below that of u*, under 1 % of the splash queries clamped.
#[test]
fn run_on_the_3d_config_succeeds() {
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_aeolian"))
        .current_dir(root())
        .args([
            "run",
            "--config",
            CONFIG,
            "--set",
            "steady.u_stars=[0.4]",
            "--set",
            "steady.samples=200",
            "--json",
            "--out",
            dir.path().to_str().unwrap(),
        ])
        .output()
        .expect("run aeolian");
    assert!(
        o.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON on stdout");
    let source = v["splash_source"].as_str().unwrap();
    assert!(source.ends_with(TABLE), "{source}");
    assert_eq!(v["converged"][0], true, "{v}");
    let th = v["impact_threshold"].as_f64().expect("a threshold");
    let ft = v["fluid_threshold"].as_f64().unwrap();
    assert!(th > 0.05 && th < ft, "u*_it = {th}, u*_ft = {ft}");
    let q = v["Q"][0].as_f64().unwrap();
    assert!((0.005..=0.05).contains(&q), "Q(0.4) = {q}");
    let shields_u = 0.4f64.powi(2) / ((2650.0 / 1.225 - 1.0) * 9.81 * 2.5e-4);
    let sb = v["shields_bed"][0].as_f64().unwrap();
    assert!(sb > 0.0 && sb < shields_u, "{sb} vs {shields_u}");
    let clamped = v["splash_clamped_fraction"][0].as_f64().unwrap();
    assert!(clamped < 0.01, "{clamped} of the queries clamped");
}

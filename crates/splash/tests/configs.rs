//! The `[table]` sections of the shipped configs parse and validate.

use splash::TableConfig;

fn table_section(path: &str) -> TableConfig {
    let text =
        std::fs::read_to_string(format!("{}/../../{path}", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let mut doc: toml::Table = text.parse().unwrap();
    let t = doc
        .remove("table")
        .map(|v| v.try_into::<TableConfig>().unwrap())
        .unwrap_or_default();
    t.validate().unwrap();
    t
}

#[test]
fn default_config_table_section_is_the_default() {
    assert_eq!(
        table_section("configs/default.toml"),
        TableConfig::default()
    );
}

#[test]
fn test_config_is_tiny() {
    let t = table_section("configs/table_test.toml");
    assert!(
        t.cells() * t.realizations <= 64,
        "{} impacts",
        t.cells() * t.realizations
    );
}

#[test]
fn unknown_key_is_an_error() {
    let e = "speedz = [1.0]"
        .parse::<toml::Table>()
        .unwrap()
        .try_into::<TableConfig>()
        .unwrap_err();
    assert!(e.to_string().contains("speedz"), "{e}");
}

/// `config` built `table`: the table's grid and impacts per cell are the
/// config's `[table]` section, and the `[dem]` it was built with (its
/// provenance) has the config's contact spring and impact duration (4e6
/// m g'/D and 2 sqrt(D/g) in every table config). Returns that stored
/// `[dem]` for further checks.
fn config_built_table(config: &str, table: &str) -> toml::Value {
    let t = table_section(config);
    let path = format!("{}/../../{table}", env!("CARGO_MANIFEST_DIR"));
    let table = splash::SplashTable::read_hdf5(std::path::Path::new(&path)).unwrap();
    assert_eq!(table.axes().speeds, t.speeds);
    assert_eq!(table.axes().angles, t.angles);
    assert_eq!(table.axes().shields, t.shields);
    let s = table.samples();
    assert!((0..s.cells()).all(|c| s.impacts_in(c) == t.realizations));
    let stored: toml::Table = table.provenance().config_toml.parse().unwrap();
    let dem = stored["dem"].clone();
    assert_eq!(dem["stiffness"].as_float(), Some(4e6));
    assert_eq!(dem["impact"]["duration"].as_float(), Some(2.0));
    dem
}

/// `configs/table_wide.toml` built `data/splash_table_wide.h5`.
#[test]
fn the_wide_config_is_the_wide_tables() {
    config_built_table("configs/table_wide.toml", "data/splash_table_wide.h5");
}

/// `configs/table_wide2.toml` built `data/splash_table_wide2.h5`, with the
/// stability limit raised for its 160 sqrt(gD) node.
#[test]
fn the_wide2_config_is_the_wide2_tables() {
    let dem = config_built_table("configs/table_wide2.toml", "data/splash_table_wide2.h5");
    assert_eq!(dem["max_overlap"].as_float(), Some(0.1));
}

/// `configs/table_3d.toml` built `data/splash_table_3d.h5`, in 3D with the
/// 3D-calibrated binary restitution.
#[test]
fn the_3d_config_is_the_3d_tables() {
    let dem = config_built_table("configs/table_3d.toml", "data/splash_table_3d.h5");
    assert_eq!(dem["dimension"].as_integer(), Some(3));
    assert_eq!(dem["restitution"].as_float(), Some(0.8188));
}

/// `configs/table_deep.toml` built `data/splash_table_deep.h5`: the wide2
/// grid on a 12-layer bed (the bed-size study, docs/splash-validation.md).
#[test]
fn the_deep_config_is_the_deep_tables() {
    let dem = config_built_table("configs/table_deep.toml", "data/splash_table_deep.h5");
    assert_eq!(dem["bed"]["layers"].as_integer(), Some(12));
    assert_eq!(dem["max_overlap"].as_float(), Some(0.1));
}

/// `configs/table_3d_wide.toml` built `data/splash_table_3d_wide.h5`: the 3D
/// DEM of `configs/table_3d.toml` on the wide2 grid (its 160 sqrt(gD) node,
/// hence the raised stability limit).
#[test]
fn the_3d_wide_config_is_the_3d_wide_tables() {
    let dem = config_built_table("configs/table_3d_wide.toml", "data/splash_table_3d_wide.h5");
    assert_eq!(dem["dimension"].as_integer(), Some(3));
    assert_eq!(dem["restitution"].as_float(), Some(0.8188));
    assert_eq!(dem["bed"]["layers"].as_integer(), Some(5));
    assert_eq!(dem["max_overlap"].as_float(), Some(0.1));
}

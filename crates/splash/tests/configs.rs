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

/// `config` built `table`: the table's grid, impacts per cell and beds are
/// the config's `[table]` section, and the `[dem]` it was built with (its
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
    assert_eq!(
        stored["table"]["beds"].as_integer(),
        Some(t.beds as i64),
        "{path}: beds"
    );
    let dem = stored["dem"].clone();
    assert_eq!(dem["stiffness"].as_float(), Some(4e6));
    assert_eq!(dem["impact"]["duration"].as_float(), Some(2.0));
    dem
}

/// The `[dem]` section of `config`, as TOML.
fn dem_section(config: &str) -> toml::Value {
    let text =
        std::fs::read_to_string(format!("{}/../../{config}", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let doc: toml::Table = text.parse().unwrap();
    doc["dem"].clone()
}

/// `configs/table_default.toml` built the shipped default
/// `data/splash_table.h5`: its grid (9 speeds x 7 angles x 4 Shields
/// numbers), 64 impacts per cell, the 12-layer bed and the stability limit
/// raised for the 160 sqrt(gD) node, in 2D.
#[test]
fn the_default_table_config_is_the_shipped_tables() {
    let dem = config_built_table("configs/table_default.toml", "data/splash_table.h5");
    assert_eq!(dem["bed"]["layers"].as_integer(), Some(12));
    assert_eq!(dem["max_overlap"].as_float(), Some(0.1));
    assert_eq!(dem["dimension"].as_integer(), Some(2));
    let t = table_section("configs/table_default.toml");
    assert_eq!((t.cells(), t.realizations, t.beds), (9 * 7 * 4, 64, 8));
}

/// The recipes of the tables no longer shipped (data/README.md: superseded
/// by `configs/table_default.toml` and `configs/table_3d_wide.toml`) stay
/// valid: their `[table]` sections parse and validate, with the grid and
/// impacts their headers state, and their `[dem]` is what the headers say
/// (benches, examples and scripts read them).
#[test]
fn the_recipes_of_the_dropped_tables_parse_and_validate() {
    // config, cells, impacts per cell, dimension, bed layers, max_overlap
    let recipes = [
        ("configs/table_wide.toml", 8 * 6 * 3, 32, None, None, None),
        (
            "configs/table_wide2.toml",
            9 * 7 * 3,
            32,
            None,
            None,
            Some(0.1),
        ),
        (
            "configs/table_deep.toml",
            9 * 7 * 3,
            32,
            None,
            Some(12),
            Some(0.1),
        ),
        (
            "configs/table_3d.toml",
            7 * 6 * 3,
            8,
            Some(3),
            Some(5),
            None,
        ),
    ];
    for (config, cells, realizations, dimension, layers, max_overlap) in recipes {
        let t = table_section(config);
        assert_eq!(
            (t.cells(), t.realizations),
            (cells, realizations),
            "{config}"
        );
        let dem = dem_section(config);
        assert_eq!(dem["stiffness"].as_float(), Some(4e6), "{config}");
        assert_eq!(dem["impact"]["duration"].as_float(), Some(2.0), "{config}");
        assert_eq!(
            dem.get("dimension").and_then(|d| d.as_integer()),
            dimension,
            "{config}"
        );
        let bed = dem.get("bed");
        assert_eq!(
            bed.and_then(|b| b["layers"].as_integer()),
            layers,
            "{config}"
        );
        assert_eq!(
            dem.get("max_overlap").and_then(|d| d.as_float()),
            max_overlap,
            "{config}"
        );
    }
    // the 3D recipe with the 3D-calibrated binary restitution
    assert_eq!(
        dem_section("configs/table_3d.toml")["restitution"].as_float(),
        Some(0.8188)
    );
}

/// `configs/table_3d_wide.toml` built `data/splash_table_3d_wide.h5`, the
/// shipped 3D alternative: the 3D DEM of `configs/table_3d.toml` on the
/// wide2 grid (its 160 sqrt(gD) node, hence the raised stability limit), 16
/// impacts per cell on the 20 x 8 D x 5-layer bed.
#[test]
fn the_3d_wide_config_is_the_3d_wide_tables() {
    let dem = config_built_table("configs/table_3d_wide.toml", "data/splash_table_3d_wide.h5");
    assert_eq!(table_section("configs/table_3d_wide.toml").realizations, 16);
    assert_eq!(dem["dimension"].as_integer(), Some(3));
    assert_eq!(dem["restitution"].as_float(), Some(0.8188));
    assert_eq!(dem["bed"]["layers"].as_integer(), Some(5));
    assert_eq!(dem["max_overlap"].as_float(), Some(0.1));
}

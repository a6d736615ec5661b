//! The composite config: one TOML file with a section per pipeline stage.
//!
//! Each stage crate owns (and validates) the struct of its section; this
//! module only composes them, applies `--set section.key=value` overrides on
//! the TOML tree before the typed parse (so an override is checked exactly like
//! the file), and reports errors that name the field.

use std::path::Path;

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};

/// The built-in default config (`configs/default.toml`), used when no
/// `--config` is given.
pub const DEFAULT_CONFIG: &str = include_str!("../configs/default.toml");

/// The whole config file.
#[derive(Debug, Clone, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    /// Master seed of every random stream of the run.
    pub seed: u64,
    /// Physical inputs (docs/model.md §0).
    pub physics: aeolian_core::Physics,
    /// The DEM splash model (docs/model.md §1).
    pub dem: dem::DemConfig,
    /// Saltation trajectories (docs/model.md §2).
    pub trajectory: trajectory::TrajectoryConfig,
    /// The splash-function table build.
    pub table: splash::TableConfig,
    /// The coupled steady state and its sweeps (docs/model.md §3).
    pub steady: steady::SteadyConfig,
}

impl Config {
    /// Validate every section.
    pub fn validate(&self) -> Result<()> {
        self.physics.validate()?;
        self.dem.validate(&self.physics)?;
        self.trajectory.validate()?;
        self.table.validate()?;
        self.steady.validate()?;
        Ok(())
    }

    /// The config as TOML text (stored as provenance in every output).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_else(|e| format!("# config not serialisable: {e}"))
    }
}

/// Longest value of `--set` echoed whole in a message.
const MAX_ECHO_CHARS: usize = 60;

/// Parse the right-hand side of `--set key=value` as a TOML value; a bare word
/// that is not valid TOML is taken as a string, but a number TOML cannot
/// hold (an integer beyond 64 bits, 100 000 digits) is refused as a number.
fn parse_override_value(key: &str, text: &str) -> Result<toml::Value> {
    let doc = format!("v = {text}");
    match doc.parse::<toml::Table>() {
        Ok(mut t) => Ok(t
            .remove("v")
            .unwrap_or(toml::Value::String(text.to_string()))),
        Err(_) if looks_numeric(text) => bail!(
            "--set {key}={}: not a number TOML holds: an integer is 64-bit, from \
             -9223372036854775808 to 9223372036854775807, a float 64-bit (e.g. 1e300)",
            aeolian_core::validate::shorten(text, MAX_ECHO_CHARS)
        ),
        Err(_) => Ok(toml::Value::String(text.to_string())),
    }
}

/// A deserialization error with the Rust type it names said in words
/// (`expected usize` -> `expected usize (a whole number >= 0)`).
fn plain_types(message: &str) -> String {
    [
        ("usize", "a whole number >= 0"),
        ("u64", "a whole number >= 0"),
        ("u32", "a whole number >= 0"),
        ("i64", "a whole number"),
        ("f64", "a number"),
    ]
    .iter()
    .fold(message.to_string(), |m, (ty, words)| {
        m.replace(
            &format!("expected {ty}"),
            &format!("expected {ty} ({words})"),
        )
    })
}

/// Does `text` look like a number (digits with a sign, a point, an exponent)?
fn looks_numeric(text: &str) -> bool {
    let t = text.trim_start_matches(['+', '-']);
    t.starts_with(|c: char| c.is_ascii_digit())
        && t.chars()
            .all(|c| c.is_ascii_digit() || "._eE+-".contains(c))
}

/// Apply one `section.key=value` override to a TOML tree.
pub fn apply_override(root: &mut toml::Table, spec: &str) -> Result<()> {
    let shown = aeolian_core::validate::shorten(spec, MAX_ECHO_CHARS);
    let Some((path, value)) = spec.split_once('=') else {
        bail!("--set `{shown}`: expected `section.key=value`");
    };
    let keys: Vec<&str> = path.trim().split('.').collect();
    if keys.iter().any(|k| k.is_empty()) {
        bail!("--set `{shown}`: empty key");
    }
    let mut table = root;
    for k in &keys[..keys.len() - 1] {
        let entry = table
            .entry(k.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        table = match entry {
            toml::Value::Table(t) => t,
            _ => bail!("--set `{shown}`: `{k}` is not a section"),
        };
    }
    table.insert(
        keys[keys.len() - 1].to_string(),
        parse_override_value(path.trim(), value.trim())?,
    );
    Ok(())
}

/// Load a config: the file (or the built-in default), then the overrides, then
/// the typed parse (`deny_unknown_fields`: a misspelt key is an error) and
/// validation.
pub fn load(path: Option<&Path>, overrides: &[String]) -> Result<Config> {
    let (text, name) = match path {
        Some(p) => (
            aeolian_core::input::read_text(p, "--config", MAX_CONFIG_BYTES)?,
            p.display().to_string(),
        ),
        None => (
            DEFAULT_CONFIG.to_string(),
            "built-in default config".to_string(),
        ),
    };
    let cfg = from_text(&text, &name, overrides)?;
    check_table_file(&cfg)?;
    Ok(cfg)
}

/// Largest config file read (`--config /dev/zero` read until memory ran
/// out): a hundred times the largest config in configs/.
pub const MAX_CONFIG_BYTES: u64 = 1 << 20;

/// The splash table a config reads (`steady.table`), when it exists, must
/// be a regular file: HDF5 would block forever opening a FIFO.
fn check_table_file(cfg: &Config) -> Result<()> {
    if cfg.steady.splash.reads_table() {
        let p = steady::config::resolve_table(&cfg.steady.table);
        if std::fs::metadata(&p).is_ok() {
            aeolian_core::input::regular_file(&p, "steady.table")?;
        }
    }
    Ok(())
}

/// [`load`] from TOML text; `name` is used in error messages.
pub fn from_text(text: &str, name: &str, overrides: &[String]) -> Result<Config> {
    let mut tree: toml::Table = text.parse().with_context(|| format!("parsing {name}"))?;
    for o in overrides {
        apply_override(&mut tree, o)?;
    }
    // name the overrides too: the offending value may be one of them, or a
    // key whose allowed range another override changed
    let source = if overrides.is_empty() {
        name.to_string()
    } else {
        let sets: Vec<String> = overrides
            .iter()
            .map(|o| {
                format!(
                    "--set {}",
                    aeolian_core::validate::shorten(o, MAX_ECHO_CHARS)
                )
            })
            .collect();
        format!("{name} with {}", sets.join(" "))
    };
    let cfg: Config = Config::deserialize(tree)
        .map_err(|e| anyhow::anyhow!(plain_types(&e.to_string())))
        .with_context(|| format!("in {source}"))?;
    cfg.validate().with_context(|| format!("in {source}"))?;
    Ok(cfg)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An invalid value after overrides names the file and the overrides, and
    /// the key with its allowed range.
    #[test]
    fn an_invalid_override_is_named_with_the_config() {
        let e = load(None, &["steady.average_generations=true".to_string()]).unwrap_err();
        let msg = format!("{e:#}");
        assert!(
            msg.contains("built-in default config with --set steady.average_generations=true"),
            "{msg}"
        );
        assert!(
            msg.contains("steady.generations") && msg.contains(">= 7"),
            "{msg}"
        );
        let e = load(None, &[]).map(|_| ());
        assert!(e.is_ok());
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig { cases: 256, ..Default::default() })]

        /// Any `--set` text is applied or refused with an error, never a panic.
        #[test]
        fn any_override_is_applied_or_refused(
            key in proptest::prop_oneof![
                proptest::strategy::Just("physics.diameter".to_string()),
                proptest::strategy::Just("dem.bed.width".to_string()),
                proptest::strategy::Just("table.speeds".to_string()),
                proptest::strategy::Just("steady.u_stars".to_string()),
                proptest::strategy::Just("trajectory.max_steps".to_string()),
                proptest::strategy::Just("seed".to_string()),
                "[a-z._]{0,24}",
            ],
            value in proptest::prop_oneof![
                proptest::strategy::Just("nan".to_string()),
                proptest::strategy::Just("inf".to_string()),
                proptest::strategy::Just("-1e308".to_string()),
                proptest::strategy::Just("[1e400]".to_string()),
                proptest::strategy::Just("18446744073709551616".to_string()),
                "[ -~]{0,24}",
            ],
        ) {
            let _ = load(None, &[format!("{key}={value}")]);
            let _ = load(None, std::slice::from_ref(&key));
        }

        /// Any text as a config file is loaded or refused, never a panic.
        #[test]
        fn any_config_text_is_loaded_or_refused(text in "[ -~\n]{0,200}") {
            let _ = from_text(&text, "fuzz", &[]);
        }

        /// The default config with one numeric key set to any float is
        /// loaded (then valid) or refused naming that key.
        #[test]
        fn any_float_for_a_numeric_key_is_validated(
            key in proptest::sample::select(vec![
                "physics.diameter", "physics.grain_density", "physics.fluid_density",
                "physics.viscosity", "physics.gravity", "dem.friction", "dem.bed.width",
                "dem.bed.span", "dem.impact.duration", "trajectory.rtol", "steady.samples",
            ]),
            v in proptest::num::f64::ANY,
        ) {
            match load(None, &[format!("{key}={v:?}")]) {
                Ok(c) => proptest::prop_assert!(c.validate().is_ok()),
                Err(e) => {
                    let msg = format!("{e:#}");
                    let leaf = key.rsplit('.').next().unwrap();
                    proptest::prop_assert!(msg.contains(leaf) || msg.contains("parsing"), "{key}={v:?}: {msg}");
                }
            }
        }
    }

    #[test]
    fn default_config_loads() {
        load(None, &[]).unwrap();
    }

    #[test]
    fn override_applies_and_is_validated() {
        let c = load(None, &["physics.diameter=3e-4".into(), "seed=9".into()]).unwrap();
        assert_eq!(c.physics.diameter, 3e-4);
        assert_eq!(c.seed, 9);
        let e = load(None, &["physics.diameter=-1".into()]).unwrap_err();
        assert!(format!("{e:#}").contains("physics.diameter"), "{e:#}");
    }

    #[test]
    fn unknown_key_is_an_error() {
        let e = load(None, &["physics.diamter=1".into()]).unwrap_err();
        assert!(format!("{e:#}").contains("diamter"), "{e:#}");
    }
}

#[cfg(test)]
mod shipped_configs {
    /// Every config in `configs/` loads and validates.
    #[test]
    fn every_config_in_configs_loads() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs");
        let mut n = 0;
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "toml") {
                super::load(Some(&p), &[]).unwrap_or_else(|e| panic!("{}: {e:#}", p.display()));
                n += 1;
            }
        }
        assert!(n >= 3, "configs found: {n}");
    }

    /// The built-in default equals every section's `Default` (the file
    /// documents the defaults, it does not change them).
    #[test]
    fn default_file_equals_the_code_defaults() {
        let c = super::load(None, &[]).unwrap();
        assert_eq!(c.physics, aeolian_core::Physics::default());
        assert_eq!(c.dem, dem::DemConfig::default());
    }
}

//! `[steady]`: the coupled steady state, its thresholds and its u* sweep.

use aeolian_core::ConfigError;
use aeolian_core::validate;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Which splash function the steady state uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum SplashSource {
    /// The DEM-built splash table at `steady.table`.
    #[default]
    Table,
    /// The closed-form `splash::SyntheticSplash::illustrative` laws (no DEM;
    /// for tests and comparisons, not a physical prediction).
    Synthetic,
    /// The published splash law of COMSALT, `splash::KokRenno2009` (Kok &
    /// Renno 2009): the swap test of the driver without the DEM.
    Literature,
    /// The smooth law fitted across the cells of the table at
    /// `steady.table` (`splash::SplashFit`, stored in the table file by
    /// `aeolian table fit`).
    Fit,
}

impl SplashSource {
    /// What a run reports as its splash (`splash_source`): the table's path,
    /// or the name of the analytic law.
    pub fn describe(self, table: &str) -> String {
        match self {
            SplashSource::Table => format!("table:{table}"),
            SplashSource::Synthetic => "synthetic:illustrative".into(),
            SplashSource::Literature => "literature:Kok & Renno 2009 (COMSALT)".into(),
            SplashSource::Fit => format!("fit:{table}"),
        }
    }

    /// Does this source read the table file `steady.table`?
    pub fn reads_table(self) -> bool {
        matches!(self, SplashSource::Table | SplashSource::Fit)
    }
}

// The burn-in constants of the statistics over coupled generations (the
// driver's errors and averages; the config check needs the latter).

/// Coupled generations left out of the generation spread of `Q` and `R`
/// ([`crate::driver::generation_errors`]): generation 0 flies the clean stage's population,
/// bred in the log-law wind, and generation 1 its offspring, which still carry
/// less flux than the stationary state (default config, shipped table, 48
/// seeds, 24 generations: mean `Q(0.2 m/s)` 1.96 and 0.80 g/m/s at
/// generations 0 and 1, 0.86-1.00 at every generation from 2 to 23;
/// docs/steady.md, "Uncertainties").
pub const SPREAD_BURN_IN: usize = 2;
/// The generation spread is used from this many generations past the burn-in
/// on (the default six generations give four).
pub const SPREAD_MIN_GENERATIONS: usize = 3;
/// Coupled generations left out of the averages of `steady.average_generations`:
/// those not yet relaxed from the clean stage's population, bred in the
/// log-law wind. Mean `Q` over 48 seeds and 24 generations, against the mean
/// of the later generations (standard error of one generation's mean in
/// brackets): default config on the shipped table at u* = 0.4 m/s, 14.56
/// and 14.25 g/m/s at generations 1 and 2 against 15.10 (0.18); the
/// literature splash at 300 samples, 0.4 m/s: 34.7, 31.5 and 30.7 at
/// generations 1-3 against 29.3 (0.46), generation 4 at 29.2. So averages
/// start at generation 4.
pub const AVERAGE_BURN_IN: usize = 4;
/// Averages need at least this many generations from [`AVERAGE_BURN_IN`] on:
/// `steady.generations >= 7` with `steady.average_generations`.
pub const AVERAGE_MIN_GENERATIONS: usize = 3;

/// Section `[steady]` (docs/model.md §3). Every key is documented in
/// `configs/default.toml` and `docs/steady.md`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SteadyConfig {
    /// Splash function: `table` (default), `synthetic`, `literature` or `fit`.
    pub splash: SplashSource,
    /// Path of the splash table (HDF5, docs/hdf5.md), used with `splash =
    /// "table"` and (its fitted law) `splash = "fit"`; a relative path that
    /// does not exist from the working directory is taken from the source
    /// tree ([`SteadyConfig::table_path`]).
    pub table: String,
    /// If set, every splash query uses this Shields number instead of the
    /// bed's `tau*_b` (the frozen-`tau*` comparison of docs/model.md §3.5).
    pub frozen_shields: Option<f64>,
    /// Lift-off samples per generation of the population.
    pub samples: usize,
    /// Generations of the population in the clean (log-law) wind, which give
    /// the replacement capacity at vanishing transport.
    pub clean_generations: usize,
    /// Generations of the population in the grain-modified wind (>= 2; all
    /// but the last are solved to `generation_tolerance` only, unless
    /// `average_generations`).
    pub generations: usize,
    /// Report `R`, `Q` and the concentration and mass-flux profiles of a
    /// converged state as means over the stationary generations (from
    /// [`AVERAGE_BURN_IN`] = 4 on; needs `generations >= 7`, e.g. 8 for four
    /// of them), with their standard error divided by the square root of
    /// their number; those generations are then solved to the final
    /// tolerances, not `generation_tolerance` (docs/steady.md,
    /// "Uncertainties": cost and gain). Off by default.
    pub average_generations: bool,
    /// Trajectory ensembles allowed per wind solve, and wind solves per
    /// search of the bed stress fraction.
    pub max_iterations: usize,
    /// Convergence: `|<P_reb + N_ej> - 1|` below this.
    pub replacement_tolerance: f64,
    /// Convergence: `max_z |tau_f + tau_g - rho_f u*^2| / (rho_f u*^2)` below this.
    pub momentum_tolerance: f64,
    /// Looser tolerance (both residuals) of the solves of the intermediate generations.
    pub generation_tolerance: f64,
    /// Stationarity of the population: the final state's offspring, flown in
    /// the final wind, must replace themselves `1 +- max(this, 4.24 x their
    /// Monte Carlo error)` times per impact \[-\].
    pub population_tolerance: f64,
    /// Initial under-relaxation `omega` of the grain-borne stress in the wind
    /// iteration, in (0, 1] (halved automatically when the iteration overshoots).
    pub wind_relaxation: f64,
    /// Critical Shields number of the fluid threshold (from the DEM mobility
    /// experiment; the seed paper finds about 0.03).
    pub critical_shields: f64,
    /// Lower end of the search bracket of the impact threshold \[m/s\].
    pub threshold_u_star_min: f64,
    /// Upper end of the bracket \[m/s\].
    pub threshold_u_star_max: f64,
    /// The search stops when the bracket is narrower than this \[m/s\].
    pub threshold_tolerance: f64,
    /// Friction velocities of the `Q(u*)` sweep \[m/s\], strictly increasing.
    pub u_stars: Vec<f64>,
    /// Hops whose apex is below this many grain diameters count as reptation,
    /// the others as saltation (`crate::diagnostics`) \[D\].
    pub reptation_height: f64,
    /// Height range of the exponential fit of the mass-flux profile \[m\]
    /// (default: the traps of Namikas 2003 above the lowest, 1-33 cm).
    pub efold_fit_min: f64,
    pub efold_fit_max: f64,
    /// Bootstrap replicas of the splash table's stored impacts for the
    /// splash part of the uncertainty of `Q` and `u*_it` (0: not computed;
    /// each replica recomputes the threshold and the whole sweep).
    pub splash_replicas: usize,
    /// Use only the first this many impacts of every cell of the table (0:
    /// all): the table a build with `realizations = table_impacts` would
    /// have written, for the convergence study of docs/splash-validation.md.
    pub table_impacts: usize,
}

impl Default for SteadyConfig {
    fn default() -> Self {
        Self {
            splash: SplashSource::Table,
            table: "data/splash_table.h5".into(),
            frozen_shields: None,
            samples: 1000,
            clean_generations: 6,
            generations: 6,
            average_generations: false,
            max_iterations: 60,
            replacement_tolerance: 1e-4,
            momentum_tolerance: 1e-4,
            generation_tolerance: 1e-2,
            population_tolerance: 0.01,
            wind_relaxation: 1.0,
            critical_shields: 0.03,
            threshold_u_star_min: 0.05,
            threshold_u_star_max: 1.0,
            threshold_tolerance: 1e-3,
            u_stars: vec![0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45, 0.5, 0.6],
            reptation_height: crate::diagnostics::DEFAULT_REPTATION_HEIGHT_D,
            efold_fit_min: crate::diagnostics::DEFAULT_EFOLD_FIT_RANGE.0,
            efold_fit_max: crate::diagnostics::DEFAULT_EFOLD_FIT_RANGE.1,
            splash_replicas: 0,
            table_impacts: 0,
        }
    }
}

/// Resolve a splash-table path: as given if it is absolute or exists
/// (relative to the working directory), else relative to the source tree
/// this crate was built in, so that the shipped `data/splash_table.h5` is
/// found from anywhere (the binary, the tests, the benches and the examples,
/// whose working directories differ).
pub fn resolve_table(path: &str) -> PathBuf {
    let p = PathBuf::from(path);
    if p.is_absolute() || p.exists() {
        return p;
    }
    let in_tree = source_root().join(path);
    if in_tree.exists() { in_tree } else { p }
}

/// The workspace root: two levels above this crate's manifest.
fn source_root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .and_then(Path::parent)
        .expect("crates/steady sits two levels below the workspace root")
}

/// Most friction velocities of one sweep (`steady.u_stars`): 100 times the
/// default sweep's ten (30 001 points were accepted, hours of work at about
/// a second a point).
pub const MAX_SWEEP_POINTS: usize = 1000;

impl SteadyConfig {
    /// `table`, resolved ([`resolve_table`]).
    pub fn table_path(&self) -> PathBuf {
        resolve_table(&self.table)
    }

    /// What a run reports as its splash (`splash_source`):
    /// [`SplashSource::describe`] of `steady.table`, and, with
    /// `steady.table_impacts` = k > 0, that only the first k impacts per
    /// cell were used (for `fit`: refitted to them).
    pub fn splash_description(&self) -> String {
        let base = self.splash.describe(&self.table);
        match (self.splash, self.table_impacts) {
            (SplashSource::Table, k) if k > 0 => format!("{base} (first {k} impacts per cell)"),
            (SplashSource::Fit, k) if k > 0 => {
                format!("{base} (refitted to the first {k} impacts per cell)")
            }
            _ => base,
        }
    }

    /// Validate every field; errors name the field (`steady.<key>`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.splash.reads_table() && self.table.trim().is_empty() {
            return Err(ConfigError::new(
                "steady.table",
                "\"\"",
                "a path to a splash table",
            ));
        }
        if let Some(t) = self.frozen_shields {
            validate::closed("steady.frozen_shields", t, 0.0, splash::MAX_SHIELDS)?;
        }
        validate::count("steady.samples", self.samples, 16, 10_000_000)?;
        validate::count("steady.clean_generations", self.clean_generations, 1, 1000)?;
        validate::count("steady.generations", self.generations, 2, 1000)?;
        let averaged = AVERAGE_BURN_IN + AVERAGE_MIN_GENERATIONS;
        if self.average_generations && self.generations < averaged {
            return Err(ConfigError::new(
                "steady.generations",
                self.generations,
                format!(
                    ">= {averaged} with steady.average_generations = true (the averages are over \
                     generations {AVERAGE_BURN_IN} to the last, at least {AVERAGE_MIN_GENERATIONS} of them)"
                ),
            ));
        }
        validate::count("steady.max_iterations", self.max_iterations, 2, 100_000)?;
        validate::open(
            "steady.replacement_tolerance",
            self.replacement_tolerance,
            0.0,
            1.0,
        )?;
        validate::open(
            "steady.momentum_tolerance",
            self.momentum_tolerance,
            0.0,
            1.0,
        )?;
        validate::open(
            "steady.generation_tolerance",
            self.generation_tolerance,
            0.0,
            1.0,
        )?;
        validate::open(
            "steady.population_tolerance",
            self.population_tolerance,
            0.0,
            1.0,
        )?;
        validate::left_open("steady.wind_relaxation", self.wind_relaxation, 0.0, 1.0)?;
        validate::open(
            "steady.critical_shields",
            self.critical_shields,
            0.0,
            splash::MAX_SHIELDS,
        )?;
        validate::positive("steady.threshold_u_star_min", self.threshold_u_star_min)?;
        if !(self.threshold_u_star_max > self.threshold_u_star_min
            && self.threshold_u_star_max.is_finite())
        {
            return Err(ConfigError::new(
                "steady.threshold_u_star_max",
                self.threshold_u_star_max,
                format!(
                    "finite and > steady.threshold_u_star_min = {}",
                    self.threshold_u_star_min
                ),
            ));
        }
        validate::positive("steady.threshold_tolerance", self.threshold_tolerance)?;
        validate::axis(
            "steady.u_stars",
            &self.u_stars,
            0.0,
            aeolian_core::physics::U_STAR_MAX,
        )?;
        validate::count(
            "steady.u_stars (its number of points)",
            self.u_stars.len(),
            1,
            MAX_SWEEP_POINTS,
        )?;
        validate::count("steady.splash_replicas", self.splash_replicas, 0, 1000)?;
        validate::count("steady.table_impacts", self.table_impacts, 0, 1_000_000)?;
        validate::open("steady.reptation_height", self.reptation_height, 0.0, 1e6)?;
        validate::positive("steady.efold_fit_min", self.efold_fit_min)?;
        if !(self.efold_fit_max > self.efold_fit_min && self.efold_fit_max.is_finite()) {
            return Err(ConfigError::new(
                "steady.efold_fit_max",
                self.efold_fit_max,
                format!("finite and > steady.efold_fit_min = {}", self.efold_fit_min),
            ));
        }
        if self.u_stars[0] <= 0.0 {
            return Err(ConfigError::new(
                "steady.u_stars[0]",
                self.u_stars[0],
                "(0, 100]",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn table_paths_resolve_from_the_working_directory_then_the_source_tree() {
        // tests run in crates/steady, where `data/` does not exist
        let shipped = "data/splash_table.h5";
        assert!(!std::path::Path::new(shipped).exists());
        let r = super::resolve_table(shipped);
        assert!(r.is_absolute() && r.exists(), "{}", r.display());
        assert!(r.ends_with(shipped) && !r.to_string_lossy().contains(".."));
        // found from the working directory first
        assert_eq!(
            super::resolve_table("Cargo.toml"),
            std::path::Path::new("Cargo.toml")
        );
        // a path found nowhere is kept as given, for the error to name it
        assert_eq!(
            super::resolve_table("no/such.h5"),
            std::path::Path::new("no/such.h5")
        );
        let abs = "/no/such/table.h5";
        assert_eq!(super::resolve_table(abs), std::path::Path::new(abs));
    }

    #[test]
    fn the_splash_description_says_how_many_impacts_were_used() {
        let mut c = SteadyConfig {
            table: "t.h5".into(),
            ..SteadyConfig::default()
        };
        assert_eq!(c.splash_description(), "table:t.h5");
        c.table_impacts = 8;
        assert_eq!(
            c.splash_description(),
            "table:t.h5 (first 8 impacts per cell)"
        );
        c.splash = SplashSource::Fit;
        assert_eq!(
            c.splash_description(),
            "fit:t.h5 (refitted to the first 8 impacts per cell)"
        );
        c.splash = SplashSource::Literature;
        assert_eq!(
            c.splash_description(),
            "literature:Kok & Renno 2009 (COMSALT)"
        );
    }
    use super::*;

    /// Averages over generations need generations 4, 5, 6 at least: 7 with
    /// generation 0; the error names the key and the bound.
    #[test]
    fn averaging_needs_seven_generations() {
        let mut c = SteadyConfig {
            average_generations: true,
            generations: 6,
            ..SteadyConfig::default()
        };
        let e = c.validate().unwrap_err();
        assert_eq!(e.field, "steady.generations");
        assert!(e.to_string().contains(">= 7"), "{e}");
        c.generations = 7;
        c.validate().unwrap();
        c.average_generations = false;
        c.generations = 2;
        c.validate().unwrap();
    }

    #[test]
    fn every_source_names_itself() {
        assert_eq!(SplashSource::Fit.describe("t.h5"), "fit:t.h5");
        assert_eq!(SplashSource::Table.describe("t.h5"), "table:t.h5");
        let c: SteadyConfig = toml::from_str("splash = \"fit\"").unwrap();
        assert_eq!(c.splash, SplashSource::Fit);
        assert!(SplashSource::Fit.reads_table() && !SplashSource::Literature.reads_table());
    }

    #[test]
    fn default_is_valid() {
        SteadyConfig::default().validate().unwrap();
    }

    #[test]
    fn errors_name_the_field() {
        let d = SteadyConfig::default;
        let field = |c: SteadyConfig| c.validate().unwrap_err().field;
        assert_eq!(field(SteadyConfig { samples: 3, ..d() }), "steady.samples");
        assert_eq!(
            field(SteadyConfig {
                wind_relaxation: 0.0,
                ..d()
            }),
            "steady.wind_relaxation"
        );
        assert_eq!(
            field(SteadyConfig {
                replacement_tolerance: -1.0,
                ..d()
            }),
            "steady.replacement_tolerance"
        );
        assert_eq!(
            field(SteadyConfig {
                frozen_shields: Some(-0.1),
                ..d()
            }),
            "steady.frozen_shields"
        );
        assert_eq!(
            field(SteadyConfig {
                threshold_u_star_max: 0.01,
                ..d()
            }),
            "steady.threshold_u_star_max"
        );
        assert_eq!(
            field(SteadyConfig {
                u_stars: vec![0.3, 0.2],
                ..d()
            }),
            "steady.u_stars[1]"
        );
        assert_eq!(
            field(SteadyConfig {
                u_stars: vec![0.0, 0.2],
                ..d()
            }),
            "steady.u_stars[0]"
        );
        assert_eq!(
            field(SteadyConfig {
                reptation_height: -1.0,
                ..d()
            }),
            "steady.reptation_height"
        );
        assert_eq!(
            field(SteadyConfig {
                efold_fit_max: 0.001,
                ..d()
            }),
            "steady.efold_fit_max"
        );
        assert_eq!(
            field(SteadyConfig {
                table: " ".into(),
                ..d()
            }),
            "steady.table"
        );
        SteadyConfig {
            table: String::new(),
            splash: SplashSource::Synthetic,
            ..d()
        }
        .validate()
        .unwrap();
        assert_eq!(
            field(SteadyConfig {
                table: String::new(),
                splash: SplashSource::Fit,
                ..d()
            }),
            "steady.table"
        );
    }
}

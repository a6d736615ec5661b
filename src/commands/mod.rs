//! One module per subcommand. Each parses its own flags, loads the config
//! through [`crate::Common`], runs its stage and prints either a human summary
//! or (with `--json`) a JSON object whose keys are a documented contract.

use clap::Subcommand;

use crate::Common;

pub mod bed;
pub mod calibrate;
pub mod dims;
pub mod hop;
pub mod impact;
pub mod mobility;
pub mod outputs;
pub mod run;
pub mod seed_figures;
pub mod shields;
pub mod splash_validation;
pub mod table;
pub mod table_fit;

#[derive(Debug, Subcommand)]
pub enum Command {
    /// THE MAIN JOB: transport rate versus friction velocity, thresholds,
    /// profiles (coupled steady state on the shipped splash table).
    Run(run::RunArgs),
    /// Shields-number sensitivity: Q(u*) with the full versus frozen-tau* splash.
    Shields(shields::ShieldsArgs),
    /// One saltation trajectory (or an ensemble) in the log-law wind.
    Hop(hop::HopArgs),
    /// Prepare a settled bed (DEM) and save it to HDF5.
    Bed(bed::BedArgs),
    /// DEM impacts at one condition and their splash statistics.
    Impact(impact::ImpactArgs),
    /// Fixed-bed restitution calibration of the normal damping (DEM).
    Calibrate(calibrate::CalibrateArgs),
    /// Bed mobility probability versus Shields number, no impact (DEM).
    Mobility(mobility::MobilityArgs),
    /// Build the splash-function table with the DEM (resumable).
    Table(table::TableArgs),
    /// Regenerate the seed paper's figures 1-7 (DEM) as SVG + HDF5.
    SeedFigures(seed_figures::SeedFiguresArgs),
    /// The DEM splash beside published experiments (Beladjine et al. 2007,
    /// Anderson & Haff 1991): restitution, rebound angle and probability.
    SplashValidation(splash_validation::SplashValidationArgs),
}

pub fn dispatch(common: &Common, cmd: &Command) -> anyhow::Result<()> {
    // every output checked before any work, then claimed (one lock over the
    // set) for as long as the command runs
    let _claim = outputs::claim(common, cmd)?;
    match cmd {
        Command::Run(a) => run::run(common, a),
        Command::Shields(a) => shields::run(common, a),
        Command::Hop(a) => hop::run(common, a),
        Command::Bed(a) => bed::run(common, a),
        Command::Impact(a) => impact::run(common, a),
        Command::Calibrate(a) => calibrate::run(common, a),
        Command::Mobility(a) => mobility::run(common, a),
        Command::Table(a) => table::run(common, a),
        Command::SeedFigures(a) => seed_figures::run(common, a),
        Command::SplashValidation(a) => splash_validation::run(common, a),
    }
}

/// Default bound on the impacts one DEM study may ask for (`--max-impacts`
/// of seed-figures and splash-validation): 1e5, far above their default
/// plans (about 640 and 350 impacts) and every documented run.
pub const DEFAULT_MAX_IMPACTS: f64 = 1e5;

/// Impacts at or above this are announced on stderr before they start.
const ANNOUNCED_IMPACTS: f64 = 1e4;

/// Refuse a study of `impacts` (its factors `how`) beyond `max`
/// (`--max-impacts`, itself checked), naming both; announce a long one.
pub fn check_total_impacts(impacts: f64, how: &str, max: f64) -> anyhow::Result<()> {
    aeolian_core::validate::positive("--max-impacts", max)?;
    aeolian_core::validate::total("--max-impacts", "impacts", how, impacts, max)?;
    if impacts >= ANNOUNCED_IMPACTS {
        eprintln!(
            "about {} DEM impacts ({how}): a long run",
            aeolian_core::validate::number(impacts)
        );
    }
    Ok(())
}

/// Print `value` as pretty JSON on stdout.
pub fn print_json(value: &serde_json::Value) {
    println!(
        "{}",
        serde_json::to_string_pretty(value).expect("JSON values always serialise")
    );
}

/// `show(v)` for a finite `v`, else `undefined` (the text for a statistic
/// without samples or without degrees of freedom), so that the printed
/// summaries never show `NaN`.
pub fn finite_or(v: f64, undefined: &str, show: impl Fn(f64) -> String) -> String {
    if v.is_finite() {
        show(v)
    } else {
        undefined.to_string()
    }
}

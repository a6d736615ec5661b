//! `aeolian impact`: one or many impacts at one condition, with the splash
//! statistics of docs/model.md §1.3.
//!
//! JSON keys: `impacts`, `rebound_probability`, `restitution_mean`,
//! `rebound_angle_mean`, `ejecta_mean`, `ejecta_speed_mean`,
//! `ejecta_speed_var`, `ejecta_angle_mean`, `ejecta_angle_var` (speeds in
//! sqrt(gD), angles in degrees above horizontal), plus `wind_mobilized`
//! (ejecta left out because the control run ejects them too),
//! `particle_steps_per_second` and `seconds`.

use clap::Args;
use rayon::prelude::*;
use serde_json::json;

use super::outputs::Outputs;
use crate::Common;
use crate::config::Config;
use splash::build::{Beds, realization, to_record};

#[derive(Debug, Clone, Args)]
pub struct ImpactArgs {
    /// Impact speed [sqrt(gD)], in (0, 1000].
    #[arg(long)]
    pub speed: f64,
    /// Impact angle below horizontal [deg], in (0, 90].
    #[arg(long)]
    pub angle: f64,
    /// Shields number of the wind on the bed.
    #[arg(long, default_value_t = 0.0)]
    pub shields: f64,
    /// Number of impacts (positions shifted along the bed, cycling over beds).
    #[arg(long, default_value_t = 1)]
    pub impacts: usize,
    /// Number of independently prepared beds, at most --impacts.
    #[arg(long, default_value_t = 1)]
    pub beds: usize,
    /// Store positions and contact forces of the first impact every this many
    /// sqrt(D/g) (> 0; HDF5, at --out, default out/impact_trace.h5; --out is
    /// written only with --trace).
    #[arg(long)]
    pub trace: Option<f64>,
}

impl ImpactArgs {
    /// Every number in the range of its config key (`--speed` like
    /// `table.speeds`, `--impacts` like `table.realizations`), and the memory
    /// a `--trace` takes within the machine's; errors name the flag.
    pub fn validate<const D: usize>(&self, cfg: &Config) -> Result<(), aeolian_core::ConfigError> {
        use aeolian_core::validate;
        validate::left_open("--speed", self.speed, 0.0, splash::MAX_SPEED)?;
        validate::left_open("--angle", self.angle, 0.0, 90.0)?;
        validate::closed("--shields", self.shields, 0.0, 1.0)?;
        validate::count("--impacts", self.impacts, 1, splash::MAX_REALIZATIONS)?;
        // the impacts cycle over the beds: a bed beyond --impacts would go unused
        validate::count("--beds", self.beds, 1, self.impacts)?;
        if let Some(dt) = self.trace {
            validate::positive("--trace", dt)?;
            let snapshots = (cfg.dem.impact.duration / dt).ceil() + 1.0;
            let grains = dem::bed::estimated_grains::<D>(&cfg.dem) + 1.0;
            aeolian_core::memory::check(
                "--trace",
                &format!("{snapshots:.3e} snapshots of {grains:.0} grains"),
                snapshots * grains * (D as f64 + 2.0) * 8.0,
            )?;
        }
        Ok(())
    }
}

/// Where the trace goes without `--out`.
pub const DEFAULT_OUT: &str = "out/impact_trace.h5";

/// The outputs: the trace with `--trace`. `--out` without `--trace` is
/// refused: it would write nothing (the statistics are printed).
pub fn outputs(common: &Common, a: &ImpactArgs) -> anyhow::Result<Outputs> {
    match (a.trace, &common.out) {
        (Some(_), _) => Ok(Outputs::file(common.out_or(DEFAULT_OUT))),
        (None, Some(out)) => anyhow::bail!(
            "--out {} is written only with --trace DT (the trace of the first impact, every DT \
             sqrt(D/g)); add --trace, or drop --out (the statistics are printed)",
            out.display()
        ),
        (None, None) => Ok(Outputs::default()),
    }
}

fn go<const D: usize>(cfg: &Config, common: &Common, a: &ImpactArgs) -> anyhow::Result<()> {
    a.validate::<D>(cfg)?;
    let p = &cfg.physics;
    let spec = dem::experiments::impact::ImpactSpec {
        speed: a.speed,
        angle: a.angle,
        shields: a.shields,
        aim_x: 0.5,
        aim_y: 0.5,
    };
    spec.validate()?;
    let t = std::time::Instant::now();
    let beds = Beds::<D>::prepare(
        &cfg.dem,
        p,
        cfg.seed,
        a.beds,
        &[a.shields],
        cfg.dem.impact.control,
    )?;
    let t_imp = std::time::Instant::now();
    let results = (0..a.impacts)
        .into_par_iter()
        .map(|r| {
            realization(
                &beds, &cfg.dem, p, cfg.seed, 0, r, a.speed, a.angle, a.shields,
            )
        })
        .collect::<splash::Result<Vec<_>>>()?;
    let impact_secs = t_imp.elapsed().as_secs_f64();
    let records: Vec<splash::ImpactRecord> = results.iter().map(|(_, r)| r.clone()).collect();
    let flagged: usize = results.iter().map(|(o, _)| to_record(o, p).1).sum();
    let psteps: u64 = results.iter().map(|(o, _)| o.particle_steps).sum();
    let s = splash::CellStats::from_records(&records, a.speed);
    if let Some(dt) = a.trace {
        let out = common.out_or(DEFAULT_OUT);
        let (_, tr) = dem::experiments::impact::run_impact(
            &beds.beds[0],
            &spec,
            &cfg.dem,
            p,
            None,
            Some(dt),
        )?;
        crate::trace_io::write_trace::<D>(
            &out,
            tr.as_ref().expect("trace requested"),
            &crate::provenance(cfg),
        )?;
        if !common.json {
            println!("trace written to {}", out.display());
        }
    }
    let secs = t.elapsed().as_secs_f64();
    let rate = psteps as f64 / impact_secs / rayon::current_num_threads() as f64;
    if common.json {
        super::print_json(&json!({
            "impacts": a.impacts,
            "rebound_probability": s.rebound_probability,
            "restitution_mean": s.restitution_mean,
            "rebound_angle_mean": s.rebound_angle_mean,
            "ejecta_mean": s.ejecta_mean,
            "ejecta_speed_mean": s.ejection_speed_mean,
            "ejecta_speed_var": s.ejection_speed_var,
            "ejecta_angle_mean": s.ejection_angle_mean,
            "ejecta_angle_var": s.ejection_angle_var,
            "wind_mobilized": flagged,
            "particle_steps_per_second": rate,
            "seconds": secs,
        }));
    } else {
        println!(
            "{} impacts at V = {} sqrt(gD), alpha = {} deg, tau* = {} ({D}D)",
            a.impacts, a.speed, a.angle, a.shields
        );
        println!("  rebound probability  {:.3}", s.rebound_probability);
        println!(
            "  restitution          {}",
            mean_and_variance(s.restitution_mean, s.restitution_var, 3, "")
        );
        println!(
            "  rebound angle        {}",
            mean_and_variance(s.rebound_angle_mean, s.rebound_angle_var, 1, " deg")
        );
        println!(
            "  ejecta per impact    {}",
            mean_and_variance(s.ejecta_mean, s.ejecta_var, 2, "")
        );
        println!(
            "  ejection speed       {}",
            mean_and_variance(s.ejection_speed_mean, s.ejection_speed_var, 3, " sqrt(gD)")
        );
        println!(
            "  ejection angle       {}",
            mean_and_variance(s.ejection_angle_mean, s.ejection_angle_var, 1, " deg")
        );
        println!("  wind-mobilized (left out) {flagged}");
        println!("  {:.2e} particle-steps/s per thread; {secs:.1} s", rate);
    }
    Ok(())
}

/// `mean unit (var v)` with `digits` decimals, saying so where a statistic
/// has too few samples to exist instead of printing `NaN`: no variance from
/// one sample, no mean from none (e.g. no rebound among the impacts).
fn mean_and_variance(mean: f64, var: f64, digits: usize, unit: &str) -> String {
    super::finite_or(mean, "undefined (no sample)", |m| {
        let var = super::finite_or(var, "var undefined: one sample", |v| {
            format!("var {v:.digits$}")
        });
        format!("{m:.digits$}{unit} ({var})")
    })
}

pub fn run(common: &Common, args: &ImpactArgs) -> anyhow::Result<()> {
    let cfg = common.load_config()?;
    crate::with_dimension!(cfg.dem.dimension, go(&cfg, common, args))
}

//! `aeolian seed-figures`: the seed paper's figures 1-7 (Mishima, Akiyama &
//! Tsuchiya; docs/model.md §1) from the project's DEM, as one SVG per figure and
//! all the data in one HDF5 file (docs/seed-reproduction.md). The runs, the
//! statistics, the file and the figures are the `seedfig` crate's; this
//! command parses the options into a [`seedfig::Plan`] and prints.
//!
//! JSON keys (a contract): `critical_shields` (number or null),
//! `conditions` (impact conditions of the grid), `impacts` (impact runs,
//! grid and traced), `figures` (SVG paths), `seconds`; also `file` (HDF5).

use anyhow::Context;
use clap::Args;
use seedfig::{CellResult, FIG2_PANELS, Grid, Inputs, Plan, Results, Traced, analysis};
use serde_json::json;

use crate::Common;
use crate::config::Config;

#[derive(Debug, Clone, Args)]
pub struct SeedFiguresArgs {
    /// Impact angles alpha [deg below horizontal] (paper: 5-20).
    #[arg(long, value_delimiter = ',', default_values_t = [5.0, 10.0, 15.0, 20.0])]
    pub angles: Vec<f64>,
    /// Impact speeds V/u* [-], in units of the friction velocity of each
    /// condition's Shields number (paper: 5-15).
    #[arg(long, value_delimiter = ',', default_values_t = [5.0, 10.0, 15.0])]
    pub speeds: Vec<f64>,
    /// Shields numbers tau* of the impact grid (paper: 0.01-0.05).
    #[arg(long, value_delimiter = ',', default_values_t = [0.01, 0.02, 0.03, 0.04, 0.05])]
    pub shields: Vec<f64>,
    /// Impacts per condition of the grid (positions shifted along the bed,
    /// cycling over the beds).
    #[arg(long, default_value_t = 8)]
    pub realizations: usize,
    /// Impacts per condition of fig. 7 (alpha 10 deg, tau* 0.03 and 0.01,
    /// every V); at least --realizations.
    #[arg(long, default_value_t = 24)]
    pub pdf_realizations: usize,
    /// Independently prepared beds (at least dem.mobility.beds are prepared;
    /// the impacts cycle over all of them).
    #[arg(long, default_value_t = 4)]
    pub beds: usize,
    /// Traced impacts per fig. 2 condition (realization 0 is drawn).
    #[arg(long, default_value_t = 3)]
    pub trace_realizations: usize,
    /// Snapshot interval of the traced impacts of fig. 2 [sqrt(D/g)].
    #[arg(long, default_value_t = 2e-3)]
    pub trace_interval: f64,
    /// Snapshot interval of fig. 3's contact forces [sqrt(D/g)] (the binary
    /// contact lasts ~1.1e-4 at the paper's stiffness).
    #[arg(long, default_value_t = 1e-5)]
    pub force_interval: f64,
    /// Time after the impact that fig. 3 shows [sqrt(D/g)].
    #[arg(long, default_value_t = 0.01)]
    pub force_window: f64,
    /// A tiny run for tests: 1 angle, 1 speed, 2 Shields numbers, 1-2
    /// impacts each, 1 bed, a short 2-point mobility sweep (so it takes
    /// none of the grid and count options).
    #[arg(long, conflicts_with_all = [
        "angles", "speeds", "shields", "realizations", "pdf_realizations", "beds",
        "trace_realizations",
    ])]
    pub quick: bool,
    /// Most impacts the options may ask for (the grid's, fig. 7's and fig.
    /// 2's together); raise it for a longer study.
    #[arg(long, default_value_t = super::DEFAULT_MAX_IMPACTS)]
    pub max_impacts: f64,
}

impl SeedFiguresArgs {
    /// The plan these options ask for (`--quick`: [`Plan::quick`]).
    fn plan(&self) -> Plan {
        if self.quick {
            Plan::quick(self.trace_interval, self.force_interval, self.force_window)
        } else {
            Plan {
                grid: Grid {
                    angles: self.angles.clone(),
                    speeds: self.speeds.clone(),
                    shields: self.shields.clone(),
                },
                realizations: self.realizations,
                pdf_realizations: self.pdf_realizations.max(self.realizations),
                beds: self.beds,
                trace_realizations: self.trace_realizations,
                trace_interval: self.trace_interval,
                force_interval: self.force_interval,
                force_window: self.force_window,
            }
        }
    }
}

fn print_tables<const D: usize>(r: &Results<D>) {
    let g = &r.grid;
    println!(
        "{D}D, {} beds of {} grains ({} D wide); {} conditions",
        r.beds.len(),
        r.grains,
        r.width,
        g.len()
    );
    println!("fig 1: mobility probability P [1/(sqrt(D/g) D)] (bed mean; per bed moved)");
    for (k, s) in r.mob_shields.iter().enumerate() {
        let moved: Vec<usize> = r.mob_runs[k].iter().map(|m| m.moved).collect();
        println!("  tau* {s:<6} P {:<10.4e} moved {moved:?}", r.mob_mean[k]);
    }
    match r.critical {
        Some(c) => println!("  critical Shields number {c}"),
        None => println!("  critical Shields number: none in the sweep"),
    }
    println!(
        "fig 2: disturbed bed, mean over traced impacts: grains moved >= {} D within {} sqrt(D/g) of the impact | moved >= {} D by the end: count, width, depth [D]",
        analysis::DISTURBED_DISPLACEMENT,
        analysis::EARLY_WINDOW,
        analysis::POCKET_DISPLACEMENT
    );
    for (k, (a, v, t)) in FIG2_PANELS.iter().enumerate() {
        let runs: Vec<&Traced<D>> = r.traced.iter().filter(|t| t.panel == k).collect();
        let n = runs.len().max(1) as f64;
        let avg = |f: &dyn Fn(&Traced<D>) -> f64| runs.iter().map(|t| f(t)).sum::<f64>() / n;
        let ej: Vec<usize> = runs.iter().map(|t| t.outcome.ejecta.len()).collect();
        println!(
            "  ({}) alpha {a} V/u* {v} tau* {t}: early {:.1} grains, {:.1} D wide, {:.2} D deep | final {:.1}, {:.1}, {:.2}; ejecta {ej:?}",
            (b'a' + k as u8) as char,
            avg(&|t| t.early.moved as f64),
            avg(&|t| t.early.width),
            avg(&|t| t.early.depth),
            avg(&|t| t.last.moved as f64),
            avg(&|t| t.last.width),
            avg(&|t| t.last.depth),
        );
    }
    // a table of f, rows V/u*, columns tau* (mean over alpha) or alpha
    // (mean over tau*)
    let table = |title: &str, over_alpha: bool, f: &dyn Fn(&CellResult) -> f64| {
        let (mean_over, cols, name) = if over_alpha {
            ("alpha", &g.shields, "tau*")
        } else {
            ("tau*", &g.angles, "alpha")
        };
        println!("{title} (mean over {mean_over}); rows V/u*, columns {name} {cols:?}");
        for v in 0..g.speeds.len() {
            let row: Vec<String> = (0..cols.len())
                .map(|k| {
                    let m = if over_alpha {
                        r.mean_over_angles(v, k, f)
                    } else {
                        r.mean_over_shields(k, v, f)
                    };
                    format!("{m:8.3}")
                })
                .collect();
            println!("  V {:<5} {}", g.speeds[v], row.join(" "));
        }
    };
    let table_vs = |title: &str, f: &dyn Fn(&CellResult) -> f64| table(title, true, f);
    let table_va = |title: &str, f: &dyn Fn(&CellResult) -> f64| table(title, false, f);
    table_vs("fig 4: ejecta per impact N_ej", &|c| c.stats.ejecta_mean);
    table_vs("      impact speed V/sqrt(gD)", &|c| c.speed_gd);
    table_vs("fig 5a: mean ejection speed V_m/u*", &|c| c.speed_mean_u());
    table_vs("      mean ejection speed V_m/sqrt(gD)", &|c| {
        c.stats.ejection_speed_mean
    });
    table_va("fig 5a': mean ejection speed V_m/u*", &|c| c.speed_mean_u());
    table_va("fig 5b: ejection speed variance Sigma_V^2/u*^2", &|c| {
        c.speed_var_u()
    });
    table_va("fig 6a: mean ejection angle beta_m [deg]", &|c| {
        c.stats.ejection_angle_mean
    });
    table_va(
        "fig 6b: ejection angle variance Sigma_beta^2 [deg^2]",
        &|c| c.stats.ejection_angle_var,
    );
    table_vs("       rebound probability", &|c| {
        c.stats.rebound_probability
    });
    for set in &r.pdfs {
        println!(
            "fig 7: tau* {} alpha {}: {} ejecta; KS(speed, exponential) {:.3}, KS(speed, uniform) {:.3}; KS(angle, uniform) {:.3}, KS(angle, exponential) {:.3}; speed CV per V {:?}",
            set.shields,
            set.angle,
            set.speed.len(),
            set.ks_speed_exp,
            set.ks_speed_uniform,
            set.ks_angle_uniform,
            set.ks_angle_exp,
            set.speed_cv
                .iter()
                .map(|c| (c * 1000.0).round() / 1000.0)
                .collect::<Vec<_>>()
        );
    }
}

/// Where the results go without `--out` (the figures beside them).
pub const DEFAULT_OUT: &str = "out/seed_figures/seed_figures.h5";

fn go<const D: usize>(cfg: &Config, common: &Common, args: &SeedFiguresArgs) -> anyhow::Result<()> {
    let t = std::time::Instant::now();
    let mut cfg = cfg.clone();
    if args.quick {
        Plan::quick_mobility(&mut cfg.dem.mobility);
    }
    let plan = args.plan();
    plan.validate()?;
    super::check_total_impacts(plan.impacts(), &plan.impacts_described(), args.max_impacts)?;
    let out = common.out_or(DEFAULT_OUT);
    let inputs = Inputs {
        physics: &cfg.physics,
        dem: &cfg.dem,
        seed: cfg.seed,
    };
    let bar = crate::progress::Bar(crate::progress::bar(0, "runs", common.json));
    let res = seedfig::compute::<D>(&inputs, &plan, &bar)?;
    bar.0.finish_and_clear();
    let secs_compute = t.elapsed().as_secs_f64();
    seedfig::h5::write::<D>(&out, &inputs, &crate::provenance(&cfg), &res, secs_compute)
        .with_context(|| format!("writing {}", out.display()))?;
    let figures = seedfig::figures::write_all::<D>(&out, &cfg.physics, &res)?;
    let secs = t.elapsed().as_secs_f64();
    let impacts: usize =
        res.cells.iter().map(|c| c.records.len()).sum::<usize>() + res.traced.len();
    if common.json {
        super::print_json(&json!({
            "critical_shields": res.critical,
            "conditions": res.grid.len(),
            "impacts": impacts,
            "figures": figures.iter().map(|f| f.display().to_string()).collect::<Vec<_>>(),
            "seconds": secs,
            "file": out.display().to_string(),
        }));
    } else {
        print_tables(&res);
        println!(
            "{impacts} impacts, {:.2e} particle-steps; {secs:.1} s",
            res.particle_steps as f64
        );
        println!("written to {}", out.display());
        for f in &figures {
            println!("  {}", f.display());
        }
    }
    Ok(())
}

pub fn run(common: &Common, args: &SeedFiguresArgs) -> anyhow::Result<()> {
    let cfg = common.load_config()?;
    crate::with_dimension!(cfg.dem.dimension, go(&cfg, common, args))
}

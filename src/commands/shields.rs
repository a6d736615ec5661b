//! `aeolian shields` — the Shields-number sensitivity study (docs/model.md §3.5):
//! Q(u*) and the impact threshold with the full `tau*`-dependent splash
//! function versus the same function frozen at `tau* = 0` (no fluid force on
//! the bed, as in Werner & Haff 1988 and Anderson & Haff 1988) and at the
//! other fixed values of `--frozen`; and the splash quantities versus `tau*`.
//!
//! JSON keys: `variants` (list of `{name, frozen_shields,
//! frozen_outside_table_axis, impact_threshold, impact_threshold_error, u_star,
//! Q, Q_error, converged}`; an error is the trajectory-sampling error and, with
//! `steady.splash_replicas` > 0, the table bootstrap's, in quadrature; null
//! where undefined), `splash_vs_shields` (`{shields, speeds, angle,
//! replacement, ejecta_mean, rebound_probability, ejection_speed_mean}`),
//! `seconds`, `files`.

use clap::Args;
use serde_json::json;
use steady::{Problem, SteadyConfig};

use crate::Common;
use crate::transport::{Transport, converged, splash_function, transport, write_transport};
use plot::{Curve, PALETTE, xy_chart};

#[derive(Debug, Clone, Args)]
pub struct ShieldsArgs {
    /// Shields numbers to freeze the splash at (besides the full model).
    #[arg(long, value_delimiter = ',', default_value = "0,0.01,0.02,0.04")]
    pub frozen: Vec<f64>,
    /// Impact speeds [sqrt(gD)] of the splash-versus-tau* curves.
    #[arg(long, value_delimiter = ',', default_value = "10,20,40")]
    pub speeds: Vec<f64>,
    /// Impact angle [deg] of the splash-versus-tau* curves.
    #[arg(long, default_value_t = 15.0)]
    pub angle: f64,
    /// Run on a splash table built for other physics (`[physics]`,
    /// `dem.dimension`) than the config's, with a warning instead of an error.
    #[arg(long)]
    pub allow_table_mismatch: bool,
}

/// Most `--frozen` values: each is a whole Q(u*) sweep (5001 were accepted,
/// with a warning line each).
const MAX_FROZEN: usize = 50;

/// Points of the splash-versus-tau* curves.
const SPLASH_POINTS: usize = 41;

impl ShieldsArgs {
    /// Every number in the range its config key would have (`--frozen` like
    /// `table.shields`, `--speeds` like `table.speeds`, `--angle` like
    /// `table.angles`); errors name the flag, the value and the range.
    pub fn validate(&self) -> Result<(), aeolian_core::ConfigError> {
        use aeolian_core::validate;
        validate::count(
            "--frozen (its number of values)",
            self.frozen.len(),
            0,
            MAX_FROZEN,
        )?;
        for (i, &f) in self.frozen.iter().enumerate() {
            validate::closed(&format!("--frozen[{i}]"), f, 0.0, splash::MAX_SHIELDS)?;
        }
        validate::list("--speeds", &self.speeds, |f, v| {
            validate::left_open(f, v, 0.0, splash::MAX_SPEED)
        })?;
        validate::left_open("--angle", self.angle, 0.0, 90.0)
    }
}

pub fn run(common: &Common, a: &ShieldsArgs) -> anyhow::Result<()> {
    let t0 = std::time::Instant::now();
    let cfg = common.load_config()?;
    a.validate()?;
    let splash = splash_function(&cfg, a.allow_table_mismatch)?;
    let u_stars = cfg.steady.u_stars.clone();
    warn_outside_axes(&cfg, a);
    let axis = table_shields_axis(&cfg);
    let outside = |f: f64| axis.is_some_and(|(lo, hi)| f < lo || f > hi);
    for (i, &f) in a.frozen.iter().enumerate() {
        if let Some((lo, hi)) = axis.filter(|_| outside(f)) {
            eprintln!(
                "warning: --frozen[{i}] = {f} is outside the table's Shields axis [{lo}, {hi}]: \
                 the splash is clamped to the axis end, so this curve is that of tau* = {}",
                f.clamp(lo, hi)
            );
        }
    }
    let mut variants: Vec<(String, Option<f64>)> =
        vec![("full tau*-dependent splash".into(), None)];
    variants.extend(a.frozen.iter().map(|&f| {
        let note = if outside(f) {
            " (outside the table axis: clamped)"
        } else {
            ""
        };
        (format!("splash frozen at tau* = {f}{note}"), Some(f))
    }));
    let bar = crate::progress::bar(
        (variants.len() * u_stars.len()) as u64,
        "u* points",
        common.json,
    );
    let mut results: Vec<(String, Option<f64>, Transport)> = vec![];
    for (name, frozen) in &variants {
        bar.set_message(name.clone());
        let sc = SteadyConfig {
            frozen_shields: *frozen,
            ..cfg.steady.clone()
        };
        let problem = Problem {
            physics: &cfg.physics,
            trajectory: &cfg.trajectory,
            steady: &sc,
            splash: splash.as_ref(),
            seed: cfg.seed,
        };
        let mut tr = transport(&problem, &u_stars, || bar.inc(1))?;
        crate::transport::add_splash_uncertainty(&cfg, &problem, &mut tr)?;
        super::run::warn_states(&tr);
        results.push((name.clone(), *frozen, tr));
    }
    bar.finish_and_clear();
    // splash quantities versus tau*
    let (s_lo, s_hi) = shields_range(&cfg);
    let grid: Vec<f64> = (0..SPLASH_POINTS)
        .map(|k| s_lo + (s_hi - s_lo) * k as f64 / (SPLASH_POINTS - 1) as f64)
        .collect();
    let m: Vec<Vec<splash::Moments>> = a
        .speeds
        .iter()
        .map(|&v| {
            grid.iter()
                .map(|&s| splash.moments(v, a.angle, s))
                .collect()
        })
        .collect();
    let dir = common.out_or("out/shields");
    std::fs::create_dir_all(&dir)?;
    let h5 = dir.join("shields.h5");
    aeolian_core::h5::write_file(
        &h5,
        crate::transport::SHIELDS_FORMAT,
        crate::transport::TRANSPORT_FORMAT_VERSION,
        Some(&crate::provenance(&cfg)),
        |f| -> anyhow::Result<()> {
            use aeolian_core::h5;
            for (k, (name, frozen, tr)) in results.iter().enumerate() {
                let g = h5::group(f, &format!("variant_{k}"))?;
                aeolian_core::output::write_str_attr(&g, "name", name)?;
                h5::attr(&g, "frozen_shields", &frozen.unwrap_or(f64::NAN))?;
                h5::attr(
                    &g,
                    "frozen_outside_table_axis",
                    &u8::from(frozen.is_some_and(outside)),
                )?;
                write_transport(&g, tr)?;
            }
            let g = h5::group(f, "splash_vs_shields")?;
            let sd = h5::coordinate(&g, "shields", &grid, "1", "bed Shields number tau*")?;
            let vd = h5::coordinate(&g, "speed", &a.speeds, "sqrt(g D)", "impact speed")?;
            h5::attr(&g, "angle", &a.angle)?;
            let put = |name: &str,
                       units: &str,
                       description: &str,
                       f: &dyn Fn(&splash::Moments) -> f64|
             -> anyhow::Result<()> {
                let flat: Vec<f64> = m.iter().flat_map(|row| row.iter().map(f)).collect();
                h5::variable(&g, name, &flat, &[&vd, &sd], units, description)?;
                Ok(())
            };
            put(
                "replacement",
                "1",
                "replacement capacity P_reb + N_ej",
                &|x| x.replacement(),
            )?;
            put("ejecta_mean", "1", "mean number of ejecta", &|x| {
                x.ejecta_mean
            })?;
            put("rebound_probability", "1", "rebound probability", &|x| {
                x.rebound_probability
            })?;
            put(
                "ejection_speed_mean",
                "sqrt(g D)",
                "mean ejection speed",
                &|x| x.ejection_speed_mean,
            )?;
            put(
                "restitution_mean",
                "1",
                "mean restitution of rebounds",
                &|x| x.restitution_mean,
            )?;
            Ok(())
        },
    )?;
    let q_svg = dir.join("transport_rate_vs_shields_model.svg");
    let curves: Vec<Curve> = results
        .iter()
        .enumerate()
        .map(|(k, (name, _, tr))| {
            let th = tr
                .threshold
                .as_ref()
                .map(|t| format!(", u*it = {:.3}", t.u_star))
                .unwrap_or_default();
            Curve::line(
                format!("{name}{th}"),
                tr.states
                    .iter()
                    .map(|s| (s.u_star, s.transport_rate))
                    .collect(),
                PALETTE[k % PALETTE.len()],
            )
            .flagged(tr.states.iter().map(converged).collect())
            .with_errors((0..tr.states.len()).map(|i| tr.q_error(i)).collect())
        })
        .collect();
    xy_chart(
        &q_svg,
        "Q(u*): full versus frozen-tau* splash",
        "u* [m/s]",
        "Q [kg/m/s]",
        &curves,
        false,
    )?;
    let mut files = vec![h5.display().to_string(), q_svg.display().to_string()];
    for (label, file, f) in [
        (
            "replacement capacity P_reb + N_ej",
            "splash_replacement_vs_shields.svg",
            (&|x: &splash::Moments| x.replacement()) as &dyn Fn(&splash::Moments) -> f64,
        ),
        (
            "mean number of ejecta",
            "splash_ejecta_vs_shields.svg",
            &|x: &splash::Moments| x.ejecta_mean,
        ),
        (
            "mean ejection speed [sqrt(gD)]",
            "splash_ejection_speed_vs_shields.svg",
            &|x: &splash::Moments| x.ejection_speed_mean,
        ),
    ] {
        let path = dir.join(file);
        let curves: Vec<Curve> = a
            .speeds
            .iter()
            .enumerate()
            .map(|(k, v)| {
                Curve::line(
                    format!("V = {v} sqrt(gD), alpha = {} deg", a.angle),
                    grid.iter().zip(&m[k]).map(|(s, x)| (*s, f(x))).collect(),
                    PALETTE[1 + k % 7],
                )
            })
            .collect();
        xy_chart(
            &path,
            &format!("Splash: {label} versus bed Shields number"),
            "tau* [-]",
            label,
            &curves,
            false,
        )?;
        files.push(path.display().to_string());
    }
    let secs = t0.elapsed().as_secs_f64();
    if common.json {
        super::print_json(&json!({
            "variants": results.iter().map(|(name, frozen, tr)| json!({
                "name": name,
                "frozen_shields": frozen,
                "frozen_outside_table_axis": frozen.is_some_and(outside),
                "impact_threshold": tr.threshold.as_ref().map(|t| t.u_star),
                "u_star": tr.states.iter().map(|s| s.u_star).collect::<Vec<_>>(),
                "Q": tr.states.iter().map(|s| s.transport_rate).collect::<Vec<_>>(),
                "Q_error": (0..tr.states.len()).map(|i| tr.q_error(i)).collect::<Vec<_>>(),
                "impact_threshold_error": tr.threshold.as_ref().map(|_| tr.threshold_uncertainty()),
                "converged": tr.states.iter().map(converged).collect::<Vec<_>>(),
            })).collect::<Vec<_>>(),
            "splash_vs_shields": {
                "shields": grid,
                "speeds": a.speeds,
                "angle": a.angle,
                "replacement": m.iter().map(|r| r.iter().map(|x| x.replacement()).collect::<Vec<_>>()).collect::<Vec<_>>(),
                "ejecta_mean": m.iter().map(|r| r.iter().map(|x| x.ejecta_mean).collect::<Vec<_>>()).collect::<Vec<_>>(),
                "rebound_probability": m.iter().map(|r| r.iter().map(|x| x.rebound_probability).collect::<Vec<_>>()).collect::<Vec<_>>(),
                "ejection_speed_mean": m.iter().map(|r| r.iter().map(|x| x.ejection_speed_mean).collect::<Vec<_>>()).collect::<Vec<_>>(),
            },
            "seconds": secs,
            "files": files,
        }));
    } else {
        for (name, _, tr) in &results {
            println!("== {name}");
            super::run::print_summary(tr);
        }
        println!("written: {} ({secs:.1} s)", files.join(", "));
    }
    Ok(())
}

/// Shields range of the splash curves of an analytic splash function.
const ANALYTIC_SHIELDS_RANGE: (f64, f64) = (0.0, 0.05);

/// The axes of the config's splash table, or `None` for an analytic splash
/// function.
fn table_axes(cfg: &crate::config::Config) -> Option<splash::Axes> {
    if cfg.steady.splash != steady::SplashSource::Table {
        return None;
    }
    let t =
        splash::SplashTable::read_hdf5(&crate::transport::resolve_table(&cfg.steady.table)).ok()?;
    Some(t.axes().clone())
}

/// `(first, last)` of an axis.
fn ends(axis: &[f64]) -> Option<(f64, f64)> {
    Some((*axis.first()?, *axis.last()?))
}

/// The Shields-number axis `(first, last)` of the config's splash table, or
/// `None` for an analytic splash function.
fn table_shields_axis(cfg: &crate::config::Config) -> Option<(f64, f64)> {
    ends(&table_axes(cfg)?.shields)
}

/// Warn on stderr for splash-curve queries (`--speeds`, `--angle`) outside
/// the table's axes: they are clamped onto the axis ends.
fn warn_outside_axes(cfg: &crate::config::Config, a: &ShieldsArgs) {
    let Some(ax) = table_axes(cfg) else {
        return;
    };
    let check = |flag: String, v: f64, axis: &[f64], name: &str| {
        if let Some((lo, hi)) = ends(axis).filter(|(lo, hi)| v < *lo || v > *hi) {
            eprintln!(
                "warning: {flag} = {v} is outside the table's {name} axis [{lo}, {hi}]: the splash curves there are those of {}",
                v.clamp(lo, hi)
            );
        }
    };
    for (i, &v) in a.speeds.iter().enumerate() {
        check(format!("--speeds[{i}]"), v, &ax.speeds, "speed");
    }
    check("--angle".into(), a.angle, &ax.angles, "angle");
}

/// The Shields-number range of the splash curves: the table's axis, or
/// [`ANALYTIC_SHIELDS_RANGE`] for an analytic splash function.
fn shields_range(cfg: &crate::config::Config) -> (f64, f64) {
    table_shields_axis(cfg).unwrap_or(ANALYTIC_SHIELDS_RANGE)
}

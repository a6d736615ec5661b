//! `aeolian run` — the main job: the coupled steady state of docs/model.md §3 on
//! the config's splash function (default: the shipped DEM table,
//! `data/splash_table.h5`), over the u* sweep `steady.u_stars`: transport
//! rate, thresholds, profiles; HDF5 + SVG plots (`transport_rate.svg` with
//! published measurements and the fitted law, `profiles.svg` semilog,
//! `bed_stress.svg`) + a summary table.
//!
//! JSON keys (arrays are per u*, in sweep order): `u_star` \[m/s\], `Q`
//! \[kg/m/s\], `impact_threshold` \[m/s\] (null if none was found), `impact_threshold_measured` \[m/s\] (Bagnold 1941, `steady::measurements::bagnold_impact_threshold`),
//! `fluid_threshold` \[m/s\], `mean_impact_speed` \[m/s\], `mean_impact_angle`
//! \[deg\], `flux_decay_height` \[m\] (the flux-weighted mean height; null
//! without transport), `shields_bed` \[-\], `converged` (bool), plus `outcome`
//! (text), `seconds`, `files`, `splash_clamped` (queries clamped per point).
//!
//! Diagnostics (docs/steady.md, "Diagnostics"): `splash_source` (text: which
//! splash the run used), `Q_error` \[kg/m/s\] (standard error of `Q`: trajectory
//! sampling, the larger of the delta method and the spread over the coupled
//! generations, and, with `steady.splash_replicas > 0`, the table bootstrap;
//! null without transport), `impact_threshold_error` \[m/s\],
//! `saltation_impact_speed` \[m/s\] and `saltation_impact_angle` \[deg\] (hops
//! with apex at or above `reptation_height` \[m\]), `reptation_impact_speed`,
//! `reptation_impact_angle`, `reptation_fraction` (share of `Q` in reptation),
//! `flux_efold_height` and `flux_efold_height_error` \[m\] (exponential fit of
//! the flux profile over `flux_efold_range` \[m\]; the error is the fit's and,
//! with `steady.splash_replicas > 0`, the spread over the bootstrap replicas,
//! in quadrature; null if no fit), `saltation_impact_speed_spread` \[m/s\]
//! (its spread over the bootstrap replicas; null without them),
//! `bed_shear_fraction` (`tau_f(0) / (rho_f u*^2)`), and `law_fit` (an object
//! with `duran_kok` and `bagnold`, each with `law`, `formula`, `c`, `c_error`,
//! `u_star_t`, `u_star_t_error`, `correlation`, `chi2_per_dof`, `points`,
//! `at_bound`),
//! `splash_bootstrap` (null unless `steady.splash_replicas > 0`: `replicas`,
//! `q_sd` \[kg/m/s\] per u*, `unconverged` per u*, `threshold_sd` \[m/s\],
//! `efold_sd` \[m\] and `saltation_impact_speed_sd` \[m/s\] per u*).
//!
//! Also `splash_clamped_fraction` (share of the splash queries clamped onto
//! the table's boundary; more than 2 % is warned about on stderr, naming the
//! axes), `splash_clamped_by_axis` (per point: `speed`, `angle`, `shields`,
//! each `[below, above]` the grid, counts of clamped queries) and
//! `discarded_liftoffs` (drawn lift-offs dropped: `v_z <= 0` or non-finite).

use clap::Args;
use serde_json::json;
use steady::{Problem, TransportLaw};

use super::finite_or;
use crate::Common;
use crate::transport::{
    Transport, add_splash_uncertainty, converged, splash_function, transport, write_transport,
};
use plot::semilog_y_chart;
use plot::{Curve, PALETTE, xy_chart};

#[derive(Debug, Clone, Args)]
pub struct RunArgs {
    /// Run on a splash table built for other physics (`[physics]`,
    /// `dem.dimension`) than the config's, with a warning instead of an error.
    #[arg(long)]
    pub allow_table_mismatch: bool,
}

/// Points of the classical-law curves on the plot.
const LAW_POINTS: usize = 100;

pub fn run(common: &Common, args: &RunArgs) -> anyhow::Result<()> {
    let t0 = std::time::Instant::now();
    let cfg = common.load_config()?;
    let splash = splash_function(&cfg, args.allow_table_mismatch)?;
    let problem = Problem {
        physics: &cfg.physics,
        trajectory: &cfg.trajectory,
        steady: &cfg.steady,
        splash: splash.as_ref(),
        seed: cfg.seed,
    };
    let u_stars = cfg.steady.u_stars.clone();
    let bar = crate::progress::bar(u_stars.len() as u64, "u* points", common.json);
    bar.set_message("steady states");
    let mut tr = transport(&problem, &u_stars, || bar.inc(1))?;
    bar.finish_and_clear();
    add_splash_uncertainty(&cfg, &problem, &mut tr)?;
    warn_states(&tr);
    let dir = common.out_or("out/run");
    std::fs::create_dir_all(&dir)?;
    let h5 = dir.join("run.h5");
    aeolian_core::h5::write_file(
        &h5,
        crate::transport::RUN_FORMAT,
        crate::transport::TRANSPORT_FORMAT_VERSION,
        Some(&crate::provenance(&cfg)),
        |f| -> anyhow::Result<()> {
            write_transport(&aeolian_core::h5::group(f, "transport")?, &tr)
        },
    )?;
    let q_svg = dir.join("transport_rate.svg");
    plot_transport(&q_svg, &cfg, &tr)?;
    let prof_svg = dir.join("profiles.svg");
    plot_profiles(&prof_svg, &cfg, &tr)?;
    let bed_svg = dir.join("bed_stress.svg");
    plot_bed_stress(&bed_svg, &tr)?;
    let secs = t0.elapsed().as_secs_f64();
    let s = &tr.states;
    let th = tr.threshold.as_ref().map(|t| t.u_star);
    if common.json {
        super::print_json(&json!({
            "u_star": s.iter().map(|x| x.u_star).collect::<Vec<_>>(),
            "Q": s.iter().map(|x| x.transport_rate).collect::<Vec<_>>(),
            "impact_threshold": th,
            "impact_threshold_measured": tr.measured_impact_threshold,
            "fluid_threshold": tr.fluid_threshold,
            "mean_impact_speed": s.iter().map(|x| x.mean_impact_speed).collect::<Vec<_>>(),
            "mean_impact_angle": s.iter().map(|x| x.mean_impact_angle_deg).collect::<Vec<_>>(),
            "flux_decay_height": s.iter().map(|x| x.flux_height).collect::<Vec<_>>(),
            "shields_bed": s.iter().map(|x| x.bed_shields).collect::<Vec<_>>(),
            "converged": s.iter().map(converged).collect::<Vec<_>>(),
            "outcome": s.iter().map(|x| format!("{:?}", x.outcome)).collect::<Vec<_>>(),
            "splash_clamped": s.iter().map(|x| x.splash_clamped).collect::<Vec<_>>(),
            "impact_threshold_error": tr.threshold.as_ref().map(|_| tr.threshold_uncertainty()),
            "Q_error": (0..s.len()).map(|i| tr.q_error(i)).collect::<Vec<_>>(),
            "saltation_impact_speed": s.iter().map(|x| x.split.saltation_impact_speed).collect::<Vec<_>>(),
            "saltation_impact_angle": s.iter().map(|x| x.split.saltation_impact_angle_deg).collect::<Vec<_>>(),
            "reptation_impact_speed": s.iter().map(|x| x.split.reptation_impact_speed).collect::<Vec<_>>(),
            "reptation_impact_angle": s.iter().map(|x| x.split.reptation_impact_angle_deg).collect::<Vec<_>>(),
            "reptation_fraction": s.iter().map(|x| x.split.reptation_fraction).collect::<Vec<_>>(),
            "reptation_height": cfg.steady.reptation_height * cfg.physics.diameter,
            "flux_efold_height": s.iter().map(|x| x.flux_efold.map(|f| f.height)).collect::<Vec<_>>(),
            "flux_efold_height_error": (0..s.len()).map(|i| s[i].flux_efold.map(|_| tr.efold_error(i))).collect::<Vec<_>>(),
            "saltation_impact_speed_spread": (0..s.len()).map(|i| tr.saltation_speed_spread(i)).collect::<Vec<_>>(),
            "flux_efold_range": [cfg.steady.efold_fit_min, cfg.steady.efold_fit_max],
            "bed_shear_fraction": s.iter().map(|x| 1.0 - x.bed_stress_fraction).collect::<Vec<_>>(),
            "splash_source": tr.splash_source,
            "law_fit": law_fit_json(&tr),
            "splash_bootstrap": tr.splash_spread,
            "splash_clamped_by_axis": s.iter().map(|x| {
                let a = x.splash_clamped_by_axis;
                json!({"speed": a[0], "angle": a[1], "shields": a[2]})
            }).collect::<Vec<_>>(),
            "splash_clamped_fraction": s.iter().map(|x| x.splash_clamped as f64 / x.splash_queries.max(1) as f64).collect::<Vec<_>>(),
            "discarded_liftoffs": s.iter().map(|x| x.discarded_liftoffs).collect::<Vec<_>>(),
            "seconds": secs,
            "files": [h5.display().to_string(), q_svg.display().to_string(), prof_svg.display().to_string(), bed_svg.display().to_string()],
        }));
    } else {
        print_summary(&tr);
        println!(
            "written: {}, {}, {}, {} ({secs:.1} s)",
            h5.display(),
            q_svg.display(),
            prof_svg.display(),
            bed_svg.display()
        );
    }
    Ok(())
}

/// Share of splash queries clamped onto the table's boundary above which a
/// state is flagged: the 2 % target of the splash-table issue (the grid must
/// cover the impacts of the steady state).
pub const CLAMP_WARN_FRACTION: f64 = 0.02;

/// Which ends of which axes the clamped queries of `s` fell beyond, e.g.
/// "speed above: 120, angle below: 4".
fn clamped_axes(s: &steady::SteadyState) -> String {
    let names = ["speed", "angle", "Shields number"];
    let mut parts = vec![];
    for (axis, n) in s.splash_clamped_by_axis.iter().zip(names) {
        for (count, side) in axis.iter().zip(["below", "above"]) {
            if *count > 0 {
                parts.push(format!("{n} {side} the grid: {count}"));
            }
        }
    }
    parts.join(", ")
}

/// Warnings on stderr for states whose splash queries were clamped more than
/// [`CLAMP_WARN_FRACTION`] or whose drawn lift-offs were dropped.
pub fn warn_states(tr: &Transport) {
    for s in &tr.states {
        let f = s.splash_clamped as f64 / s.splash_queries.max(1) as f64;
        if f > CLAMP_WARN_FRACTION {
            eprintln!(
                "warning: u* = {} m/s: {:.1} % of the splash queries fell outside the table's grid and were clamped onto its boundary (more than {:.0} %): extend the table's axes ({})",
                s.u_star,
                100.0 * f,
                100.0 * CLAMP_WARN_FRACTION,
                clamped_axes(s)
            );
        }
    }
}

/// The human summary table.
pub fn print_summary(tr: &Transport) {
    println!("splash: {}", tr.splash_source);
    match (&tr.threshold, &tr.threshold_error) {
        (Some(t), _) => println!(
            "impact threshold u*_it = {:.3} +- {:.3} m/s (tau* = {:.4}): this model's prediction; measured {:.3} m/s (Bagnold 1941, A = {})",
            t.u_star,
            tr.threshold_uncertainty(),
            t.shields,
            tr.measured_impact_threshold,
            steady::measurements::BAGNOLD_IMPACT_THRESHOLD_COEFFICIENT
        ),
        (None, Some(e)) => println!("impact threshold: not found ({e})"),
        _ => {}
    }
    println!(
        "fluid threshold  u*_ft = {:.3} m/s (steady.critical_shields)",
        tr.fluid_threshold
    );
    println!(
        "{:>7} {:>11} {:>10} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}  outcome",
        "u*",
        "Q",
        "Q_err",
        "V_imp",
        "angle",
        "V_salt",
        "a_salt",
        "rept_Q",
        "tau*_b",
        "z_q",
        "z_mean",
        "clamped"
    );
    println!(
        "{:>7} {:>11} {:>10} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}",
        "m/s", "kg/m/s", "kg/m/s", "m/s", "deg", "m/s", "deg", "%", "-", "mm", "mm", "%"
    );
    for (i, s) in tr.states.iter().enumerate() {
        let outcome = match &s.outcome {
            steady::Outcome::Converged => "steady".to_string(),
            steady::Outcome::NoSustainedSaltation => "no sustained saltation".to_string(),
            steady::Outcome::NotConverged(r) => format!("NOT CONVERGED: {r}"),
        };
        println!(
            "{:>7.3} {:>11.4e} {:>10} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9.4} {:>9} {:>9} {:>9.1}  {outcome}",
            s.u_star,
            s.transport_rate,
            finite_or(tr.q_error(i), "-", |v| format!("{v:.2e}")),
            finite_or(s.mean_impact_speed, "-", |v| format!("{v:.3}")),
            finite_or(s.mean_impact_angle_deg, "-", |v| format!("{v:.2}")),
            finite_or(s.split.saltation_impact_speed, "-", |v| format!("{v:.3}")),
            finite_or(s.split.saltation_impact_angle_deg, "-", |v| format!(
                "{v:.2}"
            )),
            finite_or(100.0 * s.split.reptation_fraction, "-", |v| format!(
                "{v:.1}"
            )),
            s.bed_shields,
            finite_or(
                s.flux_efold.map_or(f64::NAN, |f| f.height * 1e3),
                "-",
                |v| format!("{v:.2}")
            ),
            finite_or(
                s.flux_height.map_or(f64::NAN, |h| h * 1e3),
                "-",
                |v| format!("{v:.2}")
            ),
            100.0 * s.splash_clamped as f64 / s.splash_queries.max(1) as f64,
        );
    }
    println!(
        "V_salt, a_salt: impacts of saltation hops (apex >= steady.reptation_height D); rept_Q: share of Q in reptation; \
         z_q: e-folding height of the exponential fit of q(z) over steady.efold_fit_*; z_mean: flux-weighted mean height; \
         -: undefined at that point (no transport, no hop of that kind, or no fit)"
    );
    if let Some(sp) = &tr.splash_spread {
        println!(
            "Q_err includes the spread over {} bootstrap replicas of the table (steady.splash_replicas); \
             replicas not converged per u*: {:?} (left out)",
            sp.replicas, sp.unconverged
        );
    }
    for f in &tr.law_fits {
        println!(
            "law fit {}: C = {:.3} +- {:.3}{} (chi2/dof = {}, {} points)",
            f.formula,
            f.c,
            f.c_error,
            if f.u_star_t.is_finite() {
                format!(
                    ", u*t = {:.4} +- {:.4} m/s{}",
                    f.u_star_t,
                    f.u_star_t_error,
                    if f.at_bound {
                        " (at its bound, the lowest u* with transport: the points fall off \
                         faster than the law near the threshold)"
                    } else {
                        ""
                    }
                )
            } else {
                String::new()
            },
            finite_or(
                f.chi2_per_dof,
                "undefined: no degree of freedom left",
                |v| format!("{v:.2}")
            ),
            f.points
        );
    }
}

/// The `law_fit` JSON object: one entry per fitted law.
fn law_fit_json(tr: &Transport) -> serde_json::Value {
    let mut m = serde_json::Map::new();
    for f in &tr.law_fits {
        let key = if f.u_star_t.is_finite() {
            "duran_kok"
        } else {
            "bagnold"
        };
        m.insert(
            key.into(),
            serde_json::to_value(f).unwrap_or(serde_json::Value::Null),
        );
    }
    serde_json::Value::Object(m)
}

/// Q(u*) of the model beside the classical laws (with the model's impact
/// threshold, or the fluid threshold if none was found).
pub fn plot_transport(
    path: &std::path::Path,
    cfg: &crate::config::Config,
    tr: &Transport,
) -> anyhow::Result<()> {
    let p = &cfg.physics;
    let ut = tr
        .threshold
        .as_ref()
        .map(|t| t.u_star)
        .unwrap_or(tr.fluid_threshold);
    let ws = steady::laws::settling_velocity(p, &cfg.trajectory);
    let (lo, hi) = (
        tr.states.first().map(|s| s.u_star).unwrap_or(0.1),
        tr.states.last().map(|s| s.u_star).unwrap_or(1.0),
    );
    let grid: Vec<f64> = (0..=LAW_POINTS)
        .map(|k| lo + (hi - lo) * k as f64 / LAW_POINTS as f64)
        .collect();
    let model = match cfg.steady.splash {
        steady::SplashSource::Table => "this model (DEM splash table + trajectories)",
        steady::SplashSource::Synthetic => "this model with the illustrative synthetic splash",
        steady::SplashSource::Literature => "this model with the Kok & Renno 2009 splash law",
        steady::SplashSource::Fit => "this model with the splash law fitted to the DEM table",
    };
    let mut curves = vec![
        Curve::markers(
            model,
            tr.states
                .iter()
                .map(|s| (s.u_star, s.transport_rate))
                .collect(),
            PALETTE[0],
        )
        .flagged(tr.states.iter().map(converged).collect())
        .with_errors((0..tr.states.len()).map(|i| tr.q_error(i)).collect()),
    ];
    for (k, law) in TransportLaw::ALL.iter().enumerate() {
        curves.push(Curve::line(
            format!("{} (u*t = {ut:.3} m/s)", law.label()),
            grid.iter()
                .map(|&u| (u, law.transport_rate(p, u, ut, ws).max(0.0)))
                .collect(),
            PALETTE[1 + k % (PALETTE.len() - 1)],
        ));
    }
    let n = curves.len();
    for (k, m) in steady::measurements::ALL.iter().enumerate() {
        curves.push(Curve::markers(
            m.label,
            m.points.to_vec(),
            PALETTE[1 + (n + k) % (PALETTE.len() - 1)],
        ));
    }
    if let Some(f) = tr.law_fits.iter().find(|f| f.u_star_t.is_finite()) {
        curves.push(Curve::line(
            format!(
                "fit to this model: C = {:.2}, u*t = {:.3} m/s",
                f.c, f.u_star_t
            ),
            grid.iter()
                .map(|&u| {
                    let q = steady::laws::duran_kok_2012(p, u, f.u_star_t)
                        / steady::laws::DURAN_KOK_COEFFICIENT
                        * f.c;
                    (u, q)
                })
                .collect(),
            PALETTE[0],
        ));
    }
    Ok(xy_chart(
        path,
        "Transport rate versus friction velocity",
        "u* [m/s]",
        "Q [kg/m/s]",
        &curves,
        false,
    )?)
}

/// Mass-flux profiles at up to three friction velocities with transport, on
/// semilog axes (height linear from one grain diameter up, flux logarithmic:
/// an exponential profile is a straight line), each with its exponential fit
/// over the trap heights.
fn plot_profiles(
    path: &std::path::Path,
    cfg: &crate::config::Config,
    tr: &Transport,
) -> anyhow::Result<()> {
    let moving: Vec<_> = tr
        .states
        .iter()
        .filter(|s| s.transport_rate > 0.0)
        .collect();
    let pick: Vec<_> = match moving.len() {
        0 => vec![],
        1 | 2 => moving.clone(),
        n => vec![moving[0], moving[n / 2], moving[n - 1]],
    };
    let d = cfg.physics.diameter;
    let top = PROFILE_TOP_FACTOR * cfg.steady.efold_fit_max;
    let mut curves: Vec<Curve> = vec![];
    for (k, s) in pick.iter().enumerate() {
        let e = &s.profiles.edges;
        let pts: Vec<(f64, f64)> = s
            .profiles
            .mass_flux
            .iter()
            .enumerate()
            .map(|(i, q)| (0.5 * (e[i] + e[i + 1]), *q))
            .filter(|p| p.0 >= d && p.0 <= top && p.1 > 0.0)
            .collect();
        let z_data = pts.iter().map(|p| p.0).fold(0.0, f64::max);
        curves.push(Curve::markers(
            format!("u* = {:.2} m/s", s.u_star),
            pts,
            PALETTE[1 + k],
        ));
        if let Some(f) = s.flux_efold {
            let z_end = f.range[1].min(z_data);
            curves.push(Curve::line(
                format!(
                    "fit {:.0}-{:.0} cm: z_q = {:.1} mm",
                    100.0 * f.range[0],
                    100.0 * f.range[1],
                    1e3 * f.height
                ),
                (0..=LAW_POINTS)
                    .map(|j| {
                        let z = f.range[0] + (z_end - f.range[0]) * j as f64 / LAW_POINTS as f64;
                        (z, f.bed_flux * (-z / f.height).exp())
                    })
                    .collect(),
                PALETTE[1 + k],
            ));
        }
    }
    let (title, x_label, y_label) = (
        "Horizontal mass flux profiles (from 1 D up)",
        "height z [m]",
        "mass flux q(z) [kg/m^2/s] (log)",
    );
    if curves.is_empty() {
        // no u* of the run carries grains (all below the threshold): the
        // log axis has nothing to span, so an empty frame that says why
        let title = format!("{title}: no transport at any u* of this run");
        let mut c = plot::Chart::new(&title, x_label, y_label, &curves);
        c.y_scale = plot::Scale::LogOmitNonPositive;
        c.x_range = Some((0.0, top));
        c.y_range = Some(EMPTY_FLUX_AXIS);
        return Ok(plot::svg(path, plot::chart::PAGE_SIZE, |root| {
            plot::panel(root, &c)
        })?);
    }
    Ok(semilog_y_chart(path, title, x_label, y_label, &curves)?)
}

/// The flux axis of profiles.svg when no point has transport \[kg/m^2/s\]:
/// the decades of measured saltation fluxes (Bagnold's traps to the bed).
const EMPTY_FLUX_AXIS: (f64, f64) = (1e-4, 1.0);

/// Heights plotted in profiles.svg: up to this multiple of the top of the fit range.
const PROFILE_TOP_FACTOR: f64 = 1.5;

/// The fraction of the shear stress the fluid carries at the bed,
/// `tau_f(0) / (rho_f u*^2) = 1 - T`, against `u*`, beside Owen's (1964)
/// hypothesis that the bed stress stays at the threshold's, `(u*_it / u*)^2`.
fn plot_bed_stress(path: &std::path::Path, tr: &Transport) -> anyhow::Result<()> {
    let pts = tr
        .states
        .iter()
        .filter(|s| converged(s))
        .map(|s| (s.u_star, 1.0 - s.bed_stress_fraction))
        .collect();
    let mut curves = vec![Curve::markers("this model", pts, PALETTE[0])];
    if let Some(t) = &tr.threshold {
        // Owen (1964): the fluid stress at the bed stays at its threshold value.
        let (lo, hi) = (
            t.u_star,
            tr.states.last().map(|s| s.u_star).unwrap_or(t.u_star),
        );
        curves.push(Curve::line(
            format!("Owen 1964: (u*_it / u*)^2, u*_it = {:.3} m/s", t.u_star),
            (0..=LAW_POINTS)
                .map(|k| {
                    let u = lo + (hi - lo) * k as f64 / LAW_POINTS as f64;
                    (u, (t.u_star / u).powi(2))
                })
                .collect(),
            PALETTE[1],
        ));
    }
    Ok(xy_chart(
        path,
        "Bed shear-stress fraction tau_f(0) / (rho_f u*^2)",
        "u* [m/s]",
        "tau_f(0) / (rho_f u*^2) [-]",
        &curves,
        false,
    )?)
}

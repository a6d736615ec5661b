//! `aeolian splash-validation`: the DEM splash beside published experiments
//! (docs/splash-validation.md).
//!
//! Two sweeps on beds without wind (`tau* = 0`): impact angle at the speed of
//! Beladjine et al. (2007), `V = 26 sqrt(gD)`, against their fits of the
//! restitution and rebound angle; impact speed at `alpha = 10 deg` against the
//! rebound probability of Anderson & Haff (1991). Per condition: rebound
//! probability, restitution and rebound angle (mean and standard error),
//! ejecta per impact, the impact velocity actually met at the first contact,
//! and the first bounce (the impactor's velocity at the end of its first
//! contact, whether or not that bounce counts as a lift-off). Writes
//! `validation.json` and SVG plots to `--out` (default `out/splash_validation`).
//!
//! JSON keys: `dimension`, `impacts`, `angle_sweep`, `speed_sweep` (arrays
//! of conditions with `speed`, `angle`, `rebound_probability`,
//! `rebound_probability_se`, `restitution_mean`, `restitution_se`,
//! `rebound_angle_mean`, `rebound_angle_se`, `rebound_angle_of_means`
//! (Beladjine's `asin(<v'_z>/<|v'|>)`), `ejecta_mean`, `ejecta_se`,
//! `first_bounce_restitution`, `first_bounce_angle`, `impact_speed_met`,
//! `impact_angle_met`, `reference`), `seconds`.

use clap::Args;
use rayon::prelude::*;
use serde_json::{Value, json};

use crate::Common;
use crate::config::Config;
use plot::{Curve, PALETTE, xy_chart};
use splash::build::{Beds, realization};
use splash::measured;

#[derive(Debug, Clone, Args)]
pub struct SplashValidationArgs {
    /// Impact angles of the angle sweep [deg], at V = 26 sqrt(gD).
    #[arg(long, value_delimiter = ',', default_values_t = [10.0, 20.0, 40.0, 60.0, 90.0])]
    pub angles: Vec<f64>,
    /// Impact speeds of the speed sweep [sqrt(gD)], at 10 deg.
    #[arg(long, value_delimiter = ',', default_values_t = [2.0, 3.0, 5.0, 10.0, 20.0, 40.0])]
    pub speeds: Vec<f64>,
    /// Impacts per condition (cycling over the beds).
    #[arg(long, default_value_t = 32)]
    pub impacts: usize,
    /// Independently prepared beds.
    #[arg(long, default_value_t = 4)]
    pub beds: usize,
    /// Most impacts the options may ask for ((angles + speeds) x
    /// --impacts); raise it for a longer study.
    #[arg(long, default_value_t = super::DEFAULT_MAX_IMPACTS)]
    pub max_impacts: f64,
}

/// Angle of the speed sweep [deg].
const SPEED_SWEEP_ANGLE: f64 = 10.0;
/// Largest number of impacts per condition (bounds the work and memory).
const MAX_IMPACTS: usize = 100_000;

fn check_args(a: &SplashValidationArgs) -> anyhow::Result<()> {
    use aeolian_core::validate;
    for (i, &x) in a.angles.iter().enumerate() {
        validate::left_open(&format!("--angles[{i}]"), x, 0.0, 90.0)?;
    }
    for (i, &v) in a.speeds.iter().enumerate() {
        validate::left_open(&format!("--speeds[{i}]"), v, 0.0, splash::MAX_SPEED)?;
    }
    validate::count("--impacts", a.impacts, 1, MAX_IMPACTS)?;
    validate::count("--beds", a.beds, 1, a.impacts)?;
    let conditions = a.angles.len() + a.speeds.len();
    super::check_total_impacts(
        (conditions * a.impacts) as f64,
        &format!(
            "({} angles + {} speeds) x --impacts {}",
            a.angles.len(),
            a.speeds.len(),
            a.impacts
        ),
        a.max_impacts,
    )
}

/// Mean and standard error of the mean.
fn mean_se(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    if x.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let m = x.iter().sum::<f64>() / n;
    let var = if x.len() > 1 {
        x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0)
    } else {
        0.0
    };
    (m, (var / n).sqrt())
}

/// Speed [in units of the impact speed] and angle [deg above horizontal] of
/// a velocity `[vx, vz]` in sqrt(gD).
fn speed_angle(v: [f64; 2], speed: f64) -> (f64, f64) {
    (
        (v[0] * v[0] + v[1] * v[1]).sqrt() / speed,
        v[1].atan2(v[0]).to_degrees(),
    )
}

/// Rebound angle as Beladjine et al. (2007) define it from their two fits:
/// `sin(theta_re) = e_z sin(alpha) / e = <v'_z> / <|v'|>` \[deg\], the angle
/// whose sine is the mean vertical rebound velocity over the mean rebound
/// speed, from the restitutions `e` and rebound angles `th` \[deg\] of the
/// counted rebounds. NaN without rebounds. It is not the mean of the
/// per-impact angles: with a broad angle distribution the two differ.
fn angle_of_mean_velocity(e: &[f64], th: &[f64]) -> f64 {
    let vz: Vec<f64> = e
        .iter()
        .zip(th)
        .map(|(e, t)| e * t.to_radians().sin())
        .collect();
    let (vz_m, _) = mean_se(&vz);
    let (e_m, _) = mean_se(e);
    (vz_m / e_m).clamp(-1.0, 1.0).asin().to_degrees()
}

fn condition<const D: usize>(
    beds: &Beds<D>,
    cfg: &Config,
    a: &SplashValidationArgs,
    cell: usize,
    speed: f64,
    angle: f64,
) -> anyhow::Result<Value> {
    let p = &cfg.physics;
    let results = (0..a.impacts)
        .into_par_iter()
        .map(|r| realization(beds, &cfg.dem, p, cfg.seed, cell, r, speed, angle, 0.0))
        .collect::<splash::Result<Vec<_>>>()?;
    let s = p.speed_scale();
    let n = results.len() as f64;
    let (mut e, mut th, mut fe, mut fth, mut ej, mut vs, mut va) =
        (vec![], vec![], vec![], vec![], vec![], vec![], vec![]);
    for (out, rec) in &results {
        if let Some(v) = rec.rebound {
            let (ee, tt) = speed_angle(v, speed);
            e.push(ee);
            th.push(tt);
        }
        ej.push(rec.ejecta.len() as f64);
        if let Some((v, _)) = out.first_flight {
            let (ee, tt) = speed_angle([v[0] / s, v[D - 1] / s], speed);
            fe.push(ee);
            fth.push(tt);
        }
        if let Some(v) = out.impact_velocity {
            let (vv, tt) = speed_angle([v[0] / s, v[D - 1] / s], 1.0);
            vs.push(vv);
            va.push(-tt);
        }
    }
    let p_reb = e.len() as f64 / n;
    let (e_m, e_se) = mean_se(&e);
    let (th_m, th_se) = mean_se(&th);
    let th_of_means = angle_of_mean_velocity(&e, &th);
    let (ej_m, ej_se) = mean_se(&ej);
    Ok(json!({
        "speed": speed,
        "angle": angle,
        "rebound_probability": p_reb,
        "rebound_probability_se": (p_reb * (1.0 - p_reb) / n).sqrt(),
        "restitution_mean": e_m,
        "restitution_se": e_se,
        "rebound_angle_mean": th_m,
        "rebound_angle_se": th_se,
        "rebound_angle_of_means": th_of_means,
        "ejecta_mean": ej_m,
        "ejecta_se": ej_se,
        "first_bounce_restitution": mean_se(&fe).0,
        "first_bounce_angle": mean_se(&fth).0,
        "impact_speed_met": mean_se(&vs).0,
        "impact_angle_met": mean_se(&va).0,
        "reference": {
            "beladjine2007_restitution": measured::beladjine2007_restitution(angle),
            "beladjine2007_rebound_angle": measured::beladjine2007_rebound_angle(angle),
            "anderson_haff1991_rebound_probability":
                measured::anderson_haff1991_rebound_probability(speed * s),
        },
    }))
}

fn field(rows: &[Value], x: &str, y: &str) -> Vec<(f64, f64)> {
    rows.iter()
        .map(|r| {
            (
                r[x].as_f64().unwrap_or(f64::NAN),
                r[y].as_f64().unwrap_or(f64::NAN),
            )
        })
        .collect()
}

/// Points `y +- se` as two marker series' worth of points (error bar ends).
fn bars(rows: &[Value], x: &str, y: &str, se: &str) -> Vec<(f64, f64)> {
    let mut out = vec![];
    for r in rows {
        let (xv, yv, sv) = (
            r[x].as_f64().unwrap_or(f64::NAN),
            r[y].as_f64().unwrap_or(f64::NAN),
            r[se].as_f64().unwrap_or(f64::NAN),
        );
        out.push((xv, yv - sv));
        out.push((xv, yv + sv));
    }
    out
}

fn dense(lo: f64, hi: f64, f: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
    (0..=100)
        .map(|k| {
            let x = lo + (hi - lo) * k as f64 / 100.0;
            (x, f(x))
        })
        .collect()
}

fn go<const D: usize>(
    cfg: &Config,
    common: &Common,
    a: &SplashValidationArgs,
) -> anyhow::Result<()> {
    let t = std::time::Instant::now();
    let dir = common.out_or("out/splash_validation");
    std::fs::create_dir_all(&dir)
        .map_err(|e| anyhow::anyhow!("cannot create output directory {}: {e}", dir.display()))?;
    let p = &cfg.physics;
    let beds = Beds::<D>::prepare(&cfg.dem, p, cfg.seed, a.beds, &[0.0], false)?;
    let bar = crate::progress::bar(
        (a.angles.len() + a.speeds.len()) as u64,
        "conditions",
        common.json,
    );
    let mut angle_rows = vec![];
    for (k, &ang) in a.angles.iter().enumerate() {
        angle_rows.push(condition(&beds, cfg, a, k, measured::BELADJINE_SPEED, ang)?);
        bar.inc(1);
    }
    let mut speed_rows = vec![];
    for (k, &v) in a.speeds.iter().enumerate() {
        let cell = a.angles.len() + k;
        speed_rows.push(condition(&beds, cfg, a, cell, v, SPEED_SWEEP_ANGLE)?);
        bar.inc(1);
    }
    bar.finish_and_clear();
    let dim = format!("{D}D DEM, {} impacts per point", a.impacts);
    let amax = a.angles.iter().cloned().fold(10.0, f64::max);
    let amin = a.angles.iter().cloned().fold(90.0, f64::min);
    xy_chart(
        &dir.join("restitution_vs_angle.svg"),
        &format!("Restitution at V = 26 sqrt(gD), tau* = 0 ({dim})"),
        "impact angle [deg]",
        "restitution e = |v_out| / |v_in|",
        &[
            Curve::line(
                "Beladjine et al. 2007 fit, e = 0.87 - 0.72 sin(theta)",
                dense(amin, amax, measured::beladjine2007_restitution),
                PALETTE[0],
            ),
            Curve::markers(
                "DEM (counted rebounds)",
                field(&angle_rows, "angle", "restitution_mean"),
                PALETTE[1],
            ),
            Curve::markers(
                "DEM +- 1 s.e.",
                bars(&angle_rows, "angle", "restitution_mean", "restitution_se"),
                PALETTE[3],
            ),
            Curve::markers(
                "DEM first bounce",
                field(&angle_rows, "angle", "first_bounce_restitution"),
                PALETTE[2],
            ),
        ],
        false,
    )?;
    xy_chart(
        &dir.join("rebound_angle_vs_angle.svg"),
        &format!("Rebound angle at V = 26 sqrt(gD), tau* = 0 ({dim})"),
        "impact angle [deg]",
        "mean rebound angle [deg]",
        &[
            Curve::line(
                "Beladjine et al. 2007 fits (e, e_z)",
                dense(amin, amax, measured::beladjine2007_rebound_angle),
                PALETTE[0],
            ),
            Curve::markers(
                "DEM (counted rebounds)",
                field(&angle_rows, "angle", "rebound_angle_mean"),
                PALETTE[1],
            ),
            Curve::markers(
                "DEM +- 1 s.e.",
                bars(
                    &angle_rows,
                    "angle",
                    "rebound_angle_mean",
                    "rebound_angle_se",
                ),
                PALETTE[3],
            ),
            Curve::markers(
                "DEM first bounce",
                field(&angle_rows, "angle", "first_bounce_angle"),
                PALETTE[2],
            ),
            Curve::markers(
                "DEM, asin(<v'_z>/<|v'|>) (Beladjine's definition)",
                field(&angle_rows, "angle", "rebound_angle_of_means"),
                PALETTE[4],
            ),
        ],
        false,
    )?;
    let s = p.speed_scale();
    let vmax = a.speeds.iter().cloned().fold(1.0, f64::max);
    let to_ms = |pts: Vec<(f64, f64)>| pts.into_iter().map(|(x, y)| (x * s, y)).collect();
    xy_chart(
        &dir.join("rebound_probability_vs_speed.svg"),
        &format!("Rebound probability at 10 deg, tau* = 0 ({dim})"),
        "impact speed [m/s]",
        "rebound probability",
        &[
            Curve::line(
                "Anderson & Haff 1991, 0.95 (1 - exp(-2 s/m V)) (Kok & Renno 2009)",
                dense(
                    0.0,
                    vmax * s,
                    measured::anderson_haff1991_rebound_probability,
                ),
                PALETTE[0],
            ),
            Curve::markers(
                "DEM",
                to_ms(field(&speed_rows, "speed", "rebound_probability")),
                PALETTE[1],
            ),
            Curve::markers(
                "DEM +- 1 s.e.",
                to_ms(bars(
                    &speed_rows,
                    "speed",
                    "rebound_probability",
                    "rebound_probability_se",
                )),
                PALETTE[3],
            ),
        ],
        false,
    )?;
    xy_chart(
        &dir.join("ejecta_vs_speed.svg"),
        &format!("Ejecta per impact at 10 deg, tau* = 0 ({dim})"),
        "impact speed [m/s]",
        "ejecta per impact",
        &[
            Curve::markers(
                "DEM",
                to_ms(field(&speed_rows, "speed", "ejecta_mean")),
                PALETTE[1],
            ),
            Curve::markers(
                "DEM +- 1 s.e.",
                to_ms(bars(&speed_rows, "speed", "ejecta_mean", "ejecta_se")),
                PALETTE[3],
            ),
        ],
        false,
    )?;
    let summary = json!({
        "dimension": D,
        "impacts": a.impacts,
        "angle_sweep": angle_rows,
        "speed_sweep": speed_rows,
        "seconds": t.elapsed().as_secs_f64(),
    });
    let path = dir.join("validation.json");
    aeolian_core::output::write_text_atomically(&path, &serde_json::to_string_pretty(&summary)?)
        .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
    if common.json {
        super::print_json(&summary);
    } else {
        println!("splash validation ({dim}), written to {}", dir.display());
        println!("  V/sqrt(gD)  alpha   P_reb (se)      e (se)          theta_re (se)   N_ej");
        for r in angle_rows.iter().chain(&speed_rows) {
            println!(
                "  {:>9.1} {:>6.1}   {:.2} ({:.2})    {:.3} ({:.3})   {:>5.1} ({:.1})    {:.2}",
                r["speed"].as_f64().unwrap_or(f64::NAN),
                r["angle"].as_f64().unwrap_or(f64::NAN),
                r["rebound_probability"].as_f64().unwrap_or(f64::NAN),
                r["rebound_probability_se"].as_f64().unwrap_or(f64::NAN),
                r["restitution_mean"].as_f64().unwrap_or(f64::NAN),
                r["restitution_se"].as_f64().unwrap_or(f64::NAN),
                r["rebound_angle_mean"].as_f64().unwrap_or(f64::NAN),
                r["rebound_angle_se"].as_f64().unwrap_or(f64::NAN),
                r["ejecta_mean"].as_f64().unwrap_or(f64::NAN),
            );
        }
    }
    Ok(())
}

pub fn run(common: &Common, args: &SplashValidationArgs) -> anyhow::Result<()> {
    check_args(args)?;
    let cfg = common.load_config()?;
    crate::with_dimension!(cfg.dem.dimension, go(&cfg, common, args))
}

#[cfg(test)]
mod tests {
    use super::angle_of_mean_velocity;

    #[test]
    fn angle_of_means_is_not_the_mean_angle() {
        // Two unit-speed rebounds, one flat (0 deg), one vertical (90 deg):
        // <v'_z> = 1/2, <|v'|> = 1, so asin(1/2) = 30 deg, not the mean 45.
        let a = angle_of_mean_velocity(&[1.0, 1.0], &[0.0, 90.0]);
        assert!((a - 30.0).abs() < 1e-12, "{a}");
        // One rebound: the angle itself.
        let b = angle_of_mean_velocity(&[0.6], &[37.0]);
        assert!((b - 37.0).abs() < 1e-12, "{b}");
        assert!(angle_of_mean_velocity(&[], &[]).is_nan());
    }
}

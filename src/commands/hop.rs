//! `aeolian hop`: one saltation trajectory (or an ensemble) in the log-law
//! wind of `--u-star` (docs/model.md §2; crate `trajectory`).
//!
//! One hop: prints a summary; `--json` prints `hop_length` \[m\], `hop_height`
//! \[m\], `flight_time` \[s\], `impact_speed` \[m/s\], `impact_angle` \[deg below
//! horizontal\], plus `impact_velocity` \[m/s\], `momentum_gain_x` \[kg m/s per
//! grain\], `liftoff_velocity`, `u_star`, `steps`. `--out FILE` writes the
//! trajectory sample by sample (`t, x, z, vx, vz`): CSV if FILE ends in
//! `.csv`, else HDF5 (datasets `t`, `x`, `z`, `vx`, `vz` with units, and the
//! run's provenance).
//!
//! `--ensemble N`: `N` lift-off velocities drawn from the distribution of
//! `trajectory::sample_liftoffs` (speed exponential with mean `--speed`, angle
//! uniform within `--angle` +- `trajectory.ensemble_angle_half_width_deg`,
//! seeded by the config's `seed`); prints the means (JSON: the same keys,
//! as means, plus `hops`, `transport_rate_per_liftoff_rate` \[kg m/s per grain\]).
//! `--out FILE` then writes one row per hop.

use std::io::Write;
use std::path::Path;

use anyhow::Context;
use clap::Args;
use serde_json::json;

use crate::Common;
use trajectory::{
    FlyOptions, Hop, LogLaw, Sample, fly_ensemble, fly_with, liftoff_velocity, sample_liftoffs,
};

#[derive(Debug, Clone, Args)]
pub struct HopArgs {
    /// Friction velocity u* [m/s] of the log-law wind (>= 0).
    #[arg(long, allow_negative_numbers = true)]
    pub u_star: f64,
    /// Lift-off speed [m/s] (the mean speed with --ensemble), in (0, 1000],
    /// with --speed x sin(--angle) >= 1e-6 m/s.
    #[arg(long, allow_negative_numbers = true)]
    pub speed: f64,
    /// Lift-off angle [deg] from the horizontal, in (0, 180).
    #[arg(long, allow_negative_numbers = true)]
    pub angle: f64,
    /// Lift-off spin [rad/s] about +y (> 0: top moving downwind), |spin| <= 2000 m/s / D
    /// (8e6 rad/s for 250 um); acts only with trajectory.magnus = true.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub spin: f64,
    /// Fly N hops (N >= 1) with lift-off velocities drawn around --speed/--angle and print the means.
    #[arg(long, value_name = "N")]
    pub ensemble: Option<usize>,
    /// Trace points per integrator step written with --out (one hop), in
    /// [1, 1000].
    #[arg(long, default_value_t = 8)]
    pub points_per_step: usize,
}

/// Largest `--points-per-step`: a Dormand-Prince step's dense output is a
/// quartic, resolved far beyond any plot by 1000 points.
pub const MAX_POINTS_PER_STEP: usize = 1000;
/// Largest `--speed` \[m/s\]: lift-off speeds of saltation are a few m/s
/// on Earth and tens on Mars; 1000 m/s is beyond any splash.
pub const MAX_LIFTOFF_SPEED: f64 = 1000.0;
/// Largest `|--spin|` \[rad/s\] for grains of diameter `D` \[m\]:
/// `2 MAX_LIFTOFF_SPEED / D`, the spin at which the grain's surface moves at
/// the largest lift-off speed accepted (for 250 um sand 8e6 rad/s, where
/// measured spins of saltating grains are 100-1000 rev/s, below 1e4 rad/s:
/// White & Schulz 1977, "Magnus effect in saltation", J. Fluid Mech. 81,
/// 497-512).
pub fn max_spin(diameter: f64) -> f64 {
    2.0 * MAX_LIFTOFF_SPEED / diameter
}
/// Smallest vertical lift-off speed `--speed x sin(--angle)` \[m/s\]: a
/// slower grain rises less than 5e-14 m (2e-10 D for 250 um sand) for less
/// than 2e-7 s, no hop at all; around 1e-14 m/s the integrator no longer
/// resolves the flight (its time steps reach f64 resolution: flight time 0,
/// impact angle of the wrong sign).
pub const MIN_VERTICAL_LIFTOFF_SPEED: f64 = 1e-6;
/// Largest `--ensemble` (the hops are kept in memory; 10^8 hops is ~10 GB).
pub const MAX_ENSEMBLE: usize = 100_000_000;

impl HopArgs {
    /// Every number in its range, and the memory the trace or the ensemble
    /// can take within the machine's; errors name the flag.
    pub fn validate(
        &self,
        physics: &aeolian_core::Physics,
        tc: &trajectory::TrajectoryConfig,
    ) -> Result<(), aeolian_core::ConfigError> {
        use aeolian_core::validate;
        validate::closed(
            "--u-star",
            self.u_star,
            0.0,
            aeolian_core::physics::U_STAR_MAX,
        )?;
        validate::left_open("--speed", self.speed, 0.0, MAX_LIFTOFF_SPEED)?;
        validate::open("--angle", self.angle, 0.0, 180.0)?;
        let vz = self.speed * self.angle.to_radians().sin();
        if vz.is_nan() || vz < MIN_VERTICAL_LIFTOFF_SPEED {
            return Err(aeolian_core::ConfigError::new(
                "--speed x sin(--angle)",
                format!(
                    "{} m/s (--speed {} at --angle {})",
                    validate::number(vz),
                    validate::number(self.speed),
                    validate::number(self.angle)
                ),
                format!(
                    ">= {} m/s: a slower lift-off rises less than 5e-14 m for less than 2e-7 s, \
                     below what the integrator resolves as a hop",
                    validate::number(MIN_VERTICAL_LIFTOFF_SPEED)
                ),
            ));
        }
        let max = max_spin(physics.diameter);
        validate::closed("--spin", self.spin, -max, max)?;
        validate::count(
            "--points-per-step",
            self.points_per_step,
            1,
            MAX_POINTS_PER_STEP,
        )?;
        // worst case: every allowed integrator step traced
        aeolian_core::memory::check(
            "--points-per-step",
            &format!(
                "{} points per step x trajectory.max_steps = {}",
                self.points_per_step, tc.max_steps
            ),
            (self.points_per_step as f64)
                * tc.max_steps as f64
                * std::mem::size_of::<Sample>() as f64,
        )?;
        if let Some(n) = self.ensemble {
            validate::count("--ensemble", n, 1, MAX_ENSEMBLE)?;
            // the drawn angles, --angle +- the half-width, stay in (0, 180)
            let hw = tc.ensemble_angle_half_width_deg;
            validate::open("--angle", self.angle, hw, 180.0 - hw).map_err(|mut e| {
                e.allowed = format!(
                    "{} with --ensemble: the angles drawn, --angle +- \
                     trajectory.ensemble_angle_half_width_deg = {}, must lie in (0, 180)",
                    e.allowed,
                    validate::number(hw)
                );
                e
            })?;
            aeolian_core::memory::check(
                "--ensemble",
                &format!("{n} hops"),
                n as f64
                    * (std::mem::size_of::<Hop>()
                        + std::mem::size_of::<trajectory::LiftoffSample>())
                        as f64,
            )?;
        }
        Ok(())
    }
}

pub fn run(common: &Common, args: &HopArgs) -> anyhow::Result<()> {
    let cfg = common.load_config()?;
    args.validate(&cfg.physics, &cfg.trajectory)?;
    let p = &cfg.physics;
    let tc = &cfg.trajectory;
    let wind = LogLaw::new(args.u_star, p.von_karman, tc.roughness_length(p.diameter))?;
    let v0 = liftoff_velocity(args.speed, args.angle)?;
    if let Some(n) = args.ensemble {
        let samples = sample_liftoffs(
            n,
            args.speed,
            args.angle,
            tc.ensemble_angle_half_width_deg,
            cfg.seed,
        )?;
        let samples: Vec<_> = samples
            .into_iter()
            .map(|s| trajectory::LiftoffSample {
                spin: args.spin,
                ..s
            })
            .collect();
        let t = std::time::Instant::now();
        let e = fly_ensemble(p, tc, &wind, &samples, 1.0, cfg.seed)?;
        let secs = t.elapsed().as_secs_f64();
        let s = &e.summary;
        if let Some(out) = &common.out {
            write_hops(out, &e.hops, &crate::provenance(&cfg))?;
        }
        if common.json {
            super::print_json(&json!({
                "hops": s.hops,
                "hop_length": s.length,
                "hop_height": s.height,
                "flight_time": s.flight_time,
                "impact_speed": s.impact_speed,
                "impact_angle": s.impact_angle_deg,
                "impact_velocity": s.impact_velocity,
                "momentum_gain_x": s.momentum_gain_x,
                "transport_rate_per_liftoff_rate": s.transport_rate,
                "u_star": args.u_star,
                "seconds": secs,
            }));
        } else {
            println!(
                "{n} hops, u* = {} m/s, lift-off speed ~ Exp(mean {} m/s), angle ~ U({} +- {} deg), {} drag",
                args.u_star,
                args.speed,
                args.angle,
                tc.ensemble_angle_half_width_deg,
                drag_name(tc)
            );
            println!("  mean hop length    {:.6e} m", s.length);
            println!("  mean hop height    {:.6e} m", s.height);
            println!("  mean flight time   {:.6e} s", s.flight_time);
            println!("  mean impact speed  {:.6e} m/s", s.impact_speed);
            println!(
                "  mean impact angle  {:.4} deg below horizontal",
                s.impact_angle_deg
            );
            println!(
                "  Q / R = m <L>      {:.6e} kg m per grain",
                s.transport_rate
            );
            println!(
                "  ({:.0} hops/s on {} threads)",
                n as f64 / secs,
                rayon::current_num_threads()
            );
            if let Some(out) = &common.out {
                println!("hops written to {}", out.display());
            }
        }
        return Ok(());
    }

    let mut trace = Vec::new();
    let opts = FlyOptions {
        trace: common.out.is_some().then_some(&mut trace),
        trace_points_per_step: args.points_per_step,
        ..Default::default()
    };
    let mut noise =
        aeolian_core::rng::stream(cfg.seed, &[trajectory::turbulence::TURBULENCE_STREAM, 0]);
    let opts = FlyOptions {
        noise: (tc.turbulence != trajectory::TurbulenceModel::None).then_some(&mut noise),
        ..opts
    };
    let h = fly_with(p, tc, &wind, v0, args.spin, opts)?;
    if let Some(out) = &common.out {
        write_trace(out, &trace, &crate::provenance(&cfg))?;
    }
    if common.json {
        super::print_json(&json!({
            "hop_length": h.length,
            "hop_height": h.height,
            "flight_time": h.flight_time,
            "impact_speed": h.impact_speed,
            "impact_angle": h.impact_angle_deg,
            "impact_velocity": h.impact_velocity,
            "liftoff_velocity": h.liftoff_velocity,
            "momentum_gain_x": h.momentum_gain_x,
            "u_star": args.u_star,
            "steps": h.steps,
        }));
    } else {
        println!(
            "hop at u* = {} m/s, lift-off {} m/s at {} deg, {} drag (D = {} m, rho_p/rho_f = {})",
            args.u_star,
            args.speed,
            args.angle,
            drag_name(tc),
            p.diameter,
            p.density_ratio()
        );
        println!(
            "  hop length      {:.6e} m  ({:.1} D)",
            h.length,
            h.length / p.diameter
        );
        println!(
            "  hop height      {:.6e} m  ({:.1} D)",
            h.height,
            h.height / p.diameter
        );
        println!("  flight time     {:.6e} s", h.flight_time);
        println!(
            "  impact speed    {:.6e} m/s  ({:.3} sqrt(gD))",
            h.impact_speed,
            h.impact_speed / p.speed_scale()
        );
        println!(
            "  impact angle    {:.4} deg below horizontal",
            h.impact_angle_deg
        );
        println!(
            "  momentum gain   {:.6e} kg m/s (m dv_x)",
            h.momentum_gain_x
        );
        println!(
            "  integrator      {} steps, {} rejected",
            h.steps, h.rejected_steps
        );
        if let Some(out) = &common.out {
            println!(
                "trajectory ({} samples) written to {}",
                trace.len(),
                out.display()
            );
        }
    }
    Ok(())
}

fn drag_name(tc: &trajectory::TrajectoryConfig) -> String {
    serde_json::to_value(tc.drag_law)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

fn is_csv(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
}

/// Root attribute `format` of a trajectory file.
pub const TRAJECTORY_FORMAT: &str = "aeolian trajectory";
/// Root attribute `format` of an ensemble's hop file.
pub const HOPS_FORMAT: &str = "aeolian hop ensemble";
/// Version of both layouts (docs/hdf5.md).
pub const HOP_FORMAT_VERSION: u32 = 1;

/// What the rows of a column file are, in HDF5.
enum Row {
    /// The first column is the coordinate of the rows (a trace's time).
    Coordinate,
    /// The rows are a dimension without values of this name.
    Index(&'static str),
}

/// HDF5 layout of a column file.
struct Layout {
    format: &'static str,
    dimension: Row,
}

fn write_columns(
    path: &Path,
    layout: Layout,
    names: &[(&str, &str)],
    columns: &[Vec<f64>],
    prov: &aeolian_core::output::Provenance,
) -> anyhow::Result<()> {
    if is_csv(path) {
        let mut text = Vec::new();
        writeln!(
            text,
            "# aeolian {} ({}), {}",
            prov.crate_version, prov.git_commit, prov.created
        )?;
        let header: Vec<String> = names.iter().map(|(n, u)| format!("{n} [{u}]")).collect();
        writeln!(text, "{}", header.join(","))?;
        for i in 0..columns.first().map_or(0, Vec::len) {
            let row: Vec<String> = columns.iter().map(|c| format!("{:e}", c[i])).collect();
            writeln!(text, "{}", row.join(","))?;
        }
        aeolian_core::output::write_atomically(path, |tmp| std::fs::write(tmp, &text))
            .with_context(|| format!("writing {}", path.display()))
    } else {
        use aeolian_core::h5;
        h5::write_file(
            path,
            layout.format,
            HOP_FORMAT_VERSION,
            Some(prov),
            |f| -> anyhow::Result<()> {
                let n = columns.first().map_or(0, Vec::len);
                // the first column is the coordinate (time of a trace), or
                // the rows are a bare dimension (the hops of an ensemble)
                let (dim, skip) = match layout.dimension {
                    Row::Coordinate => (
                        h5::coordinate(f, names[0].0, &columns[0], names[0].1, names[0].0)?,
                        1,
                    ),
                    Row::Index(name) => (h5::dimension(f, name, n)?, 0),
                };
                for ((name, units), col) in names.iter().zip(columns).skip(skip) {
                    h5::variable(f, name, col, &[&dim], units, name)?;
                }
                Ok(())
            },
        )
        .with_context(|| format!("writing {}", path.display()))
    }
}

fn write_trace(
    path: &Path,
    trace: &[Sample],
    prov: &aeolian_core::output::Provenance,
) -> anyhow::Result<()> {
    let col = |f: fn(&Sample) -> f64| trace.iter().map(f).collect::<Vec<f64>>();
    write_columns(
        path,
        Layout {
            format: TRAJECTORY_FORMAT,
            dimension: Row::Coordinate,
        },
        &[
            ("t", "s"),
            ("x", "m"),
            ("z", "m"),
            ("vx", "m/s"),
            ("vz", "m/s"),
        ],
        &[
            col(|s| s.t),
            col(|s| s.position[0]),
            col(|s| s.position[1]),
            col(|s| s.velocity[0]),
            col(|s| s.velocity[1]),
        ],
        prov,
    )
}

fn write_hops(
    path: &Path,
    hops: &[Hop],
    prov: &aeolian_core::output::Provenance,
) -> anyhow::Result<()> {
    let col = |f: fn(&Hop) -> f64| hops.iter().map(f).collect::<Vec<f64>>();
    write_columns(
        path,
        Layout {
            format: HOPS_FORMAT,
            dimension: Row::Index("hop"),
        },
        &[
            ("liftoff_vx", "m/s"),
            ("liftoff_vz", "m/s"),
            ("impact_vx", "m/s"),
            ("impact_vz", "m/s"),
            ("impact_speed", "m/s"),
            ("impact_angle", "deg below horizontal"),
            ("length", "m"),
            ("height", "m"),
            ("flight_time", "s"),
            ("momentum_gain_x", "kg m/s"),
        ],
        &[
            col(|h| h.liftoff_velocity[0]),
            col(|h| h.liftoff_velocity[1]),
            col(|h| h.impact_velocity[0]),
            col(|h| h.impact_velocity[1]),
            col(|h| h.impact_speed),
            col(|h| h.impact_angle_deg),
            col(|h| h.length),
            col(|h| h.height),
            col(|h| h.flight_time),
            col(|h| h.momentum_gain_x),
        ],
        prov,
    )
}

//! Ensembles of hops: many lift-off samples, flown in parallel, with the
//! impact distribution and the height profiles of the population.
//!
//! **Reproducibility.** Samples are cut into fixed chunks of
//! [`ENSEMBLE_CHUNK`] (independent of the thread count); each chunk is flown
//! and summed sequentially, and the chunk sums are added in chunk order. Each
//! sample's turbulent fluctuations (if any) come from its own stream
//! `aeolian_core::rng::stream(seed, [TURBULENCE_STREAM, index])`. Results are
//! therefore bit-identical for any number of threads.

use aeolian_core::Physics;
use rand::RngExt;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::config::TrajectoryConfig;
use crate::error::{TrajectoryError, check_finite, check_non_negative};
use crate::flight::{FlyOptions, Hop, fly_with, liftoff_velocity};
use crate::profile::{ProfileTally, Profiles};
use crate::turbulence::{TURBULENCE_STREAM, TurbulenceModel};
use crate::wind::WindProfile;

/// Samples per sequentially-summed chunk of an ensemble.
pub const ENSEMBLE_CHUNK: usize = 64;

/// First index of the random streams of [`sample_liftoffs`].
pub const LIFTOFF_STREAM: u64 = 0x6c69_6674; // "lift"

/// One lift-off sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LiftoffSample {
    /// Lift-off velocity `[v_x, v_z]` \[m/s\], `v_z > 0`.
    pub velocity: [f64; 2],
    /// Spin `omega` \[rad/s\] (used with `trajectory.magnus`).
    pub spin: f64,
    /// Relative weight (>= 0): the sample's share of the lift-off rate is
    /// `weight / sum(weights)`.
    pub weight: f64,
}

impl LiftoffSample {
    /// A sample of weight 1 without spin.
    pub fn new(velocity: [f64; 2]) -> Self {
        Self {
            velocity,
            spin: 0.0,
            weight: 1.0,
        }
    }
}

/// Weighted means over an ensemble (weights `w_i / sum w`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EnsembleSummary {
    /// Number of hops.
    pub hops: usize,
    /// Mean impact speed \[m/s\].
    pub impact_speed: f64,
    /// Mean impact angle below horizontal \[deg\].
    pub impact_angle_deg: f64,
    /// Mean impact velocity `[v_x, v_z]` \[m/s\].
    pub impact_velocity: [f64; 2],
    /// Mean hop length \[m\].
    pub length: f64,
    /// Mean hop height \[m\].
    pub height: f64,
    /// Mean flight time \[s\].
    pub flight_time: f64,
    /// Mean horizontal momentum gain per grain \[kg m/s\].
    pub momentum_gain_x: f64,
    /// Lift-off rate `R` \[m^-2 s^-1\].
    pub liftoff_rate: f64,
    /// Transport rate `Q = R m <L>` \[kg m^-1 s^-1\].
    pub transport_rate: f64,
    /// Grain-borne shear stress at the bed `tau_g(0) = R <m dv_x>` \[Pa\].
    pub bed_grain_stress: f64,
}

/// All hops of an ensemble (in sample order) and the population's profiles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Ensemble {
    pub hops: Vec<Hop>,
    pub profiles: Profiles,
    pub summary: EnsembleSummary,
}

/// Fly every sample in `wind` and return the hops and the profiles of a
/// steady population lifting off at `liftoff_rate` \[grains m^-2 s^-1\] with
/// the samples' distribution, on the height grid of `cfg`. `seed` seeds the
/// turbulent fluctuations (unused without turbulence). Parallel (rayon) and
/// bit-identical for any thread count.
pub fn fly_ensemble<W: WindProfile + ?Sized>(
    physics: &Physics,
    cfg: &TrajectoryConfig,
    wind: &W,
    samples: &[LiftoffSample],
    liftoff_rate: f64,
    seed: u64,
) -> Result<Ensemble, TrajectoryError> {
    let (hops, summary, profiles) = fly_all(physics, cfg, wind, samples, liftoff_rate, seed, true)?;
    Ok(Ensemble {
        hops,
        profiles: profiles.expect("profiles were asked for"),
        summary,
    })
}

/// [`fly_ensemble`] without the height profiles: the same hops (bit for
/// bit) and summary, for a caller that needs neither the profiles nor the
/// grain-borne stress above the bed (e.g. the replacement capacity of a
/// population in the clean log-law wind). The profile tally (the crossing
/// of every bin edge) is about a quarter of an ensemble's time.
pub fn fly_ensemble_hops<W: WindProfile + ?Sized>(
    physics: &Physics,
    cfg: &TrajectoryConfig,
    wind: &W,
    samples: &[LiftoffSample],
    liftoff_rate: f64,
    seed: u64,
) -> Result<(Vec<Hop>, EnsembleSummary), TrajectoryError> {
    let (hops, summary, _) = fly_all(physics, cfg, wind, samples, liftoff_rate, seed, false)?;
    Ok((hops, summary))
}

/// The hops, their summary and (with `profiles`) the population's profiles.
#[allow(clippy::type_complexity)]
fn fly_all<W: WindProfile + ?Sized>(
    physics: &Physics,
    cfg: &TrajectoryConfig,
    wind: &W,
    samples: &[LiftoffSample],
    liftoff_rate: f64,
    seed: u64,
    profiles: bool,
) -> Result<(Vec<Hop>, EnsembleSummary, Option<Profiles>), TrajectoryError> {
    physics.validate()?;
    cfg.validate()?;
    check_non_negative("liftoff_rate", liftoff_rate)?;
    if samples.is_empty() {
        return Err(TrajectoryError::invalid(
            "samples",
            "[]",
            "at least one lift-off sample",
        ));
    }
    let mut total_weight = 0.0;
    for (i, s) in samples.iter().enumerate() {
        check_non_negative(&format!("samples[{i}].weight"), s.weight)?;
        total_weight += s.weight;
    }
    check_finite("sum of sample weights", total_weight)?;
    if total_weight <= 0.0 {
        return Err(TrajectoryError::invalid(
            "sum of sample weights",
            total_weight,
            "> 0",
        ));
    }
    let grid = cfg.height_grid()?;
    let turbulent = cfg.turbulence == TurbulenceModel::RandomWalk;

    let chunks: Vec<Result<(Vec<Hop>, ProfileTally<'_>), TrajectoryError>> = samples
        .par_chunks(ENSEMBLE_CHUNK)
        .enumerate()
        .map(|(c, chunk)| {
            let mut tally = ProfileTally::new(&grid);
            let mut hops = Vec::with_capacity(chunk.len());
            for (j, s) in chunk.iter().enumerate() {
                let index = c * ENSEMBLE_CHUNK + j;
                tally.weight = liftoff_rate * s.weight / total_weight;
                let mut rng = turbulent
                    .then(|| aeolian_core::rng::stream(seed, &[TURBULENCE_STREAM, index as u64]));
                let opts = FlyOptions {
                    noise: rng.as_mut(),
                    profile: profiles.then_some(&mut tally),
                    ..Default::default()
                };
                let hop = fly_with(physics, cfg, wind, s.velocity, s.spin, opts).map_err(|e| {
                    TrajectoryError::Sample {
                        index,
                        error: Box::new(e),
                    }
                })?;
                hops.push(hop);
            }
            Ok((hops, tally))
        })
        .collect();

    let mut tally = ProfileTally::new(&grid);
    let mut hops = Vec::with_capacity(samples.len());
    for chunk in chunks {
        let (h, t) = chunk?;
        tally.add(&t);
        hops.extend(h);
    }
    let summary = summarize(
        &hops,
        samples,
        total_weight,
        liftoff_rate,
        physics.grain_mass(),
    );
    let profiles = profiles.then(|| Profiles::new(&tally, physics.grain_mass()));
    Ok((hops, summary, profiles))
}

fn summarize(
    hops: &[Hop],
    samples: &[LiftoffSample],
    total: f64,
    rate: f64,
    m: f64,
) -> EnsembleSummary {
    let mut s = EnsembleSummary {
        hops: hops.len(),
        impact_speed: 0.0,
        impact_angle_deg: 0.0,
        impact_velocity: [0.0, 0.0],
        length: 0.0,
        height: 0.0,
        flight_time: 0.0,
        momentum_gain_x: 0.0,
        liftoff_rate: rate,
        transport_rate: 0.0,
        bed_grain_stress: 0.0,
    };
    for (h, smp) in hops.iter().zip(samples) {
        let w = smp.weight / total;
        s.impact_speed += w * h.impact_speed;
        s.impact_angle_deg += w * h.impact_angle_deg;
        s.impact_velocity[0] += w * h.impact_velocity[0];
        s.impact_velocity[1] += w * h.impact_velocity[1];
        s.length += w * h.length;
        s.height += w * h.height;
        s.flight_time += w * h.flight_time;
        s.momentum_gain_x += w * h.momentum_gain_x;
    }
    s.transport_rate = rate * m * s.length;
    s.bed_grain_stress = rate * s.momentum_gain_x;
    s
}

/// The lift-off distribution of `aeolian hop --ensemble`: `n` samples with the
/// speed exponentially distributed with mean `mean_speed` \[m/s\] (the
/// exponential ejection-speed PDF of the seed paper and of splash
/// experiments) and the angle uniform in `[angle - half_width, angle + half_width]`
/// \[deg\]; weight 1, no spin. Sample `i` draws from
/// `aeolian_core::rng::stream(seed, [LIFTOFF_STREAM, i])`.
pub fn sample_liftoffs(
    n: usize,
    mean_speed: f64,
    angle_deg: f64,
    half_width_deg: f64,
    seed: u64,
) -> Result<Vec<LiftoffSample>, TrajectoryError> {
    liftoff_velocity(mean_speed, angle_deg)?;
    if !(half_width_deg.is_finite() && half_width_deg >= 0.0) {
        return Err(TrajectoryError::invalid(
            "angle half-width",
            half_width_deg,
            "finite and >= 0",
        ));
    }
    if angle_deg - half_width_deg <= 0.0 || angle_deg + half_width_deg >= 180.0 {
        return Err(TrajectoryError::invalid(
            "liftoff angle",
            angle_deg,
            "angle +- half-width inside (0, 180) degrees",
        ));
    }
    (0..n)
        .map(|i| {
            let mut rng = aeolian_core::rng::stream(seed, &[LIFTOFF_STREAM, i as u64]);
            let mut speed = 0.0;
            while speed <= 0.0 {
                let u: f64 = rng.random();
                speed = -mean_speed * (1.0 - u).ln();
            }
            let a = angle_deg + half_width_deg * (2.0 * rng.random::<f64>() - 1.0);
            Ok(LiftoffSample::new(liftoff_velocity(speed, a)?))
        })
        .collect()
}

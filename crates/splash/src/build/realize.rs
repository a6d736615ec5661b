//! Running DEM impacts for the splash statistics: the one place that knows
//! both the DEM's outcome type and the splash table's record type.
//!
//! Realization `r` of a condition uses bed `r % beds` and an aim point drawn
//! from the random stream `(seed, STREAM_IMPACT, cell, r)`, so results do not
//! depend on scheduling. Lift-off velocities are converted to units of
//! `sqrt(g D)` as `[vx, vz]` (in 3D the cross-wind component is dropped:
//! the trajectory model is 2D); ejecta the wind alone mobilizes (found by the
//! control run of the same bed) are left out and counted.

use aeolian_core::Physics;
use dem::bed::Bed;
use dem::config::DemConfig;
use dem::experiments::impact::{ImpactOutcome, ImpactSpec, control_run, run_impact};
use rand::RngExt;
use rayon::prelude::*;

use crate::error::{Result, SplashError};
use crate::record::ImpactRecord;

/// Stream tag of impact aim points.
pub const STREAM_IMPACT: u64 = 0x1A9AC7;

/// Beds and their control runs at a set of Shields numbers.
pub struct Beds<const D: usize> {
    pub beds: Vec<Bed<D>>,
    /// `controls[s][b]`: grains the wind alone ejects from bed `b` at `shields[s]`.
    pub controls: Vec<Vec<Vec<usize>>>,
    pub shields: Vec<f64>,
}

impl<const D: usize> Beds<D> {
    /// Prepare `n` beds and, when `control` is on, their control runs at every
    /// positive Shields number.
    pub fn prepare(
        cfg: &DemConfig,
        p: &Physics,
        seed: u64,
        n: usize,
        shields: &[f64],
        control: bool,
    ) -> Result<Self> {
        let beds = dem::bed::prepare_many::<D>(cfg, p, seed, n)?;
        let controls = shields
            .iter()
            .map(|&s| {
                if control && s > 0.0 {
                    beds.par_iter()
                        .enumerate()
                        .map(|(b, bed)| {
                            control_run(bed, s, cfg, p).map_err(|error| SplashError::Control {
                                bed: b,
                                shields: s,
                                error,
                            })
                        })
                        .collect::<Result<Vec<_>>>()
                } else {
                    Ok(vec![vec![]; beds.len()])
                }
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            beds,
            controls,
            shields: shields.to_vec(),
        })
    }

    fn control(&self, shields: f64, bed: usize) -> Option<&[usize]> {
        self.shields
            .iter()
            .position(|&s| s.to_bits() == shields.to_bits())
            .map(|k| self.controls[k][bed].as_slice())
    }
}

/// Convert a DEM outcome to a splash record (units of sqrt(gD), `[vx, vz]`).
/// Returns the record and the number of wind-mobilized ejecta left out.
pub fn to_record<const D: usize>(out: &ImpactOutcome<D>, p: &Physics) -> (ImpactRecord, usize) {
    let s = p.speed_scale();
    let conv = |v: &dem::space::Vect<D>| [v[0] / s, v[D - 1] / s];
    let rebound = out.rebound.as_ref().map(|r| conv(&r.velocity));
    let ejecta: Vec<[f64; 2]> = out
        .ejecta
        .iter()
        .filter(|e| !e.wind_mobilized)
        .map(|e| conv(&e.velocity))
        .collect();
    let flagged = out.ejecta.len() - ejecta.len();
    (ImpactRecord { rebound, ejecta }, flagged)
}

/// Realization `r` of condition `cell` at (speed, angle, shields).
#[allow(clippy::too_many_arguments)]
pub fn realization<const D: usize>(
    beds: &Beds<D>,
    cfg: &DemConfig,
    p: &Physics,
    seed: u64,
    cell: usize,
    r: usize,
    speed: f64,
    angle: f64,
    shields: f64,
) -> Result<(ImpactOutcome<D>, ImpactRecord)> {
    let b = r % beds.beds.len();
    let mut rng = aeolian_core::rng::stream(seed, &[STREAM_IMPACT, cell as u64, r as u64]);
    let spec = ImpactSpec {
        speed,
        angle,
        shields,
        aim_x: rng.random::<f64>(),
        aim_y: rng.random::<f64>(),
    };
    let (out, _) = run_impact(&beds.beds[b], &spec, cfg, p, beds.control(shields, b), None)
        .map_err(|error| SplashError::Impact {
            cell: format!(
                "cell {cell} (V = {speed} sqrt(gD), alpha = {angle} deg, tau* = {shields})"
            ),
            realization: r,
            error,
        })?;
    let (rec, _) = to_record(&out, p);
    Ok((out, rec))
}

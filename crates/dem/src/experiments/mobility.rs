//! The mobility experiment (docs/model.md §1.1; seed fig. 1).
//!
//! A settled bed is put under the wind of Shields number `tau*` with no
//! impact. A grain has left its pocket when it has moved more than
//! `dem.mobility.displacement` (D/2) from where it sat; each grain counts
//! once. The mobility probability is the count per unit time and unit bed
//! length (area in 3D), in units of `1 / (sqrt(D/g) D)` (`1 / (sqrt(D/g) D^2)`
//! in 3D). The critical Shields number is where it departs from zero.

use aeolian_core::Physics;

use crate::bed::Bed;
use crate::config::DemConfig;
use crate::experiments::impact::{ImpactError, sim_from_bed};
use crate::setup::{run_params, wind};
use crate::space::Vect;

/// Result of one bed at one Shields number.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mobility {
    pub shields: f64,
    /// Grains that left their pocket.
    pub moved: usize,
    /// Mobile grains of the bed.
    pub grains: usize,
    /// Mobility probability \[1 / (sqrt(D/g) D^(dim-1))\].
    pub probability: f64,
}

/// Run the mobility experiment on one bed.
pub fn mobility<const D: usize>(
    bed: &Bed<D>,
    shields: f64,
    cfg: &DemConfig,
    p: &Physics,
) -> Result<Mobility, ImpactError> {
    let rp = run_params(cfg, p)?;
    let mut sim = sim_from_bed(bed, cfg, p, &rp, false);
    sim.set_wind(Some(wind(cfg, p, shields, bed.surface)));
    sim.init_forces();
    let ts = p.time_scale();
    let chunk = ((0.01 * ts / rp.dt).round() as u64).max(1);
    let t_end = cfg.mobility.duration * ts;
    let lim2 = (cfg.mobility.displacement * p.diameter).powi(2);
    let start: Vec<Vect<D>> = bed.pos.clone();
    // unwrapped displacement: track periodic wraps through the rebuild-free
    // difference of successive positions
    let mut unwrapped: Vec<Vect<D>> = start.clone();
    let mut prev: Vec<Vect<D>> = sim.positions().to_vec();
    let mut moved = vec![false; bed.pos.len()];
    while sim.time() < t_end {
        sim.run(chunk)?;
        for i in 0..bed.pos.len() {
            if bed.fixed[i] {
                continue;
            }
            let mut dx = sim.pos(i) - prev[i];
            for a in 0..D - 1 {
                let l = bed.period[a];
                dx[a] -= (dx[a] / l).round() * l;
            }
            unwrapped[i] += dx;
            prev[i] = sim.pos(i);
            if !moved[i] && (unwrapped[i] - start[i]).norm_squared() > lim2 {
                moved[i] = true;
            }
        }
    }
    let grains = bed.fixed.iter().filter(|f| !**f).count();
    let n = moved.iter().filter(|m| **m).count();
    let extent = if D == 2 {
        bed.period[0] / p.diameter
    } else {
        bed.period[0] * bed.period[1] / (p.diameter * p.diameter)
    };
    Ok(Mobility {
        shields,
        moved: n,
        grains,
        probability: n as f64 / (cfg.mobility.duration * extent),
    })
}

/// The critical Shields number of a sweep: the lowest swept `tau*` at which
/// the mean probability is positive, or `None` if it never is.
pub fn critical_shields(shields: &[f64], probability: &[f64]) -> Option<f64> {
    shields
        .iter()
        .zip(probability)
        .find(|(_, p)| **p > 0.0)
        .map(|(s, _)| *s)
}

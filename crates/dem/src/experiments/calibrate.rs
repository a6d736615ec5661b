//! Damping calibration (docs/model.md §1.7): the normal dashpot is chosen so that a
//! grain bouncing off a FIXED bed (bed grains held still) has restitution
//! `dem.calibrate.target` (0.8 in the seed paper).
//!
//! For a trial binary restitution `e_b` (which sets `gamma_n`), impacts at
//! `dem.calibrate.speed` and `dem.calibrate.angle` are fired at evenly
//! spaced points of a frozen bed; the fixed-bed restitution is the mean of
//! `|v_out| / |v_in|`. It rises monotonically with `e_b`, and bisection on
//! `e_b` in [0.2, 1] meets the target to `dem.calibrate.tolerance`.

use aeolian_core::Physics;

use crate::bed::Bed;
use crate::config::DemConfig;
use crate::experiments::impact::{
    ImpactError, ImpactSpec, LiftOffRule, can_still_lift_off, sim_from_bed,
};
use crate::setup::{RunParams, run_params};
use crate::space::{Vect, up};

/// Lowest binary restitution bisection starts from.
pub const MIN_BINARY_RESTITUTION: f64 = crate::contact::MIN_RESTITUTION;
/// Bisection steps at most.
pub const MAX_BISECTIONS: usize = 40;

/// Restitution `|v_out| / |v_in|` of one impact on the frozen bed, or `None`
/// if the impactor does not rebound (it stays in a pocket, or the run hits
/// `dem.impact.duration`).
///
/// The impactor is released as in the impact experiment (on a straight line
/// through the aim point, `dem.impact.release_height` above the surface) in
/// a still fluid: the restitution is a property of the contact law, so no
/// fluid force acts. `v_in` is the impactor's velocity at the step before
/// its first contact (it has gained `~g' h / V` on the way down, 1% of `V`
/// for `V = 10 sqrt(gD)` and `h = 1 D`, which is why the nominal `V` is not
/// used), `v_out` its velocity at its last contact before rising to
/// `dem.impact.ejection_height` above the surface.
pub fn fixed_bed_bounce<const D: usize>(
    bed: &Bed<D>,
    spec: &ImpactSpec,
    cfg: &DemConfig,
    p: &Physics,
    rp: &RunParams,
) -> Result<Option<f64>, ImpactError> {
    spec.validate()?;
    let zk = up::<D>();
    let d = p.diameter;
    let mut sim = sim_from_bed(bed, cfg, p, rp, true);
    sim.set_wind(None);
    let a = spec.angle.to_radians();
    let mut dir = Vect::<D>::zeros();
    dir[0] = a.cos();
    dir[zk] = -a.sin();
    let mut aim = Vect::<D>::zeros();
    aim[0] = spec.aim_x * bed.period[0];
    if D == 3 {
        aim[1] = spec.aim_y * bed.period[1];
    }
    aim[zk] = bed.surface;
    let r_imp = 0.5 * d;
    let mut start = aim - dir * (cfg.impact.release_height * d / a.sin());
    // back off along the path until clear of every bed grain
    let clear = |x: &Vect<D>| {
        (0..sim.len()).all(|j| {
            let mut dx = x - sim.pos(j);
            for ax in 0..D - 1 {
                let l = bed.period[ax];
                dx[ax] -= (dx[ax] / l).round() * l;
            }
            dx.norm() > r_imp + sim.radius(j) + CLEARANCE * d
        })
    };
    let mut guard = 0;
    while !clear(&start) && guard < MAX_BACKOFF_STEPS {
        start -= dir * (BACKOFF_STEP * d);
        guard += 1;
    }
    let imp = sim.add_grain(start, r_imp, p.grain_density, p.added_mass_factor(), false);
    sim.set_vel(imp, dir * (spec.speed * p.speed_scale()));
    sim.init_forces();
    let thr = bed.surface + cfg.impact.ejection_height * d;
    let t_end = cfg.impact.duration * p.time_scale();
    let mut v_in: Option<f64> = None;
    while sim.time() < t_end {
        let before = sim.vel(imp);
        sim.step()?;
        let touching = sim.contacts(imp) > 0;
        if touching {
            v_in.get_or_insert(before.norm());
            continue;
        }
        let Some(vi) = v_in else { continue };
        if sim.pos(imp)[zk] >= thr {
            return Ok(Some(sim.last_contact_vel(imp).norm() / vi));
        }
        // in free flight: decided once it cannot reach the threshold any more
        if !can_still_lift_off(&sim, &LiftOffRule::height_only(thr)) {
            return Ok(None);
        }
    }
    Ok(None)
}

/// Clearance between the released impactor and any bed grain \[D\].
pub const CLEARANCE: f64 = 0.01;
/// Step of the back-off along the path when the release point is not clear \[D\].
pub const BACKOFF_STEP: f64 = 0.05;
/// Largest number of back-off steps.
pub const MAX_BACKOFF_STEPS: usize = 400;

/// The mean fixed-bed restitution for the config's `dem.restitution` over
/// `dem.calibrate.impacts` impacts at evenly spaced aim points, and the
/// number of impacts that rebounded (the mean is over those).
pub fn fixed_bed_restitution<const D: usize>(
    bed: &Bed<D>,
    cfg: &DemConfig,
    p: &Physics,
) -> Result<(f64, usize), ImpactError> {
    let rp = run_params(cfg, p)?;
    let c = &cfg.calibrate;
    let mut sum = 0.0;
    let mut n = 0;
    for k in 0..c.impacts {
        let spec = ImpactSpec {
            speed: c.speed,
            angle: c.angle,
            shields: 0.0,
            aim_x: (k as f64 + 0.5) / c.impacts as f64,
            aim_y: ((k * 7 + 3) % c.impacts) as f64 / c.impacts as f64,
        };
        if let Some(e) = fixed_bed_bounce(bed, &spec, cfg, p, &rp)? {
            sum += e;
            n += 1;
        }
    }
    Ok((if n > 0 { sum / n as f64 } else { 0.0 }, n))
}

/// Result of the calibration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calibration {
    /// Binary restitution to put in `dem.restitution`.
    pub binary_restitution: f64,
    /// Fixed-bed restitution it gives.
    pub fixed_bed_restitution: f64,
    /// Normal dashpot coefficient \[N s/m\].
    pub gamma_n: f64,
    pub iterations: usize,
}

/// Bisection on `dem.restitution` for the target fixed-bed restitution.
pub fn calibrate<const D: usize>(
    bed: &Bed<D>,
    cfg: &DemConfig,
    p: &Physics,
) -> Result<Calibration, ImpactError> {
    let target = cfg.calibrate.target;
    let eval = |e: f64| -> Result<f64, ImpactError> {
        let c = DemConfig {
            restitution: e,
            ..cfg.clone()
        };
        Ok(fixed_bed_restitution(bed, &c, p)?.0)
    };
    let (mut lo, mut hi) = (MIN_BINARY_RESTITUTION, 1.0);
    let (mut flo, fhi) = (eval(lo)?, eval(hi)?);
    let mut best = if (fhi - target).abs() < (flo - target).abs() {
        (hi, fhi)
    } else {
        (lo, flo)
    };
    let mut it = 0;
    if target > flo && target < fhi {
        while it < MAX_BISECTIONS && (best.1 - target).abs() > cfg.calibrate.tolerance {
            let mid = 0.5 * (lo + hi);
            let fm = eval(mid)?;
            if (fm - target).abs() < (best.1 - target).abs() {
                best = (mid, fm);
            }
            if fm < target {
                lo = mid;
                flo = fm;
            } else {
                hi = mid;
            }
            it += 1;
        }
    }
    let _ = flo;
    let c = DemConfig {
        restitution: best.0,
        ..cfg.clone()
    };
    let law = crate::setup::contact_law(&c, p);
    Ok(Calibration {
        binary_restitution: best.0,
        fixed_bed_restitution: best.1,
        gamma_n: law.gamma_n,
        iterations: it,
    })
}

//! The impact experiment (docs/model.md §1.2; seed figs. 2-7).
//!
//! An impactor meets the bed at speed `V` and angle `alpha` below horizontal,
//! near a chosen point of the surface: by default it starts a hair before its
//! first contact on the parabola that makes that contact happen at exactly
//! `(V, alpha)` ([`crate::experiments::placement`]); the seed paper's release
//! from `release_height` on a straight line is `placement = "release"`. The
//! run goes on until the outcome is decided: every grain that, after losing
//! its last contact, rises with its centre `ejection_height` above the
//! undisturbed surface and `liftoff_rise` above its centre at that last
//! contact ([`LiftOffRule`]) is recorded with its velocity at that last
//! contact and taken out of the run (so it cannot fall back and splash
//! again); the impactor so recorded is the rebound, every other such grain
//! an ejectum. The run stops, once [`MIN_TIME_AFTER_IMPACT`] has passed and
//! the impactor has touched the bed, when the outcome is decided — nothing
//! moves faster than `rest_speed`, or no grain has the kinetic energy left to
//! lift off ([`can_still_lift_off`]) — or after `duration`.
//!
//! Where the wind alone mobilises grains (`tau* > 0`), a control run of the
//! same bed without the impact ([`control_run`]) lists the grains the wind
//! ejects by itself; ejecta of the impact run among them are flagged
//! `wind_mobilized` (the splash statistics leave them out).

use aeolian_core::Physics;

use crate::bed::Bed;
use crate::config::{DemConfig, Placement};
use crate::experiments::placement::{Obstacles, first_contact_start};
use crate::setup::{RunParams, run_params, wind};
use crate::sim::{Sim, Unstable};
use crate::space::{Vect, up};

/// What counts as leaving the bed: having lost its last contact, a grain's
/// centre rises to `threshold_z` (the undisturbed surface plus
/// `dem.impact.ejection_height`, the seed paper's rule) and at least `rise`
/// above its centre height at that last contact (`dem.impact.liftoff_rise`:
/// the hop height the trajectory crate would fly it to from the bed level).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiftOffRule {
    /// Height the centre must reach \[m\].
    pub threshold_z: f64,
    /// Rise of the centre above its last-contact height it must reach \[m\].
    pub rise: f64,
}

impl LiftOffRule {
    /// The rule of a config for a bed whose undisturbed surface is at `surface` \[m\].
    pub fn new(cfg: &DemConfig, p: &Physics, surface: f64) -> Self {
        Self {
            threshold_z: surface + cfg.impact.ejection_height * p.diameter,
            rise: cfg.impact.liftoff_rise * p.diameter,
        }
    }

    /// The seed paper's rule alone: the centre reaches `threshold_z`.
    pub fn height_only(threshold_z: f64) -> Self {
        Self {
            threshold_z,
            rise: 0.0,
        }
    }

    /// Whether a grain without contact, whose centre is now at `z` and was at
    /// `last_contact_z` at its last contact, has lifted off (the rule of the
    /// impact run's lift-off detection).
    pub fn has_risen(&self, last_contact_z: f64, z: f64) -> bool {
        let from_below = self.rise > 0.0 || last_contact_z < self.threshold_z;
        from_below && z >= self.threshold_z && z - last_contact_z >= self.rise
    }

    /// Height grain `i` must reach to count: the larger of the threshold and
    /// its last-contact height plus `rise` (its current height while it is in
    /// contact).
    fn target<const D: usize>(&self, sim: &Sim<D>, i: usize) -> f64 {
        let base = if sim.contacts(i) > 0 {
            sim.pos(i)[up::<D>()]
        } else {
            sim.last_contact_z(i)
        };
        self.threshold_z.max(base + self.rise)
    }
}

/// Whether any mobile grain can still lift off: grain `i` can rise at most to
/// `z_i + |v_i|^2 / (2 g')` (all of its kinetic energy turned into height).
/// When no grain can reach its [`LiftOffRule`] target, the outcome is decided.
pub fn can_still_lift_off<const D: usize>(sim: &Sim<D>, rule: &LiftOffRule) -> bool {
    let zk = up::<D>();
    let two_g = 2.0 * sim.reduced_gravity();
    (0..sim.len()).any(|i| {
        sim.mobile(i) && sim.pos(i)[zk] + sim.vel(i).norm_squared() / two_g >= rule.target(sim, i)
    })
}

/// Shortest simulated time after release before a run may stop early \[sqrt(D/g)\].
pub const MIN_TIME_AFTER_IMPACT: f64 = 0.3;
/// Interval between checks for lift-offs and rest \[sqrt(D/g)\].
pub const CHECK_INTERVAL: f64 = 0.005;

/// What to fire at the bed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpactSpec {
    /// Impact speed \[sqrt(g D)\].
    pub speed: f64,
    /// Impact angle below horizontal \[deg\], in (0, 90].
    pub angle: f64,
    /// Shields number of the wind on the bed.
    pub shields: f64,
    /// Aim point as a fraction of the bed length (x) \[0, 1).
    pub aim_x: f64,
    /// Aim point as a fraction of the bed span (y, 3D only) \[0, 1).
    pub aim_y: f64,
}

/// A grain that left the bed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiftOff<const D: usize> {
    /// Index of the grain in the run.
    pub grain: usize,
    /// Velocity at its last contact \[m/s\].
    pub velocity: Vect<D>,
    /// Time of detection since release \[s\].
    pub time: f64,
    /// Also ejected by the wind alone in the control run.
    pub wind_mobilized: bool,
}

/// Outcome of one impact.
#[derive(Debug, Clone, PartialEq)]
pub struct ImpactOutcome<const D: usize> {
    /// The impactor's lift-off, if it rebounded.
    pub rebound: Option<LiftOff<D>>,
    /// Every other grain that left the bed.
    pub ejecta: Vec<LiftOff<D>>,
    /// Simulated time after release \[s\].
    pub duration: f64,
    /// Steps taken (after release).
    pub steps: u64,
    /// Particle-steps (mobile grains x steps), for throughput figures.
    pub particle_steps: u64,
    /// Whether the run ended because everything came to rest (vs. the time cap).
    pub came_to_rest: bool,
    /// The impactor's first free flight after its first contact: its velocity
    /// at the end of that contact \[m/s\] and its centre height then above the
    /// undisturbed surface \[m\] (seen at the first check without contact;
    /// a diagnostic of the first bounce, whatever the lift-off rule counts).
    pub first_flight: Option<(Vect<D>, f64)>,
    /// The impactor's velocity at the end of the step before its first
    /// contact \[m/s\] (`None` if it never touched the bed).
    pub impact_velocity: Option<Vect<D>>,
}

/// Trace of an impact for figures 2-3: snapshots of every grain's position,
/// and the contact-force resultant of chosen grains.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Snapshot times since release \[s\].
    pub times: Vec<f64>,
    /// Positions per snapshot, flattened `[snapshot][grain][axis]` \[m\].
    pub positions: Vec<f64>,
    /// Grains whose contact forces are traced (the impactor first).
    pub grains: Vec<usize>,
    /// Contact-force resultant magnitude `F_s` per snapshot and traced grain \[N\].
    pub force: Vec<f64>,
    /// Direction `psi` of the resultant, degrees from +x towards +z.
    pub direction: Vec<f64>,
    /// Number of grains per snapshot.
    pub n_grains: usize,
}

/// Errors of an impact run.
#[derive(Debug, thiserror::Error)]
pub enum ImpactError {
    #[error(transparent)]
    Unstable(#[from] Unstable),
    #[error(transparent)]
    Config(#[from] aeolian_core::ConfigError),
    #[error("impact spec: `{field}` = {value} is outside {allowed}")]
    Spec {
        field: &'static str,
        value: f64,
        allowed: &'static str,
    },
}

impl ImpactSpec {
    /// Check the spec; errors name the field.
    pub fn validate(&self) -> Result<(), ImpactError> {
        let bad = |field, value, allowed| {
            Err(ImpactError::Spec {
                field,
                value,
                allowed,
            })
        };
        if !(self.speed.is_finite() && self.speed > 0.0) {
            return bad("speed", self.speed, "(0, inf) sqrt(gD)");
        }
        if !(self.angle > 0.0 && self.angle <= 90.0) {
            return bad("angle", self.angle, "(0, 90] deg");
        }
        if !(self.shields.is_finite() && (0.0..=1.0).contains(&self.shields)) {
            return bad("shields", self.shields, "[0, 1]");
        }
        if !(0.0..1.0).contains(&self.aim_x) {
            return bad("aim_x", self.aim_x, "[0, 1)");
        }
        if !(0.0..1.0).contains(&self.aim_y) {
            return bad("aim_y", self.aim_y, "[0, 1)");
        }
        Ok(())
    }
}

/// Re-exported from [`crate::bed`], which owns the bed and its runs.
pub use crate::bed::sim_from_bed;

/// Detect lift-offs: grains without contact, that touched something since
/// tracking began, whose centre is at the rule's threshold height and has
/// RISEN since its last contact:
///
/// * with a rise (`liftoff_rise > 0`): by at least `rise` above its
///   last-contact height, wherever that contact was. A rebound off a
///   protruding grain whose last contact lies above the threshold height
///   counts (it used to be missed: the impactor flew off and the run ended at
///   its time cap with the impact counted as a trap); a slow grain merely
///   grazing a surface peak does not, as it does not rise `rise` above it.
/// * with the seed's rule alone (`rise = 0`): through the threshold, from a
///   last contact below it (so that grazing a peak above the threshold is not
///   a lift-off).
///
/// Recorded grains are deactivated.
fn collect_liftoffs<const D: usize>(
    sim: &mut Sim<D>,
    rule: &LiftOffRule,
    t0: f64,
    out: &mut Vec<(usize, Vect<D>, f64)>,
) {
    let zk = up::<D>();
    for i in 0..sim.len() {
        if sim.mobile(i)
            && sim.contacts(i) == 0
            && sim.had_contact(i)
            && rule.has_risen(sim.last_contact_z(i), sim.pos(i)[zk])
        {
            out.push((i, sim.last_contact_vel(i), sim.time() - t0));
            sim.deactivate(i);
        }
    }
}

/// Bring a bed under the wind of `shields` for the configured pre-relaxation.
fn prerelaxed<const D: usize>(
    bed: &Bed<D>,
    cfg: &DemConfig,
    p: &Physics,
    rp: &RunParams,
    shields: f64,
    freeze: bool,
) -> Result<Sim<D>, Unstable> {
    let mut sim = sim_from_bed(bed, cfg, p, rp, freeze);
    sim.set_wind(Some(wind(cfg, p, shields, bed.surface)));
    sim.init_forces();
    if shields > 0.0 {
        // a bed restarted with its contact history is at rest without wind
        let steps = (cfg.impact.prerelax * p.time_scale() / rp.dt).round() as u64;
        sim.run(steps)?;
    }
    Ok(sim)
}

/// The control run: the same bed under the same wind for the same time, no
/// impact. Returns the indices of the grains the wind alone ejects.
pub fn control_run<const D: usize>(
    bed: &Bed<D>,
    shields: f64,
    cfg: &DemConfig,
    p: &Physics,
) -> Result<Vec<usize>, ImpactError> {
    let rp = run_params(cfg, p)?;
    let mut sim = prerelaxed(bed, cfg, p, &rp, shields, false)?;
    let t0 = sim.time();
    let rule = LiftOffRule::new(cfg, p, bed.surface);
    let check = ((CHECK_INTERVAL * p.time_scale() / rp.dt).round() as u64).max(1);
    let t_end = t0 + cfg.impact.duration * p.time_scale();
    let t_min = t0 + MIN_TIME_AFTER_IMPACT * p.time_scale();
    let rest = cfg.impact.rest_speed * p.speed_scale();
    let mut found = vec![];
    while sim.time() < t_end {
        sim.run(check)?;
        collect_liftoffs(&mut sim, &rule, t0, &mut found);
        if sim.time() >= t_min && (sim.max_speed() < rest || !can_still_lift_off(&sim, &rule)) {
            break; // the same stopping rule as the impact runs
        }
    }
    let mut idx: Vec<usize> = found.into_iter().map(|f| f.0).collect();
    idx.sort_unstable();
    Ok(idx)
}

/// Run one impact on `bed`. `control` lists grains the wind ejects by itself
/// (from [`control_run`]); `trace` (snapshot interval in sqrt(D/g)) records
/// positions and contact forces.
pub fn run_impact<const D: usize>(
    bed: &Bed<D>,
    spec: &ImpactSpec,
    cfg: &DemConfig,
    p: &Physics,
    control: Option<&[usize]>,
    trace_interval: Option<f64>,
) -> Result<(ImpactOutcome<D>, Option<Trace>), ImpactError> {
    spec.validate()?;
    let rp = run_params(cfg, p)?;
    run_impact_with(bed, spec, cfg, p, &rp, control, trace_interval, false)
}

/// [`run_impact`] with explicit run parameters and an optional frozen bed.
#[allow(clippy::too_many_arguments)]
pub fn run_impact_with<const D: usize>(
    bed: &Bed<D>,
    spec: &ImpactSpec,
    cfg: &DemConfig,
    p: &Physics,
    rp: &RunParams,
    control: Option<&[usize]>,
    trace_interval: Option<f64>,
    freeze: bool,
) -> Result<(ImpactOutcome<D>, Option<Trace>), ImpactError> {
    if let Some(dt) = trace_interval.filter(|dt| !(dt.is_finite() && *dt > 0.0)) {
        // a zero, negative or NaN interval used to mean "every step"
        return Err(ImpactError::Spec {
            field: "trace interval",
            value: dt,
            allowed: "(0, inf) sqrt(D/g)",
        });
    }
    let zk = up::<D>();
    let d = p.diameter;
    let mut sim = prerelaxed(bed, cfg, p, rp, spec.shields, freeze)?;
    for i in 0..sim.len() {
        sim.set_had_contact(i, true); // bed grains sit in contact
    }
    // the impactor: aimed at a random point of the surface
    let a = spec.angle.to_radians();
    let v = spec.speed * p.speed_scale();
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
    let (start, v_start) = match cfg.impact.placement {
        Placement::Contact => {
            let obs = Obstacles {
                pos: sim.positions(),
                radius: sim.radii(),
                active: sim.active_flags(),
                period: bed.period,
            };
            let accel = -sim.reduced_gravity() / p.added_mass_factor();
            let (x, v0, _) =
                first_contact_start(&obs, &aim, &(dir * v), r_imp, accel, bed.surface, d);
            (x, v0)
        }
        Placement::Release => (straight_release(&sim, bed, &aim, &dir, cfg, d), dir * v),
    };
    let imp = sim.add_grain(start, r_imp, p.grain_density, p.added_mass_factor(), false);
    sim.set_vel(imp, v_start);
    sim.set_had_contact(imp, false);
    sim.init_forces();

    let t0 = sim.time();
    let rule = LiftOffRule::new(cfg, p, bed.surface);
    let ts = p.time_scale();
    let check = ((CHECK_INTERVAL * ts / rp.dt).round() as u64).max(1);
    let t_end = t0 + cfg.impact.duration * ts;
    let t_min = t0 + MIN_TIME_AFTER_IMPACT * ts;
    let rest = cfg.impact.rest_speed * p.speed_scale();
    let mut found: Vec<(usize, Vect<D>, f64)> = vec![];
    let mut trace = trace_interval.map(|_| Trace {
        n_grains: sim.len(),
        ..Trace::default()
    });
    let trace_every = trace_interval.map(|dt| ((dt * ts / rp.dt).round() as u64).max(1));
    let mut particle_steps = 0u64;
    let step0 = sim.steps();
    let mut came_to_rest = false;
    let mut first_flight = None;
    let mut impact_velocity = None;
    if let Some(tr) = trace.as_mut() {
        tr.grains = traced_grains(&sim, imp, &aim, 2.5 * d);
        snapshot(&sim, tr, t0);
    }
    while sim.time() < t_end {
        let mobile = (0..sim.len()).filter(|&i| sim.mobile(i)).count() as u64;
        if trace_every.is_some() || impact_velocity.is_none() {
            // step by step: for the trace, and until the impactor's first
            // contact, whose incoming velocity is recorded
            for _ in 0..check {
                let before = sim.vel(imp);
                sim.step()?;
                if impact_velocity.is_none() && sim.contacts(imp) > 0 {
                    impact_velocity = Some(before);
                }
                if let Some(every) = trace_every
                    && (sim.steps() - step0) % every == 0
                {
                    snapshot(&sim, trace.as_mut().expect("trace is on"), t0);
                }
            }
        } else {
            sim.run(check)?
        }
        particle_steps += mobile * check;
        if first_flight.is_none() && sim.contacts(imp) == 0 && sim.had_contact(imp) {
            first_flight = Some((
                sim.last_contact_vel(imp),
                sim.last_contact_z(imp) - bed.surface,
            ));
        }
        collect_liftoffs(&mut sim, &rule, t0, &mut found);
        if sim.time() >= t_min {
            // the impactor's fate is decided once it has reached the bed: from
            // then on it is one of the grains the energy bound speaks for
            let impactor_decided = !sim.is_active(imp) || sim.had_contact(imp);
            if impactor_decided && (sim.max_speed() < rest || !can_still_lift_off(&sim, &rule)) {
                came_to_rest = true;
                break;
            }
        }
    }
    let mut rebound = None;
    let mut ejecta = vec![];
    for (i, vel, t) in found {
        let wind_mobilized = control.is_some_and(|c| c.binary_search(&i).is_ok());
        let l = LiftOff {
            grain: i,
            velocity: vel,
            time: t,
            wind_mobilized,
        };
        if i == imp {
            rebound = Some(l)
        } else {
            ejecta.push(l)
        }
    }
    Ok((
        ImpactOutcome {
            rebound,
            ejecta,
            duration: sim.time() - t0,
            steps: sim.steps() - step0,
            particle_steps,
            came_to_rest,
            first_flight,
            impact_velocity,
        },
        trace,
    ))
}

/// The seed paper's start: `release_height` above the surface on the straight
/// line through the aim point along `dir`, backed off along it until clear of
/// every grain (protruding grains).
fn straight_release<const D: usize>(
    sim: &Sim<D>,
    bed: &Bed<D>,
    aim: &Vect<D>,
    dir: &Vect<D>,
    cfg: &DemConfig,
    d: f64,
) -> Vect<D> {
    let rise = cfg.impact.release_height * d;
    let mut start = aim - dir * (rise / (-dir[up::<D>()]));
    let obs = Obstacles {
        pos: sim.positions(),
        radius: sim.radii(),
        active: sim.active_flags(),
        period: bed.period,
    };
    let mut guard = 0;
    while obs.clearance(&start, 0.5 * d) <= 0.01 * d && guard < 400 {
        start -= dir * (0.05 * d);
        guard += 1;
    }
    start
}

/// The impactor and the bed grains near the aim point.
fn traced_grains<const D: usize>(
    sim: &Sim<D>,
    imp: usize,
    aim: &Vect<D>,
    radius: f64,
) -> Vec<usize> {
    let mut g = vec![imp];
    for j in 0..sim.len() {
        if j != imp && sim.mobile(j) {
            let mut dx = sim.pos(j) - aim;
            for ax in 0..D - 1 {
                let l = sim.period()[ax];
                dx[ax] -= (dx[ax] / l).round() * l;
            }
            if dx.norm() < radius {
                g.push(j);
            }
        }
    }
    g
}

fn snapshot<const D: usize>(sim: &Sim<D>, tr: &mut Trace, t0: f64) {
    tr.times.push(sim.time() - t0);
    for x in sim.positions() {
        tr.positions.extend(x.iter());
    }
    let zk = up::<D>();
    for &g in &tr.grains {
        let f = contact_force_resultant(sim, g);
        tr.force.push(f.norm());
        tr.direction.push(f[zk].atan2(f[0]).to_degrees());
    }
}

/// Resultant of the contact forces on grain `g` at the current state \[N\]
/// (normal spring-dashpot and the stored tangential spring, Coulomb-limited).
pub fn contact_force_resultant<const D: usize>(sim: &Sim<D>, g: usize) -> Vect<D> {
    sim.contact_force_on(g)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::setup::empty_sim;

    /// A grain dropped at 5 sqrt(gD) onto a fixed grain that protrudes 2.5 D
    /// above the surface (z = 0) bounces from a last contact 4 D up, far
    /// above the 1 D ejection height; returns what `collect_liftoffs` saw
    /// within 2 sqrt(D/g), and the grain's peak height \[D\].
    fn bounce_off_a_peak(rule: impl Fn(f64) -> LiftOffRule) -> (Vec<(usize, Vect<2>, f64)>, f64) {
        let p = Physics::default();
        let cfg = DemConfig::default();
        let rp = run_params(&cfg, &p).expect("default run parameters");
        let d = p.diameter;
        let mut sim: Sim<2> = empty_sim(&cfg, &p, &rp, [40.0 * d, 40.0 * d]);
        let amf = p.added_mass_factor();
        sim.add_grain(
            Vect::<2>::new(20.0 * d, 3.0 * d),
            0.5 * d,
            p.grain_density,
            amf,
            true,
        );
        let g = sim.add_grain(
            Vect::<2>::new(20.0 * d, 4.02 * d),
            0.5 * d,
            p.grain_density,
            amf,
            false,
        );
        sim.set_vel(g, Vect::<2>::new(0.0, -5.0 * p.speed_scale()));
        sim.init_forces();
        let rule = rule(d);
        let check = ((CHECK_INTERVAL * p.time_scale() / rp.dt).round() as u64).max(1);
        let (mut found, mut peak) = (vec![], f64::NEG_INFINITY);
        while sim.time() < 2.0 * p.time_scale() && found.is_empty() {
            sim.run(check).expect("stable");
            peak = peak.max(sim.pos(g)[1] / d);
            collect_liftoffs(&mut sim, &rule, 0.0, &mut found);
        }
        assert!(sim.had_contact(g), "the grain must have hit the peak");
        (found, peak)
    }

    #[test]
    fn a_rebound_off_a_protruding_grain_counts_with_the_rise_rule() {
        let (found, peak) = bounce_off_a_peak(|d| LiftOffRule {
            threshold_z: d,
            rise: d,
        });
        assert_eq!(
            found.len(),
            1,
            "rebound off the peak missed (peak {peak:.2} D)"
        );
        assert_eq!(found[0].0, 1);
        // recorded with its velocity at the last contact: upward
        assert!(found[0].1[1] > 0.0, "{:?}", found[0].1);
    }

    #[test]
    fn the_seed_rule_alone_ignores_contacts_above_its_height() {
        // rise = 0: a last contact above the threshold height is a graze
        let (found, peak) = bounce_off_a_peak(LiftOffRule::height_only);
        assert!(peak > 5.0, "the grain did bounce high (peak {peak:.2} D)");
        assert!(found.is_empty(), "{found:?}");
    }

    #[test]
    fn has_risen_needs_the_rise_above_the_last_contact() {
        let r = LiftOffRule {
            threshold_z: 1.0,
            rise: 1.0,
        };
        assert!(r.has_risen(0.2, 1.2));
        assert!(!r.has_risen(0.5, 1.2), "risen 0.7 < 1");
        assert!(r.has_risen(3.0, 4.0), "last contact above the threshold");
        assert!(!r.has_risen(3.0, 3.9));
        assert!(!r.has_risen(-2.0, 0.9), "below the threshold height");
    }
}

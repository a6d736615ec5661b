//! One saltation hop: the equation of motion, its integration, and the hop's
//! summary.
//!
//! **Equation of motion** (docs/model.md §2.1), per unit grain mass `m`, in the
//! vertical plane (x downwind, z up, bed at z = 0):
//!
//! `(1 + C_M/s) dv/dt = -g' z_hat + F_drag/m + F_Magnus/m`,
//!
//! * `g' = (1 - 1/s) g` the buoyant gravity, `1 + C_M/s` the added-mass factor
//!   (`aeolian_core::Physics`);
//! * `F_drag/m = (3/4)(rho_f/rho_p) C_D(Re) |w| w / D`, `w = u - v` the wind
//!   relative to the grain, `Re = |w| D/nu` (see [`crate::drag`]);
//! * optional Magnus lift (`trajectory.magnus = true`; Rubinow & Keller 1961,
//!   J. Fluid Mech. 11, 447): `F_M = (pi/8) rho_f D^3 Omega x (v - u)`, i.e.
//!   `F_M/m = (3/4)(rho_f/rho_p) omega (-w_z, w_x)` for the spin `Omega = omega y_hat`
//!   (`omega > 0`: the top of the grain moves downwind, the forward spin an
//!   oblique impact gives; it lifts a grain slower than the wind). The spin is
//!   held at its lift-off value (no spin decay: an upper bound of the effect);
//!   the formula is a low-Re result, used here beyond its range, as in the
//!   literature (White & Schulz 1977);
//! * optional turbulent fluctuations of `u` (see [`crate::turbulence`]).
//!
//! **Lift-off and landing.** A grain lifts off from the bed level z = 0 (the
//! centre of a grain resting on the bed surface is taken as the reference
//! level: the same level for lift-off and impact, so a hop starts and ends at
//! z = 0, where the wind is zero since `z < z0`), with `v_z > 0`. It lands at
//! the first time `z` returns to 0: after the first accepted step ending at
//! `z <= 0`, the landing time is the root of the step's dense output
//! `z(t) = 0` (Newton safeguarded by bisection, to `f64` resolution), and the
//! impact state is the dense output there. Between step ends the check is
//! exact as long as `z(t)` has a single maximum per hop, which holds for drag
//! and gravity alone (`v_z` decreases monotonically after the apex).
//!
//! **State** `[x, z, v_x, v_z, J_x/m, J_z/m]`: `J` is the drag impulse
//! `int F_drag dt` \[N s\], integrated with the trajectory (and under the same
//! error control) for the momentum bookkeeping.

use aeolian_core::Physics;
use aeolian_core::rng::Pcg64;
use serde::{Deserialize, Serialize};

use crate::config::TrajectoryConfig;
use crate::drag::{DRAG_PREFACTOR, Drag, GrainDrag};
use crate::error::{TrajectoryError, check_finite};
use crate::profile::ProfileTally;
use crate::rk::{self, Dense, Vector};
use crate::turbulence::{self, TurbulenceModel};
use crate::wind::WindProfile;

/// Summary of one hop. Velocities \[m/s\] are `[v_x, v_z]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Hop {
    /// Lift-off velocity `[v_x, v_z]` \[m/s\].
    pub liftoff_velocity: [f64; 2],
    /// Lift-off spin `omega` \[rad/s\] (about +y; > 0: top moving downwind).
    pub spin: f64,
    /// Impact velocity `[v_x, v_z]` \[m/s\] (`v_z < 0`).
    pub impact_velocity: [f64; 2],
    /// Impact speed `|v|` \[m/s\].
    pub impact_speed: f64,
    /// Impact angle below the horizontal \[deg\], in `(0, 180)`: `atan2(-v_z, v_x)`.
    pub impact_angle_deg: f64,
    /// Hop length: downwind distance from lift-off to impact \[m\].
    pub length: f64,
    /// Hop height: maximum of `z` \[m\].
    pub height: f64,
    /// Flight time \[s\].
    pub flight_time: f64,
    /// Horizontal momentum gained from the fluid, per grain:
    /// `m (v_x,impact - v_x,liftoff)` \[kg m/s\]. The rate at which the
    /// population takes momentum from the wind at the bed is `tau_g(0) = R x this`.
    /// Without Magnus lift it equals `drag_impulse[0] / (1 + C_M/s)` (the rest of
    /// the drag impulse goes into the fluid's added-mass reaction).
    pub momentum_gain_x: f64,
    /// Drag impulse `int F_drag dt` per grain `[J_x, J_z]` \[N s\].
    pub drag_impulse: [f64; 2],
    /// Accepted integrator steps.
    pub steps: usize,
    /// Rejected integrator steps.
    pub rejected_steps: usize,
}

/// One point of a recorded trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Time since lift-off \[s\].
    pub t: f64,
    /// Position `[x, z]` \[m\].
    pub position: [f64; 2],
    /// Velocity `[v_x, v_z]` \[m/s\].
    pub velocity: [f64; 2],
}

/// Optional outputs and inputs of [`fly_with`].
#[derive(Debug, Default)]
pub struct FlyOptions<'a, 'g> {
    /// The random stream of the turbulent fluctuations (required when
    /// `trajectory.turbulence` is on).
    pub noise: Option<&'a mut Pcg64>,
    /// Record the trajectory: lift-off, then `trace_points_per_step` points
    /// equally spaced in time over each accepted step (the last at its end;
    /// the landing step ends at the landing).
    pub trace: Option<&'a mut Vec<Sample>>,
    /// Points per step of the trace (at least 1).
    pub trace_points_per_step: usize,
    /// Add the hop's profile contributions (weighted by `tally.weight`).
    pub profile: Option<&'a mut ProfileTally<'g>>,
}

/// Lift-off velocity `[v cos a, v sin a]` \[m/s\] from a speed `v` \[m/s\] and an
/// angle `a` \[deg\] from the horizontal; errors name the argument
/// (`liftoff speed` finite and > 0; `liftoff angle` in (0, 180)).
pub fn liftoff_velocity(speed: f64, angle_deg: f64) -> Result<[f64; 2], TrajectoryError> {
    if !(speed.is_finite() && speed > 0.0) {
        return Err(TrajectoryError::invalid(
            "liftoff speed",
            speed,
            "finite and > 0 m/s",
        ));
    }
    if !(angle_deg.is_finite() && angle_deg > 0.0 && angle_deg < 180.0) {
        return Err(TrajectoryError::invalid(
            "liftoff angle",
            angle_deg,
            "(0, 180) degrees from horizontal",
        ));
    }
    let a = angle_deg.to_radians();
    Ok([speed * a.cos(), speed * a.sin()])
}

/// Fly one hop in `wind` from the lift-off velocity `liftoff` \[m/s\] with spin
/// `spin` \[rad/s\] (used only with `trajectory.magnus`). Deterministic: with
/// turbulence on, use [`fly_with`] and give a random stream.
pub fn fly<W: WindProfile + ?Sized>(
    physics: &Physics,
    cfg: &TrajectoryConfig,
    wind: &W,
    liftoff: [f64; 2],
    spin: f64,
) -> Result<Hop, TrajectoryError> {
    fly_with(physics, cfg, wind, liftoff, spin, FlyOptions::default())
}

/// Right-hand side of the equation of motion, per unit mass.
struct Motion<'w, W: WindProfile + ?Sized> {
    wind: &'w W,
    drag: GrainDrag,
    /// `1 / (1 + C_M/s)`.
    inv_inertia: f64,
    /// `g'` \[m/s^2\].
    gravity: f64,
    /// `(3/4)(rho_f/rho_p) omega` \[1/s\], 0 without Magnus lift.
    magnus: f64,
    /// Turbulent fluctuation `[u', w']` \[m/s\] of the current eddy.
    eddy: [f64; 2],
}

impl<W: WindProfile + ?Sized> Motion<'_, W> {
    #[inline]
    fn rhs(&self, y: &Vector) -> Vector {
        let w = [
            self.wind.speed(y[1]) + self.eddy[0] - y[2],
            self.eddy[1] - y[3],
        ];
        let a = self.drag.per_mass(w);
        let ax = (a[0] - self.magnus * w[1]) * self.inv_inertia;
        let az = (a[1] + self.magnus * w[0] - self.gravity) * self.inv_inertia;
        [y[2], y[3], ax, az, a[0], a[1]]
    }
}

fn check_inputs(
    physics: &Physics,
    cfg: &TrajectoryConfig,
    liftoff: [f64; 2],
    spin: f64,
) -> Result<(), TrajectoryError> {
    physics.validate()?;
    cfg.validate()?;
    check_finite("liftoff velocity x", liftoff[0])?;
    check_finite("liftoff velocity z", liftoff[1])?;
    check_finite("spin", spin)?;
    let angle = liftoff[1].atan2(liftoff[0]).to_degrees();
    if !(liftoff[1] > 0.0 && angle > 0.0 && angle < 180.0) {
        return Err(TrajectoryError::invalid(
            "liftoff angle",
            angle,
            "(0, 180) degrees from horizontal (v_z > 0)",
        ));
    }
    Ok(())
}

/// [`fly`] with options: a random stream for turbulence, a trace, a profile tally.
pub fn fly_with<W: WindProfile + ?Sized>(
    physics: &Physics,
    cfg: &TrajectoryConfig,
    wind: &W,
    liftoff: [f64; 2],
    spin: f64,
    mut opts: FlyOptions<'_, '_>,
) -> Result<Hop, TrajectoryError> {
    check_inputs(physics, cfg, liftoff, spin)?;
    let turbulent = cfg.turbulence == TurbulenceModel::RandomWalk;
    if turbulent && opts.noise.is_none() {
        return Err(TrajectoryError::TurbulenceNeedsRng);
    }
    let mut motion = Motion {
        wind,
        drag: GrainDrag::new(physics, Drag::new(cfg.drag_law, cfg.drag_coefficient)),
        inv_inertia: 1.0 / physics.added_mass_factor(),
        gravity: physics.reduced_gravity(),
        magnus: if cfg.magnus {
            DRAG_PREFACTOR * physics.fluid_density / physics.grain_density * spin
        } else {
            0.0
        },
        eddy: [0.0, 0.0],
    };
    let mut next_eddy = f64::INFINITY;
    let new_eddy =
        |motion: &mut Motion<'_, W>, rng: &mut Pcg64, z: f64| -> Result<f64, TrajectoryError> {
            let uf = motion
                .wind
                .friction_velocity(z)
                .ok_or(TrajectoryError::TurbulenceNeedsFrictionVelocity)?;
            let (su, sw) = (cfg.sigma_u_over_u_star * uf, cfg.sigma_w_over_u_star * uf);
            motion.eddy = turbulence::draw_fluctuation(rng, su, sw);
            Ok(turbulence::eddy_lifetime(
                cfg.lagrangian_time_coefficient,
                z,
                physics.diameter,
                sw,
            ))
        };
    if turbulent {
        next_eddy = new_eddy(&mut motion, opts.noise.as_deref_mut().unwrap(), 0.0)?;
    }

    let (rtol, atol) = (cfg.rtol, cfg.atol);
    let mut y: Vector = [0.0, 0.0, liftoff[0], liftoff[1], 0.0, 0.0];
    let mut t = 0.0;
    let mut k1 = motion.rhs(&y);
    let mut h = rk::initial_step(&mut |s: &Vector| motion.rhs(s), &y, &k1, rtol, atol);
    let mut height: f64 = 0.0;
    let (mut accepted, mut rejected) = (0usize, 0usize);
    let mut last_rejected = false;
    let mut control = rk::Controller::default();
    let kink = wind.kink_height().filter(|z| z.is_finite() && *z > 0.0);
    let per_step = opts.trace_points_per_step.max(1);
    if let Some(tr) = opts.trace.as_deref_mut() {
        tr.push(Sample {
            t: 0.0,
            position: [0.0, 0.0],
            velocity: liftoff,
        });
    }
    if let Some(p) = opts.profile.as_deref_mut() {
        p.liftoff(liftoff[0]);
    }

    loop {
        if accepted + rejected >= cfg.max_steps {
            return Err(TrajectoryError::StepLimit {
                steps: accepted + rejected,
                time: t,
                height: y[1],
            });
        }
        let h_free = h;
        if let Some(zk) = kink {
            // end the step just past the kink of the wind at z0 rather than straddling it
            let (z, vz) = (y[1], y[3]);
            let cross = (z < zk && z + h * vz > zk) || (z > zk && z + h * vz < zk);
            if cross && vz != 0.0 {
                h = h.min((zk - z) / vz * KINK_OVERSHOOT);
            }
        }
        let eddy_limited = turbulent && t + h >= next_eddy;
        if eddy_limited {
            h = next_eddy - t;
        }
        if h.is_nan() || h <= f64::EPSILON * t.max(f64::MIN_POSITIVE) * 4.0 {
            return Err(TrajectoryError::StepUnderflow { time: t, step: h });
        }
        let step = rk::attempt(&mut |s: &Vector| motion.rhs(s), &y, &k1, h, rtol, atol);
        if !step.err.is_finite() || step.y1.iter().any(|v| !v.is_finite()) {
            // e.g. an overflow in a far too long trial step: shrink and retry
            // (a persistent failure ends as a step-size underflow)
            rejected += 1;
            last_rejected = true;
            h *= rk::MIN_SHRINK;
            continue;
        }
        if step.err > 1.0 {
            rejected += 1;
            last_rejected = true;
            h *= rk::step_factor(step.err);
            continue;
        }
        accepted += 1;
        let landed = step.y1[1] <= 0.0;
        let rising = step.y0[3] > 0.0;
        let apex_here = rising && step.k[6][1] <= 0.0;
        let needs_dense = landed || apex_here || opts.profile.is_some() || opts.trace.is_some();
        if needs_dense {
            let d = Dense::new(&step);
            let end = if landed {
                if step.y0[1] == 0.0 {
                    d.root_after_zero_start(1)
                } else {
                    d.crossing(1, 0.0, 0.0, 1.0)
                }
            } else {
                1.0
            };
            // apex inside [0, end]: split the step into monotone pieces
            let apex = if rising && d.slope(1, end) <= 0.0 {
                Some(d.extremum(1, 0.0, end))
            } else {
                None
            };
            let mut rhs = |v: &Vector| motion.rhs(v);
            if let Some(ta) = apex {
                height = height.max(refined_apex(&mut rhs, &step, ta, rtol, atol));
            }
            // the landing state: a 5th-order sub-step from the step start to the
            // dense-output root, then one Newton correction onto z = 0
            let landing = landed.then(|| refined_landing(&mut rhs, &step, end, rtol, atol));
            if let Some(p) = opts.profile.as_deref_mut() {
                match apex {
                    Some(ta) => {
                        p.piece(&d, 0.0, ta);
                        p.piece(&d, ta, end);
                    }
                    None => p.piece(&d, 0.0, end),
                }
                if let Some((s, dt)) = landing {
                    // the refinement's (tiny) shift of the landing belongs to the lowest bin
                    p.landing(s[2], dt, s[0] - d.value(0, end));
                }
            }
            if let Some(tr) = opts.trace.as_deref_mut() {
                for j in 1..=per_step {
                    let th = end * j as f64 / per_step as f64;
                    let (s, ts) = match landing {
                        Some((s, dt)) if j == per_step => (s, t + end * h + dt),
                        _ => (d.state(th), t + th * h),
                    };
                    tr.push(Sample {
                        t: ts,
                        position: [s[0], s[1]],
                        velocity: [s[2], s[3]],
                    });
                }
            }
            if let Some((s, dt)) = landing {
                return Ok(make_hop(
                    physics,
                    liftoff,
                    spin,
                    &s,
                    t + end * h + dt,
                    height,
                    accepted,
                    rejected,
                ));
            }
            height = height.max(step.y1[1]);
        } else {
            height = height.max(step.y1[1]);
        }
        t += h;
        y = step.y1;
        k1 = step.k[6];
        let mut h_next = control.accepted(h, step.err, last_rejected);
        if eddy_limited && h < h_free {
            // after a step shortened to meet an eddy renewal, resume with the
            // step the controller had proposed
            h_next = h_next.max(h_free);
        }
        // Descending towards the bed the wind's length scale is z itself
        // (du/dz = u*/(kappa z)): shrink the proposal with the time to reach
        // the bed, tau = z/|v_z|, so that the steps follow the geometric
        // approach to the bed instead of alternating accept/reject.
        if step.y0[3] < 0.0 && step.y1[3] < 0.0 && step.y0[1] > 0.0 {
            let ratio = (step.y1[1] / -step.y1[3]) / (step.y0[1] / -step.y0[3]);
            if ratio < 1.0 {
                h_next *= ratio.max(rk::MIN_SHRINK);
            }
        }
        last_rejected = false;
        if eddy_limited {
            // new eddy at the current height; the right-hand side jumps, so k1 is re-evaluated
            next_eddy = t + new_eddy(
                &mut motion,
                opts.noise.as_deref_mut().unwrap(),
                y[1].max(0.0),
            )?;
            k1 = motion.rhs(&y);
        }
        h = h_next;
    }
}

/// A step aimed at the kink height ends this factor beyond it (linear
/// prediction), so that the kink falls within the last 0.1% of the step and
/// the next step starts on the other side.
const KINK_OVERSHOOT: f64 = 1.001;

/// Apex height of a step whose dense output has its maximum of `z` at `ta`:
/// a 5th-order sub-step from the step start to `ta`, then
/// `z_max = z - v_z^2 / (2 dv_z/dt)` (the residual `v_z` there is tiny).
fn refined_apex(
    f: &mut impl FnMut(&Vector) -> Vector,
    step: &rk::Step,
    ta: f64,
    rtol: f64,
    atol: f64,
) -> f64 {
    if ta <= 0.0 {
        return step.y0[1];
    }
    let s = rk::attempt(f, &step.y0, &step.k[0], ta * step.h, rtol, atol).y1;
    let a = f(&s)[3];
    if a < 0.0 {
        s[1] - s[3] * s[3] / (2.0 * a)
    } else {
        s[1]
    }
}

/// Landing state and time correction `(state, dt)` for a step whose dense
/// output reaches `z = 0` at `end`: a 5th-order sub-step from the step start to
/// `end`, then one Newton step `dt = -z / v_z` along the derivative. The
/// returned state has `z = 0` exactly.
fn refined_landing(
    f: &mut impl FnMut(&Vector) -> Vector,
    step: &rk::Step,
    end: f64,
    rtol: f64,
    atol: f64,
) -> (Vector, f64) {
    let mut s = rk::attempt(f, &step.y0, &step.k[0], end * step.h, rtol, atol).y1;
    let ds = f(&s);
    let dt = if ds[1] < 0.0 { -s[1] / ds[1] } else { 0.0 };
    for (v, d) in s.iter_mut().zip(ds) {
        *v += dt * d;
    }
    s[1] = 0.0;
    (s, dt)
}

#[allow(clippy::too_many_arguments)]
fn make_hop(
    physics: &Physics,
    liftoff: [f64; 2],
    spin: f64,
    s: &Vector,
    time: f64,
    height: f64,
    steps: usize,
    rejected_steps: usize,
) -> Hop {
    let m = physics.grain_mass();
    let v = [s[2], s[3]];
    Hop {
        liftoff_velocity: liftoff,
        spin,
        impact_velocity: v,
        impact_speed: v[0].hypot(v[1]),
        impact_angle_deg: (-v[1]).atan2(v[0]).to_degrees(),
        length: s[0],
        height,
        flight_time: time,
        momentum_gain_x: m * (v[0] - liftoff[0]),
        drag_impulse: [m * s[4], m * s[5]],
        steps,
        rejected_steps,
    }
}

/// Free flight without a bed: integrate the equation of motion from
/// `position` \[m\], `velocity` \[m/s\] for the time `duration` \[s\] (no landing;
/// the wind below z = 0 is whatever `wind` gives). For analytic tests such as
/// the fall from rest to the terminal velocity. Returns the final `[x, z, v_x, v_z]`.
pub fn free_flight(
    physics: &Physics,
    cfg: &TrajectoryConfig,
    wind: &dyn WindProfile,
    position: [f64; 2],
    velocity: [f64; 2],
    duration: f64,
) -> Result<[f64; 4], TrajectoryError> {
    physics.validate()?;
    cfg.validate()?;
    crate::error::check_non_negative("duration", duration)?;
    let motion = Motion {
        wind,
        drag: GrainDrag::new(physics, Drag::new(cfg.drag_law, cfg.drag_coefficient)),
        inv_inertia: 1.0 / physics.added_mass_factor(),
        gravity: physics.reduced_gravity(),
        magnus: 0.0,
        eddy: [0.0, 0.0],
    };
    let mut y: Vector = [position[0], position[1], velocity[0], velocity[1], 0.0, 0.0];
    let mut k1 = motion.rhs(&y);
    let mut h = rk::initial_step(&mut |s: &Vector| motion.rhs(s), &y, &k1, cfg.rtol, cfg.atol);
    let mut t = 0.0;
    let mut n = 0;
    while t < duration {
        n += 1;
        if n > cfg.max_steps {
            return Err(TrajectoryError::StepLimit {
                steps: n,
                time: t,
                height: y[1],
            });
        }
        let hh = h.min(duration - t);
        let s = rk::attempt(
            &mut |v: &Vector| motion.rhs(v),
            &y,
            &k1,
            hh,
            cfg.rtol,
            cfg.atol,
        );
        if s.err <= 1.0 {
            t = if hh == duration - t { duration } else { t + hh };
            y = s.y1;
            k1 = s.k[6];
        }
        h = hh * rk::step_factor(s.err);
    }
    if y.iter().any(|v| !v.is_finite()) {
        return Err(TrajectoryError::NonFinite { time: t });
    }
    Ok([y[0], y[1], y[2], y[3]])
}

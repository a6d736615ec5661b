//! The DEM run: grains ([`crate::grains`]), their neighbours
//! ([`crate::neighbour`]) and the contact kernel ([`crate::kernel`]) put
//! together with gravity, the fluid forces and the velocity-Verlet
//! integrator.
//!
//! Owns the run's parameters (contact law, time step, gravity, wind, periodic
//! box, overlap limit), its clock, the force evaluation and the step, and
//! the narrow API through which the experiments set up a run and read it
//! (grain by grain, or as read-only slices). One [`Sim`] is one run (a bed,
//! possibly an impactor); it is single-threaded and deterministic.
//! Parallelism lives one level up (independent impacts).

use std::any::Any;

use nalgebra::{Const, Vector3};

use crate::contact::ContactLaw;
use crate::fluid::Wind;
use crate::grains::Grains;
pub use crate::kernel::Pair;
use crate::kernel::{Dim, KernelIn, KernelOut, PairState, contact_loop, pair_force};
use crate::neighbour::Neighbours;
use crate::space::{Vect, from3, to3, up};

/// A run that became numerically unusable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Unstable {
    #[error(
        "unstable run at t = {time:.3e} s (step {step}): overlap {overlap:.3} D between grains {i} and {j} exceeds the limit {limit} D; lower dem.time_step / raise dem.steps_per_contact, or raise dem.stiffness"
    )]
    Overlap {
        step: u64,
        time: f64,
        i: usize,
        j: usize,
        overlap: f64,
        limit: f64,
    },
    #[error(
        "unstable run at t = {time:.3e} s (step {step}): grain {i} has a non-finite position or velocity"
    )]
    NotFinite { step: u64, time: f64, i: usize },
}

/// State and parameters of one DEM run, SI units.
#[derive(Debug, Clone)]
pub struct Sim<const D: usize> {
    g: Grains<D>,
    nbr: Neighbours<D>,
    /// Periodic lengths of the horizontal axes \[m\] (`D - 1` used).
    period: [f64; 2],
    law: ContactLaw,
    dt: f64,
    /// Buoyant gravity `g'` \[m/s^2\].
    reduced_gravity: f64,
    /// Wind; `None` = still fluid (no fluid forces).
    wind: Option<Wind>,
    /// Overlap limit \[m\].
    max_overlap: f64,
    /// Nominal diameter \[m\] (for reporting overlaps in D).
    diameter: f64,
    time: f64,
    steps: u64,
    /// Largest overlap seen in the last force evaluation, and its pair.
    last_max_overlap: (f64, usize, usize),
}

impl<const D: usize> Sim<D> {
    /// An empty run with the given parameters.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        law: ContactLaw,
        dt: f64,
        reduced_gravity: f64,
        period: [f64; 2],
        skin: f64,
        max_overlap: f64,
        diameter: f64,
        shielding_radius: f64,
    ) -> Self {
        const { assert!(D == 2 || D == 3, "a run is 2D or 3D") };
        Self {
            g: Grains::default(),
            nbr: Neighbours::new(skin, shielding_radius),
            period,
            law,
            dt,
            reduced_gravity,
            wind: None,
            max_overlap,
            diameter,
            time: 0.0,
            steps: 0,
            last_max_overlap: (0.0, 0, 0),
        }
    }

    /// Number of grains (fixed and inactive ones included).
    pub fn len(&self) -> usize {
        self.g.len()
    }

    pub fn is_empty(&self) -> bool {
        self.g.is_empty()
    }

    /// Add a grain at rest; `added_mass_factor` is `1 + C_M / s`. Returns its
    /// index.
    pub fn add_grain(
        &mut self,
        pos: Vect<D>,
        radius: f64,
        density: f64,
        added_mass_factor: f64,
        fixed: bool,
    ) -> usize {
        self.nbr.need_rebuild = true;
        self.g.push(pos, radius, density, added_mass_factor, fixed)
    }

    /// Change the contact law and time step mid-run. Between linear laws
    /// the tangential springs are rescaled by `k_t,old / k_t,new` so that
    /// every stored tangential force stays continuous; to or from a Hertz law
    /// (whose `k_t` depends on the overlap) they are kept as they are.
    pub fn set_law(&mut self, law: ContactLaw, dt: f64) {
        let linear = law.hertz.is_none() && self.law.hertz.is_none();
        if linear && law.kt > 0.0 && self.law.kt > 0.0 {
            self.nbr.rescale_springs(self.law.kt / law.kt);
        }
        self.law = law;
        self.dt = dt;
    }

    /// The tangential springs of the open contacts, `(i, j, xi)` sorted by
    /// `(i, j)` (for storing a bed with its frictional state).
    pub fn contact_history(&self) -> Vec<(u32, u32, [f64; 3])> {
        self.nbr.contact_history()
    }

    /// Restore tangential springs saved by [`Self::contact_history`]; they are
    /// attached to their pairs at the next neighbour-list build.
    pub fn seed_history(&mut self, history: &[(u32, u32, [f64; 3])]) {
        self.nbr.seed_history(history);
    }

    /// Take grain `i` out of the run (a recorded ejectum, say).
    pub fn deactivate(&mut self, i: usize) {
        self.g.active[i] = false;
        self.g.vel[i] = Vect::zeros();
        self.g.omega[i] = Vector3::zeros();
        self.nbr.need_rebuild = true;
    }

    /// Force a neighbour-list rebuild before the next force evaluation.
    pub fn invalidate(&mut self) {
        self.nbr.need_rebuild = true;
    }

    /// Current Verlet list (for diagnostics and tests).
    pub fn pairs(&self) -> &[Pair<D>] {
        &self.nbr.pairs
    }

    /// Whether grain `i` moves (not fixed, active).
    #[inline]
    pub fn mobile(&self, i: usize) -> bool {
        self.g.mobile(i)
    }

    // --- grain state (read) ---

    /// Position of grain `i` \[m\] (periodic coordinates wrapped into
    /// `[0, L)` at each neighbour-list build).
    #[inline]
    pub fn pos(&self, i: usize) -> Vect<D> {
        self.g.pos[i]
    }
    /// Every position \[m\].
    pub fn positions(&self) -> &[Vect<D>] {
        &self.g.pos
    }
    /// Velocity of grain `i` \[m/s\].
    #[inline]
    pub fn vel(&self, i: usize) -> Vect<D> {
        self.g.vel[i]
    }
    /// Angular velocity of grain `i` \[rad/s\] (about `y` in 2D).
    pub fn spin(&self, i: usize) -> Vector3<f64> {
        self.g.omega[i]
    }
    /// Radius of grain `i` \[m\].
    #[inline]
    pub fn radius(&self, i: usize) -> f64 {
        self.g.radius[i]
    }
    /// Every radius \[m\].
    pub fn radii(&self) -> &[f64] {
        &self.g.radius
    }
    /// Whether grain `i` is fixed (part of the floor, or a frozen bed).
    pub fn is_fixed(&self, i: usize) -> bool {
        self.g.fixed[i]
    }
    /// Every grain's fixed flag.
    pub fn fixed_flags(&self) -> &[bool] {
        &self.g.fixed
    }
    /// Whether grain `i` takes part in the run.
    pub fn is_active(&self, i: usize) -> bool {
        self.g.active[i]
    }
    /// Every grain's active flag.
    pub fn active_flags(&self) -> &[bool] {
        &self.g.active
    }
    /// Total force on grain `i` at the last evaluation \[N\].
    pub fn force(&self, i: usize) -> Vect<D> {
        self.g.force[i]
    }
    /// Contacts of grain `i` at the last force evaluation.
    #[inline]
    pub fn contacts(&self, i: usize) -> u32 {
        self.g.contacts[i]
    }
    /// Contacts of every grain at the last force evaluation.
    pub fn contact_counts(&self) -> &[u32] {
        &self.g.contacts
    }
    /// Shielding factors `(eps_D, eps_L)` of grain `i` from the last
    /// neighbour-list build under a wind on the bed (`u* > 0`; builds without
    /// one leave them as they were).
    pub fn shielding(&self, i: usize) -> (f64, f64) {
        (self.g.eps_drag[i], self.g.eps_lift[i])
    }
    /// Whether grain `i` has been in contact since tracking started.
    pub fn had_contact(&self, i: usize) -> bool {
        self.g.had_contact[i]
    }
    /// Velocity of grain `i` at the last step it was in contact \[m/s\].
    pub fn last_contact_vel(&self, i: usize) -> Vect<D> {
        self.g.last_contact_vel[i]
    }
    /// Height of grain `i`'s centre at the last step it was in contact \[m\].
    pub fn last_contact_z(&self, i: usize) -> f64 {
        self.g.last_contact_z[i]
    }

    // --- grain state (write) ---

    /// Set the velocity of grain `i` \[m/s\].
    pub fn set_vel(&mut self, i: usize, v: Vect<D>) {
        self.g.vel[i] = v;
    }
    /// Set the angular velocity of grain `i` \[rad/s\]; a 2D run keeps the
    /// `y` component only.
    pub fn set_spin(&mut self, i: usize, w: Vector3<f64>) {
        self.g.omega[i] = if D == 2 {
            Vector3::new(0.0, w[1], 0.0)
        } else {
            w
        };
    }
    /// Mark grain `i` as having been in contact (or not) since tracking
    /// started: the bed grains of an impact sit in contact, the impactor not.
    pub fn set_had_contact(&mut self, i: usize, yes: bool) {
        self.g.had_contact[i] = yes;
    }

    // --- run parameters and clock ---

    /// Periodic lengths of the horizontal axes \[m\].
    pub fn period(&self) -> [f64; 2] {
        self.period
    }
    /// The contact law.
    pub fn law(&self) -> ContactLaw {
        self.law
    }
    /// Time step \[s\].
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// Buoyant gravity `g'` \[m/s^2\].
    pub fn reduced_gravity(&self) -> f64 {
        self.reduced_gravity
    }
    /// Set the buoyant gravity (0: no gravity, for contact tests).
    pub fn set_reduced_gravity(&mut self, g: f64) {
        self.reduced_gravity = g;
    }
    /// The wind (`None`: still fluid, no fluid forces).
    pub fn wind(&self) -> Option<Wind> {
        self.wind
    }
    /// Set the wind. A wind on the bed needs the shielding factors: if the
    /// last neighbour-list build went without them, the next step rebuilds.
    pub fn set_wind(&mut self, w: Option<Wind>) {
        self.wind = w;
        if self.wind_on_bed() && !self.nbr.shielded {
            self.nbr.need_rebuild = true;
        }
    }
    /// Whether a wind shears the bed (`u* > 0`): the only case in which the
    /// bed drag and lift, and so the shielding factors, are not zero.
    fn wind_on_bed(&self) -> bool {
        self.wind.is_some_and(|w| w.u_star > 0.0)
    }
    /// Simulated time \[s\].
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// Neighbour-list builds so far.
    pub fn rebuilds(&self) -> u64 {
        self.nbr.rebuilds
    }

    /// Evaluate every force and torque at the current positions and (half-step)
    /// velocities.
    fn compute_forces(&mut self) {
        if self.nbr.need_rebuild {
            let shield = self.wind_on_bed();
            self.nbr.rebuild(&mut self.g, self.period, shield);
        }
        let zk = up::<D>();
        let n = self.g.len();
        {
            let force = &mut self.g.force[..n];
            let torque = &mut self.g.torque[..n];
            let contacts = &mut self.g.contacts[..n];
            let mass = &self.g.mass[..n];
            for i in 0..n {
                force[i] = Vect::zeros();
                force[i][zk] = -mass[i] * self.reduced_gravity;
                torque[i] = Vector3::zeros();
                contacts[i] = 0;
            }
        }
        self.last_max_overlap = self.with_dim(
            |s| s.contact_forces::<Const<2>>(),
            |s| s.contact_forces::<Const<3>>(),
        );
        if let Some(w) = self.wind {
            self.fluid_forces(&w);
        }
    }

    /// Add the fluid forces ([`crate::fluid`]): the shielded bed drag and lift
    /// on mobile grains in contact, the drag of the log-law wind on mobile
    /// grains without contact.
    fn fluid_forces(&mut self, w: &Wind) {
        let zk = up::<D>();
        let n = self.g.len();
        let (pos, vel, radius) = (&self.g.pos[..n], &self.g.vel[..n], &self.g.radius[..n]);
        let (fixed, active, contacts) = (
            &self.g.fixed[..n],
            &self.g.active[..n],
            &self.g.contacts[..n],
        );
        let (eps_drag, eps_lift) = (&self.g.eps_drag[..n], &self.g.eps_lift[..n]);
        let force = &mut self.g.force[..n];
        for i in 0..n {
            if fixed[i] || !active[i] {
                continue;
            }
            let d = 2.0 * radius[i];
            if contacts[i] > 0 {
                // buried grains (fully shielded) feel nothing
                if eps_drag[i] == 0.0 && eps_lift[i] == 0.0 {
                    continue;
                }
                let f0 = w.bed_drag(d);
                force[i][0] += f0 * eps_drag[i];
                force[i][zk] += f0 * w.lift_ratio * eps_lift[i];
            } else {
                let mut rel = -vel[i];
                rel[0] += w.speed_at(pos[i][zk]);
                force[i] += rel * (w.flight_drag_coefficient(d) * rel.norm());
            }
        }
    }

    /// Add the contact forces and torques of every pair of the Verlet list
    /// in contact ([`crate::kernel::contact_loop`] at this run's dimension).
    fn contact_forces<K: Dim<D>>(&mut self) -> (f64, usize, usize) {
        let n = self.g.len();
        let g = &mut self.g;
        contact_loop::<D, K>(
            &self.law,
            self.dt,
            &mut self.nbr.pairs,
            KernelIn {
                pos: &g.pos[..n],
                vel: &g.vel[..n],
                omega: &g.omega[..n],
                radius: &g.radius[..n],
            },
            KernelOut {
                force: &mut g.force[..n],
                torque: &mut g.torque[..n],
                contacts: &mut g.contacts[..n],
            },
        )
    }

    /// Evaluate forces at the current state (call once before the first step
    /// if the initial forces matter).
    pub fn init_forces(&mut self) {
        self.compute_forces();
    }

    /// This run as the `Sim<2>` or `Sim<3>` it is, for the code generic over
    /// [`Dim`]: the one place where the run's `const D` meets its trait.
    #[inline(always)]
    fn with_dim<R>(
        &mut self,
        two: impl FnOnce(&mut Sim<2>) -> R,
        three: impl FnOnce(&mut Sim<3>) -> R,
    ) -> R {
        let any: &mut dyn Any = self;
        if let Some(s) = any.downcast_mut::<Sim<2>>() {
            two(s)
        } else if let Some(s) = any.downcast_mut::<Sim<3>>() {
            three(s)
        } else {
            unreachable!("Sim::new admits D = 2 or 3 only")
        }
    }

    /// [`Self::with_dim`] for shared access.
    #[inline(always)]
    fn with_dim_ref<R>(
        &self,
        two: impl FnOnce(&Sim<2>) -> R,
        three: impl FnOnce(&Sim<3>) -> R,
    ) -> R {
        let any: &dyn Any = self;
        if let Some(s) = any.downcast_ref::<Sim<2>>() {
            two(s)
        } else if let Some(s) = any.downcast_ref::<Sim<3>>() {
            three(s)
        } else {
            unreachable!("Sim::new admits D = 2 or 3 only")
        }
    }

    /// Resultant of the contact forces on grain `g` at the current state
    /// \[N\]: the kernel's force of each of its pairs in contact, with the
    /// stored tangential springs (Coulomb-limited) and no stretch.
    pub fn contact_force_on(&self, g: usize) -> Vect<D> {
        self.with_dim_ref(
            |s| from3(&to3(&s.contact_force_in::<Const<2>>(g))),
            |s| from3(&to3(&s.contact_force_in::<Const<3>>(g))),
        )
    }

    fn contact_force_in<K: Dim<D>>(&self, g: usize) -> Vect<D> {
        let mut total = Vect::<D>::zeros();
        for p in &self.nbr.pairs {
            let (i, j) = (p.i as usize, p.j as usize);
            if i != g && j != g {
                continue;
            }
            let s = PairState {
                r: self.g.pos[i] - (self.g.pos[j] + p.shift),
                radius_i: self.g.radius[i],
                radius_j: self.g.radius[j],
                dv: self.g.vel[i] - self.g.vel[j],
                spin_i: K::spin(&self.g.omega[i]),
                spin_j: K::spin(&self.g.omega[j]),
            };
            let (mut xi, mut xi_roll) = (p.xi, p.xi_roll);
            if let Some(c) = pair_force::<D, K>(&self.law, 0.0, &s, &mut xi, &mut xi_roll) {
                total += if i == g { c.force } else { -c.force };
            }
        }
        total
    }

    /// One velocity-Verlet step: half kick, drift, forces, half kick.
    /// Checks for overlap beyond the limit and non-finite states.
    pub fn step(&mut self) -> Result<(), Unstable> {
        self.run(1)
    }

    /// Run `steps` velocity-Verlet steps. Between two steps the closing half
    /// kick of one and the opening half kick and drift of the next are done
    /// in one pass over the grains: the same operations on each grain in the
    /// same order as [`Self::step`] after [`Self::step`] (so the same bits),
    /// one pass fewer per step. The run ends with synchronous velocities.
    pub fn run(&mut self, steps: u64) -> Result<(), Unstable> {
        self.with_dim(
            |s| s.run_in::<Const<2>>(steps),
            |s| s.run_in::<Const<3>>(steps),
        )
    }

    fn run_in<K: Dim<D>>(&mut self, steps: u64) -> Result<(), Unstable> {
        if steps == 0 {
            return Ok(());
        }
        self.kicks::<K, false, true>()?;
        for _ in 1..steps {
            self.forces_checked()?;
            self.kicks::<K, true, true>()?;
        }
        self.forces_checked()?;
        self.kicks::<K, true, false>()
    }

    /// Evaluate the forces; an overlap beyond the limit is an error.
    fn forces_checked(&mut self) -> Result<(), Unstable> {
        self.compute_forces();
        let (ov, oi, oj) = self.last_max_overlap;
        if ov > self.max_overlap {
            return Err(Unstable::Overlap {
                step: self.steps,
                time: self.time,
                i: oi,
                j: oj,
                overlap: ov / self.diameter,
                limit: self.max_overlap / self.diameter,
            });
        }
        Ok(())
    }

    /// One pass over the mobile grains: with `CLOSE`, the closing half kick
    /// of the current step and its contact bookkeeping (and the clock
    /// advances); with `OPEN`, the opening half kick and the drift of the
    /// next step, with the skin and finiteness checks. The checks only set
    /// flags (no branch inside the pass); a non-finite grain is named after
    /// it: the first mobile grain whose displacement is not finite.
    fn kicks<K: Dim<D>, const CLOSE: bool, const OPEN: bool>(&mut self) -> Result<(), Unstable> {
        let (close, open) = (CLOSE, OPEN);
        let h = 0.5 * self.dt;
        let dt = self.dt;
        let n = self.g.len();
        let half_skin2 = 0.25 * self.nbr.skin * self.nbr.skin;
        if close {
            self.time += self.dt;
            self.steps += 1;
        }
        let mut rebuild = self.nbr.need_rebuild;
        let mut bad = false;
        {
            // slices of one length: the loop below runs without bounds checks
            let g = &mut self.g;
            let pos = &mut g.pos[..n];
            let vel = &mut g.vel[..n];
            let omega = &mut g.omega[..n];
            let (force, torque) = (&g.force[..n], &g.torque[..n]);
            let (inv_t, inv_r) = (&g.inv_inertia_t[..n], &g.inv_inertia_r[..n]);
            let (fixed, active) = (&g.fixed[..n], &g.active[..n]);
            let contacts = &g.contacts[..n];
            let last_contact_vel = &mut g.last_contact_vel[..n];
            let last_contact_z = &mut g.last_contact_z[..n];
            let had_contact = &mut g.had_contact[..n];
            let ref_pos = &self.nbr.ref_pos[..n];
            for i in 0..n {
                // the new state is computed for every grain and kept for the
                // mobile ones (selects instead of branches)
                let mobile = !fixed[i] && active[i];
                let (c, cr) = (inv_t[i] * h, inv_r[i] * h);
                let mut v = vel[i];
                let mut w = omega[i];
                if close {
                    v += force[i] * c;
                    K::kick(&mut w, &torque[i], cr);
                    let touched = mobile && contacts[i] > 0;
                    if touched {
                        last_contact_vel[i] = v;
                        last_contact_z[i] = pos[i][D - 1];
                    }
                    had_contact[i] |= touched;
                }
                if open {
                    v += force[i] * c;
                    K::kick(&mut w, &torque[i], cr);
                    let x = pos[i] + v * dt;
                    let moved = (x - ref_pos[i]).norm_squared();
                    // an infinite displacement also exceeds the skin: the error
                    // below comes first, so no neighbour-list build sizes its
                    // cell grid from an infinite height
                    bad |= mobile && !moved.is_finite();
                    rebuild |= mobile && moved > half_skin2;
                    if mobile {
                        pos[i] = x;
                    }
                }
                if mobile {
                    vel[i] = v;
                    omega[i] = w;
                }
            }
        }
        if bad {
            let g = &self.g;
            let i = (0..n)
                .find(|&i| {
                    g.mobile(i) && !(g.pos[i] - self.nbr.ref_pos[i]).norm_squared().is_finite()
                })
                .expect("a non-finite displacement was seen");
            return Err(Unstable::NotFinite {
                step: self.steps,
                time: self.time,
                i,
            });
        }
        self.nbr.need_rebuild = rebuild;
        Ok(())
    }

    /// Largest speed among mobile grains \[m/s\].
    pub fn max_speed(&self) -> f64 {
        (0..self.g.len())
            .filter(|&i| self.g.mobile(i))
            .map(|i| self.g.vel[i].norm())
            .fold(0.0, f64::max)
    }

    /// Kinetic energy (translational with added mass, and rotational) \[J\].
    pub fn kinetic_energy(&self) -> f64 {
        (0..self.g.len())
            .filter(|&i| self.g.mobile(i))
            .map(|i| {
                0.5 * self.g.vel[i].norm_squared() / self.g.inv_inertia_t[i]
                    + 0.5 * self.g.omega[i].norm_squared() / self.g.inv_inertia_r[i]
            })
            .sum()
    }

    /// Elastic energy stored in the normal, tangential and rolling springs
    /// \[J\]: `k_n delta^2 / 2` (Hooke) or `8/15 E* sqrt(R*) delta^(5/2)`
    /// (Hertz), `k_t xi^2 / 2` at the current `k_t`, `k_r xi_r^2 / 2`.
    pub fn elastic_energy(&self) -> f64 {
        let mut e = 0.0;
        for p in &self.nbr.pairs {
            let (i, j) = (p.i as usize, p.j as usize);
            let r = self.g.pos[i] - (self.g.pos[j] + p.shift);
            let (ri, rj) = (self.g.radius[i], self.g.radius[j]);
            let delta = ri + rj - r.norm();
            if delta <= 0.0 {
                continue;
            }
            e += match &self.law.hertz {
                None => 0.5 * self.law.kn * delta * delta + 0.5 * self.law.kt * p.xi.norm_squared(),
                Some(h) => {
                    let r_star = ri * rj / (ri + rj);
                    let a = (r_star * delta).sqrt();
                    8.0 / 15.0 * h.e_star * a * delta * delta
                        + 0.5 * 8.0 * h.g_star * a * p.xi.norm_squared()
                }
            };
            if let Some(rl) = &self.law.rolling {
                e += 0.5 * rl.k * p.xi_roll.norm_squared();
            }
        }
        e
    }

    /// Potential energy of the buoyant weight, `sum m g' z` \[J\].
    pub fn gravity_energy(&self) -> f64 {
        let zk = up::<D>();
        (0..self.g.len())
            .filter(|&i| self.g.mobile(i))
            .map(|i| self.g.mass[i] * self.reduced_gravity * self.g.pos[i][zk])
            .sum()
    }

    /// Largest overlap of the last force evaluation \[m\].
    pub fn max_overlap_now(&self) -> f64 {
        self.last_max_overlap.0
    }
}

//! The contact kernel: the force and torques of one pair of grains in
//! contact ([`pair_force`]) and the loop over the Verlet list
//! ([`contact_loop`]).
//!
//! Owns the arithmetic of a contact: geometry (normal, overlap, lever arms),
//! the relative velocity of the contact points, and the assembly of normal
//! and tangential forces into forces and torques on the two grains. The force
//! laws themselves live in [`crate::contact`]; the pairs and their contact
//! history in [`crate::neighbour`]; the grain arrays in [`crate::grains`].
//!
//! One code path serves both dimensions. What differs between them is the
//! rotation: in 3D a spin is a 3-vector, in 2D (grains in the x-z plane,
//! rotating about `y`) a scalar, as parry's `AngVector` is. The sealed trait
//! [`Dim`], implemented for `Const<2>` and `Const<3>`, supplies exactly those
//! operations; everything else is `SVector<f64, D>` arithmetic. The 2D
//! instance performs the same floating-point operations, in the same order,
//! as the former hand-written 2D loop (no products with the zero `y`
//! components of a 3D embedding), so its results are bit-identical to it.

use std::ops::{Add, Mul, Neg, Sub};

use nalgebra::{Const, Vector3};

use crate::contact::{
    ContactLaw,
    normal::{hertz_force, normal_force},
    tangential::tangential_force,
};
use crate::space::Vect;

#[cfg(target_arch = "x86_64")]
mod lanes;
#[cfg(target_arch = "x86_64")]
mod pairs2d;
#[cfg(target_arch = "x86_64")]
mod pairs3d;

mod sealed {
    pub trait Sealed {}
    impl Sealed for nalgebra::Const<2> {}
    impl Sealed for nalgebra::Const<3> {}
}

/// The rotational algebra of a dimension (sealed: implemented for
/// `Const<2>` and `Const<3>` only). Spins and torques are stored as
/// 3-vectors in both dimensions ([`crate::space`]); a 2D run uses their `y`
/// component only, which [`Dim::spin`] and [`Dim::add_torque`] read and write.
pub trait Dim<const D: usize>: sealed::Sealed {
    /// An angular velocity or torque: `f64` about `y` in 2D, a 3-vector in 3D.
    type Spin: Copy
        + Add<Output = Self::Spin>
        + Sub<Output = Self::Spin>
        + Neg<Output = Self::Spin>
        + Mul<f64, Output = Self::Spin>;
    /// The spin of a stored 3-vector.
    fn spin(w: &Vector3<f64>) -> Self::Spin;
    /// `w x n` for a spin `w` and an in-plane vector `n`.
    fn spin_cross(w: Self::Spin, n: &Vect<D>) -> Vect<D>;
    /// The moment `n x f` of two in-plane vectors.
    fn moment(n: &Vect<D>, f: &Vect<D>) -> Self::Spin;
    /// `t += m` on a stored torque.
    fn add_torque(t: &mut Vector3<f64>, m: Self::Spin);
    /// Half kick of a stored spin: `w += t c`.
    fn kick(w: &mut Vector3<f64>, t: &Vector3<f64>, c: f64);
    /// The contact loop of the default sub-models (Hooke, no rolling
    /// resistance): [`contact_loop_with`], or a bit-identical faster form of
    /// it where this dimension has one (on x86-64: [`pairs2d`], [`pairs3d`]).
    #[inline]
    fn hooke_loop(
        law: &ContactLaw,
        dt: f64,
        pairs: &mut [Pair<D>],
        g: KernelIn<'_, D>,
        out: KernelOut<'_, D>,
    ) -> (f64, usize, usize)
    where
        Self: Sized,
    {
        contact_loop_with::<D, Self, Hooke, false>(law, dt, pairs, g, out)
    }
}

impl Dim<2> for Const<2> {
    type Spin = f64;
    #[inline(always)]
    fn spin(w: &Vector3<f64>) -> f64 {
        w[1]
    }
    /// `w y x (n_x, n_z) = (w n_z, -w n_x)` (right-handed x-y-z).
    #[inline(always)]
    fn spin_cross(w: f64, n: &Vect<2>) -> Vect<2> {
        Vect::<2>::new(w * n[1], -(w * n[0]))
    }
    /// `(n x f)_y = n_z f_x - n_x f_z`.
    #[inline(always)]
    fn moment(n: &Vect<2>, f: &Vect<2>) -> f64 {
        n[1] * f[0] - n[0] * f[1]
    }
    #[inline(always)]
    fn add_torque(t: &mut Vector3<f64>, m: f64) {
        t[1] += m;
    }
    #[inline(always)]
    fn kick(w: &mut Vector3<f64>, t: &Vector3<f64>, c: f64) {
        w[1] += t[1] * c;
    }
    #[cfg(target_arch = "x86_64")]
    fn hooke_loop(
        law: &ContactLaw,
        dt: f64,
        pairs: &mut [Pair<2>],
        g: KernelIn<'_, 2>,
        out: KernelOut<'_, 2>,
    ) -> (f64, usize, usize) {
        lanes::contact_loop::<2, pairs2d::Paired2d>(law, dt, pairs, g, out)
    }
}

impl Dim<3> for Const<3> {
    type Spin = Vector3<f64>;
    #[inline(always)]
    fn spin(w: &Vector3<f64>) -> Vector3<f64> {
        *w
    }
    #[inline(always)]
    fn spin_cross(w: Vector3<f64>, n: &Vect<3>) -> Vect<3> {
        w.cross(n)
    }
    #[inline(always)]
    fn moment(n: &Vect<3>, f: &Vect<3>) -> Vector3<f64> {
        n.cross(f)
    }
    #[inline(always)]
    fn add_torque(t: &mut Vector3<f64>, m: Vector3<f64>) {
        *t += m;
    }
    #[inline(always)]
    fn kick(w: &mut Vector3<f64>, t: &Vector3<f64>, c: f64) {
        *w += t * c;
    }
    #[cfg(target_arch = "x86_64")]
    fn hooke_loop(
        law: &ContactLaw,
        dt: f64,
        pairs: &mut [Pair<3>],
        g: KernelIn<'_, 3>,
        out: KernelOut<'_, 3>,
    ) -> (f64, usize, usize) {
        lanes::contact_loop::<3, pairs3d::Paired3d>(law, dt, pairs, g, out)
    }
}

/// The contact of one pair: overlap, force on `i` (minus the force on `j`),
/// and the torques on `i` and `j`.
#[derive(Debug, Clone, Copy)]
pub struct PairForce<const D: usize, S> {
    /// Overlap `delta = R_i + R_j - |r_ij|` \[m\], > 0.
    pub delta: f64,
    /// Contact force on grain `i` \[N\].
    pub force: Vect<D>,
    /// Torque on grain `i` \[N m\].
    pub torque_i: S,
    /// Torque on grain `j` \[N m\].
    pub torque_j: S,
}

/// The two grains of a pair as the kernel sees them: `r = x_i - x_j` (the
/// periodic image of `j` included), radii, relative velocity `v_i - v_j`
/// and spins.
#[derive(Debug, Clone, Copy)]
pub struct PairState<const D: usize, S> {
    pub r: Vect<D>,
    pub radius_i: f64,
    pub radius_j: f64,
    pub dv: Vect<D>,
    pub spin_i: S,
    pub spin_j: S,
}

/// A normal sub-model: the normal force of an overlap, and the tangential
/// spring and dashpot that go with it.
pub trait NormalModel {
    /// `(F_n, k_t, gamma_t)` for overlap `delta` \[m\] and overlap rate
    /// `delta_dot` \[m/s\] of grains of radii `ri`, `rj`.
    fn eval(law: &ContactLaw, ri: f64, rj: f64, delta: f64, delta_dot: f64) -> (f64, f64, f64);
}

/// Linear spring-dashpot, constant `k_t`, `gamma_t`.
pub struct Hooke;

impl NormalModel for Hooke {
    #[inline(always)]
    fn eval(law: &ContactLaw, _ri: f64, _rj: f64, delta: f64, delta_dot: f64) -> (f64, f64, f64) {
        (
            normal_force(law.kn, law.gamma_n, delta, delta_dot),
            law.kt,
            law.gamma_t,
        )
    }
}

/// Hertz with Tsuji damping; Mindlin's `k_t = 8 G* a`, `gamma_t` a fixed
/// fraction of `eta_n` ([`crate::contact::HertzLaw`]).
pub struct Hertz;

impl NormalModel for Hertz {
    #[inline(always)]
    fn eval(law: &ContactLaw, ri: f64, rj: f64, delta: f64, delta_dot: f64) -> (f64, f64, f64) {
        let h = law.hertz.as_ref().expect("a Hertz law");
        let r_star = ri * rj / (ri + rj);
        let (f, eta, a) = hertz_force(h.e_star, h.alpha, h.m_eff, r_star, delta, delta_dot);
        (f, 8.0 * h.g_star * a, h.tangential_damping_ratio * eta)
    }
}

/// Force and torques of one pair under normal model `M` (rolling resistance
/// when `ROLL`), updating its tangential spring `xi` and rolling spring
/// `xi_roll` over the step `dt` (`dt = 0` evaluates the force without
/// stretching them). `None` when the grains do not touch; the springs are
/// then reset (the contact has ended). The normal points from `j` to `i`;
/// the lever arms reach the middle of the overlap.
#[inline(always)]
pub fn pair_force_with<const D: usize, K: Dim<D>, M: NormalModel, const ROLL: bool>(
    law: &ContactLaw,
    dt: f64,
    s: &PairState<D, K::Spin>,
    xi: &mut Vect<D>,
    xi_roll: &mut Vect<D>,
) -> Option<PairForce<D, K::Spin>> {
    let d2 = s.r.norm_squared();
    let sum_r = s.radius_i + s.radius_j;
    if d2 >= sum_r * sum_r {
        *xi = Vect::zeros();
        if ROLL {
            *xi_roll = Vect::zeros();
        }
        return None;
    }
    let dist = d2.sqrt();
    let delta = sum_r - dist;
    let n = s.r / dist;
    // lever arms to the contact point (middle of the overlap)
    let ai = s.radius_i - 0.5 * delta;
    let aj = s.radius_j - 0.5 * delta;
    let vc = s.dv - K::spin_cross(s.spin_i * ai + s.spin_j * aj, &n);
    let vn = vc.dot(&n);
    let vt = vc - n * vn;
    let (fnm, kt, gamma_t) = M::eval(law, s.radius_i, s.radius_j, delta, -vn);
    let ft = tangential_force(xi, &n, &vt, dt, kt, gamma_t, law.mu, fnm);
    let tq = K::moment(&n, &ft);
    let (mut torque_i, mut torque_j) = (-(tq * ai), -(tq * aj));
    if ROLL {
        let rl = law.rolling.as_ref().expect("a rolling law");
        let r_star = s.radius_i * s.radius_j / sum_r;
        let vr = K::spin_cross(s.spin_i - s.spin_j, &n) * r_star;
        let fr = tangential_force(xi_roll, &n, &vr, dt, rl.k, rl.gamma, rl.mu, fnm);
        let m = K::moment(&n, &fr) * r_star;
        torque_i = torque_i + m;
        torque_j = torque_j - m;
    }
    Some(PairForce {
        delta,
        force: n * fnm + ft,
        torque_i,
        torque_j,
    })
}

/// [`pair_force_with`] under the law's own sub-models.
pub fn pair_force<const D: usize, K: Dim<D>>(
    law: &ContactLaw,
    dt: f64,
    s: &PairState<D, K::Spin>,
    xi: &mut Vect<D>,
    xi_roll: &mut Vect<D>,
) -> Option<PairForce<D, K::Spin>> {
    match (law.hertz.is_some(), law.rolling.is_some()) {
        (false, false) => pair_force_with::<D, K, Hooke, false>(law, dt, s, xi, xi_roll),
        (false, true) => pair_force_with::<D, K, Hooke, true>(law, dt, s, xi, xi_roll),
        (true, false) => pair_force_with::<D, K, Hertz, false>(law, dt, s, xi, xi_roll),
        (true, true) => pair_force_with::<D, K, Hertz, true>(law, dt, s, xi, xi_roll),
    }
}

/// One entry of the Verlet list: a pair within the contact cutoff + skin, and
/// the springs of their contact.
#[derive(Debug, Clone, Copy)]
pub struct Pair<const D: usize> {
    pub i: u32,
    pub j: u32,
    /// Periodic image offset added to `x_j`.
    pub shift: Vect<D>,
    /// Tangential spring `xi` \[m\] (zero when not in contact), in the
    /// contact's tangent plane.
    pub xi: Vect<D>,
    /// Rolling spring \[m\] (zero unless rolling resistance is on).
    pub xi_roll: Vect<D>,
}

/// The grain arrays the contact loop reads, all of one length.
pub struct KernelIn<'a, const D: usize> {
    pub pos: &'a [Vect<D>],
    pub vel: &'a [Vect<D>],
    pub omega: &'a [Vector3<f64>],
    pub radius: &'a [f64],
}

/// The grain arrays the contact loop adds to, all of the same length.
pub struct KernelOut<'a, const D: usize> {
    pub force: &'a mut [Vect<D>],
    pub torque: &'a mut [Vector3<f64>],
    pub contacts: &'a mut [u32],
}

/// Add the contact forces and torques of every pair of the Verlet list in
/// contact, count the contacts, and return the largest overlap and its
/// pair; one instance per combination of sub-models ([`contact_loop`]
/// picks it once per force evaluation).
pub fn contact_loop_with<const D: usize, K: Dim<D>, M: NormalModel, const ROLL: bool>(
    law: &ContactLaw,
    dt: f64,
    pairs: &mut [Pair<D>],
    g: KernelIn<'_, D>,
    out: KernelOut<'_, D>,
) -> (f64, usize, usize) {
    let n = g.pos.len();
    let (pos, vel, omega, radius) = (g.pos, &g.vel[..n], &g.omega[..n], &g.radius[..n]);
    let (force, torque, contacts) = (
        &mut out.force[..n],
        &mut out.torque[..n],
        &mut out.contacts[..n],
    );
    let mut max_ov = (0.0f64, 0usize, 0usize);
    for p in pairs.iter_mut() {
        let (i, j) = (p.i as usize, p.j as usize);
        // one check for the loop's fourteen accesses to slices of length n
        assert!(i < n && j < n);
        let s = PairState {
            r: pos[i] - (pos[j] + p.shift),
            radius_i: radius[i],
            radius_j: radius[j],
            dv: vel[i] - vel[j],
            spin_i: K::spin(&omega[i]),
            spin_j: K::spin(&omega[j]),
        };
        let Some(c) = pair_force_with::<D, K, M, ROLL>(law, dt, &s, &mut p.xi, &mut p.xi_roll)
        else {
            continue;
        };
        if c.delta > max_ov.0 {
            max_ov = (c.delta, i, j);
        }
        force[i] += c.force;
        force[j] -= c.force;
        K::add_torque(&mut torque[i], c.torque_i);
        K::add_torque(&mut torque[j], c.torque_j);
        contacts[i] += 1;
        contacts[j] += 1;
    }
    max_ov
}

/// [`contact_loop_with`] under the law's own sub-models.
pub fn contact_loop<const D: usize, K: Dim<D>>(
    law: &ContactLaw,
    dt: f64,
    pairs: &mut [Pair<D>],
    g: KernelIn<'_, D>,
    out: KernelOut<'_, D>,
) -> (f64, usize, usize) {
    match (law.hertz.is_some(), law.rolling.is_some()) {
        (false, false) => K::hooke_loop(law, dt, pairs, g, out),
        (false, true) => contact_loop_with::<D, K, Hooke, true>(law, dt, pairs, g, out),
        (true, false) => contact_loop_with::<D, K, Hertz, false>(law, dt, pairs, g, out),
        (true, true) => contact_loop_with::<D, K, Hertz, true>(law, dt, pairs, g, out),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 2D algebra is the 3D algebra restricted to the x-z plane and the
    /// `y` axis.
    #[test]
    fn two_d_spin_algebra_is_the_embedded_three_d_one() {
        let n2 = Vect::<2>::new(0.6, -0.8);
        let f2 = Vect::<2>::new(-1.5, 0.25);
        let n3 = Vector3::new(0.6, 0.0, -0.8);
        let f3 = Vector3::new(-1.5, 0.0, 0.25);
        let w = 2.5;
        let c3 = Vector3::new(0.0, w, 0.0).cross(&n3);
        let c2 = <Const<2> as Dim<2>>::spin_cross(w, &n2);
        assert_eq!((c2[0], c2[1]), (c3[0], c3[2]));
        assert_eq!(c3[1], 0.0);
        let m3 = n3.cross(&f3);
        assert_eq!(<Const<2> as Dim<2>>::moment(&n2, &f2), m3[1]);
        assert_eq!((m3[0], m3[2]), (0.0, 0.0));
    }
}

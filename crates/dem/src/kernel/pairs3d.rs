//! The 3D contact loop of the default sub-models (Hooke normal force with
//! its dashpot, the history tangential spring with its Coulomb limit, no
//! rolling resistance), several pairs of the Verlet list at a time in the
//! lanes of a SIMD register ([`super::lanes`]): four with AVX where the CPU
//! has it (found at run time), else two with SSE2 (x86-64 only; elsewhere
//! the generic loop runs). The 3D counterpart of [`super::pairs2d`].
//!
//! Bit-identical to the generic loop ([`super::contact_loop_with`] with
//! [`super::Hooke`] in 3D), whichever width runs: every lane performs
//! [`super::pair_force_with`]'s floating-point operations in the same order
//! as nalgebra does them for 3-vectors (a dot product `(a0 b0 + a1 b1) + a2
//! b2`, the cross product `(a1 b2 - a2 b1, a2 b0 - a0 b2, a0 b1 - a1 b0)`,
//! everything else component by component), the rare sliding contacts are
//! limited by the scalar code itself
//! ([`crate::contact::tangential::coulomb_limit`]), and the pairs' forces,
//! torques and contact counts are added to the grains in list order.

use nalgebra::{Const, Vector3};

use super::lanes::{LaneLoop, Lanes};
use super::{Hooke, KernelIn, KernelOut, Pair, contact_loop_with};
use crate::contact::ContactLaw;
use crate::contact::tangential::coulomb_limit;
use crate::space::Vect;

/// [`super::contact_loop_with`]`::<3, Const<3>, Hooke, false>` in lanes
/// ([`super::lanes::contact_loop`] picks their width).
pub(super) struct Paired3d;

/// A 3-vector of `N` lanes: one register per component.
#[derive(Clone, Copy)]
struct V3<L, const N: usize>([L; 3]);

impl<L: Lanes<N>, const N: usize> V3<L, N> {
    /// Component by component of `N` 3-vectors.
    #[inline(always)]
    fn gather(v: [&Vector3<f64>; N]) -> Self {
        V3(std::array::from_fn(|c| {
            L::of(std::array::from_fn(|l| v[l][c]))
        }))
    }
    #[inline(always)]
    fn scatter(self) -> [Vector3<f64>; N] {
        let [x, y, z] = self.0.map(|c| c.to());
        std::array::from_fn(|l| Vector3::new(x[l], y[l], z[l]))
    }
    #[inline(always)]
    fn map(self, f: impl Fn(L) -> L) -> Self {
        V3(self.0.map(f))
    }
    #[inline(always)]
    fn map2(self, b: Self, f: impl Fn(L, L) -> L) -> Self {
        let (a, b) = (self.0, b.0);
        V3([f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2])])
    }
    /// `self + b`, `self - b` component by component.
    #[inline(always)]
    fn add(self, b: Self) -> Self {
        self.map2(b, L::add)
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        self.map2(b, L::sub)
    }
    /// `self * s` for lanes of scalars `s`.
    #[inline(always)]
    fn scale(self, s: L) -> Self {
        self.map(|c| c.mul(s))
    }
    /// nalgebra's `dot` of 3-vectors: `(a0 b0 + a1 b1) + a2 b2`.
    #[inline(always)]
    fn dot(self, b: Self) -> L {
        let [a0, a1, a2] = self.0;
        let [b0, b1, b2] = b.0;
        a0.mul(b0).add(a1.mul(b1)).add(a2.mul(b2))
    }
    /// nalgebra's `cross`: `(a1 b2 - a2 b1, a2 b0 - a0 b2, a0 b1 - a1 b0)`.
    #[inline(always)]
    fn cross(self, b: Self) -> Self {
        let [ax, ay, az] = self.0;
        let [bx, by, bz] = b.0;
        V3([
            ay.mul(bz).sub(az.mul(by)),
            az.mul(bx).sub(ax.mul(bz)),
            ax.mul(by).sub(ay.mul(bx)),
        ])
    }
}

impl LaneLoop<3> for Paired3d {
    /// The pairs `N` at a time in the lanes of `L`, the remainder by the
    /// generic loop.
    #[inline(always)]
    fn run<const N: usize, L: Lanes<N>>(
        law: &ContactLaw,
        dt: f64,
        pairs: &mut [Pair<3>],
        g: KernelIn<'_, 3>,
        out: KernelOut<'_, 3>,
    ) -> (f64, usize, usize) {
        let n = g.pos.len();
        let (pos, vel, omega, radius) = (g.pos, &g.vel[..n], &g.omega[..n], &g.radius[..n]);
        let (force, torque, contacts) = (
            &mut out.force[..n],
            &mut out.torque[..n],
            &mut out.contacts[..n],
        );
        let mut max_ov = (0.0f64, 0usize, 0usize);
        let (kn, gamma_n) = (L::splat(law.kn), L::splat(law.gamma_n));
        let (kt, gamma_t) = (L::splat(law.kt), L::splat(law.gamma_t));
        let (mu, step, half) = (L::splat(law.mu), L::splat(dt), L::splat(0.5));
        let mut chunks = pairs.chunks_exact_mut(N);
        for chunk in &mut chunks {
            let ij: [(usize, usize); N] =
                std::array::from_fn(|l| (chunk[l].i as usize, chunk[l].j as usize));
            assert!(ij.iter().all(|&(i, j)| i < n && j < n));
            // r = x_i - (x_j + shift)
            let pi = V3::<L, N>::gather(std::array::from_fn(|l| &pos[ij[l].0]));
            let pj = V3::<L, N>::gather(std::array::from_fn(|l| &pos[ij[l].1]));
            let shift = V3::<L, N>::gather(std::array::from_fn(|l| &chunk[l].shift));
            let r = pi.sub(pj.add(shift));
            let ri = L::of(std::array::from_fn(|l| radius[ij[l].0]));
            let rj = L::of(std::array::from_fn(|l| radius[ij[l].1]));
            let d2 = r.dot(r);
            let sum_r = ri.add(rj);
            let touching = d2.lt(sum_r.mul(sum_r));
            if touching == 0 {
                for p in chunk.iter_mut() {
                    p.xi = Vect::zeros();
                }
                continue;
            }
            let dist = d2.sqrt();
            let delta = sum_r.sub(dist);
            let nv = r.map(|c| c.div(dist));
            let hd = half.mul(delta);
            let (ai, aj) = (ri.sub(hd), rj.sub(hd));
            // v_c = dv - (w_i a_i + w_j a_j) x n
            let wi = V3::<L, N>::gather(std::array::from_fn(|l| &omega[ij[l].0]));
            let wj = V3::<L, N>::gather(std::array::from_fn(|l| &omega[ij[l].1]));
            let w = wi.scale(ai).add(wj.scale(aj));
            let vi = V3::<L, N>::gather(std::array::from_fn(|l| &vel[ij[l].0]));
            let vj = V3::<L, N>::gather(std::array::from_fn(|l| &vel[ij[l].1]));
            let vc = vi.sub(vj).sub(w.cross(nv));
            let vn = vc.dot(nv);
            let vt = vc.sub(nv.scale(vn));
            // normal_force: max(k_n delta + gamma_n delta_dot, 0), delta_dot = -v_n
            let fnm = kn.mul(delta).add(gamma_n.mul(vn.neg())).max0();
            // tangential_force: project, stretch, trial force
            let xi = V3::<L, N>::gather(std::array::from_fn(|l| &chunk[l].xi));
            let xi = xi.sub(nv.scale(xi.dot(nv)));
            let mut xi = xi.add(vt.scale(step));
            let mut ft = xi.map(|c| c.mul(kt).neg()).sub(vt.scale(gamma_t));
            let fmax = mu.mul(fnm);
            let f2 = ft.dot(ft);
            let sliding = f2.gt(fmax.mul(fmax)) & touching;
            if sliding != 0 {
                // the Coulomb limit, lane by lane, by the scalar code
                let (mut fl, mut xl) = (ft.scatter(), xi.scatter());
                let (vl, fm, f2) = (vt.scatter(), fmax.to(), f2.to());
                for l in 0..N {
                    if sliding & (1 << l) != 0 {
                        let (f, x) = (&mut fl[l], &mut xl[l]);
                        coulomb_limit(f, x, &vl[l], f2[l], fm[l], law.kt, law.gamma_t);
                    }
                }
                ft = V3::gather(std::array::from_fn(|l| &fl[l]));
                xi = V3::gather(std::array::from_fn(|l| &xl[l]));
            }
            // moment n x f; torques -(tq a_i), -(tq a_j)
            let tq = nv.cross(ft);
            let ti = tq.scale(ai).map(L::neg).scatter();
            let tj = tq.scale(aj).map(L::neg).scatter();
            let f = nv.scale(fnm).add(ft).scatter();
            let xi = xi.scatter();
            let delta = delta.to();
            for (l, p) in chunk.iter_mut().enumerate() {
                if touching & (1 << l) == 0 {
                    p.xi = Vect::zeros();
                    continue;
                }
                let (i, j) = ij[l];
                p.xi = xi[l];
                if delta[l] > max_ov.0 {
                    max_ov = (delta[l], i, j);
                }
                force[i] += f[l];
                force[j] -= f[l];
                torque[i] += ti[l];
                torque[j] += tj[l];
                contacts[i] += 1;
                contacts[j] += 1;
            }
        }
        // the remainder, fewer than N pairs, by the generic loop (its largest
        // overlap replaces the lanes' only if larger, as in one scan)
        let g = KernelIn {
            pos,
            vel,
            omega,
            radius,
        };
        let out = KernelOut {
            force,
            torque,
            contacts,
        };
        let tail = contact_loop_with::<3, Const<3>, Hooke, false>(
            law,
            dt,
            chunks.into_remainder(),
            g,
            out,
        );
        if tail.0 > max_ov.0 {
            max_ov = tail;
        }
        max_ov
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;
    use rand::{RngExt, SeedableRng};

    use super::super::{Pair, lanes};
    use super::Paired3d;
    use crate::contact::ContactLaw;
    use crate::space::Vect;

    /// Spheres packed so that most pairs touch and some do not, random
    /// velocities and spins about every axis, springs stretched up to past
    /// the Coulomb limit (so that every lane of a chunk slides, some or
    /// none), periodic shifts, and pair counts that leave both scalar
    /// tails: the lane loops give the generic loop's forces, torques,
    /// counts, springs and largest overlap, bit for bit.
    #[test]
    fn the_lane_loop_is_the_generic_loop_bit_for_bit() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(23);
        let law = ContactLaw {
            kn: 2.0e3,
            gamma_n: 0.7,
            kt: 2.0e3 * 2.0 / 7.0,
            gamma_t: 0.35,
            mu: 0.5,
            hertz: None,
            rolling: None,
        };
        let dt = 1e-4;
        for (count, spread) in [(30, 1.3), (31, 2.2), (6, 0.8)] {
            let mut vec3 =
                |a: f64, b: f64| Vector3::from_fn(|_, _| a + (b - a) * rng.random::<f64>());
            let radius: Vec<f64> = (0..count).map(|_| vec3(0.4, 0.6)[0]).collect();
            let pos: Vec<Vect<3>> = (0..count).map(|_| vec3(0.0, spread)).collect();
            let vel: Vec<Vect<3>> = (0..count).map(|_| vec3(-1.0, 1.0)).collect();
            let omega: Vec<Vector3<f64>> = (0..count).map(|_| vec3(-5.0, 5.0)).collect();
            let mut pairs = Vec::new();
            for i in 0..count {
                for j in i + 1..count {
                    let shift = if (i + j) % 5 == 0 {
                        vec3(-0.02, 0.02)
                    } else {
                        Vect::zeros()
                    };
                    let s = vec3(0.0, 2.0)[0];
                    let xi = vec3(-s, s);
                    pairs.push(Pair {
                        i: i as u32,
                        j: j as u32,
                        shift,
                        xi,
                        xi_roll: Vect::zeros(),
                    });
                }
            }
            if pairs.len() % 4 == 0 {
                pairs.pop();
            }
            lanes::assert_lanes_are_the_generic_loop::<3, Paired3d>(
                &law,
                dt,
                &pairs,
                &pos,
                &vel,
                &omega,
                &radius,
                Vect::<3>::new(0.0, 0.0, -1.0),
                Vector3::new(0.1, -0.2, 0.3),
            );
        }
    }
}

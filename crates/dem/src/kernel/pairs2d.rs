//! The 2D contact loop of the default sub-models (Hooke normal force with
//! its dashpot, the history tangential spring with its Coulomb limit, no
//! rolling resistance), several pairs of the Verlet list at a time, one in
//! each lane of a SIMD register: four with AVX where the CPU has it (found at
//! run time), else two with SSE2, which every x86-64 CPU has (x86-64 only;
//! elsewhere the generic loop runs).
//!
//! Bit-identical to the generic loop ([`super::contact_loop_with`] with
//! [`super::Hooke`]), whichever width runs: every lane performs
//! [`super::pair_force_with`]'s floating-point operations in the same order,
//! the SIMD add, subtract, multiply, divide, square root and maximum are the
//! same IEEE-754 operations as the scalar ones (no fused multiply-add), the
//! rare sliding contacts are limited by the scalar code itself, and the
//! pairs' forces, torques and contact counts are added to the grains in list
//! order. What changes is the number of instructions per pair: the loop is
//! bound by the latency of each pair's chain (a square root, a division,
//! the spring), and one chain for several pairs keeps more of them in
//! flight (docs/performance.md).

use nalgebra::Const;

use super::lanes::{LaneLoop, Lanes};
use super::{Hooke, KernelIn, KernelOut, Pair, contact_loop_with};
use crate::contact::ContactLaw;
use crate::contact::tangential::coulomb_limit;
use crate::space::Vect;

/// [`super::contact_loop_with`]`::<2, Const<2>, Hooke, false>` in lanes
/// ([`super::lanes::contact_loop`] picks their width).
pub(super) struct Paired2d;

impl LaneLoop<2> for Paired2d {
    /// The pairs `N` at a time in the lanes of `L`, the remainder by the
    /// generic loop.
    #[inline(always)]
    fn run<const N: usize, L: Lanes<N>>(
        law: &ContactLaw,
        dt: f64,
        pairs: &mut [Pair<2>],
        g: KernelIn<'_, 2>,
        out: KernelOut<'_, 2>,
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
            // r = x_i - (x_j + shift), dv = v_i - v_j, per component
            let (pix, piz) = L::gather(std::array::from_fn(|l| &pos[ij[l].0]));
            let (pjx, pjz) = L::gather(std::array::from_fn(|l| &pos[ij[l].1]));
            let (shx, shz) = L::gather(std::array::from_fn(|l| &chunk[l].shift));
            let (rx, rz) = (pix.sub(pjx.add(shx)), piz.sub(pjz.add(shz)));
            let ri = L::of(std::array::from_fn(|l| radius[ij[l].0]));
            let rj = L::of(std::array::from_fn(|l| radius[ij[l].1]));
            let d2 = rx.mul(rx).add(rz.mul(rz));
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
            let (nx, nz) = (rx.div(dist), rz.div(dist));
            let hd = half.mul(delta);
            let (ai, aj) = (ri.sub(hd), rj.sub(hd));
            let spin_i = L::of(std::array::from_fn(|l| omega[ij[l].0][1]));
            let spin_j = L::of(std::array::from_fn(|l| omega[ij[l].1][1]));
            let w = spin_i.mul(ai).add(spin_j.mul(aj));
            // v_c = dv - (w n_z, -(w n_x))
            let (vix, viz) = L::gather(std::array::from_fn(|l| &vel[ij[l].0]));
            let (vjx, vjz) = L::gather(std::array::from_fn(|l| &vel[ij[l].1]));
            let vcx = vix.sub(vjx).sub(w.mul(nz));
            let vcz = viz.sub(vjz).sub(w.mul(nx).neg());
            let vn = vcx.mul(nx).add(vcz.mul(nz));
            let (vtx, vtz) = (vcx.sub(nx.mul(vn)), vcz.sub(nz.mul(vn)));
            // normal_force: max(k_n delta + gamma_n delta_dot, 0), delta_dot = -v_n
            let fnm = kn.mul(delta).add(gamma_n.mul(vn.neg())).max0();
            // tangential_force: project, stretch, trial force
            let (xix, xiz) = L::gather(std::array::from_fn(|l| &chunk[l].xi));
            let xn = xix.mul(nx).add(xiz.mul(nz));
            let (xix, xiz) = (xix.sub(nx.mul(xn)), xiz.sub(nz.mul(xn)));
            let (mut xix, mut xiz) = (xix.add(vtx.mul(step)), xiz.add(vtz.mul(step)));
            let mut ftx = xix.mul(kt).neg().sub(vtx.mul(gamma_t));
            let mut ftz = xiz.mul(kt).neg().sub(vtz.mul(gamma_t));
            let fmax = mu.mul(fnm);
            let f2 = ftx.mul(ftx).add(ftz.mul(ftz));
            let sliding = f2.gt(fmax.mul(fmax)) & touching;
            if sliding != 0 {
                // the Coulomb limit, lane by lane, by the scalar code's operations
                let (mut fx, mut fz, mut xi_x, mut xi_z) = (ftx.to(), ftz.to(), xix.to(), xiz.to());
                let (vx, vz, fm, f2) = (vtx.to(), vtz.to(), fmax.to(), f2.to());
                for l in 0..N {
                    if sliding & (1 << l) == 0 {
                        continue;
                    }
                    let mut ft = Vect::<2>::new(fx[l], fz[l]);
                    let mut xi = Vect::<2>::new(xi_x[l], xi_z[l]);
                    let vt = Vect::<2>::new(vx[l], vz[l]);
                    coulomb_limit(&mut ft, &mut xi, &vt, f2[l], fm[l], law.kt, law.gamma_t);
                    (fx[l], fz[l], xi_x[l], xi_z[l]) = (ft[0], ft[1], xi[0], xi[1]);
                }
                (ftx, ftz, xix, xiz) = (L::of(fx), L::of(fz), L::of(xi_x), L::of(xi_z));
            }
            // moment (n x f)_y = n_z f_x - n_x f_z; torques -(tq a_i), -(tq a_j)
            let tq = nz.mul(ftx).sub(nx.mul(ftz));
            let (ti, tj) = (tq.mul(ai).neg().to(), tq.mul(aj).neg().to());
            let f = L::scatter(nx.mul(fnm).add(ftx), nz.mul(fnm).add(ftz));
            let xi = L::scatter(xix, xiz);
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
                torque[i][1] += ti[l];
                torque[j][1] += tj[l];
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
        let tail = contact_loop_with::<2, Const<2>, Hooke, false>(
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
    use super::Paired2d;
    use crate::contact::ContactLaw;
    use crate::space::Vect;

    /// Grains packed so that most pairs touch and some do not, random
    /// velocities and spins, springs stretched up to past the Coulomb limit
    /// (so both lanes slide, one or none), periodic shifts, and an odd
    /// number of pairs (the scalar tail): the paired loop gives the generic
    /// loop's forces, torques, counts, springs and largest overlap, bit for
    /// bit.
    #[test]
    fn the_paired_loop_is_the_generic_loop_bit_for_bit() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(17);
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
        // pair counts odd and not multiples of four: both scalar tails
        for (count, spread) in [(40, 1.6), (41, 3.0), (7, 0.9)] {
            let mut u = |a: f64, b: f64| a + (b - a) * rng.random::<f64>();
            let radius: Vec<f64> = (0..count).map(|_| u(0.4, 0.6)).collect();
            let pos: Vec<Vect<2>> = (0..count)
                .map(|_| Vect::<2>::new(u(0.0, spread), u(0.0, spread)))
                .collect();
            let vel: Vec<Vect<2>> = (0..count)
                .map(|_| Vect::<2>::new(u(-1.0, 1.0), u(-1.0, 1.0)))
                .collect();
            let omega: Vec<Vector3<f64>> = (0..count)
                .map(|_| Vector3::new(0.0, u(-5.0, 5.0), 0.0))
                .collect();
            let mut pairs = Vec::new();
            for i in 0..count {
                for j in i + 1..count {
                    let shift = if (i + j) % 5 == 0 {
                        Vect::<2>::new(u(-0.02, 0.02), 0.0)
                    } else {
                        Vect::zeros()
                    };
                    // from no spring to past the sticking range (mu F_n / k_t
                    // is 0.1-0.5 at these overlaps)
                    let s = u(0.0, 1.0);
                    let xi = Vect::<2>::new(u(-s, s), u(-s, s));
                    pairs.push(Pair {
                        i: i as u32,
                        j: j as u32,
                        shift,
                        xi,
                        xi_roll: Vect::zeros(),
                    });
                }
            }
            if pairs.len() % 2 == 0 {
                pairs.pop();
            }
            lanes::assert_lanes_are_the_generic_loop::<2, Paired2d>(
                &law,
                dt,
                &pairs,
                &pos,
                &vel,
                &omega,
                &radius,
                Vect::<2>::new(0.0, -1.0),
                Vector3::zeros(),
            );
        }
    }
}

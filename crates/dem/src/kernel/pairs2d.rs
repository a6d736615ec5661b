//! The 2D contact loop of the default sub-models (Hooke normal force with
//! its dashpot, the history tangential spring with its Coulomb limit, no
//! rolling resistance), two pairs of the Verlet list at a time, one in each
//! lane of an SSE2 register (x86-64; elsewhere the generic loop runs).
//!
//! Bit-identical to the generic loop ([`super::contact_loop_with`] with
//! [`super::Hooke`]): every lane performs [`super::pair_force_with`]'s
//! floating-point operations in the same order, SSE2's add, subtract,
//! multiply, divide, square root and maximum are the same IEEE-754
//! operations as the scalar ones, the rare sliding contacts are limited by
//! the scalar code itself, and the pairs' forces, torques and contact counts
//! are added to the grains in list order. What changes is the number of
//! instructions per pair: the loop is bound by the latency of each pair's
//! chain (a square root, a division, the spring), and two pairs in one
//! chain keep twice as many in flight (docs/performance.md).

use core::arch::x86_64::{
    __m128d, _mm_add_pd, _mm_cmpgt_pd, _mm_cmplt_pd, _mm_cvtsd_f64, _mm_div_pd, _mm_loadu_pd,
    _mm_max_pd, _mm_movemask_pd, _mm_mul_pd, _mm_set_pd, _mm_set1_pd, _mm_setzero_pd, _mm_sqrt_pd,
    _mm_storeu_pd, _mm_sub_pd, _mm_unpackhi_pd, _mm_unpacklo_pd, _mm_xor_pd,
};

use nalgebra::Const;

use super::{Hooke, KernelIn, KernelOut, Pair, PairState, pair_force_with};
use crate::contact::ContactLaw;
use crate::space::Vect;

#[inline]
#[target_feature(enable = "sse2")]
fn add(a: __m128d, b: __m128d) -> __m128d {
    _mm_add_pd(a, b)
}
#[inline]
#[target_feature(enable = "sse2")]
fn sub(a: __m128d, b: __m128d) -> __m128d {
    _mm_sub_pd(a, b)
}
#[inline]
#[target_feature(enable = "sse2")]
fn mul(a: __m128d, b: __m128d) -> __m128d {
    _mm_mul_pd(a, b)
}
/// `-a`: the sign bit flipped, as the scalar `-a` (not `0 - a`).
#[inline]
#[target_feature(enable = "sse2")]
fn neg(a: __m128d) -> __m128d {
    _mm_xor_pd(a, _mm_set1_pd(-0.0))
}
/// Lane 0 from pair `a`, lane 1 from pair `b`.
#[inline]
#[target_feature(enable = "sse2")]
fn lanes(a: f64, b: f64) -> __m128d {
    _mm_set_pd(b, a)
}
/// A 2-vector `[x, z]` in one register.
#[inline]
#[target_feature(enable = "sse2")]
fn load(v: &Vect<2>) -> __m128d {
    // SAFETY: a `Vect<2>` is two contiguous f64, the 16 bytes read.
    unsafe { _mm_loadu_pd(v.as_ptr()) }
}
#[inline]
#[target_feature(enable = "sse2")]
fn store(v: &mut Vect<2>, x: __m128d) {
    // SAFETY: as in `load`, the 16 bytes written.
    unsafe { _mm_storeu_pd(v.as_mut_ptr(), x) }
}
/// The x and z lanes of two 2-vectors `[xa, za]`, `[xb, zb]`: `([xa, xb],
/// [za, zb])`; applied to the lanes, it turns them back into the vectors.
#[inline]
#[target_feature(enable = "sse2")]
fn transpose(a: __m128d, b: __m128d) -> (__m128d, __m128d) {
    (_mm_unpacklo_pd(a, b), _mm_unpackhi_pd(a, b))
}
/// Lane 0 and lane 1.
#[inline]
#[target_feature(enable = "sse2")]
fn split(v: __m128d) -> [f64; 2] {
    [_mm_cvtsd_f64(v), _mm_cvtsd_f64(_mm_unpackhi_pd(v, v))]
}
#[inline]
#[target_feature(enable = "sse2")]
fn unpack(v: __m128d) -> [f64; 2] {
    let mut out = [0.0; 2];
    // SAFETY: `out` holds two f64, the 16 bytes the unaligned store writes.
    unsafe { _mm_storeu_pd(out.as_mut_ptr(), v) };
    out
}

/// [`super::contact_loop_with`]`::<2, Const<2>, Hooke, false>`, two pairs at a time.
#[target_feature(enable = "sse2")]
pub(super) fn contact_loop(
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
    let (kn, gamma_n) = (_mm_set1_pd(law.kn), _mm_set1_pd(law.gamma_n));
    let (kt, gamma_t) = (_mm_set1_pd(law.kt), _mm_set1_pd(law.gamma_t));
    let (mu, step, half) = (_mm_set1_pd(law.mu), _mm_set1_pd(dt), _mm_set1_pd(0.5));
    let mut chunks = pairs.chunks_exact_mut(2);
    for two in &mut chunks {
        let [a, b] = two else {
            unreachable!("chunks of two")
        };
        let (ia, ja, ib, jb) = (a.i as usize, a.j as usize, b.i as usize, b.j as usize);
        assert!(ia < n && ja < n && ib < n && jb < n);
        // r = x_i - (x_j + shift), dv = v_i - v_j, per component
        let (pix, piz) = transpose(load(&pos[ia]), load(&pos[ib]));
        let (pjx, pjz) = transpose(load(&pos[ja]), load(&pos[jb]));
        let (shx, shz) = transpose(load(&a.shift), load(&b.shift));
        let (rx, rz) = (sub(pix, add(pjx, shx)), sub(piz, add(pjz, shz)));
        let (ri, rj) = (lanes(radius[ia], radius[ib]), lanes(radius[ja], radius[jb]));
        let d2 = add(mul(rx, rx), mul(rz, rz));
        let sum_r = add(ri, rj);
        let touching = _mm_movemask_pd(_mm_cmplt_pd(d2, mul(sum_r, sum_r)));
        if touching == 0 {
            a.xi = Vect::zeros();
            b.xi = Vect::zeros();
            continue;
        }
        let dist = _mm_sqrt_pd(d2);
        let delta = sub(sum_r, dist);
        let (nx, nz) = (_mm_div_pd(rx, dist), _mm_div_pd(rz, dist));
        let hd = mul(half, delta);
        let (ai, aj) = (sub(ri, hd), sub(rj, hd));
        let w = add(
            mul(lanes(omega[ia][1], omega[ib][1]), ai),
            mul(lanes(omega[ja][1], omega[jb][1]), aj),
        );
        // v_c = dv - (w n_z, -(w n_x))
        let (vix, viz) = transpose(load(&vel[ia]), load(&vel[ib]));
        let (vjx, vjz) = transpose(load(&vel[ja]), load(&vel[jb]));
        let vcx = sub(sub(vix, vjx), mul(w, nz));
        let vcz = sub(sub(viz, vjz), neg(mul(w, nx)));
        let vn = add(mul(vcx, nx), mul(vcz, nz));
        let (vtx, vtz) = (sub(vcx, mul(nx, vn)), sub(vcz, mul(nz, vn)));
        // normal_force: max(k_n delta + gamma_n delta_dot, 0), delta_dot = -v_n
        let fnm = _mm_max_pd(add(mul(kn, delta), mul(gamma_n, neg(vn))), _mm_setzero_pd());
        // tangential_force: project, stretch, trial force
        let (xix, xiz) = transpose(load(&a.xi), load(&b.xi));
        let xn = add(mul(xix, nx), mul(xiz, nz));
        let (xix, xiz) = (sub(xix, mul(nx, xn)), sub(xiz, mul(nz, xn)));
        let (xix, xiz) = (add(xix, mul(vtx, step)), add(xiz, mul(vtz, step)));
        let mut ftx = sub(neg(mul(xix, kt)), mul(vtx, gamma_t));
        let mut ftz = sub(neg(mul(xiz, kt)), mul(vtz, gamma_t));
        let fmax = mul(mu, fnm);
        let f2 = add(mul(ftx, ftx), mul(ftz, ftz));
        let sliding = _mm_movemask_pd(_mm_cmpgt_pd(f2, mul(fmax, fmax))) & touching;
        let (mut xix, mut xiz) = (xix, xiz);
        if sliding != 0 {
            // the Coulomb limit, lane by lane, by the scalar code's operations
            let (mut fx, mut fz) = (unpack(ftx), unpack(ftz));
            let (mut xi_x, mut xi_z) = (unpack(xix), unpack(xiz));
            let (vx, vz, fm, f2) = (unpack(vtx), unpack(vtz), unpack(fmax), unpack(f2));
            for l in 0..2 {
                if sliding & (1 << l) == 0 {
                    continue;
                }
                let mut ft = Vect::<2>::new(fx[l], fz[l]);
                let vt = Vect::<2>::new(vx[l], vz[l]);
                if f2[l] > 0.0 {
                    ft *= fm[l] / f2[l].sqrt();
                }
                let xi = if law.kt > 0.0 {
                    -(ft + vt * law.gamma_t) / law.kt
                } else {
                    Vect::zeros()
                };
                (fx[l], fz[l], xi_x[l], xi_z[l]) = (ft[0], ft[1], xi[0], xi[1]);
            }
            (ftx, ftz) = (lanes(fx[0], fx[1]), lanes(fz[0], fz[1]));
            (xix, xiz) = (lanes(xi_x[0], xi_x[1]), lanes(xi_z[0], xi_z[1]));
        }
        // moment (n x f)_y = n_z f_x - n_x f_z; torques -(tq a_i), -(tq a_j)
        let tq = sub(mul(nz, ftx), mul(nx, ftz));
        let (ti, tj) = (split(neg(mul(tq, ai))), split(neg(mul(tq, aj))));
        let f = transpose(add(mul(nx, fnm), ftx), add(mul(nz, fnm), ftz));
        let xi = transpose(xix, xiz);
        let delta = split(delta);
        for (l, p) in [a, b].into_iter().enumerate() {
            if touching & (1 << l) == 0 {
                p.xi = Vect::zeros();
                continue;
            }
            let (i, j) = (p.i as usize, p.j as usize);
            let (f, xi) = if l == 0 { (f.0, xi.0) } else { (f.1, xi.1) };
            store(&mut p.xi, xi);
            if delta[l] > max_ov.0 {
                max_ov = (delta[l], i, j);
            }
            let fi = add(load(&force[i]), f);
            store(&mut force[i], fi);
            let fj = sub(load(&force[j]), f);
            store(&mut force[j], fj);
            torque[i][1] += ti[l];
            torque[j][1] += tj[l];
            contacts[i] += 1;
            contacts[j] += 1;
        }
    }
    for p in chunks.into_remainder() {
        let (i, j) = (p.i as usize, p.j as usize);
        let s = PairState {
            r: pos[i] - (pos[j] + p.shift),
            radius_i: radius[i],
            radius_j: radius[j],
            dv: vel[i] - vel[j],
            spin_i: omega[i][1],
            spin_j: omega[j][1],
        };
        let Some(c) =
            pair_force_with::<2, Const<2>, Hooke, false>(law, dt, &s, &mut p.xi, &mut p.xi_roll)
        else {
            continue;
        };
        if c.delta > max_ov.0 {
            max_ov = (c.delta, i, j);
        }
        force[i] += c.force;
        force[j] -= c.force;
        torque[i][1] += c.torque_i;
        torque[j][1] += c.torque_j;
        contacts[i] += 1;
        contacts[j] += 1;
    }
    max_ov
}

#[cfg(test)]
mod tests {
    use nalgebra::{Const, Vector3};
    use rand::{RngExt, SeedableRng};

    use super::super::{Hooke, KernelIn, KernelOut, Pair, contact_loop_with};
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
            let run = |paired: bool, law: &ContactLaw| {
                let mut pairs = pairs.clone();
                let mut force = vec![Vect::<2>::new(0.0, -1.0); count];
                let mut torque = vec![Vector3::zeros(); count];
                let mut contacts = vec![0u32; count];
                let g = KernelIn {
                    pos: &pos,
                    vel: &vel,
                    omega: &omega,
                    radius: &radius,
                };
                let out = KernelOut {
                    force: &mut force,
                    torque: &mut torque,
                    contacts: &mut contacts,
                };
                let max = if paired {
                    // SAFETY: SSE2 is part of the x86-64 baseline.
                    unsafe { super::contact_loop(law, dt, &mut pairs, g, out) }
                } else {
                    contact_loop_with::<2, Const<2>, Hooke, false>(law, dt, &mut pairs, g, out)
                };
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
                let f: Vec<f64> = force.iter().flat_map(|f| [f[0], f[1]]).collect();
                let t: Vec<f64> = torque.iter().map(|t| t[1]).collect();
                let xi: Vec<f64> = pairs.iter().flat_map(|p| [p.xi[0], p.xi[1]]).collect();
                (
                    bits(&f),
                    bits(&t),
                    contacts,
                    bits(&xi),
                    max.0.to_bits(),
                    max.1,
                    max.2,
                )
            };
            let (generic, paired) = (run(false, &law), run(true, &law));
            assert_eq!(generic, paired, "{count} grains");
            // the case covers touching and (in the larger boxes) separate
            // pairs, sticking and sliding contacts
            let touching = generic.2.iter().sum::<u32>() as usize / 2;
            let sticky = ContactLaw { mu: 1e12, ..law };
            let no_slip = run(false, &sticky);
            let slid = (0..pairs.len())
                .filter(|&k| generic.3[2 * k] != no_slip.3[2 * k])
                .count();
            assert!(slid > 0 && slid < touching, "{slid} of {touching} slid");
            if count > 10 {
                assert!(
                    touching > 10 && touching < pairs.len(),
                    "{touching} of {} touch",
                    pairs.len()
                );
            }
        }
    }
}

//! `N` lanes of `f64` in one SIMD register, for the contact loops that run
//! several pairs of the Verlet list at a time ([`super::pairs2d`],
//! [`super::pairs3d`]): two with SSE2 (every x86-64 CPU), four with AVX
//! (where the CPU has it, detected at run time by the loops).
//!
//! Every operation is the IEEE-754 operation of the scalar code (add,
//! subtract, multiply, divide, square root; no fused multiply-add), so a
//! lane computes the bits the scalar kernel computes when it performs the
//! same operations in the same order.

use core::arch::x86_64::*;

use super::{KernelIn, KernelOut, Pair};
use crate::contact::ContactLaw;
use crate::space::Vect;

/// A contact loop of dimension `D` written once for any lane width: `run`
/// takes the pairs `N` at a time in the lanes of `L` ([`super::pairs2d`],
/// [`super::pairs3d`]). [`contact_loop`] picks the width for the CPU.
pub(super) trait LaneLoop<const D: usize> {
    fn run<const N: usize, L: Lanes<N>>(
        law: &ContactLaw,
        dt: f64,
        pairs: &mut [Pair<D>],
        g: KernelIn<'_, D>,
        out: KernelOut<'_, D>,
    ) -> (f64, usize, usize);
}

/// `K`'s loop as fast as the CPU allows: four lanes with AVX (detected at
/// run time), else two with SSE2; the same bits either way.
pub(super) fn contact_loop<const D: usize, K: LaneLoop<D>>(
    law: &ContactLaw,
    dt: f64,
    pairs: &mut [Pair<D>],
    g: KernelIn<'_, D>,
    out: KernelOut<'_, D>,
) -> (f64, usize, usize) {
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX.
        unsafe { contact_loop_avx::<D, K>(law, dt, pairs, g, out) }
    } else {
        // SAFETY: SSE2 is part of the x86-64 baseline.
        unsafe { contact_loop_sse2::<D, K>(law, dt, pairs, g, out) }
    }
}

/// `K`'s loop two pairs at a time.
#[target_feature(enable = "sse2")]
pub(super) fn contact_loop_sse2<const D: usize, K: LaneLoop<D>>(
    law: &ContactLaw,
    dt: f64,
    pairs: &mut [Pair<D>],
    g: KernelIn<'_, D>,
    out: KernelOut<'_, D>,
) -> (f64, usize, usize) {
    K::run::<2, Sse2>(law, dt, pairs, g, out)
}

/// `K`'s loop four pairs at a time.
#[target_feature(enable = "avx")]
pub(super) fn contact_loop_avx<const D: usize, K: LaneLoop<D>>(
    law: &ContactLaw,
    dt: f64,
    pairs: &mut [Pair<D>],
    g: KernelIn<'_, D>,
    out: KernelOut<'_, D>,
) -> (f64, usize, usize) {
    K::run::<4, Avx>(law, dt, pairs, g, out)
}

/// `N` lanes of f64 in one register: the operations the loop needs. Every
/// method is `unsafe` to call outside a loop instance compiled for its
/// instruction set ([`contact_loop_sse2`], [`contact_loop_avx`]), into which
/// it is inlined.
pub(super) trait Lanes<const N: usize>: Copy {
    fn splat(x: f64) -> Self;
    fn of(x: [f64; N]) -> Self;
    fn to(self) -> [f64; N];
    fn add(self, b: Self) -> Self;
    fn sub(self, b: Self) -> Self;
    fn mul(self, b: Self) -> Self;
    fn div(self, b: Self) -> Self;
    fn sqrt(self) -> Self;
    /// `max(self, 0)` as `maxpd`: `self` if it is above 0, else 0.
    fn max0(self) -> Self;
    /// `-self`: the sign bit flipped, as the scalar `-x` (not `0 - x`).
    fn neg(self) -> Self;
    /// Bit `l` set where lane `l` of `self` is below `b`.
    fn lt(self, b: Self) -> u32;
    /// Bit `l` set where lane `l` of `self` is above `b`.
    fn gt(self, b: Self) -> u32;
    /// The x and z lanes of `N` 2-vectors.
    fn gather(v: [&Vect<2>; N]) -> (Self, Self);
    /// The `N` 2-vectors of x and z lanes.
    fn scatter(x: Self, z: Self) -> [Vect<2>; N];
}

#[derive(Clone, Copy)]
pub(super) struct Sse2(__m128d);

// SAFETY (every `unsafe` block of this impl): SSE2 is part of the x86-64
// baseline; the loads and stores touch the 16 bytes of a `Vect<2>` or an
// `[f64; 2]`.
impl Lanes<2> for Sse2 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Sse2(unsafe { _mm_set1_pd(x) })
    }
    #[inline(always)]
    fn of(x: [f64; 2]) -> Self {
        Sse2(unsafe { _mm_set_pd(x[1], x[0]) })
    }
    #[inline(always)]
    fn to(self) -> [f64; 2] {
        let mut out = [0.0; 2];
        unsafe { _mm_storeu_pd(out.as_mut_ptr(), self.0) };
        out
    }
    #[inline(always)]
    fn add(self, b: Self) -> Self {
        Sse2(unsafe { _mm_add_pd(self.0, b.0) })
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        Sse2(unsafe { _mm_sub_pd(self.0, b.0) })
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        Sse2(unsafe { _mm_mul_pd(self.0, b.0) })
    }
    #[inline(always)]
    fn div(self, b: Self) -> Self {
        Sse2(unsafe { _mm_div_pd(self.0, b.0) })
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Sse2(unsafe { _mm_sqrt_pd(self.0) })
    }
    #[inline(always)]
    fn max0(self) -> Self {
        Sse2(unsafe { _mm_max_pd(self.0, _mm_setzero_pd()) })
    }
    #[inline(always)]
    fn neg(self) -> Self {
        Sse2(unsafe { _mm_xor_pd(self.0, _mm_set1_pd(-0.0)) })
    }
    #[inline(always)]
    fn lt(self, b: Self) -> u32 {
        unsafe { _mm_movemask_pd(_mm_cmplt_pd(self.0, b.0)) as u32 }
    }
    #[inline(always)]
    fn gt(self, b: Self) -> u32 {
        unsafe { _mm_movemask_pd(_mm_cmpgt_pd(self.0, b.0)) as u32 }
    }
    #[inline(always)]
    fn gather(v: [&Vect<2>; 2]) -> (Self, Self) {
        unsafe {
            let (a, b) = (_mm_loadu_pd(v[0].as_ptr()), _mm_loadu_pd(v[1].as_ptr()));
            (Sse2(_mm_unpacklo_pd(a, b)), Sse2(_mm_unpackhi_pd(a, b)))
        }
    }
    #[inline(always)]
    fn scatter(x: Self, z: Self) -> [Vect<2>; 2] {
        let (a, b) = unsafe { (_mm_unpacklo_pd(x.0, z.0), _mm_unpackhi_pd(x.0, z.0)) };
        [Sse2(a).to().into(), Sse2(b).to().into()]
    }
}

#[derive(Clone, Copy)]
pub(super) struct Avx(__m256d);

// SAFETY (every `unsafe` block of this impl): only reached through
// [`contact_loop_avx`], which runs only where the CPU has AVX (detected at
// run time); the loads and stores touch the bytes of `Vect<2>`s and
// `[f64; 4]`s.
impl Lanes<4> for Avx {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Avx(unsafe { _mm256_set1_pd(x) })
    }
    #[inline(always)]
    fn of(x: [f64; 4]) -> Self {
        Avx(unsafe { _mm256_set_pd(x[3], x[2], x[1], x[0]) })
    }
    #[inline(always)]
    fn to(self) -> [f64; 4] {
        let mut out = [0.0; 4];
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
        out
    }
    #[inline(always)]
    fn add(self, b: Self) -> Self {
        Avx(unsafe { _mm256_add_pd(self.0, b.0) })
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        Avx(unsafe { _mm256_sub_pd(self.0, b.0) })
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        Avx(unsafe { _mm256_mul_pd(self.0, b.0) })
    }
    #[inline(always)]
    fn div(self, b: Self) -> Self {
        Avx(unsafe { _mm256_div_pd(self.0, b.0) })
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Avx(unsafe { _mm256_sqrt_pd(self.0) })
    }
    #[inline(always)]
    fn max0(self) -> Self {
        Avx(unsafe { _mm256_max_pd(self.0, _mm256_setzero_pd()) })
    }
    #[inline(always)]
    fn neg(self) -> Self {
        Avx(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
    }
    #[inline(always)]
    fn lt(self, b: Self) -> u32 {
        unsafe { _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(self.0, b.0)) as u32 }
    }
    #[inline(always)]
    fn gt(self, b: Self) -> u32 {
        unsafe { _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(self.0, b.0)) as u32 }
    }
    #[inline(always)]
    fn gather(v: [&Vect<2>; 4]) -> (Self, Self) {
        unsafe {
            // [x0 z0 | x2 z2] and [x1 z1 | x3 z3], then unpack within halves
            let lo = _mm256_loadu2_m128d(v[2].as_ptr(), v[0].as_ptr());
            let hi = _mm256_loadu2_m128d(v[3].as_ptr(), v[1].as_ptr());
            (
                Avx(_mm256_unpacklo_pd(lo, hi)),
                Avx(_mm256_unpackhi_pd(lo, hi)),
            )
        }
    }
    #[inline(always)]
    fn scatter(x: Self, z: Self) -> [Vect<2>; 4] {
        // [x0 z0 | x2 z2] and [x1 z1 | x3 z3]
        let (a, b) = unsafe { (_mm256_unpacklo_pd(x.0, z.0), _mm256_unpackhi_pd(x.0, z.0)) };
        let (a, b) = (Avx(a).to(), Avx(b).to());
        [
            Vect::<2>::new(a[0], a[1]),
            Vect::<2>::new(b[0], b[1]),
            Vect::<2>::new(a[2], a[3]),
            Vect::<2>::new(b[2], b[3]),
        ]
    }
}

/// The check both lane loops' tests make: `K`'s loop at both widths (AVX
/// where the CPU has it) gives the generic loop's forces, torques, contact
/// counts, springs and largest overlap bit for bit, and the case covers
/// sliding and sticking contacts and, with more than ten grains, touching
/// and separate pairs.
#[cfg(test)]
#[allow(clippy::too_many_arguments)]
pub(super) fn assert_lanes_are_the_generic_loop<const D: usize, K: LaneLoop<D>>(
    law: &ContactLaw,
    dt: f64,
    pairs: &[Pair<D>],
    pos: &[Vect<D>],
    vel: &[Vect<D>],
    omega: &[nalgebra::Vector3<f64>],
    radius: &[f64],
    force0: Vect<D>,
    torque0: nalgebra::Vector3<f64>,
) where
    nalgebra::Const<D>: super::Dim<D>,
{
    let count = pos.len();
    let run = |width: usize, law: &ContactLaw| {
        let mut pairs = pairs.to_vec();
        let mut force = vec![force0; count];
        let mut torque = vec![torque0; count];
        let mut contacts = vec![0u32; count];
        let g = KernelIn {
            pos,
            vel,
            omega,
            radius,
        };
        let out = KernelOut {
            force: &mut force,
            torque: &mut torque,
            contacts: &mut contacts,
        };
        let max = match width {
            // SAFETY: SSE2 is part of the x86-64 baseline.
            2 => unsafe { contact_loop_sse2::<D, K>(law, dt, &mut pairs, g, out) },
            // SAFETY: only where the CPU has AVX (checked below).
            4 => unsafe { contact_loop_avx::<D, K>(law, dt, &mut pairs, g, out) },
            _ => super::contact_loop_with::<D, nalgebra::Const<D>, super::Hooke, false>(
                law, dt, &mut pairs, g, out,
            ),
        };
        let bits = |v: &mut dyn Iterator<Item = f64>| v.map(f64::to_bits).collect::<Vec<u64>>();
        (
            bits(&mut force.iter().flat_map(|f| f.iter().copied())),
            bits(&mut torque.iter().flat_map(|t| t.iter().copied())),
            contacts,
            bits(&mut pairs.iter().flat_map(|p| p.xi.iter().copied())),
            max.0.to_bits(),
            max.1,
            max.2,
        )
    };
    let generic = run(1, law);
    assert_eq!(generic, run(2, law), "{count} grains, SSE2");
    if std::arch::is_x86_feature_detected!("avx") {
        assert_eq!(generic, run(4, law), "{count} grains, AVX");
    }
    // the case covers touching and (in the larger boxes) separate pairs,
    // sticking and sliding contacts
    let touching = generic.2.iter().sum::<u32>() as usize / 2;
    let sticky = ContactLaw { mu: 1e12, ..*law };
    let no_slip = run(1, &sticky);
    let slid = (0..pairs.len())
        .filter(|&k| generic.3[D * k] != no_slip.3[D * k])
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

//! Four hops in SIMD lanes: the arithmetic of the right-hand side and of a
//! Dormand-Prince attempt on `wide::f64x4`, one hop per lane.
//!
//! Every lane is computed by the same IEEE operations as every other, with
//! no operation across lanes, so a hop's bits do not depend on its lane or
//! on its neighbours; a hop flown alone ([`crate::fly`]) runs through the
//! same functions with its state in every lane. The logarithms and
//! exponentials are `wide`'s (within 2.2e-16 of the platform's; on x86-64
//! they use no fused multiply-add unless the build enables FMA), so a hop's
//! bits do not depend on the `libm` of the machine either.

use wide::f64x4;

use crate::rk::{N, Vector};

/// Hops flown together by one thread.
pub const LANES: usize = 4;

/// One number per lane.
pub type L = f64x4;

/// A state or a derivative of four hops, component by component.
pub type Lanes = [L; N];

/// The state `y` in every lane.
#[inline]
pub fn splat(y: &Vector) -> Lanes {
    y.map(L::splat)
}

/// Lane `l` of `y`.
#[inline]
pub fn lane(y: &Lanes, l: usize) -> Vector {
    let mut out = [0.0; N];
    for (o, v) in out.iter_mut().zip(y) {
        *o = v.as_array()[l];
    }
    out
}

/// Four states, one per lane.
#[inline]
pub fn gather(ys: &[Vector; LANES]) -> Lanes {
    let mut out = [L::ZERO; N];
    for (i, o) in out.iter_mut().enumerate() {
        *o = L::from([ys[0][i], ys[1][i], ys[2][i], ys[3][i]]);
    }
    out
}

//! The transcendental chain of one Runge-Kutta stage of a hop, four hops at
//! a time: the log-law wind `u = (u*/kappa) ln(z/z0)`, then the rearranged
//! Cheng (1997) drag `(K + |w|^(2/3))^(3/2)` with `|w|^(2/3) = exp(ln(|w|^2)/3)`
//! (`drag::GrainDrag::per_mass`). Four independent chains in scalar `f64`
//! with the platform's `ln`/`exp` against one `wide::f64x4` chain (portable
//! SIMD, the build's target features: SSE2 on the default x86-64 target).
//! Each iteration feeds its result into the next, as the stages of a step
//! do, so the figure is the chain's latency-and-throughput cost, per four
//! lanes. `cargo bench -p trajectory --bench stage_math`; docs/performance.md
//! reads it (the case for flying four hops per thread in SIMD lanes). A
//! second group runs the scalar chain for one hop and for two interleaved
//! hops: how far a stage is bound by latency rather than by throughput.

use std::hint::black_box;

use aeolian_core::Physics;
use criterion::{Criterion, criterion_group, criterion_main};
use trajectory::TrajectoryConfig;
use trajectory::drag::{
    CHENG_NEWTON_COEFFICIENT, CHENG_STOKES_CONSTANT, DRAG_PREFACTOR, Drag, GrainDrag,
};
use trajectory::wind::log_law;
use wide::f64x4;

/// Iterations per benchmark sample.
const ITERATIONS: usize = 1000;
/// Lift-off heights of the four lanes [m] (log layer) and the relaxation
/// factor of the feedback (any contraction: it only chains the iterations).
const HEIGHTS: [f64; 4] = [1e-4, 2e-4, 5e-4, 1e-3];
const RELAX: f64 = 0.999;
/// Growth of the heights per iteration: each iteration takes the logarithm
/// of a new height, as a stage does (a loop-invariant height would let the
/// compiler hoist the wind's `ln` out of the loop).
const CLIMB: f64 = 1.0001;

fn bench(c: &mut Criterion) {
    let p = Physics::default();
    let z0 = TrajectoryConfig::default().roughness_length(p.diameter);
    let (u_star, kappa) = (0.4, p.von_karman);
    let drag = GrainDrag::new(&p, Drag::Cheng1997);
    // the constants of GrainDrag (private), for the SIMD replica of its Cheng branch
    let cheng_k = (CHENG_STOKES_CONSTANT / (p.diameter / p.viscosity)).powf(2.0 / 3.0);
    let k = DRAG_PREFACTOR * p.fluid_density / (p.grain_density * p.diameter);
    // one stage of one hop, in the integrator's scalar code
    let stage = |v: f64, z: f64| {
        let w = [log_law(u_star, kappa, z0, z) - v, -0.3];
        let a = drag.per_mass(w);
        v * RELAX + a[0] * 1e-4
    };
    let mut g = c.benchmark_group("stage chain x 4 lanes");
    g.bench_function("scalar f64, platform ln/exp", |b| {
        b.iter(|| {
            let (mut v, mut z) = ([0.8; 4], black_box(HEIGHTS));
            for _ in 0..ITERATIONS {
                for (vl, zl) in v.iter_mut().zip(z.iter_mut()) {
                    *vl = stage(*vl, *zl);
                    *zl *= CLIMB;
                }
            }
            v
        })
    });
    g.bench_function("wide::f64x4", |b| {
        let (us, zi) = (f64x4::splat(u_star / kappa), f64x4::splat(z0.recip()));
        b.iter(|| {
            let mut v = f64x4::splat(0.8);
            let mut z = f64x4::from(black_box(HEIGHTS));
            for _ in 0..ITERATIONS {
                let wx = us * (z * zi).ln() - v;
                let wz = f64x4::splat(-0.3);
                let s = wx * wx + wz * wz;
                let bb = f64x4::splat(cheng_k)
                    + f64x4::splat(CHENG_NEWTON_COEFFICIENT)
                        * (s.ln() * f64x4::splat(1.0 / 3.0)).exp();
                let ax = f64x4::splat(k) * bb * bb.sqrt() * wx;
                v = v * f64x4::splat(RELAX) + ax * f64x4::splat(1e-4);
                z *= f64x4::splat(CLIMB);
            }
            v
        })
    });
    g.finish();

    // The same chain for one hop, and for two hops interleaved: if a hop's
    // stages were bound by throughput, two chains would take twice as long
    // as one; the ratio 2 x one / two is how much of the stage time is
    // latency that a second hop could fill.
    let mut g = c.benchmark_group("stage chain, one or two hops");
    g.bench_function("one chain", |b| {
        b.iter(|| {
            let (mut v, mut z) = (0.8, black_box(HEIGHTS[0]));
            for _ in 0..ITERATIONS {
                v = stage(v, z);
                z *= CLIMB;
            }
            v
        })
    });
    g.bench_function("two chains interleaved", |b| {
        b.iter(|| {
            let (mut v, mut z) = ([0.8, 0.7], black_box([HEIGHTS[0], HEIGHTS[1]]));
            for _ in 0..ITERATIONS {
                v = [stage(v[0], z[0]), stage(v[1], z[1])];
                z = [z[0] * CLIMB, z[1] * CLIMB];
            }
            v
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

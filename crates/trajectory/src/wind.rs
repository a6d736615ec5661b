//! Wind profiles `u(z)` over the bed (z = 0), behind one trait.
//!
//! * [`LogLaw`]: the clean-air law of the wall `u = (u*/kappa) ln(z/z0)`.
//! * [`ModifiedWind`]: the wind as modified by the grains (docs/model.md §2.3),
//!   `du/dz = sqrt(tau_f(z)/rho_f) / (kappa z)` with
//!   `tau_f = rho_f u*^2 - tau_g(z)` clamped at zero.
//! * [`StillAir`], [`UniformWind`]: analytic test cases.
//!
//! Below the roughness height `z0` the wind is zero (a grain lifting off from
//! the bed starts in still air).

use crate::error::{TrajectoryError, check_non_negative, check_positive};

/// `D / z0 = 30`: roughness length of a bed of grains of diameter `D`,
/// `z0 = k_s / 30` with Nikuradse's sand roughness `k_s = D` (Bagnold 1941;
/// docs/model.md §2.3).
pub const NIKURADSE_DIAMETER_OVER_Z0: f64 = 30.0;

/// A horizontal wind `u(z)` \[m/s\] along +x at height `z` \[m\] above the bed.
pub trait WindProfile: Sync {
    /// Horizontal wind speed `u(z)` \[m/s\].
    fn speed(&self, z: f64) -> f64;

    /// Local friction velocity `sqrt(tau_f(z)/rho_f)` \[m/s\], which scales the
    /// turbulent fluctuations; `None` if the profile does not define one
    /// (then `trajectory.turbulence` cannot be used with it).
    fn friction_velocity(&self, _z: f64) -> Option<f64> {
        None
    }

    /// Height \[m\] below which the wind is zero and at which `u(z)` has a
    /// kink (`z0`), if any: the integrator ends a step there instead of
    /// stepping across it (fewer rejected steps, same accuracy).
    fn kink_height(&self) -> Option<f64> {
        None
    }
}

/// The log law of the wall: `u(z) = (u*/kappa) ln(z/z0)` for `z > z0`, 0 below.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogLaw {
    /// Friction velocity `u*` \[m/s\].
    pub u_star: f64,
    /// Von Kármán constant `kappa` \[-\].
    pub kappa: f64,
    /// Roughness length `z0` \[m\].
    pub z0: f64,
}

impl LogLaw {
    /// Checked constructor: `u_star >= 0`, `kappa > 0`, `z0 > 0`, all finite.
    pub fn new(u_star: f64, kappa: f64, z0: f64) -> Result<Self, TrajectoryError> {
        check_non_negative("u_star", u_star)?;
        check_positive("kappa", kappa)?;
        check_positive("z0", z0)?;
        Ok(Self { u_star, kappa, z0 })
    }
}

/// `u(z) = (u*/kappa) ln(z/z0)` \[m/s\] for `z > z0`, else 0.
#[inline]
pub fn log_law(u_star: f64, kappa: f64, z0: f64, z: f64) -> f64 {
    if z > z0 {
        // z / z0 as z (1 / z0): the reciprocal does not wait for z, so in the
        // integrator only a multiplication precedes the ln of each stage
        u_star / kappa * (z * z0.recip()).ln()
    } else {
        0.0
    }
}

impl WindProfile for LogLaw {
    #[inline]
    fn speed(&self, z: f64) -> f64 {
        log_law(self.u_star, self.kappa, self.z0, z)
    }
    fn friction_velocity(&self, _z: f64) -> Option<f64> {
        Some(self.u_star)
    }
    fn kink_height(&self) -> Option<f64> {
        Some(self.z0)
    }
}

/// No wind anywhere.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StillAir;

impl WindProfile for StillAir {
    fn speed(&self, _z: f64) -> f64 {
        0.0
    }
}

/// The same wind `u` \[m/s\] at every height (analytic test cases).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UniformWind(pub f64);

impl WindProfile for UniformWind {
    fn speed(&self, _z: f64) -> f64 {
        self.0
    }
}

/// The wind modified by a grain-borne shear stress `tau_g(z)`.
///
/// `u(z) = int_{z0}^{z} sqrt(max(rho_f u*^2 - tau_g(z'), 0) / rho_f) / (kappa z') dz'`,
/// `u = 0` for `z <= z0`.
///
/// **Interpolation.** `tau_g` is given at nodes `z_j`. Its value at `z0` is
/// interpolated linearly in `z` between the nodes that bracket `z0` (or is the
/// end value if `z0` lies outside the nodes); between `z0` and the nodes above
/// it, and between those nodes, `tau_g` is linear in `ln z`; above the last
/// node it is constant (the last value). Linear interpolation preserves the
/// monotonicity of the data, and `tau_f` is clamped at zero, so `u(z)` is
/// non-decreasing. With `tau_f/rho_f = s^2` linear in `xi = ln z`, the integral
/// over a segment is exact:
/// `int s dxi / kappa = (2 dxi / (3 kappa)) (s_a^2 + s_a s_b + s_b^2) / (s_a + s_b)`
/// (split where `tau_f` crosses zero). With `tau_g = 0` this is the log law.
#[derive(Debug, Clone, PartialEq)]
pub struct ModifiedWind {
    u_star: f64,
    kappa: f64,
    z0: f64,
    /// `ln z` of the effective nodes; `xi[0] = ln z0`.
    xi: Vec<f64>,
    /// `tau_f / rho_f = u*^2 - tau_g / rho_f` at the nodes \[m^2/s^2\], unclamped.
    s2: Vec<f64>,
    /// `u` at the nodes \[m/s\].
    u: Vec<f64>,
    /// Per segment `k` (from node `k` to `k + 1`): `d s2 / d xi` and
    /// `sqrt(max(s2_k, 0))`, so that [`WindProfile::speed`] needs no division
    /// for the interpolation and one square root less.
    slope: Vec<f64>,
    root: Vec<f64>,
    /// `1 / kappa`.
    inv_kappa: f64,
    /// Segment lookup from the bits of `z` (an `f64 > 0` orders as its bit
    /// pattern, which grows about linearly with `log2 z`): bucket `b` holds
    /// the segment of its lower end, the height of bits `bits_z0 + (b <<
    /// bucket_shift)`, with about [`BUCKETS_PER_SEGMENT`] buckets per
    /// segment between the first and the last node. The bucket needs no
    /// `ln z`, so it is found while `ln z` is computed (a shorter dependent
    /// chain in every Runge-Kutta stage; issue 9).
    bucket_segment: Vec<usize>,
    bits_z0: u64,
    bucket_shift: u32,
}

/// Buckets of the segment lookup of [`ModifiedWind`] per segment, on average
/// (log-spaced nodes have equal segments in `xi`; a bucket of bits spans
/// from half to twice its average in `xi` within an octave: one or two
/// steps of the walk).
const BUCKETS_PER_SEGMENT: usize = 4;

/// `int_{xi_a}^{xi_b} sqrt(max(s2, 0)) dxi` for `s2` linear in `xi` from `s2a` to `s2b`.
fn segment_integral(dxi: f64, s2a: f64, s2b: f64) -> f64 {
    if s2a >= 0.0 && s2b >= 0.0 {
        let (a, b) = (s2a.sqrt(), s2b.sqrt());
        if a + b == 0.0 {
            0.0
        } else {
            2.0 * dxi / 3.0 * (s2a + a * b + s2b) / (a + b)
        }
    } else if s2a <= 0.0 && s2b <= 0.0 {
        0.0
    } else if s2a > 0.0 {
        // positive from xi_a to the zero crossing at fraction f
        let f = s2a / (s2a - s2b);
        2.0 / 3.0 * f * dxi * s2a.sqrt()
    } else {
        let f = s2a / (s2a - s2b);
        2.0 / 3.0 * (1.0 - f) * dxi * s2b.sqrt()
    }
}

impl ModifiedWind {
    /// Build from `tau_g` \[Pa\] at `heights` \[m\] (strictly increasing, `>= 0`),
    /// for friction velocity `u_star` \[m/s\], von Kármán `kappa`, roughness
    /// `z0` \[m\] and fluid density `rho_f` \[kg/m^3\].
    pub fn new(
        u_star: f64,
        kappa: f64,
        z0: f64,
        fluid_density: f64,
        heights: &[f64],
        tau_g: &[f64],
    ) -> Result<Self, TrajectoryError> {
        check_non_negative("u_star", u_star)?;
        check_positive("kappa", kappa)?;
        check_positive("z0", z0)?;
        check_positive("fluid_density", fluid_density)?;
        if heights.is_empty() || heights.len() != tau_g.len() {
            return Err(TrajectoryError::invalid(
                "tau_g",
                format!("{} values at {} heights", tau_g.len(), heights.len()),
                "one value per height, at least one",
            ));
        }
        for (j, (&z, &t)) in heights.iter().zip(tau_g).enumerate() {
            check_non_negative(&format!("heights[{j}]"), z)?;
            if j > 0 && z <= heights[j - 1] {
                return Err(TrajectoryError::invalid(
                    &format!("heights[{j}]"),
                    z,
                    "strictly increasing",
                ));
            }
            crate::error::check_finite(&format!("tau_g[{j}]"), t)?;
        }
        // tau_g at z0: linear in z between the bracketing nodes, end values outside.
        let first_above = heights.partition_point(|&z| z <= z0);
        let tau0 = if first_above == 0 {
            tau_g[0]
        } else if first_above == heights.len() {
            tau_g[heights.len() - 1]
        } else {
            let (za, zb) = (heights[first_above - 1], heights[first_above]);
            let f = (z0 - za) / (zb - za);
            tau_g[first_above - 1] + f * (tau_g[first_above] - tau_g[first_above - 1])
        };
        let s2_of = |tau: f64| u_star * u_star - tau / fluid_density;
        let mut xi = vec![z0.ln()];
        let mut s2 = vec![s2_of(tau0)];
        for j in first_above..heights.len() {
            xi.push(heights[j].ln());
            s2.push(s2_of(tau_g[j]));
        }
        let mut u = vec![0.0];
        for k in 1..xi.len() {
            let du = segment_integral(xi[k] - xi[k - 1], s2[k - 1], s2[k]) / kappa;
            u.push(u[k - 1] + du);
        }
        let n = xi.len();
        let slope: Vec<f64> = (0..n)
            .map(|k| {
                if k + 1 < n {
                    (s2[k + 1] - s2[k]) / (xi[k + 1] - xi[k])
                } else {
                    0.0
                }
            })
            .collect();
        let root = s2.iter().map(|v| v.max(0.0).sqrt()).collect();
        // buckets of 2^shift bit patterns from z0 to the last node
        let bits_z0 = z0.to_bits();
        let z_last = if n > 1 {
            heights[heights.len() - 1]
        } else {
            z0
        };
        let span_bits = z_last.to_bits() - bits_z0;
        let target = (BUCKETS_PER_SEGMENT * (n - 1)).max(1) as u64;
        let mut bucket_shift = 0;
        while (span_bits >> bucket_shift) >= target {
            bucket_shift += 1;
        }
        let bucket_segment = (0..=(span_bits >> bucket_shift))
            .map(|b| {
                let lower = f64::from_bits(bits_z0 + (b << bucket_shift)).ln();
                xi.partition_point(|&x| x <= lower).saturating_sub(1)
            })
            .collect();
        Ok(Self {
            u_star,
            kappa,
            z0,
            xi,
            s2,
            u,
            slope,
            root,
            inv_kappa: 1.0 / kappa,
            bucket_segment,
            bits_z0,
            bucket_shift,
        })
    }

    /// The segment `k` with `xi_k <= xi < xi_{k+1}` for `xi = ln z` (the
    /// last node's index at or beyond it, 0 at or below the first): the
    /// index `partition_point(x <= xi) - 1` of a binary search, from the
    /// bucket of `z`'s bits and a walk of a step or two in `xi`. The walk
    /// alone decides, so the result depends on `xi` only (`z` only guides
    /// where it starts; tested against the search with wrong `z` too).
    #[inline]
    fn segment(&self, z: f64, xi: f64) -> usize {
        let x = &self.xi;
        let n = x.len();
        let b = (z.to_bits().saturating_sub(self.bits_z0) >> self.bucket_shift) as usize;
        let mut k = self.bucket_segment[b.min(self.bucket_segment.len() - 1)];
        if xi >= x[n - 1] {
            return n - 1;
        }
        if xi <= x[0] {
            return 0;
        }
        while k + 1 < n && x[k + 1] <= xi {
            k += 1;
        }
        while k > 0 && x[k] > xi {
            k -= 1;
        }
        k
    }

    /// Friction velocity `u*` \[m/s\] far above the grains (where `tau_g = 0`).
    pub fn u_star(&self) -> f64 {
        self.u_star
    }

    /// Roughness length `z0` \[m\].
    pub fn z0(&self) -> f64 {
        self.z0
    }

    /// Index of the segment holding `xi = ln z` and `tau_f/rho_f` there (unclamped).
    #[inline]
    fn locate(&self, z: f64, xi: f64) -> (usize, f64) {
        let k = self.segment(z, xi);
        // constant beyond the last node (slope 0 there)
        (k, self.s2[k] + (xi - self.xi[k]) * self.slope[k])
    }

    /// Fluid shear stress over density, `tau_f(z)/rho_f` \[m^2/s^2\], clamped at 0.
    pub fn fluid_stress_over_density(&self, z: f64) -> f64 {
        let z = z.max(self.z0);
        self.locate(z, z.ln()).1.max(0.0)
    }
}

impl WindProfile for ModifiedWind {
    #[inline]
    fn speed(&self, z: f64) -> f64 {
        if z <= self.z0 {
            return 0.0;
        }
        let xi = z.ln();
        let (k, s2) = self.locate(z, xi);
        let (s2a, a, dxi) = (self.s2[k], self.root[k], xi - self.xi[k]);
        let integral = if s2a >= 0.0 && s2 >= 0.0 {
            // segment_integral's first case, with the precomputed sqrt(s2a)
            let b = s2.sqrt();
            if a + b == 0.0 {
                0.0
            } else {
                2.0 * dxi / 3.0 * (s2a + a * b + s2) / (a + b)
            }
        } else {
            segment_integral(dxi, s2a, s2)
        };
        self.u[k] + integral * self.inv_kappa
    }

    fn friction_velocity(&self, z: f64) -> Option<f64> {
        Some(self.fluid_stress_over_density(z).sqrt())
    }
    fn kink_height(&self) -> Option<f64> {
        Some(self.z0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const U: f64 = 0.4;
    const K: f64 = 0.4;
    const Z0: f64 = 2.5e-4 / 30.0;
    const RHO: f64 = 1.225;

    #[test]
    fn zero_grain_stress_is_the_log_law() {
        let h: Vec<f64> = (0..40)
            .map(|i| if i == 0 { 0.0 } else { 1e-6 * 1.4f64.powi(i) })
            .collect();
        let w = ModifiedWind::new(U, K, Z0, RHO, &h, &vec![0.0; h.len()]).unwrap();
        let l = LogLaw::new(U, K, Z0).unwrap();
        for i in 0..400 {
            let z = 1e-7 * 1.05f64.powi(i);
            let (a, b) = (w.speed(z), l.speed(z));
            assert!(
                (a - b).abs() <= 1e-13 * b.abs().max(1.0),
                "z = {z}: {a} vs {b}"
            );
        }
        assert_eq!(w.speed(Z0 * 0.5), 0.0);
    }

    #[test]
    fn step_in_grain_stress_matches_hand_integral() {
        // tau_g = T below z_s, 0 above (a step, with a ramp of relative width 1e-12):
        // u = (s_T/kappa) ln(z/z0) for z0 < z < z_s,
        // u = (s_T/kappa) ln(z_s/z0) + (u*/kappa) ln(z/z_s) above, s_T = sqrt(u*^2 - T/rho_f).
        let t = 0.6 * RHO * U * U;
        let zs = 1e-3;
        let h = [0.0, zs, zs * (1.0 + 1e-12), 1.0];
        let w = ModifiedWind::new(U, K, Z0, RHO, &h, &[t, t, 0.0, 0.0]).unwrap();
        let st = (U * U - t / RHO).sqrt();
        for &z in &[2e-5, 1e-4, 5e-4, 9.99e-4, 1.01e-3, 1e-2, 0.3, 2.0] {
            let hand = if z < zs {
                st / K * (z / Z0).ln()
            } else {
                st / K * (zs / Z0).ln() + U / K * (z / zs).ln()
            };
            assert!(
                (w.speed(z) / hand - 1.0).abs() < 1e-11,
                "z = {z}: {} vs {hand}",
                w.speed(z)
            );
        }
        // A grain-borne stress above rho_f u*^2 stops the wind (tau_f clamped at 0).
        let w = ModifiedWind::new(U, K, Z0, RHO, &h, &[2.0 * t, 2.0 * t, 0.0, 0.0]).unwrap();
        assert_eq!(w.speed(5e-4), 0.0);
        assert!((w.speed(0.1) - U / K * (0.1f64 / zs).ln()).abs() < 1e-11);
    }

    #[test]
    fn ramp_matches_numerical_quadrature() {
        // tau_g linear in ln z from T at 1e-4 to 0 at 1e-1; compare with composite Simpson in ln z.
        let t = 0.9 * RHO * U * U;
        let h = [1e-4, 1e-1];
        let w = ModifiedWind::new(U, K, Z0, RHO, &h, &[t, 0.0]).unwrap();
        let tau = |xi: f64| {
            let f = ((xi - 1e-4f64.ln()) / (1e-1f64.ln() - 1e-4f64.ln())).clamp(0.0, 1.0);
            t * (1.0 - f)
        };
        let integrand = |xi: f64| ((U * U - tau(xi) / RHO).max(0.0)).sqrt() / K;
        let z: f64 = 0.05;
        let (a, b, n) = (Z0.ln(), z.ln(), 20_000);
        let dx = (b - a) / n as f64;
        let mut s = integrand(a) + integrand(b);
        for i in 1..n {
            s += integrand(a + i as f64 * dx) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        let simpson = s * dx / 3.0;
        assert!(
            (w.speed(z) / simpson - 1.0).abs() < 1e-9,
            "{} vs {simpson}",
            w.speed(z)
        );
        // monotone
        let mut last = 0.0;
        for i in 0..300 {
            let v = w.speed(1e-6 * 1.05f64.powi(i));
            assert!(v >= last);
            last = v;
        }
    }

    /// The bucket lookup finds the segment a binary search finds, on
    /// log-spaced nodes (the profile grid), on irregular ones, at the nodes
    /// themselves and beyond both ends.
    #[test]
    fn segment_lookup_is_the_binary_search() {
        let log: Vec<f64> = (0..61)
            .map(|i| if i == 0 { 0.0 } else { 1e-5 * 1.2f64.powi(i) })
            .collect();
        let irregular = [0.0, 2e-5, 2.1e-5, 3e-4, 0.2, 0.21, 5.0];
        for h in [&log[..], &irregular[..]] {
            let w = ModifiedWind::new(U, K, Z0, RHO, h, &vec![0.01; h.len()]).unwrap();
            let mut probes: Vec<f64> = w.xi.clone();
            for i in 0..5000 {
                probes.push(Z0.ln() - 1.0 + 16.0 * i as f64 / 5000.0);
            }
            for x in w.xi.iter() {
                probes.push(x.next_up());
                probes.push(x.next_down());
            }
            for xi in probes {
                let search = w.xi.partition_point(|&x| x <= xi).saturating_sub(1);
                // the height itself, and hints far off it: the walk decides
                for z in [xi.exp(), 0.5 * xi.exp(), 3.0 * xi.exp(), 0.0, 1e300] {
                    assert_eq!(w.segment(z, xi), search, "xi = {xi}, z = {z:e}");
                }
            }
        }
    }

    #[test]
    fn bad_input_is_named() {
        let e = LogLaw::new(-0.1, K, Z0).unwrap_err();
        assert!(e.to_string().contains("u_star"), "{e}");
        let e = ModifiedWind::new(U, K, Z0, RHO, &[1.0, 0.5], &[0.0, 0.0]).unwrap_err();
        assert!(e.to_string().contains("heights[1]"), "{e}");
    }
}

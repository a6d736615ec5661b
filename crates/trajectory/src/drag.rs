//! Drag laws `C_D(Re)` of a grain in a fluid, behind one trait.
//!
//! The drag force on a grain of diameter `D` moving at `v` through fluid of
//! velocity `u` is `F = (pi/8) rho_f D^2 C_D(Re) |u - v| (u - v)` with the
//! particle Reynolds number `Re = |u - v| D / nu` (docs/model.md §2.2). Each law is a
//! plain function of `Re` below; [`Drag`] selects one from the config.

use serde::{Deserialize, Serialize};

use aeolian_core::Physics;

/// Cheng (1997)'s fitted Stokes-regime constant, `32` in `(32/Re)^(2/3)`.
pub const CHENG_STOKES_CONSTANT: f64 = 32.0;
/// Cheng (1997)'s high-Re drag coefficient of natural sand, `1` (the `+ 1`).
pub const CHENG_NEWTON_COEFFICIENT: f64 = 1.0;
/// Stokes (1851) constant: `C_D = 24/Re` for a sphere at `Re << 1`.
pub const STOKES_CONSTANT: f64 = 24.0;
/// High-Re drag coefficient of natural sand grains in the
/// `(sqrt(C_inf) + sqrt(24/Re))^2` law, `C_inf = 0.5` (Jimenez & Madsen 2003;
/// Durán, Claudin & Andreotti 2011).
pub const NATURAL_SAND_C_INF: f64 = 0.5;
/// Schiller & Naumann (1933) correction coefficient `0.15`.
pub const SCHILLER_NAUMANN_A: f64 = 0.15;
/// Schiller & Naumann (1933) exponent `0.687`.
pub const SCHILLER_NAUMANN_B: f64 = 0.687;
/// Reynolds number above which Schiller & Naumann's law is replaced by the
/// Newton-regime value (Clift, Grace & Weber 1978, table 5.2).
pub const SCHILLER_NAUMANN_RE_MAX: f64 = 1000.0;
/// Newton-regime sphere drag coefficient `0.44` used above `Re = 1000`.
pub const NEWTON_SPHERE_DRAG: f64 = 0.44;

/// A drag law: the drag coefficient as a function of the particle Reynolds number.
pub trait DragLaw: Sync {
    /// `C_D(Re)` \[-\] for `Re > 0`.
    fn coefficient(&self, re: f64) -> f64;
}

/// Constant drag coefficient `C_D = c` (the seed paper uses `c = 0.4`).
pub fn constant_drag(c: f64, _re: f64) -> f64 {
    c
}

/// Cheng (1997), natural sand: `C_D = ((32/Re)^(2/3) + 1)^(3/2)` \[-\].
///
/// N.-S. Cheng, "Simplified settling velocity formula for sediment particle",
/// J. Hydraul. Eng. 123(2), 149-152 (1997). Tends to `32/Re` at small `Re`
/// and to 1 at large `Re`. The default law.
pub fn cheng_1997(re: f64) -> f64 {
    // (32/Re)^(2/3) as exp((2/3) ln(32/Re)): the platform's exp and ln are
    // several times faster than the software cbrt linked here (within a few ulp).
    let a = ((CHENG_STOKES_CONSTANT / re).ln() * (2.0 / 3.0)).exp();
    let b = a + CHENG_NEWTON_COEFFICIENT;
    b * b.sqrt()
}

/// Natural-sand law `C_D = (sqrt(0.5) + sqrt(24/Re))^2` \[-\].
///
/// The form of Jimenez & Madsen (2003), "A simple formula to estimate settling
/// velocity of natural sediments", J. Waterway Port Coastal Ocean Eng. 129(2),
/// 70-78, with `C_inf = 0.5`, as used in DEM-fluid saltation models (Durán,
/// Claudin & Andreotti 2011, Aeolian Research 3, 243-270; Kok & Renno 2009).
pub fn jimenez_madsen_2003(re: f64) -> f64 {
    let s = NATURAL_SAND_C_INF.sqrt() + (STOKES_CONSTANT / re).sqrt();
    s * s
}

/// Standard sphere, Schiller & Naumann (1933):
/// `C_D = (24/Re)(1 + 0.15 Re^0.687)` for `Re <= 1000`, `0.44` above \[-\].
///
/// L. Schiller & A. Naumann, Z. Ver. Dtsch. Ing. 77, 318-320 (1933); the
/// Newton-regime continuation as in Clift, Grace & Weber, "Bubbles, drops and
/// particles" (1978). (The two branches meet within 2% at `Re = 1000`.)
pub fn schiller_naumann_1933(re: f64) -> f64 {
    if re <= SCHILLER_NAUMANN_RE_MAX {
        STOKES_CONSTANT / re * (1.0 + SCHILLER_NAUMANN_A * re.powf(SCHILLER_NAUMANN_B))
    } else {
        NEWTON_SPHERE_DRAG
    }
}

/// Stokes (1851) creeping flow: `C_D = 24/Re` \[-\], i.e. the linear drag
/// `F = 3 pi rho_f nu D (u - v)`. Valid for `Re << 1`; used for the
/// closed-form linear-drag test.
pub fn stokes_1851(re: f64) -> f64 {
    STOKES_CONSTANT / re
}

/// The drag law named in the config (`trajectory.drag_law`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum DragLawKind {
    /// [`constant_drag`] with `trajectory.drag_coefficient`.
    Constant,
    /// [`cheng_1997`] (default).
    #[default]
    #[serde(rename = "cheng1997")]
    Cheng1997,
    /// [`jimenez_madsen_2003`].
    #[serde(rename = "jimenez_madsen2003")]
    JimenezMadsen2003,
    /// [`schiller_naumann_1933`].
    #[serde(rename = "schiller_naumann1933")]
    SchillerNaumann1933,
    /// [`stokes_1851`].
    Stokes,
}

/// A resolved drag law (the kind plus the constant's value).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Drag {
    Constant(f64),
    Cheng1997,
    JimenezMadsen2003,
    SchillerNaumann1933,
    Stokes,
}

impl Drag {
    /// The law of `kind`; `constant` is the value used by [`DragLawKind::Constant`].
    pub fn new(kind: DragLawKind, constant: f64) -> Self {
        match kind {
            DragLawKind::Constant => Drag::Constant(constant),
            DragLawKind::Cheng1997 => Drag::Cheng1997,
            DragLawKind::JimenezMadsen2003 => Drag::JimenezMadsen2003,
            DragLawKind::SchillerNaumann1933 => Drag::SchillerNaumann1933,
            DragLawKind::Stokes => Drag::Stokes,
        }
    }
}

impl DragLaw for Drag {
    #[inline]
    fn coefficient(&self, re: f64) -> f64 {
        match *self {
            Drag::Constant(c) => constant_drag(c, re),
            Drag::Cheng1997 => cheng_1997(re),
            Drag::JimenezMadsen2003 => jimenez_madsen_2003(re),
            Drag::SchillerNaumann1933 => schiller_naumann_1933(re),
            Drag::Stokes => stokes_1851(re),
        }
    }
}

/// Drag force per unit grain mass \[m/s^2\] for the relative velocity `w = u - v` \[m/s\]:
/// `F/m = (pi/8) rho_f D^2 C_D(Re) |w| w / m = (3/4) (rho_f/rho_p) C_D(Re) |w| w / D`,
/// `Re = |w| D / nu`. Zero for `w = 0`.
#[inline]
pub fn drag_per_mass(physics: &Physics, law: &Drag, w: [f64; 2]) -> [f64; 2] {
    GrainDrag::new(physics, *law).per_mass(w)
}

/// The drag of one grain size in one fluid, with the constants of
/// [`drag_per_mass`] precomputed (the integrator's inner loop).
///
/// For [`Drag::Cheng1997`] the product `C_D(Re) |w|` that the force needs is
/// evaluated in the rearranged closed form
/// `C_D |w| = ((32/Re)^(2/3) + 1)^(3/2) |w| = (K + |w|^(2/3))^(3/2)`
/// (the `1` is [`CHENG_NEWTON_COEFFICIENT`]),
/// `K = (32 nu / D)^(2/3)` (the same law: multiply the bracket by
/// `|w|^(2/3)` and the power by `|w|^-1`), with `|w|^(2/3) = (|w|^2)^(1/3)`:
/// one `exp`/`ln` pair and one square root per evaluation instead of two
/// square roots, a division and the `exp`/`ln` pair of `(32/Re)^(2/3)`,
/// a shorter chain of dependent operations in every Runge-Kutta stage
/// (issue 9; agrees with [`cheng_1997`] to rounding, tested).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GrainDrag {
    law: Drag,
    /// `(3/4) rho_f / (rho_p D)` \[1/m\].
    k: f64,
    /// `D / nu` \[s/m\].
    re_per_speed: f64,
    /// `K = (32 nu / D)^(2/3)` \[m^(2/3) s^(-2/3)\] of the rearranged Cheng law.
    cheng_k: f64,
}

impl GrainDrag {
    pub fn new(physics: &Physics, law: Drag) -> Self {
        let re_per_speed = physics.diameter / physics.viscosity;
        Self {
            law,
            k: DRAG_PREFACTOR * physics.fluid_density / (physics.grain_density * physics.diameter),
            re_per_speed,
            cheng_k: (CHENG_STOKES_CONSTANT / re_per_speed).powf(2.0 / 3.0),
        }
    }

    /// [`drag_per_mass`] \[m/s^2\] for `w = u - v` \[m/s\].
    #[inline]
    pub fn per_mass(&self, w: [f64; 2]) -> [f64; 2] {
        let s = w[0] * w[0] + w[1] * w[1];
        if s == 0.0 {
            return [0.0, 0.0];
        }
        let cd_speed = if let Drag::Cheng1997 = self.law {
            // (K + C |w|^(2/3))^(3/2), C = CHENG_NEWTON_COEFFICIENT
            let b = self.cheng_k + CHENG_NEWTON_COEFFICIENT * (s.ln() * (1.0 / 3.0)).exp();
            b * b.sqrt()
        } else {
            let speed = s.sqrt();
            self.law.coefficient(speed * self.re_per_speed) * speed
        };
        let c = self.k * cd_speed;
        [c * w[0], c * w[1]]
    }
}

/// `(pi/8) D^2 / m = (pi/8) D^2 / (rho_p pi D^3 / 6) = 3 / (4 rho_p D)`: the `3/4`.
pub const DRAG_PREFACTOR: f64 = 0.75;

/// Terminal settling speed \[m/s\] in still fluid: the root `w > 0` of the
/// drag-weight balance `(pi/8) rho_f D^2 C_D(w D / nu) w^2 = m g'`, found by
/// bisection to machine precision (the balance is monotone in `w` for every
/// law here).
pub fn terminal_velocity(physics: &Physics, law: &Drag) -> f64 {
    let g = physics.reduced_gravity();
    let residual = |w: f64| drag_per_mass(physics, law, [0.0, w])[1] - g;
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    while residual(hi) < 0.0 {
        lo = hi;
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if residual(mid) < 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn laws_have_their_limits() {
        // Cheng -> 32/Re at small Re, -> 1 at large Re.
        assert!((cheng_1997(1e-6) * 1e-6 / 32.0 - 1.0).abs() < 1e-3);
        assert!((cheng_1997(1e12) - 1.0).abs() < 1e-6);
        // Natural-sand law -> 24/Re and -> 0.5.
        assert!((jimenez_madsen_2003(1e-8) * 1e-8 / 24.0 - 1.0).abs() < 1e-3);
        assert!((jimenez_madsen_2003(1e14) - 0.5).abs() < 1e-6);
        // Schiller-Naumann: value at Re = 100 by hand, 24/100 (1 + 0.15 100^0.687) = 1.0917...
        assert!(
            (schiller_naumann_1933(100.0) - 0.24 * (1.0 + 0.15 * 100f64.powf(0.687))).abs() < 1e-14
        );
        assert!((schiller_naumann_1933(100.0) - 1.0917).abs() < 1e-3);
        assert_eq!(schiller_naumann_1933(2000.0), 0.44);
        assert_eq!(stokes_1851(2.0), 12.0);
        assert_eq!(Drag::new(DragLawKind::Constant, 0.4).coefficient(7.0), 0.4);
        for re in [1e-3, 0.7, 13.0, 450.0, 1e5] {
            let direct = ((32.0f64 / re).powf(2.0 / 3.0) + 1.0).powf(1.5);
            assert!((cheng_1997(re) / direct - 1.0).abs() < 1e-14, "{re}");
        }
        // Cheng at Re = 10 by hand: (3.2^(2/3) + 1)^1.5 = 5.648122098061164
        assert!(
            (cheng_1997(10.0) - 5.648122098061164).abs() < 1e-12,
            "{}",
            cheng_1997(10.0)
        );
    }

    /// The rearranged Cheng law of [`GrainDrag::per_mass`] is the law:
    /// against `(3/4)(rho_f/rho_p) C_D(Re) |w| w / D` from [`cheng_1997`],
    /// for relative speeds from creeping flow to far beyond saltation, in
    /// both components and every direction.
    #[test]
    fn rearranged_cheng_drag_is_cheng_drag() {
        let p = Physics::default();
        let g = GrainDrag::new(&p, Drag::Cheng1997);
        let k = DRAG_PREFACTOR * p.fluid_density / (p.grain_density * p.diameter);
        let mut worst: f64 = 0.0;
        for i in 0..=2000 {
            let speed = 10f64.powf(-9.0 + 12.0 * i as f64 / 2000.0);
            let dir = 0.37 * i as f64;
            let w = [speed * dir.cos(), speed * dir.sin()];
            let re = speed * p.diameter / p.viscosity;
            let direct = k * cheng_1997(re) * speed;
            let a = g.per_mass(w);
            for j in 0..2 {
                if w[j].abs() > 1e-3 * speed {
                    worst = worst.max((a[j] / (direct * w[j]) - 1.0).abs());
                }
            }
        }
        assert!(worst < 1e-13, "{worst:e}");
        assert_eq!(g.per_mass([0.0, 0.0]), [0.0, 0.0]);
    }

    /// The root against the closed forms where they exist (not against the
    /// balance it was solved from): constant `C_D`, `w = sqrt(4 rho_p D g' /
    /// (3 rho_f C_D))`, and Stokes, `w = g' D^2 rho_p / (18 rho_f nu)`; and
    /// the Stokes limit of the Reynolds-dependent laws for a tiny grain.
    #[test]
    fn terminal_velocity_matches_the_closed_forms() {
        let p = Physics::default();
        for cd in [0.4, 1.0, 2.5] {
            let w = terminal_velocity(&p, &Drag::Constant(cd));
            let exact = (4.0 * p.grain_density * p.diameter * p.reduced_gravity()
                / (3.0 * p.fluid_density * cd))
                .sqrt();
            assert!((w / exact - 1.0).abs() < 1e-12, "C_D {cd}: {w} vs {exact}");
        }
        // 250 um quartz with C_D = 0.4 settles at 4.2 m/s (by hand)
        assert!((terminal_velocity(&p, &Drag::Constant(0.4)) - 4.2).abs() < 0.05);
        let stokes = |p: &Physics| {
            p.reduced_gravity() * p.diameter.powi(2) * p.grain_density
                / (18.0 * p.fluid_density * p.viscosity)
        };
        let w = terminal_velocity(&p, &Drag::Stokes);
        assert!((w / stokes(&p) - 1.0).abs() < 1e-12);
        // a 5 um grain settles at Re ~ 1e-3, where Schiller-Naumann tends to
        // Stokes' C_D = 24/Re and Cheng to its 32/Re (so w -> 24/32 of
        // Stokes'), within their O(Re^(2/3)) corrections
        let tiny = Physics {
            diameter: 5e-6,
            ..p
        };
        for (law, limit) in [
            (Drag::SchillerNaumann1933, 1.0),
            (Drag::Cheng1997, 24.0 / 32.0),
        ] {
            let w = terminal_velocity(&tiny, &law);
            assert!(
                (w / (limit * stokes(&tiny)) - 1.0).abs() < 0.02,
                "{law:?}: {w}"
            );
        }
    }
}

//! Fluid forces on grains (docs/model.md §1.6; seed paper eq. 2-3).
//!
//! * Grains in contact with others (the bed, and grains rolling on it) feel
//!   the seed paper's drag along +x and lift along +z, evaluated with the
//!   wind speed one diameter above the bed, `A_r u*`, and reduced by the
//!   shielding factors of [`crate::shielding`]:
//!   `F_D = (pi/8) rho_f D^2 C_D eps_D (A_r u*)^2`,
//!   `F_L = (pi/8) rho_f D^2 C_L eps_L (A_r u*)^2`.
//! * Grains without contact (the impactor before it lands, ejecta in flight)
//!   feel drag from their velocity relative to the log-law wind,
//!   `F = (pi/8) rho_f D^2 C_D |u - v| (u - v)`,
//!   `u(h) = (u*/kappa) ln(h / z0)` for `h > z0`, 0 below, with `h` the
//!   height of the grain's centre above the bed surface.
//!
//! In units of the buoyant weight `m g'` the bed force is
//! `F_D / (m g') = (3/4) C_D eps_D A_r^2 tau*`: the Shields number alone sets
//! it (seed eq. 3).

use std::f64::consts::PI;

/// The wind acting on a DEM run, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wind {
    /// Friction velocity `u*` \[m/s\].
    pub u_star: f64,
    /// Von Kármán constant \[-\].
    pub kappa: f64,
    /// Roughness length `z0` \[m\].
    pub z0: f64,
    /// Height of the zero plane (the bed surface) \[m\].
    pub surface: f64,
    /// Fluid density \[kg/m^3\].
    pub rho_f: f64,
    /// Drag coefficient \[-\].
    pub cd: f64,
    /// Lift to drag ratio `C_L / C_D` \[-\].
    pub lift_ratio: f64,
    /// `A_r`: wind speed one diameter above the bed in units of `u*` \[-\].
    pub reference_speed: f64,
}

impl Wind {
    /// Log-law wind speed \[m/s\] at height `z` \[m\] (absolute), zero below `surface + z0`.
    #[inline]
    pub fn speed_at(&self, z: f64) -> f64 {
        let h = z - self.surface;
        if h > self.z0 {
            self.u_star / self.kappa * (h / self.z0).ln()
        } else {
            0.0
        }
    }

    /// Unshielded bed drag magnitude \[N\] on a grain of diameter `d` \[m\]:
    /// `(pi/8) rho_f d^2 C_D (A_r u*)^2`.
    #[inline]
    pub fn bed_drag(&self, d: f64) -> f64 {
        PI / 8.0 * self.rho_f * d * d * self.cd * (self.reference_speed * self.u_star).powi(2)
    }

    /// Quadratic drag coefficient `(pi/8) rho_f d^2 C_D` \[kg/m\] of a grain in
    /// flight: the force is this times `|u - v| (u - v)`.
    #[inline]
    pub fn flight_drag_coefficient(&self, d: f64) -> f64 {
        PI / 8.0 * self.rho_f * d * d * self.cd
    }
}

/// Ratio of the unshielded bed drag to the buoyant weight of the grain:
/// `F_D / (m g') = (3/4) C_D A_r^2 tau*` (seed eq. 3).
pub fn bed_drag_to_weight(cd: f64, reference_speed: f64, shields: f64) -> f64 {
    0.75 * cd * reference_speed * reference_speed * shields
}

#[cfg(test)]
mod tests {
    use super::*;
    use aeolian_core::Physics;

    #[test]
    fn bed_force_over_weight_is_set_by_shields_alone() {
        for (p, tau) in [
            (Physics::default(), 0.03),
            (
                Physics {
                    fluid_density: 1000.0,
                    ..Physics::default()
                },
                0.05,
            ),
        ] {
            let u = p.u_star_of_shields(tau);
            let w = Wind {
                u_star: u,
                kappa: 0.4,
                z0: p.diameter / 30.0,
                surface: 0.0,
                rho_f: p.fluid_density,
                cd: 0.4,
                lift_ratio: 0.85,
                reference_speed: 8.5,
            };
            let ratio = w.bed_drag(p.diameter) / (p.grain_mass() * p.reduced_gravity());
            assert!(
                (ratio - bed_drag_to_weight(0.4, 8.5, tau)).abs() < 1e-12 * ratio,
                "{ratio}"
            );
        }
    }

    #[test]
    fn log_law_is_a_r_one_diameter_up() {
        let d = 2.5e-4;
        let w = Wind {
            u_star: 0.3,
            kappa: 0.4,
            z0: d / 30.0,
            surface: 1.0,
            rho_f: 1.2,
            cd: 0.4,
            lift_ratio: 0.85,
            reference_speed: 8.5,
        };
        assert!((w.speed_at(1.0 + d) / 0.3 - 30f64.ln() / 0.4).abs() < 1e-12);
        assert!((30f64.ln() / 0.4 - 8.5).abs() < 0.01);
        assert_eq!(w.speed_at(1.0), 0.0);
    }
}

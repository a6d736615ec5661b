//! Classical saltation transport laws `Q(u*)` \[kg m^-1 s^-1\], for comparison
//! with the coupled model on one plot (docs/model.md §3.6).
//!
//! `rho_f` is the fluid density, `g` gravity, `D` the grain diameter,
//! `u*t` a threshold friction velocity (the impact threshold, in the modern
//! reading of these laws) and `D_ref = 250 um`. Laws with a threshold give
//! `Q = 0` for `u* <= u*t`. Coefficients are the ones collected in the review
//! of Kok, Parteli, Michaels & Karam (2012), Rep. Prog. Phys. 75, 106901.

use aeolian_core::Physics;
use serde::Serialize;

/// Reference grain diameter of Bagnold's and Lettau & Lettau's laws, 250 um.
pub const REFERENCE_DIAMETER: f64 = 250e-6;
/// Bagnold (1941) coefficient for naturally graded sand, `C_B = 1.8`
/// (1.5 for nearly uniform sand, 2.8 for poorly sorted sand).
pub const BAGNOLD_COEFFICIENT: f64 = 1.8;
/// Kawamura (1951) coefficient, `C_K = 2.78`.
pub const KAWAMURA_COEFFICIENT: f64 = 2.78;
/// Lettau & Lettau (1978) coefficient, `C_L = 6.7`.
pub const LETTAU_COEFFICIENT: f64 = 6.7;
/// Owen (1964) constant term of the saltation-layer coefficient, `0.25`.
pub const OWEN_CONSTANT: f64 = 0.25;
/// Coefficient of the Duran et al. (2011) / Kok et al. (2012) law, `C_DK = 5`.
pub const DURAN_KOK_COEFFICIENT: f64 = 5.0;

/// `rho_f / g` \[kg s^2 m^-4\].
fn rho_over_g(p: &Physics) -> f64 {
    p.fluid_density / p.gravity
}

/// Bagnold (1941), *The Physics of Blown Sand and Desert Dunes*:
/// `Q = C_B sqrt(D / D_ref) (rho_f / g) u*^3` (no threshold).
pub fn bagnold_1941(p: &Physics, u_star: f64) -> f64 {
    BAGNOLD_COEFFICIENT * (p.diameter / REFERENCE_DIAMETER).sqrt() * rho_over_g(p) * u_star.powi(3)
}

/// Kawamura (1951), Rep. Inst. Sci. Tech. Univ. Tokyo 5, 95:
/// `Q = C_K (rho_f / g) (u* - u*t) (u* + u*t)^2`.
pub fn kawamura_1951(p: &Physics, u_star: f64, u_star_t: f64) -> f64 {
    if u_star <= u_star_t {
        return 0.0;
    }
    KAWAMURA_COEFFICIENT * rho_over_g(p) * (u_star - u_star_t) * (u_star + u_star_t).powi(2)
}

/// Owen (1964), J. Fluid Mech. 20, 225:
/// `Q = (rho_f / g) u*^3 (0.25 + w_s / (3 u*)) (1 - u*t^2 / u*^2)`,
/// with `w_s` \[m/s\] the grains' terminal settling velocity.
pub fn owen_1964(p: &Physics, u_star: f64, u_star_t: f64, settling_velocity: f64) -> f64 {
    if u_star <= u_star_t {
        return 0.0;
    }
    rho_over_g(p)
        * u_star.powi(3)
        * (OWEN_CONSTANT + settling_velocity / (3.0 * u_star))
        * (1.0 - (u_star_t / u_star).powi(2))
}

/// Lettau & Lettau (1978), in *Exploring the World's Driest Climate*, IES
/// Report 101, Univ. Wisconsin: `Q = C_L sqrt(D / D_ref) (rho_f / g) u*^2 (u* - u*t)`.
pub fn lettau_lettau_1978(p: &Physics, u_star: f64, u_star_t: f64) -> f64 {
    if u_star <= u_star_t {
        return 0.0;
    }
    LETTAU_COEFFICIENT
        * (p.diameter / REFERENCE_DIAMETER).sqrt()
        * rho_over_g(p)
        * u_star
        * u_star
        * (u_star - u_star_t)
}

/// Duran, Claudin & Andreotti (2011), Aeolian Res. 3, 243, in the form of
/// Kok et al. (2012): `Q = C_DK (rho_f / g) u*t (u*^2 - u*t^2)`.
pub fn duran_kok_2012(p: &Physics, u_star: f64, u_star_t: f64) -> f64 {
    if u_star <= u_star_t {
        return 0.0;
    }
    DURAN_KOK_COEFFICIENT * rho_over_g(p) * u_star_t * (u_star * u_star - u_star_t * u_star_t)
}

/// Terminal settling velocity `w_s` \[m/s\] of the grains in still fluid, for
/// Owen's law: the speed at which the drag of the configured drag law
/// (`trajectory.drag_law`) balances the buoyant weight.
pub fn settling_velocity(p: &Physics, cfg: &trajectory::TrajectoryConfig) -> f64 {
    trajectory::terminal_velocity(
        p,
        &trajectory::Drag::new(cfg.drag_law, cfg.drag_coefficient),
    )
}

/// The laws above, by name, for tables and plots.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum TransportLaw {
    Bagnold1941,
    Kawamura1951,
    Owen1964,
    LettauLettau1978,
    DuranKok2012,
}

impl TransportLaw {
    /// Every law, in chronological order.
    pub const ALL: [TransportLaw; 5] = [
        TransportLaw::Bagnold1941,
        TransportLaw::Kawamura1951,
        TransportLaw::Owen1964,
        TransportLaw::LettauLettau1978,
        TransportLaw::DuranKok2012,
    ];

    /// Short label, e.g. for a plot legend.
    pub fn label(self) -> &'static str {
        match self {
            TransportLaw::Bagnold1941 => "Bagnold 1941",
            TransportLaw::Kawamura1951 => "Kawamura 1951",
            TransportLaw::Owen1964 => "Owen 1964",
            TransportLaw::LettauLettau1978 => "Lettau & Lettau 1978",
            TransportLaw::DuranKok2012 => "Duran et al. 2011 / Kok et al. 2012",
        }
    }

    /// The formula, in text.
    pub fn formula(self) -> &'static str {
        match self {
            TransportLaw::Bagnold1941 => "Q = 1.8 sqrt(D/250um) (rho_f/g) u*^3",
            TransportLaw::Kawamura1951 => "Q = 2.78 (rho_f/g) (u* - u*t) (u* + u*t)^2",
            TransportLaw::Owen1964 => "Q = (rho_f/g) u*^3 (0.25 + w_s/(3 u*)) (1 - u*t^2/u*^2)",
            TransportLaw::LettauLettau1978 => "Q = 6.7 sqrt(D/250um) (rho_f/g) u*^2 (u* - u*t)",
            TransportLaw::DuranKok2012 => "Q = 5 (rho_f/g) u*t (u*^2 - u*t^2)",
        }
    }

    /// `Q` \[kg m^-1 s^-1\] at `u_star` \[m/s\] for threshold `u_star_t` \[m/s\]
    /// and settling velocity `settling_velocity` \[m/s\] (Owen only).
    pub fn transport_rate(
        self,
        p: &Physics,
        u_star: f64,
        u_star_t: f64,
        settling_velocity: f64,
    ) -> f64 {
        match self {
            TransportLaw::Bagnold1941 => bagnold_1941(p, u_star),
            TransportLaw::Kawamura1951 => kawamura_1951(p, u_star, u_star_t),
            TransportLaw::Owen1964 => owen_1964(p, u_star, u_star_t, settling_velocity),
            TransportLaw::LettauLettau1978 => lettau_lettau_1978(p, u_star, u_star_t),
            TransportLaw::DuranKok2012 => duran_kok_2012(p, u_star, u_star_t),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_values() {
        let p = Physics::default();
        let rg = 1.225 / 9.81;
        // D = D_ref: Bagnold = 1.8 rho/g u*^3.
        assert!((bagnold_1941(&p, 0.4) - 1.8 * rg * 0.064).abs() < 1e-15);
        assert!((kawamura_1951(&p, 0.4, 0.2) - 2.78 * rg * 0.2 * 0.36).abs() < 1e-15);
        assert!((lettau_lettau_1978(&p, 0.4, 0.2) - 6.7 * rg * 0.16 * 0.2).abs() < 1e-15);
        assert!((duran_kok_2012(&p, 0.4, 0.2) - 5.0 * rg * 0.2 * 0.12).abs() < 1e-15);
        assert!(
            (owen_1964(&p, 0.4, 0.2, 1.5) - rg * 0.064 * (0.25 + 1.5 / 1.2) * 0.75).abs() < 1e-15
        );
        // Q at u* = 0.4 m/s: all of order 0.01-0.04 kg/m/s for 250 um sand.
        for law in TransportLaw::ALL {
            let q = law.transport_rate(&p, 0.4, 0.2, 1.5);
            assert!(q > 0.003 && q < 0.05, "{}: {q}", law.label());
        }
    }

    #[test]
    fn settling_velocity_of_quartz_sand_in_air() {
        // 250 um quartz in air settles at about 1.5-2 m/s with natural-sand drag laws.
        let w = settling_velocity(
            &Physics::default(),
            &trajectory::TrajectoryConfig::default(),
        );
        assert!(w > 1.0 && w < 2.5, "{w}");
    }

    #[test]
    fn zero_at_and_below_threshold() {
        let p = Physics::default();
        for law in TransportLaw::ALL.into_iter().skip(1) {
            assert_eq!(
                law.transport_rate(&p, 0.2, 0.2, 1.0),
                0.0,
                "{}",
                law.label()
            );
            assert_eq!(
                law.transport_rate(&p, 0.1, 0.2, 1.0),
                0.0,
                "{}",
                law.label()
            );
        }
    }
}

//! Physical inputs and the dimensionless groups of docs/model.md §0.
//!
//! All quantities are SI. The splash outcome depends only on the groups
//! computed here (impact speed in units of `sqrt(g D)`, angle, Shields number,
//! density ratio, contact parameters), which is why the splash table is stored
//! in those units.

use serde::{Deserialize, Serialize};

use crate::validate::{self, Valid};

/// Added-mass coefficient of a sphere, `C_M = 1/2` (potential flow; the seed
/// paper's value).
pub const ADDED_MASS_COEFFICIENT: f64 = 0.5;

/// Moment of inertia of a solid sphere in units of `m D^2`: `I = m D^2 / 10`.
pub const SPHERE_INERTIA_FACTOR: f64 = 0.1;

/// Allowed range of `physics.diameter` \[m\]: from the micron-sized dust
/// that Martian dust storms and cometary outflows lift (1-3 um; Lemmon et
/// al. 2004, Science 306, 1753) to pebbles (10 cm), two decades beyond the
/// coarsest grains that wind moves on Earth (megaripple granules of a few
/// mm; Lämmel et al. 2018, Nature Physics 14, 759).
pub const DIAMETER_RANGE: (f64, f64) = (1e-6, 1e-1);
/// Allowed range of `physics.von_karman` \[-\]: a sensitivity range far
/// around the measured values, 0.37-0.42 (Högström 1988, Boundary-Layer
/// Meteorol. 42, 55; Marusic et al. 2013, J. Fluid Mech. 716, R3: 0.39).
pub const VON_KARMAN_RANGE: (f64, f64) = (0.1, 1.0);
/// Allowed range of `physics.fluid_density` \[kg/m^3\]: from the thinnest
/// atmosphere over a sand-covered surface in the planetary literature,
/// Pluto's nitrogen at about 1 Pa and 40 K (`rho_f ~ 8e-5`; Telfer et al. 2018,
/// Science 360, 992), through Mars (`~0.02`), Earth (1.2), Titan (5.4) and
/// Venus (65), to liquids (water 1000, dense brines and oils below 2000).
pub const FLUID_DENSITY_RANGE: (f64, f64) = (1e-5, 2e3);
/// Allowed range of `physics.grain_density` \[kg/m^3\]: from snow and
/// organic sands (ice 917, Titan's organics ~1000; with a margin for porous
/// grains) to the densest placer minerals (native gold 19,300).
pub const GRAIN_DENSITY_RANGE: (f64, f64) = (1e2, 2.5e4);
/// Allowed range of `physics.viscosity` (kinematic) \[m^2/s\]: from dense
/// fluids (Venus' CO2 ~ 5e-7, water 1e-6) to the rarefied gas of Pluto
/// (`mu ~ 4e-6 Pa s` over `rho_f ~ 8e-5`: ~0.05), with a decade's margin each side.
pub const VISCOSITY_RANGE: (f64, f64) = (1e-8, 1.0);
/// Allowed range of `physics.gravity` \[m/s^2\]: from the surface of a comet
/// nucleus (67P: 1e-4 to 2e-4; wind-driven transport there is discussed by
/// Jia et al. 2017, PNAS 114, 2509) with a decade's margin, to beyond
/// Jupiter's 24.8.
pub const GRAVITY_RANGE: (f64, f64) = (1e-5, 1e2);

/// Largest friction velocity `u*` accepted anywhere \[m/s\] (`steady.u_stars`,
/// `aeolian hop --u-star`): two orders of magnitude above terrestrial and
/// Martian dust storms (`u* ~ 1-3 m/s`), beyond which the log-law wind over a
/// grain bed is no longer a model of anything.
pub const U_STAR_MAX: f64 = 100.0;

/// Physical inputs (docs/model.md §0), section `[physics]` of a config.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Physics {
    /// Grain diameter `D` \[m\].
    pub diameter: f64,
    /// Grain density `rho_p` \[kg/m^3\] (quartz 2650).
    pub grain_density: f64,
    /// Fluid density `rho_f` \[kg/m^3\] (air 1.225, water 1000).
    pub fluid_density: f64,
    /// Fluid kinematic viscosity `nu` \[m^2/s\].
    pub viscosity: f64,
    /// Gravitational acceleration `g` \[m/s^2\].
    pub gravity: f64,
    /// Von Kármán constant `kappa` \[-\].
    pub von_karman: f64,
}

impl Default for Physics {
    fn default() -> Self {
        Self {
            diameter: 2.5e-4,
            grain_density: 2650.0,
            fluid_density: 1.225,
            viscosity: 1.5e-5,
            gravity: 9.81,
            von_karman: 0.4,
        }
    }
}

impl Physics {
    /// Check every field; the error names the field (`physics.<name>`).
    pub fn validate(&self) -> Valid {
        let (lo, hi) = DIAMETER_RANGE;
        validate::closed("physics.diameter", self.diameter, lo, hi)?;
        let (lo, hi) = GRAIN_DENSITY_RANGE;
        validate::closed("physics.grain_density", self.grain_density, lo, hi)?;
        let (lo, hi) = FLUID_DENSITY_RANGE;
        validate::closed("physics.fluid_density", self.fluid_density, lo, hi)?;
        if self.grain_density <= self.fluid_density {
            return Err(crate::ConfigError::new(
                "physics.grain_density",
                self.grain_density,
                format!(
                    "> physics.fluid_density = {} (grains must sink)",
                    self.fluid_density
                ),
            ));
        }
        let (lo, hi) = VISCOSITY_RANGE;
        validate::closed("physics.viscosity", self.viscosity, lo, hi)?;
        let (lo, hi) = GRAVITY_RANGE;
        validate::closed("physics.gravity", self.gravity, lo, hi)?;
        let (lo, hi) = VON_KARMAN_RANGE;
        validate::closed("physics.von_karman", self.von_karman, lo, hi)?;
        Ok(())
    }

    /// Density ratio `s = rho_p / rho_f` \[-\].
    pub fn density_ratio(&self) -> f64 {
        self.grain_density / self.fluid_density
    }

    /// Buoyant (reduced) gravity `g' = (1 - 1/s) g` \[m/s^2\].
    pub fn reduced_gravity(&self) -> f64 {
        (1.0 - 1.0 / self.density_ratio()) * self.gravity
    }

    /// Grain volume `pi D^3 / 6` \[m^3\].
    pub fn grain_volume(&self) -> f64 {
        std::f64::consts::PI * self.diameter.powi(3) / 6.0
    }

    /// Grain mass `m = rho_p pi D^3 / 6` \[kg\].
    pub fn grain_mass(&self) -> f64 {
        self.grain_density * self.grain_volume()
    }

    /// Translational inertia factor `1 + C_M / s` \[-\]: a grain accelerating
    /// through the fluid carries half its displaced fluid mass with it.
    pub fn added_mass_factor(&self) -> f64 {
        1.0 + ADDED_MASS_COEFFICIENT / self.density_ratio()
    }

    /// Shields number `tau* = u*^2 / ((s - 1) g D)` \[-\] for friction velocity
    /// `u_star` \[m/s\].
    pub fn shields(&self, u_star: f64) -> f64 {
        u_star * u_star / ((self.density_ratio() - 1.0) * self.gravity * self.diameter)
    }

    /// Friction velocity \[m/s\] of a Shields number: the inverse of [`Self::shields`].
    pub fn u_star_of_shields(&self, shields: f64) -> f64 {
        (shields * (self.density_ratio() - 1.0) * self.gravity * self.diameter).sqrt()
    }

    /// Shields number of a fluid shear stress `tau` \[Pa\]:
    /// `tau* = tau / ((rho_p - rho_f) g D)`.
    pub fn shields_of_stress(&self, tau: f64) -> f64 {
        tau / ((self.grain_density - self.fluid_density) * self.gravity * self.diameter)
    }

    /// Velocity scale `sqrt(g D)` \[m/s\] of the splash table's speed axis.
    pub fn speed_scale(&self) -> f64 {
        (self.gravity * self.diameter).sqrt()
    }

    /// Time scale `sqrt(D / g)` \[s\].
    pub fn time_scale(&self) -> f64 {
        (self.diameter / self.gravity).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shields_round_trip_and_value() {
        let p = Physics::default();
        // u* = 0.4 m/s over 250 um quartz in air: tau* = 0.16/((2163.3-1) 9.81 2.5e-4) = 0.0302
        let t = p.shields(0.4);
        assert!((t - 0.16 / ((2650.0 / 1.225 - 1.0) * 9.81 * 2.5e-4)).abs() < 1e-15);
        assert!((t - 0.0302).abs() < 1e-3, "{t}");
        assert!((p.u_star_of_shields(t) - 0.4).abs() < 1e-12);
        // Shields number of the stress rho_f u*^2 equals shields(u*).
        assert!((p.shields_of_stress(p.fluid_density * 0.16) - t).abs() < 1e-12);
    }

    #[test]
    fn water_limit_added_mass_matters() {
        let p = Physics {
            fluid_density: 1000.0,
            ..Physics::default()
        };
        p.validate().unwrap();
        assert!((p.added_mass_factor() - (1.0 + 0.5 / 2.65)).abs() < 1e-12);
        assert!((p.reduced_gravity() - 9.81 * (1.65 / 2.65)).abs() < 1e-12);
    }

    #[test]
    fn bad_physics_is_named() {
        let p = Physics {
            diameter: -1.0,
            ..Physics::default()
        };
        assert!(p.validate().unwrap_err().field == "physics.diameter");
        let p = Physics {
            grain_density: 1200.0,
            fluid_density: 1500.0,
            ..Physics::default()
        };
        assert!(p.validate().unwrap_err().field == "physics.grain_density");
    }

    /// The allowed ranges that `configs/default.toml` restates for its
    /// readers are the ones enforced here: each `key [lo, hi]` of its
    /// comment against the constant (a range changed in one place only
    /// fails this).
    #[test]
    fn the_default_config_states_the_enforced_ranges() {
        let config = include_str!("../../../configs/default.toml");
        let comment: String = config
            .lines()
            .skip_while(|l| !l.starts_with("# Allowed ranges"))
            .take_while(|l| l.starts_with('#'))
            .map(|l| l.trim_start_matches('#').trim())
            .collect::<Vec<_>>()
            .join(" ");
        let stated = |key: &str| -> (f64, f64) {
            let at = comment
                .find(&format!("{key} ["))
                .unwrap_or_else(|| panic!("configs/default.toml states no range of {key}"));
            let rest = &comment[at + key.len() + 2..];
            let inner = &rest[..rest.find(']').expect("a closing bracket")];
            let (lo, hi) = inner.split_once(',').expect("two numbers");
            (lo.trim().parse().unwrap(), hi.trim().parse().unwrap())
        };
        for (key, range) in [
            ("diameter", DIAMETER_RANGE),
            ("grain_density", GRAIN_DENSITY_RANGE),
            ("fluid_density", FLUID_DENSITY_RANGE),
            ("viscosity", VISCOSITY_RANGE),
            ("gravity", GRAVITY_RANGE),
            ("von_karman", VON_KARMAN_RANGE),
        ] {
            assert_eq!(stated(key), range, "physics.{key}");
        }
    }

    /// The planetary cases of the literature load; values beyond the
    /// ranges are refused naming the field and the range, before a run
    /// (a viscosity of 1e300 m^2/s used to end in a step-size underflow of
    /// the trajectory integrator, without the field's name).
    #[test]
    fn planetary_physics_loads_and_the_ranges_are_enforced() {
        let mars = Physics {
            fluid_density: 0.02,
            viscosity: 6e-4,
            gravity: 3.71,
            ..Physics::default()
        };
        let titan = Physics {
            grain_density: 1000.0,
            fluid_density: 5.4,
            viscosity: 1.3e-6,
            gravity: 1.35,
            ..Physics::default()
        };
        let venus = Physics {
            fluid_density: 65.0,
            viscosity: 5e-7,
            gravity: 8.87,
            ..Physics::default()
        };
        let pluto = Physics {
            grain_density: 1000.0,
            fluid_density: 6e-5,
            viscosity: 0.08,
            gravity: 0.62,
            ..Physics::default()
        };
        for p in [mars, titan, venus, pluto] {
            p.validate().unwrap();
        }
        type Set = fn(&mut Physics);
        let with = |set: Set| {
            let mut p = Physics::default();
            set(&mut p);
            p
        };
        let cases: [(&str, Set); 8] = [
            ("physics.diameter", |p| p.diameter = 0.5),
            ("physics.von_karman", |p| p.von_karman = 2.0),
            ("physics.viscosity", |p| p.viscosity = 1e300),
            ("physics.viscosity", |p| p.viscosity = 1e-9),
            ("physics.gravity", |p| p.gravity = 1e3),
            ("physics.gravity", |p| p.gravity = 1e-6),
            ("physics.fluid_density", |p| p.fluid_density = 1e-6),
            ("physics.grain_density", |p| p.grain_density = 3e4),
        ];
        for (field, set) in cases {
            let e = with(set).validate().unwrap_err();
            assert_eq!(e.field, field);
            assert!(format!("{e}").contains('['), "{e}");
        }
    }
}

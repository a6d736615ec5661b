//! The `[trajectory]` config section: drag law, wind roughness, integrator
//! tolerances, optional Magnus lift and turbulence, the height grid of the
//! profiles, and the lift-off distribution of `aeolian hop --ensemble`.
//! Every key is documented in `configs/default.toml` and `docs/trajectory.md`.

use aeolian_core::ConfigError;
use aeolian_core::validate;
use serde::{Deserialize, Serialize};

use crate::drag::DragLawKind;
use crate::profile::{HeightGrid, Spacing};
use crate::turbulence::{
    LAGRANGIAN_TIME_COEFFICIENT, SIGMA_U_OVER_U_STAR, SIGMA_W_OVER_U_STAR, TurbulenceModel,
};
use crate::wind::NIKURADSE_DIAMETER_OVER_Z0;

/// The seed paper's (constant) drag coefficient, `C_D = 0.4` (Mishima, Akiyama
/// & Tsuchiya; docs/model.md §1.6).
pub const SEED_PAPER_DRAG_COEFFICIENT: f64 = 0.4;

/// Default relative tolerance of the Dormand-Prince 5(4) integrator: with
/// [`DEFAULT_ATOL`] a typical hop's length is accurate to ~3e-8 and its impact
/// speed to ~2e-7 relative; halving both changes the length by < 1e-6 (tested;
/// see docs/trajectory.md).
pub const DEFAULT_RTOL: f64 = 1e-6;
/// Default absolute tolerance \[m for positions, m/s for velocities\]: sets the
/// accuracy of the state near the bed, where `z -> 0`.
pub const DEFAULT_ATOL: f64 = 1e-9;

/// Config section `[trajectory]` (docs/model.md §2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrajectoryConfig {
    /// Drag law `C_D(Re)`: `cheng1997` (default), `constant`,
    /// `jimenez_madsen2003`, `schiller_naumann1933`, `stokes`.
    pub drag_law: DragLawKind,
    /// `C_D` of the `constant` law \[-\] (ignored by the others); 0 switches drag off.
    pub drag_coefficient: f64,
    /// `D / z0` \[-\]: the aerodynamic roughness of the log law is `z0 = D / diameter_over_z0`
    /// (30 for a bed of grains of diameter `D`: Nikuradse / Bagnold).
    pub diameter_over_z0: f64,
    /// Relative tolerance of the adaptive Dormand-Prince 5(4) integrator \[-\].
    pub rtol: f64,
    /// Absolute tolerance \[m, m/s\].
    pub atol: f64,
    /// Maximum number of integrator steps (accepted + rejected) per trajectory.
    pub max_steps: usize,
    /// Magnus lift from the lift-off spin (Rubinow & Keller 1961); off by default.
    pub magnus: bool,
    /// Turbulent velocity fluctuations: `none` (default) or `random_walk`.
    pub turbulence: TurbulenceModel,
    /// `sigma_u / u*` of the streamwise fluctuations \[-\] (random walk only).
    pub sigma_u_over_u_star: f64,
    /// `sigma_w / u*` of the vertical fluctuations \[-\] (random walk only).
    pub sigma_w_over_u_star: f64,
    /// `c` in the eddy lifetime `T_L = c max(z, D) / sigma_w` \[-\] (random walk only).
    pub lagrangian_time_coefficient: f64,
    /// Spacing of the profile bins: `log` (default) or `uniform`.
    pub profile_spacing: Spacing,
    /// Height of the first bin edge above the bed \[m\] (`log` spacing; the
    /// lowest bin is `[0, profile_lowest_edge]`).
    pub profile_lowest_edge: f64,
    /// Top of the profile grid \[m\]; time spent above it is kept as an overflow.
    pub profile_top: f64,
    /// Number of height bins.
    pub profile_bins: usize,
    /// Half-width \[deg\] of the uniform lift-off angle distribution of `aeolian hop --ensemble`.
    pub ensemble_angle_half_width_deg: f64,
}

impl Default for TrajectoryConfig {
    fn default() -> Self {
        Self {
            drag_law: DragLawKind::Cheng1997,
            drag_coefficient: SEED_PAPER_DRAG_COEFFICIENT,
            diameter_over_z0: NIKURADSE_DIAMETER_OVER_Z0,
            rtol: DEFAULT_RTOL,
            atol: DEFAULT_ATOL,
            max_steps: 100_000,
            magnus: false,
            turbulence: TurbulenceModel::None,
            sigma_u_over_u_star: SIGMA_U_OVER_U_STAR,
            sigma_w_over_u_star: SIGMA_W_OVER_U_STAR,
            lagrangian_time_coefficient: LAGRANGIAN_TIME_COEFFICIENT,
            profile_spacing: Spacing::Log,
            profile_lowest_edge: 1e-5,
            profile_top: 1.0,
            profile_bins: 60,
            ensemble_angle_half_width_deg: 15.0,
        }
    }
}

impl TrajectoryConfig {
    /// Validate every field; errors name the field (`trajectory.<key>`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        validate::non_negative("trajectory.drag_coefficient", self.drag_coefficient)?;
        validate::closed(
            "trajectory.diameter_over_z0",
            self.diameter_over_z0,
            1.0,
            1e4,
        )?;
        validate::closed("trajectory.rtol", self.rtol, 1e-14, 1e-2)?;
        validate::left_open("trajectory.atol", self.atol, 0.0, 1e-2)?;
        validate::count("trajectory.max_steps", self.max_steps, 10, 100_000_000)?;
        validate::positive("trajectory.sigma_u_over_u_star", self.sigma_u_over_u_star)?;
        validate::positive("trajectory.sigma_w_over_u_star", self.sigma_w_over_u_star)?;
        validate::positive(
            "trajectory.lagrangian_time_coefficient",
            self.lagrangian_time_coefficient,
        )?;
        validate::positive("trajectory.profile_top", self.profile_top)?;
        validate::open(
            "trajectory.profile_lowest_edge",
            self.profile_lowest_edge,
            0.0,
            self.profile_top,
        )?;
        validate::count("trajectory.profile_bins", self.profile_bins, 1, 100_000)?;
        let w = self.ensemble_angle_half_width_deg;
        if !(w.is_finite() && (0.0..90.0).contains(&w)) {
            return Err(ConfigError::new(
                "trajectory.ensemble_angle_half_width_deg",
                w,
                "[0, 90)",
            ));
        }
        Ok(())
    }

    /// The height grid of the profiles described by the `profile_*` keys.
    pub fn height_grid(&self) -> Result<HeightGrid, ConfigError> {
        HeightGrid::new(
            self.profile_spacing,
            self.profile_lowest_edge,
            self.profile_top,
            self.profile_bins,
        )
    }

    /// The log law's roughness length `z0 = D / diameter_over_z0` \[m\] for grain diameter `d` \[m\].
    pub fn roughness_length(&self, d: f64) -> f64 {
        d / self.diameter_over_z0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_and_errors_name_the_key() {
        TrajectoryConfig::default().validate().unwrap();
        let c = TrajectoryConfig {
            rtol: 0.0,
            ..Default::default()
        };
        assert_eq!(c.validate().unwrap_err().field, "trajectory.rtol");
        let c = TrajectoryConfig {
            profile_lowest_edge: 2.0,
            ..Default::default()
        };
        assert_eq!(
            c.validate().unwrap_err().field,
            "trajectory.profile_lowest_edge"
        );
        let c = TrajectoryConfig {
            ensemble_angle_half_width_deg: 90.0,
            ..Default::default()
        };
        assert_eq!(
            c.validate().unwrap_err().field,
            "trajectory.ensemble_angle_half_width_deg"
        );
        let c = TrajectoryConfig {
            ensemble_angle_half_width_deg: 0.0,
            ..Default::default()
        };
        c.validate().unwrap();
    }
}

//! What a steady-state computation reports, and the quantities derived from
//! the profiles (flux height, apparent roughness).

use serde::Serialize;

/// How a steady-state computation ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum Outcome {
    /// A steady state with `Q > 0`: every residual below its tolerance.
    Converged,
    /// No sustained saltation: in the clean (log-law) wind an impact replaces
    /// itself less than once on average (`clean_replacement < 1`), so no
    /// population can sustain itself and `Q = 0`.
    NoSustainedSaltation,
    /// The iteration stopped without meeting its tolerances; the reason says
    /// which residual and how far. The numbers reported are those of the last
    /// iterate and are **not** a steady state.
    NotConverged(String),
}

/// Which part of the computation an iteration belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Stage {
    /// Population generations in the clean log-law wind (vanishing transport).
    Clean,
    /// Solves of the bed stress fraction and wind for generation `n` of the population.
    Coupled(usize),
    /// The final state's offspring flown in the final wind (stationarity check).
    Check,
}

/// One trajectory ensemble of the iteration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Iteration {
    pub stage: Stage,
    /// Bed stress fraction `T = tau_g(0) / (rho_f u*^2)` \[-\] (0 in the clean stage).
    pub bed_stress_fraction: f64,
    /// Lift-off rate \[grains m^-2 s^-1\] (0 in the clean stage).
    pub liftoff_rate: f64,
    /// Replacement capacity `<P_reb + N_ej>` of the population's impacts \[-\].
    pub replacement: f64,
    /// `max_z |tau_f + tau_g - rho_f u*^2| / (rho_f u*^2)` \[-\].
    pub momentum_residual: f64,
    /// Bed Shields number of the wind used, `tau*_b` \[-\].
    pub bed_shields: f64,
    /// `Q` \[kg m^-1 s^-1\].
    pub transport_rate: f64,
    /// Mean impact speed \[m/s\].
    pub mean_impact_speed: f64,
}

/// Vertical profiles of the steady state (SI).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SteadyProfiles {
    /// Bin edges `z_k` \[m\], `edges[0] = 0` the bed (`trajectory.profile_*`).
    pub edges: Vec<f64>,
    /// Wind speed `u(z_k)` at the edges \[m/s\].
    pub wind: Vec<f64>,
    /// Fluid shear stress of the wind, `tau_f(z_k)` \[Pa\].
    pub fluid_stress: Vec<f64>,
    /// Grain-borne shear stress of the trajectories flown in that wind, `tau_g(z_k)` \[Pa\].
    pub grain_stress: Vec<f64>,
    /// Mass concentration per bin \[kg/m^3\].
    pub concentration: Vec<f64>,
    /// Horizontal mass flux per bin \[kg m^-2 s^-1\].
    pub mass_flux: Vec<f64>,
}

/// The steady state at one friction velocity.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SteadyState {
    /// Friction velocity `u*` \[m/s\].
    pub u_star: f64,
    /// Shields number of `u*`, `rho_f u*^2 / ((rho_p - rho_f) g D)` \[-\].
    pub shields: f64,
    pub outcome: Outcome,
    /// Transport rate `Q` \[kg m^-1 s^-1\] (0 without sustained saltation).
    pub transport_rate: f64,
    /// Lift-off rate `R` \[grains m^-2 s^-1\].
    pub liftoff_rate: f64,
    /// Relative Monte Carlo standard errors of `R` and `Q`: the larger of the
    /// final population's delta method ([`crate::driver::monte_carlo_errors`])
    /// and the spread over the coupled generations
    /// ([`crate::driver::generation_errors`]); NaN if `Q = 0`.
    pub liftoff_rate_error: f64,
    pub transport_rate_error: f64,
    /// Bed stress fraction `T = tau_g(0) / (rho_f u*^2)` \[-\].
    pub bed_stress_fraction: f64,
    /// Mean impact speed \[m/s\] and angle below horizontal \[deg\] (without
    /// sustained saltation: those of the clean-wind population).
    pub mean_impact_speed: f64,
    pub mean_impact_angle_deg: f64,
    /// Mean hop length \[m\] and height \[m\].
    pub mean_hop_length: f64,
    pub mean_hop_height: f64,
    /// Fluid shear stress at the bed `tau_f(0) = rho_f u*^2 - tau_g(0)` \[Pa\].
    pub bed_fluid_stress: f64,
    /// Bed Shields number `tau*_b = tau_f(0) / ((rho_p - rho_f) g D)` \[-\].
    pub bed_shields: f64,
    /// Shields number the splash was queried at (`tau*_b`, or `steady.frozen_shields`).
    pub splash_shields: f64,
    /// Replacement capacity of the final population's impacts \[-\] (1 at steady state).
    pub replacement: f64,
    /// `replacement - 1`.
    pub replacement_residual: f64,
    /// Monte Carlo standard error of `replacement` \[-\].
    pub replacement_error: f64,
    /// `max_z |tau_f + tau_g - rho_f u*^2| / (rho_f u*^2)` of the final state \[-\].
    pub momentum_residual: f64,
    /// Stationarity of the population: `Lambda' - 1`, the replacement capacity
    /// of the final state's offspring flown in the final wind, minus 1 \[-\]
    /// (NaN if not computed).
    pub population_residual: f64,
    /// Replacement capacity in the clean log-law wind (transport -> 0) \[-\]:
    /// a steady state with `Q > 0` exists iff it exceeds 1.
    pub clean_replacement: f64,
    pub profiles: SteadyProfiles,
    /// e-folding height of the mass-flux profile \[m\] ([`flux_height`]); `None` if `Q = 0`.
    pub flux_height: Option<f64>,
    /// Apparent roughness `z0s` \[m\] ([`apparent_roughness`]).
    pub apparent_roughness: f64,
    /// Saltation/reptation split of the final hops ([`crate::diagnostics::split`]).
    pub split: crate::diagnostics::Split,
    /// Exponential fit of the mass-flux profile over `steady.efold_fit_*`
    /// ([`crate::diagnostics::exponential_fit`]); `None` without transport or
    /// with fewer than two bins of flux in the range.
    pub flux_efold: Option<crate::diagnostics::ExponentialFit>,
    /// Every trajectory ensemble of the computation, in order.
    pub history: Vec<Iteration>,
    /// Splash queries during this computation, and how many were clamped onto
    /// the table's grid (0 for analytic splash functions).
    pub splash_queries: u64,
    pub splash_clamped: u64,
    /// Clamped queries per axis and side, `[speed, angle, Shields][below,
    /// above]` (a query outside on two axes counts on both): which end of
    /// which axis the table should extend.
    pub splash_clamped_by_axis: [[u64; 2]; 3],
    /// Drawn lift-offs dropped because they could not fly (`v_z <= 0`).
    pub discarded_liftoffs: usize,
    /// Hops flown in total.
    pub hops: usize,
    /// Wall-clock time \[s\].
    pub seconds: f64,
}

/// e-folding height of the mass-flux profile, estimated as the flux-weighted
/// mean height `z_q = int z q dz / int q dz` \[m\] (bin midpoints): for an
/// exponential profile `q = q0 exp(-z / z_q)` this moment equals the
/// e-folding height exactly, and it needs no choice of fitting range.
/// `None` if the flux vanishes.
pub fn flux_height(edges: &[f64], mass_flux: &[f64]) -> Option<f64> {
    let (mut num, mut den) = (0.0, 0.0);
    for (k, q) in mass_flux.iter().enumerate() {
        let (a, b) = (edges[k], edges[k + 1]);
        num += 0.5 * (a + b) * q * (b - a);
        den += q * (b - a);
    }
    (den > 0.0).then(|| num / den)
}

/// Apparent roughness `z0s` \[m\]: above the saltation layer (`tau_g = 0`)
/// the modified wind is again a log law, `u = (u*/kappa) ln(z / z0s)`, so
/// `z0s = z exp(-kappa u(z) / u*)` evaluated at a height `z` \[m\] above the
/// grains (the top of the profile grid), with wind `u` \[m/s\] there.
pub fn apparent_roughness(z: f64, u: f64, u_star: f64, kappa: f64) -> f64 {
    z * (-kappa * u / u_star).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flux_height_of_an_exponential() {
        let lambda = 0.01;
        let edges: Vec<f64> = (0..=4000).map(|k| k as f64 * 5e-5).collect();
        let q: Vec<f64> = edges
            .windows(2)
            .map(|w| (-(0.5 * (w[0] + w[1])) / lambda).exp())
            .collect();
        let h = flux_height(&edges, &q).unwrap();
        assert!((h / lambda - 1.0).abs() < 1e-3, "{h}");
        assert_eq!(flux_height(&edges, &vec![0.0; q.len()]), None);
    }

    #[test]
    fn roughness_of_a_log_law() {
        let (us, k, z0) = (0.4, 0.4, 1e-4);
        let u = us / k * (0.5f64 / z0).ln();
        assert!((apparent_roughness(0.5, u, us, k) / z0 - 1.0).abs() < 1e-12);
    }
}

//! # steady — the coupled steady state of saltation (docs/model.md §3)
//!
//! What this crate owns:
//!
//! * [`SteadyConfig`] (`[steady]`);
//! * the fixed point lift-off population -> trajectories in the current wind
//!   -> impacts -> splash at the bed Shields number -> next population, with
//!   the lift-off rate as the unknown that makes each impact replace itself
//!   and the grain-modified wind that closes the momentum balance
//!   ([`Problem::steady_state`], algorithm in [`driver`]), reported with its
//!   residuals and iteration history ([`SteadyState`]);
//! * the impact threshold (Brent's bracketing search on the existence of a steady state) and
//!   the fluid threshold (from a critical Shields number) ([`threshold`]);
//! * `u*` sweeps ([`sweep`]) and the classical transport laws for comparison
//!   ([`laws`]);
//! * diagnostics the field compares with: the saltation/reptation split and
//!   the e-folding height of the flux profile ([`diagnostics`]), and fits of
//!   `Q(u*)` to the transport laws of continuum models ([`lawfit`]);
//! * published field measurements of `Q(u*)` ([`measurements`]);
//! * the uncertainty of `Q` and `u*_it` from a splash function estimated from
//!   finitely many impacts (bootstrap hook, [`uncertainty`]).
//!
//! What it does not own: trajectories and wind profiles (crate `trajectory`,
//! used through `fly_ensemble` and `ModifiedWind`), the splash function
//! (crate `splash`, used through `SplashFunction`), the DEM, files and the
//! command line.

pub mod config;
pub mod diagnostics;
pub mod driver;
pub mod error;
pub mod lawfit;
pub mod laws;
pub mod measurements;
pub mod output;
pub mod population;
pub mod search;
pub mod threshold;
pub mod uncertainty;

pub use config::{SplashSource, SteadyConfig};
pub use driver::Problem;
pub use error::SteadyError;
pub use laws::TransportLaw;
pub use output::{
    Iteration, Outcome, Stage, SteadyProfiles, SteadyState, apparent_roughness, flux_height,
};
pub use threshold::{Threshold, fluid_threshold, impact_threshold, load_splash, read_table, sweep};

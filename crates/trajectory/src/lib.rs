//! # trajectory: saltation hops of sand grains (docs/model.md §2)
//!
//! The second stage of the pipeline: **lift-off velocities in, hops and
//! profiles out.**
//!
//! What this crate owns:
//!
//! * wind profiles over the bed behind [`WindProfile`]: the log law
//!   [`LogLaw`] and the grain-modified wind [`ModifiedWind`] built from a
//!   tabulated grain-borne shear stress `tau_g(z)` ([`wind`]);
//! * drag laws `C_D(Re)` behind [`DragLaw`] ([`drag`]);
//! * the equation of motion of a grain in flight (buoyancy, added mass, drag,
//!   optional Magnus lift and turbulent fluctuations) and its integration by an
//!   adaptive Dormand-Prince 5(4) scheme with dense output, with the landing
//!   time found exactly ([`flight`], [`rk`], [`turbulence`]);
//! * the per-hop summary [`Hop`] (impact speed and angle, length, height,
//!   flight time, momentum gained from the wind) and the height profiles of a
//!   population of hops (concentration, mass flux, ascending/descending
//!   momentum fluxes and `tau_g(z)`) ([`profile`]);
//! * parallel, thread-count-independent ensembles ([`ensemble`]).
//!
//! What it does not own: the physical inputs and dimensionless groups
//! (`aeolian_core::Physics`), the splash of an impact (crate `splash`), and the
//! coupling loop that finds the steady lift-off rate and iterates wind,
//! trajectories and splash (crate `steady`). It knows nothing of the splash
//! table: the steady-state driver turns impacts into lift-off samples.
//!
//! Conventions: SI units; x downwind, z up, the bed at z = 0; velocities are
//! `[v_x, v_z]`; angles in degrees, impact angles below the horizontal.

pub mod config;
pub mod drag;
pub mod ensemble;
pub mod error;
pub mod flight;
pub mod profile;
pub mod rk;
pub mod turbulence;
pub mod wind;

pub use config::TrajectoryConfig;
pub use drag::{Drag, DragLaw, DragLawKind, terminal_velocity};
pub use ensemble::{
    Ensemble, EnsembleSummary, LiftoffSample, fly_ensemble, fly_ensemble_hops, sample_liftoffs,
};
pub use error::TrajectoryError;
pub use flight::{FlyOptions, Hop, Sample, fly, fly_with, free_flight, liftoff_velocity};
pub use profile::{HeightGrid, ProfileTally, Profiles, Spacing};
pub use turbulence::TurbulenceModel;
pub use wind::{LogLaw, ModifiedWind, StillAir, UniformWind, WindProfile};

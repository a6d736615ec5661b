//! # dem — the discrete-element splash model (docs/model.md §1)
//!
//! Owns: the engine, split by data as rapier splits its own — per-grain
//! state ([`grains`]), the broad phase (periodic cell grid, Verlet list and
//! contact history: [`neighbour`]), the contact kernel generic over the
//! dimension ([`kernel`]), the contact laws ([`contact`]), and the run that
//! joins them with the integrator and the narrow API the experiments use
//! ([`sim`]); the seed paper's fluid forces on bed grains and the log-law drag
//! on grains in flight ([`fluid`]), the shielding factors ([`shielding`]),
//! bed preparation and storage ([`bed`]), and the experiments: restitution
//! calibration, mobility, impacts ([`experiments`]).
//!
//! Does not own: the splash table's statistics and file format (crate
//! `splash`), trajectories (crate `trajectory`), the coupled steady state.
//! One code path serves 2D (x-z) and 3D (x-y-z) through `const D: usize`.

pub mod bed;
pub mod config;
pub mod contact;
pub mod experiments;
pub mod fluid;
pub mod grains;
pub mod kernel;
pub mod neighbour;
pub mod setup;
pub mod shielding;
pub mod sim;
pub mod space;

pub use config::DemConfig;
pub use sim::{Sim, Unstable};

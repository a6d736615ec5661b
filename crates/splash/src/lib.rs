//! # splash — the splash-function table
//!
//! The contract between the DEM (which simulates impacts) and everything
//! downstream (trajectories, the steady state). Readable without the DEM.
//!
//! What this crate owns:
//!
//! * [`TableConfig`] (`[table]`): the grid — impact speed `V / sqrt(g D)`,
//!   impact angle `alpha` (degrees below horizontal), bed Shields number
//!   `tau*` — and the build parameters (realizations per cell, beds, control
//!   runs).
//! * [`ImpactRecord`]: one DEM impact's outcome (rebound velocity or none,
//!   ejecta velocities; dimensionless, units of `sqrt(g D)`, `[vx, vz]`).
//! * [`CellStats`]: per-cell statistics (rebound probability; restitution and
//!   rebound angle mean and variance; number of ejecta mean, variance and
//!   histogram; ejection speed and angle mean and variance).
//! * [`SplashTable`]: axes + statistics + raw samples (flattened with
//!   offsets) + [`Provenance`](aeolian_core::output::Provenance); multilinear
//!   interpolation of the [`Moments`] with clamping that is counted
//!   ([`ClampCounts`]), never extrapolated; a sampler drawing from the
//!   empirical samples; HDF5 read/write (layout in `docs/hdf5.md`).
//! * [`CellStore`]: one file per finished cell and a manifest, so that an
//!   interrupted build resumes and produces the same file bits; locked
//!   against a second writer.
//! * [`Shard`], [`merge`], [`status`]: a build split into shards (e.g. a
//!   Slurm job array, [`slurm`]) and merged into the table of the
//!   one-machine build, bit for bit.
//! * [`build`] (cargo feature `build`, on by default): the table build
//!   itself — the DEM (crate `dem`) run over every cell of the grid into a
//!   cell store. Without the feature the crate reads, samples, merges and
//!   writes tables without compiling the DEM.
//! * [`SplashFunction`]: the sampling trait consumers use, implemented by the
//!   table and by [`SyntheticSplash`] (closed-form laws with known moments,
//!   for tests), and by [`KokRenno2009`] (the published splash law of
//!   COMSALT, Kok & Renno 2009, for the swap test of the steady state), and
//!   by [`SplashFit`].
//! * [`fit`]: the splash law fitted across the table's cells
//!   ([`fit_table`]; forms from Anderson & Haff 1991, Beladjine et al. 2007,
//!   Kok & Renno 2009, Lammel et al. 2017, Comola & Lehning 2017), with
//!   parameter covariances and `chi^2` per degree of freedom, stored in the
//!   table's HDF5 file (group `/fit`) and usable as a splash function.
//!
//! What it does not own: the DEM engine (crate `dem`), trajectories, the
//! steady state.

mod axes;
#[cfg(feature = "build")]
pub mod build;
mod config;
mod error;
pub mod fit;
mod function;
pub mod groups;
mod hdf5io;
mod literature;
pub mod measured;
mod record;
mod shard;
pub mod slurm;
mod stats;
mod store;
mod storedir;
mod synthetic;
mod table;

pub use axes::{Axes, Bracket, ClampCounter, ClampCounts, Corners, Side, bracket};
pub use config::{MAX_REALIZATIONS, MAX_SHIELDS, MAX_SPEED, TableConfig};
pub use error::{Result, SplashError};
pub use fit::{Quantity, SplashFit, fit_table};
pub use function::SplashFunction;
pub use hdf5io::{CELL_FORMAT, CellFile, FORMAT_VERSION, MANIFEST_FORMAT, TABLE_FORMAT};
pub use literature::{
    COMSALT_CODE_REBOUND_MAX, COMSALT_CODE_REBOUND_RATE, KOK_RENNO_EJECTA_MOMENTUM_DIVISOR,
    KOK_RENNO_EJECTA_PER_SPEED, KOK_RENNO_EJECTION_ANGLE_DEG, KOK_RENNO_REBOUND_ANGLE_DEG,
    KOK_RENNO_REBOUND_ENERGY_MEAN, KOK_RENNO_REBOUND_ENERGY_SD, KokRenno2009,
};
pub use record::{ImpactRecord, SplashDraw, lift_off_angle_deg, speed, velocity_from_speed_angle};
pub use shard::{
    MAX_SHARDS, ProvenanceDiff, Shard, Status, StoreStatus, default_cells_dir, describe_cell,
    describe_cells, merge, status,
};
pub use stats::{CellStats, Moments, N_MOMENTS, mean_var};
pub use store::{CellStore, LOCK_NAME, MANIFEST_NAME, Manifest};
pub use synthetic::{
    ANDERSON_HAFF_REBOUND_MAX, ANDERSON_HAFF_REBOUND_RATE, EjectionLaw, ReboundLaw, SyntheticSplash,
};
pub use table::{ImpactView, Samples, SplashTable, dead_lowest_speed_row};

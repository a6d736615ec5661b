//! # aeolian-core
//!
//! The one place for what every stage of the pipeline shares:
//!
//! * [`physics`]: the physical inputs of docs/model.md §0 (grain diameter and
//!   density, fluid density and viscosity, gravity, von Kármán constant) and
//!   the dimensionless groups derived from them (density ratio `s`, Shields
//!   number `tau*`, buoyant gravity `g'`, added-mass inertia factor).
//! * [`validate`]: the [`ConfigError`] every config uses, naming the field, the
//!   value and the allowed range.
//! * [`rng`]: reproducible random streams, one per (seed, index...) tuple, so
//!   that parallel work is bit-identical for any thread count.
//! * [`output`]: atomic, exclusive file writes (unique temporary file +
//!   rename, a lock per output path) and run provenance (crate version, git
//!   commit, ISO 8601 time).
//! * [`input`]: user-named input files read only when they are regular
//!   files, text only up to a size cap.
//! * [`lock`]: advisory locks that record and name their holder (a result,
//!   a directory of results, a cell store).
//! * [`h5`]: the one HDF5 writing module: format attributes, provenance,
//!   byte-reproducible files, netCDF-4 dimension scales, units.
//! * [`memory`]: size estimates checked before a large allocation against
//!   the smallest of the machine's memory and the process's limits
//!   ([`memlimits`]: rlimits, cgroup, Slurm).
//!
//! It owns no model: no contact law, no wind, no splash statistics.

pub mod h5;
pub mod input;
pub mod lock;
pub mod memlimits;
pub mod memory;
pub mod output;
pub mod physics;
pub mod rng;
pub mod validate;

pub use physics::Physics;
pub use validate::ConfigError;

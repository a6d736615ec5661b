//! The DEM experiments of docs/model.md §1: fixed-bed restitution calibration,
//! bed mobility under the wind, and impacts.

pub mod calibrate;
pub mod impact;
pub mod mobility;
pub mod placement;

//! `[table]`: the grid of the splash table and how many DEM impacts fill it.

use aeolian_core::ConfigError;
use aeolian_core::validate;
use serde::{Deserialize, Serialize};

/// Largest impact speed the speed axis may hold, in units of `sqrt(g D)`
/// (1000 `sqrt(gD)` is ~50 m/s for 250 um sand: far above any saltation).
pub const MAX_SPEED: f64 = 1000.0;
/// Largest Shields number the Shields axis may hold (10: far into sheet flow).
pub const MAX_SHIELDS: f64 = 10.0;
/// Largest number of realizations per cell the config accepts.
pub const MAX_REALIZATIONS: usize = 10_000_000;

/// Section `[table]`: the grid (impact speed, impact angle, bed Shields
/// number) and the build parameters of the splash table.
///
/// Cells are the Cartesian product `speeds x angles x shields`; in every cell
/// `realizations` impacts are simulated, cycling over `beds` independently
/// prepared beds (realization `r` uses bed `r % beds`, see
/// [`TableConfig::bed_of_realization`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TableConfig {
    /// Impact speeds `V / sqrt(g D)` \[-\], strictly increasing, in `(0, 1000]`.
    pub speeds: Vec<f64>,
    /// Impact angles `alpha` \[deg below horizontal\], strictly increasing, in `(0, 90]`.
    pub angles: Vec<f64>,
    /// Bed Shields numbers `tau*` \[-\], strictly increasing, in `[0, 10]`.
    pub shields: Vec<f64>,
    /// Impacts simulated per cell (over shifted impact positions and beds).
    pub realizations: usize,
    /// Number of independently prepared beds the realizations cycle over,
    /// in `[1, realizations]`.
    pub beds: usize,
    /// Also run each realization's bed without the impact (same duration) and
    /// discount the grains the bed shear stress alone mobilizes (docs/model.md §1.2).
    pub control_runs: bool,
}

impl Default for TableConfig {
    fn default() -> Self {
        Self {
            speeds: vec![5.0, 10.0, 15.0, 20.0, 30.0, 40.0, 60.0, 80.0, 110.0],
            angles: vec![5.0, 10.0, 15.0, 20.0, 30.0, 45.0],
            shields: vec![0.0, 0.005, 0.01, 0.02, 0.03, 0.05, 0.08],
            realizations: 100,
            beds: 5,
            control_runs: true,
        }
    }
}

/// Most nodes of one axis of the table's grid: 100 times the research
/// table's (9 speeds; 40 001 nodes were accepted, a build of years).
pub const MAX_AXIS_NODES: usize = 1000;

impl TableConfig {
    /// Validate every field; errors name the field (`table.<name>[i]`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        validate::axis_left_open("table.speeds", &self.speeds, 0.0, MAX_SPEED)?;
        validate::axis_left_open("table.angles", &self.angles, 0.0, 90.0)?;
        validate::axis("table.shields", &self.shields, 0.0, MAX_SHIELDS)?;
        for (name, axis) in [
            ("table.speeds", &self.speeds),
            ("table.angles", &self.angles),
            ("table.shields", &self.shields),
        ] {
            validate::count(
                &format!("{name} (its number of nodes)"),
                axis.len(),
                1,
                MAX_AXIS_NODES,
            )?;
        }
        validate::count("table.realizations", self.realizations, 1, MAX_REALIZATIONS)?;
        validate::count("table.beds", self.beds, 1, self.realizations)?;
        Ok(())
    }

    /// The grid axes of this config.
    pub fn axes(&self) -> crate::Axes {
        crate::Axes::new(
            self.speeds.clone(),
            self.angles.clone(),
            self.shields.clone(),
        )
    }

    /// Number of cells of the grid.
    pub fn cells(&self) -> usize {
        self.speeds.len() * self.angles.len() * self.shields.len()
    }

    /// The bed that realization `r` of a cell uses: `r % beds` (realizations
    /// cycle over the beds, so each bed gets `realizations / beds` impacts,
    /// +1 for the first `realizations % beds` beds).
    pub fn bed_of_realization(&self, r: usize) -> usize {
        r % self.beds
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid() {
        TableConfig::default().validate().unwrap();
    }

    #[test]
    fn errors_name_the_field() {
        let field = |c: TableConfig| c.validate().unwrap_err().field;
        let d = TableConfig::default;
        assert_eq!(
            field(TableConfig {
                speeds: vec![],
                ..d()
            }),
            "table.speeds"
        );
        assert_eq!(
            field(TableConfig {
                speeds: vec![0.0, 1.0],
                ..d()
            }),
            "table.speeds[0]"
        );
        assert_eq!(
            field(TableConfig {
                speeds: vec![1.0, 1.0],
                ..d()
            }),
            "table.speeds[1]"
        );
        assert_eq!(
            field(TableConfig {
                angles: vec![10.0, 95.0],
                ..d()
            }),
            "table.angles[1]"
        );
        assert_eq!(
            field(TableConfig {
                shields: vec![-0.01],
                ..d()
            }),
            "table.shields[0]"
        );
        assert_eq!(
            field(TableConfig {
                shields: vec![0.0, f64::NAN],
                ..d()
            }),
            "table.shields[1]"
        );
        assert_eq!(
            field(TableConfig {
                realizations: 0,
                ..d()
            }),
            "table.realizations"
        );
        assert_eq!(field(TableConfig { beds: 0, ..d() }), "table.beds");
        assert_eq!(
            field(TableConfig {
                realizations: 3,
                beds: 4,
                ..d()
            }),
            "table.beds"
        );
    }

    #[test]
    fn realizations_cycle_over_beds() {
        let c = TableConfig {
            realizations: 7,
            beds: 3,
            ..TableConfig::default()
        };
        let beds: Vec<usize> = (0..7).map(|r| c.bed_of_realization(r)).collect();
        assert_eq!(beds, vec![0, 1, 2, 0, 1, 2, 0]);
    }
}

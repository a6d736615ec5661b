//! The dimensionless groups a splash table was built at, and which runs it
//! serves (docs/model.md §0, "Which grains a table serves").
//!
//! The DEM works in units of the grain diameter `D`, `sqrt(D/g)`, `sqrt(g D)`
//! and the buoyant weight `m g'`, and has no viscosity: its bed forcing is
//! `(3/4) C_D eps A_r^2 tau*` weights (seed eq. 3), its in-flight drag is
//! `(3/4) C_D (U - V)^2 / (s - 1)` weights, and the inertia carries the
//! added mass `1 + C_M / s`. So in those units the splash depends on the
//! Shields number (an axis of the table), the density ratio `s` and the
//! dimensionless contact parameters, and not on the Galileo number
//! `Ga = sqrt((s - 1) g D^3) / nu`. A table therefore serves every grain
//! and fluid of the same `s` (within [`density_ratio_effect`]'s bound), the
//! same DEM (dimension and contact parameters, compared as the stored
//! config's `[dem]`), and a Galileo number inside the verified envelope
//! [`GALILEO_ENVELOPE`].

use aeolian_core::Physics;
use aeolian_core::output::Provenance;

use crate::error::{Result, SplashError};

/// Envelope of the Galileo number, as ratios `Ga_run / Ga_table`, inside
/// which a table is used without a flag: `[(150/250)^1.5, (400/250)^1.5]`,
/// the grain sizes 150-400 um of quartz in air whose DEM splash was compared
/// with the 250 um default cell by cell and found the same within the
/// statistical errors (docs/default-table.md, "Other grain sizes"). The DEM
/// is Galileo-free (module doc), so the study verifies an invariance of the
/// implementation; the envelope stays where it was verified, because the
/// seed paper's bed forcing (`C_D = 0.4`, `A_r = 8.5`) was chosen for sand in
/// air and does not follow the grains into other flow regimes.
pub const GALILEO_ENVELOPE: (f64, f64) = (0.464_758_001_544_890_1, 2.023_857_702_507_763);

/// Relative rounding allowance at the ends of [`GALILEO_ENVELOPE`] \[-\].
const ENVELOPE_ROUNDING: f64 = 1e-9;

/// Largest relative change of the DEM's lift-off velocities that a
/// different density ratio may cause for a table to be used without a flag
/// \[-\]: a tenth of a percent, far below the tables' statistical errors
/// (1-10 % per cell; [`density_ratio_effect`]).
pub const DENSITY_RATIO_TOLERANCE: f64 = 1e-3;

/// Height over which a lift-off's velocity is exposed to the in-flight drag
/// before it is recorded, in `D`: the 1 D rise above the surface and 1 D
/// above the last contact of the lift-off rule (docs/model.md §1.2), added.
pub const LIFTOFF_EXPOSURE_HEIGHT: f64 = 2.0;

/// The groups of one table (or of one run's `[physics]`).
#[derive(Debug, Clone, PartialEq)]
pub struct Groups {
    /// `s = rho_p / rho_f` \[-\].
    pub density_ratio: f64,
    /// `Ga = sqrt((s - 1) g D^3) / nu` \[-\].
    pub galileo_number: f64,
    /// DEM dimension (2 or 3).
    pub dimension: u64,
    /// The in-flight drag coefficient of the DEM, `dem.fluid.drag_coefficient`.
    pub drag_coefficient: f64,
}

/// Galileo number `Ga = sqrt((s - 1) g D^3) / nu` \[-\] of `p`.
pub fn galileo_number(p: &Physics) -> f64 {
    ((p.density_ratio() - 1.0) * p.gravity * p.diameter.powi(3)).sqrt() / p.viscosity
}

/// Estimated relative change of the DEM's lift-off velocities between
/// density ratios `s_a` and `s_b` \[-\]: the in-flight drag decelerates a
/// grain of speed `V` by `(3/4) C_D V^2 / (s - 1)` `g` over the time `h / V`
/// it takes to rise the exposure height `h`, a relative change
/// `(3/4) C_D h / (s - 1)` whatever `V`; the added mass changes the inertia
/// by `C_M / s`. The estimate is the difference of both between `s_a` and
/// `s_b`, `(3/4) C_D h |1/(s_a - 1) - 1/(s_b - 1)| + C_M |1/s_a - 1/s_b|`.
pub fn density_ratio_effect(s_a: f64, s_b: f64, drag_coefficient: f64) -> f64 {
    let drag = 0.75 * drag_coefficient * LIFTOFF_EXPOSURE_HEIGHT;
    drag * (1.0 / (s_a - 1.0) - 1.0 / (s_b - 1.0)).abs()
        + aeolian_core::physics::ADDED_MASS_COEFFICIENT * (1.0 / s_a - 1.0 / s_b).abs()
}

impl Groups {
    /// The groups of `physics` with the DEM `dimension` and in-flight
    /// `drag_coefficient`.
    pub fn new(physics: &Physics, dimension: u64, drag_coefficient: f64) -> Self {
        Self {
            density_ratio: physics.density_ratio(),
            galileo_number: galileo_number(physics),
            dimension,
            drag_coefficient,
        }
    }

    /// The groups a table was built at, from the config in its provenance
    /// (`[physics]`, `dem.dimension`, `dem.fluid.drag_coefficient`).
    pub fn of_provenance(prov: &Provenance) -> Result<Self> {
        let bad = |what: String| SplashError::Invalid(format!("the table's stored config: {what}"));
        let doc: toml::Table = prov
            .config_toml
            .parse()
            .map_err(|e| bad(format!("not TOML ({e})")))?;
        let physics: Physics = doc
            .get("physics")
            .cloned()
            .ok_or_else(|| bad("no [physics]".into()))?
            .try_into()
            .map_err(|e| bad(format!("[physics]: {e}")))?;
        let dem = doc.get("dem").and_then(|d| d.as_table());
        let dimension = dem
            .and_then(|d| d.get("dimension"))
            .and_then(|v| v.as_integer())
            .ok_or_else(|| bad("no dem.dimension".into()))?;
        let drag_coefficient = dem
            .and_then(|d| d.get("fluid"))
            .and_then(|f| f.get("drag_coefficient"))
            .and_then(|v| v.as_float())
            .ok_or_else(|| bad("no dem.fluid.drag_coefficient".into()))?;
        Ok(Self::new(&physics, dimension as u64, drag_coefficient))
    }

    /// Whether a run of `run`'s groups may use a table of these groups: the
    /// reasons it may not (empty: it may), each naming the group, both
    /// values and the envelope.
    pub fn mismatches(&self, run: &Groups) -> Vec<String> {
        let mut why = vec![];
        if run.dimension != self.dimension {
            why.push(format!(
                "dem.dimension: table {}, this run {}",
                self.dimension, run.dimension
            ));
        }
        let effect =
            density_ratio_effect(self.density_ratio, run.density_ratio, self.drag_coefficient);
        if !(effect <= DENSITY_RATIO_TOLERANCE) {
            why.push(format!(
                "density ratio s = rho_p/rho_f: table {:.4}, this run {:.4}, which changes the DEM's lift-off velocities by about {:.2e} (allowed: at most {:.0e}; docs/model.md §0)",
                self.density_ratio, run.density_ratio, effect, DENSITY_RATIO_TOLERANCE
            ));
        }
        let ratio = run.galileo_number / self.galileo_number;
        let (lo, hi) = GALILEO_ENVELOPE;
        // the ends are included, to the rounding of Ga's powers
        let slack = 1.0 + ENVELOPE_ROUNDING;
        if !(lo / slack..=hi * slack).contains(&ratio) {
            why.push(format!(
                "Galileo number Ga = sqrt((s-1) g D^3)/nu: table {:.2}, this run {:.2} (allowed: [{:.2}, {:.2}], {lo:.3} to {hi:.3} times the table's: docs/default-table.md, \"Other grain sizes\")",
                self.galileo_number,
                run.galileo_number,
                lo * self.galileo_number,
                hi * self.galileo_number
            ));
        }
        why
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quartz_in_air(diameter: f64) -> Physics {
        Physics {
            diameter,
            ..Physics::default()
        }
    }

    /// Ga by hand for 250 um quartz in air: s = 2650/1.225 = 2163.27,
    /// sqrt(2162.27 x 9.81 x (2.5e-4)^3) / 1.5e-5 = 38.38.
    #[test]
    fn galileo_number_of_the_default_sand() {
        let ga = galileo_number(&quartz_in_air(2.5e-4));
        let want = (2650.0f64 / 1.225 - 1.0) * 9.81 * 2.5e-4f64.powi(3);
        assert!((ga - want.sqrt() / 1.5e-5).abs() < 1e-12 * ga);
        assert!((ga - 38.38).abs() < 0.01, "{ga}");
    }

    /// The envelope's ends are the Galileo numbers of 150 and 400 um.
    #[test]
    fn the_envelope_is_150_to_400_um() {
        let ga = |d| galileo_number(&quartz_in_air(d));
        let (lo, hi) = GALILEO_ENVELOPE;
        assert!((lo - ga(1.5e-4) / ga(2.5e-4)).abs() < 1e-9);
        assert!((hi - ga(4e-4) / ga(2.5e-4)).abs() < 1e-9);
    }

    fn groups(p: &Physics) -> Groups {
        Groups::new(p, 2, 0.4)
    }

    #[test]
    fn grain_sizes_inside_the_envelope_pass_and_outside_are_named() {
        let table = groups(&quartz_in_air(2.5e-4));
        for d in [1.5e-4, 2e-4, 3.5e-4, 4e-4] {
            assert!(
                table.mismatches(&groups(&quartz_in_air(d))).is_empty(),
                "{d}"
            );
        }
        for d in [1.4e-4, 4.2e-4, 1e-3] {
            let why = table.mismatches(&groups(&quartz_in_air(d)));
            assert_eq!(why.len(), 1, "{d}: {why:?}");
            assert!(
                why[0].contains("Galileo number") && why[0].contains("allowed"),
                "{why:?}"
            );
        }
    }

    /// In air a different sand density or air density changes the DEM's
    /// lift-offs by far less than the tolerance; water is another table.
    #[test]
    fn density_ratio_of_air_passes_and_water_is_refused() {
        let table = groups(&quartz_in_air(2.5e-4));
        let light = Physics {
            grain_density: 2500.0,
            fluid_density: 1.1,
            ..quartz_in_air(2.5e-4)
        };
        assert!(table.mismatches(&groups(&light)).is_empty());
        let water = Physics {
            fluid_density: 1000.0,
            viscosity: 1e-6,
            ..quartz_in_air(2.5e-4)
        };
        let why = table.mismatches(&groups(&water));
        assert!(why.iter().any(|w| w.contains("density ratio")), "{why:?}");
        let mut three_d = groups(&quartz_in_air(2.5e-4));
        three_d.dimension = 3;
        assert!(table.mismatches(&three_d)[0].contains("dem.dimension"));
    }

    /// The estimate by hand: s 2163 against 1000, C_D 0.4, h = 2 D:
    /// 0.6 |1/2162 - 1/999| + 0.5 |1/2163 - 1/1000| = 3.23e-4 + 2.69e-4.
    #[test]
    fn density_ratio_effect_by_hand() {
        let e = density_ratio_effect(2163.0, 1000.0, 0.4);
        let want = 0.6 * (1.0 / 999.0 - 1.0 / 2162.0) + 0.5 * (1.0 / 1000.0 - 1.0 / 2163.0);
        assert!((e - want).abs() < 1e-15);
        assert_eq!(density_ratio_effect(5.0, 5.0, 0.4), 0.0);
    }
}

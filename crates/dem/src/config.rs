//! The `[dem]` config section: contact law, bed geometry, bed fluid forces and
//! the parameters of each experiment. Dimensionless wherever the physics is:
//! lengths in grain diameters `D`, times in `sqrt(D/g)`, speeds in `sqrt(g D)`,
//! stiffness in `m g' / D`.

use aeolian_core::validate::{self, Valid};
use aeolian_core::{ConfigError, Physics};
use serde::{Deserialize, Serialize};

/// Smallest allowed number of time steps per binary contact duration
/// (docs/model.md §1.4: the step is at most 1/20 of the contact duration).
pub const MIN_STEPS_PER_CONTACT: f64 = 20.0;

/// Normal sub-models (`dem.normal`).
pub const NORMAL_MODELS: &str = "\"hooke\" | \"hertz\"";
/// Rolling sub-models (`dem.rolling`).
pub const ROLLING_MODELS: &str = "\"none\" | \"sds\"";

/// `[dem]`: everything the DEM engine needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DemConfig {
    /// Spatial dimension of the DEM runs: 2 (grains in the x-z plane, the
    /// seed paper's) or 3.
    pub dimension: usize,
    /// Normal stiffness `k_n D / (m g')` \[-\] (seed paper: 4e8).
    pub stiffness: f64,
    /// Tangential to normal stiffness `k_t / k_n` \[-\] (2/7: equal normal
    /// and tangential oscillation periods of a sphere, the LAMMPS default).
    pub tangential_stiffness_ratio: f64,
    /// Restitution coefficient of a head-on binary collision that sets the
    /// normal dashpot \[-\], in \[0.2, 1\]. `aeolian calibrate` finds the value for
    /// which the FIXED-bed restitution is 0.8 (the seed paper's choice).
    pub restitution: f64,
    /// Tangential to normal dashpot `gamma_t / gamma_n` \[-\] (LAMMPS default 1/2).
    pub tangential_damping_ratio: f64,
    /// Coulomb friction coefficient `mu` \[-\].
    pub friction: f64,
    /// Normal contact sub-model (LAMMPS `pair granular` style): `"hooke"`
    /// (linear spring `stiffness`, the seed paper's) or `"hertz"` (Hertz
    /// spring of `young_modulus`, `poisson_ratio`).
    pub normal: String,
    /// Normal damping sub-model: `"viscous"` (with Hooke: a constant
    /// dashpot giving the binary `restitution`) or `"tsuji"` (with Hertz:
    /// Tsuji et al. 1992, `eta ~ delta^(1/4)`, the same `restitution` at
    /// every impact speed).
    pub damping: String,
    /// Tangential sub-model: `"history"` (with Hooke: spring
    /// `tangential_stiffness_ratio k_n`) or `"mindlin"` (with Hertz:
    /// Mindlin's `k_t = 8 G* a`); both with a dashpot
    /// `tangential_damping_ratio` times the normal one and the Coulomb cap.
    pub tangential: String,
    /// Young's modulus `E` of the grains, Hertz only \[m g' / D^2\]
    /// (2e10: quartz, 70 GPa, for 250 um grains, `m g'/D^2 = 3.4 Pa`).
    pub young_modulus: f64,
    /// Poisson ratio `nu` of the grains, Hertz only, in (-1, 0.5) \[-\]
    /// (0.17: quartz).
    pub poisson_ratio: f64,
    /// Relative impact speed at which the Hertz contact duration sets the
    /// time step (`steps_per_contact` per contact at that speed; the
    /// duration falls as `v^(-1/5)`), Hertz only \[sqrt(g D)\].
    pub hertz_reference_speed: f64,
    /// Rolling resistance sub-model: `"none"` (the default) or `"sds"`
    /// (spring-dashpot-slider, Ai et al. 2011; LAMMPS `rolling sds`).
    pub rolling: String,
    /// Rolling spring `k_r` \[m g' / D\] (sds).
    pub rolling_stiffness: f64,
    /// Rolling dashpot as a fraction of critical, `gamma_r / (2 sqrt(m_eff
    /// k_r))`, in \[0, 1\] (sds).
    pub rolling_damping: f64,
    /// Rolling friction coefficient `mu_r` (sds): the rolling torque is
    /// capped at `R* mu_r F_n`.
    pub rolling_friction: f64,
    /// Time steps per binary contact duration `pi sqrt(m_eff / k_n)`; >= 20.
    pub steps_per_contact: f64,
    /// Explicit time step \[s\]; 0 means "derived from `steps_per_contact`".
    /// Must not exceed 1/20 of the contact duration.
    pub time_step: f64,
    /// Verlet-list skin \[D\].
    pub skin: f64,
    /// Largest overlap \[D\] before a run is declared unstable and stopped.
    pub max_overlap: f64,
    /// The bed.
    pub bed: BedConfig,
    /// Fluid forces (seed paper eq. 2-3, and drag on grains in flight).
    pub fluid: FluidConfig,
    /// Impact experiments.
    pub impact: ImpactConfig,
    /// Mobility experiment (seed paper fig. 1).
    pub mobility: MobilityConfig,
    /// Fixed-bed restitution calibration.
    pub calibrate: CalibrateConfig,
}

impl Default for DemConfig {
    fn default() -> Self {
        Self {
            dimension: 2,
            stiffness: 4e8,
            tangential_stiffness_ratio: 2.0 / 7.0,
            restitution: 0.76875,
            tangential_damping_ratio: 0.5,
            friction: 0.5,
            normal: "hooke".into(),
            damping: "viscous".into(),
            tangential: "history".into(),
            young_modulus: 2e10,
            poisson_ratio: 0.17,
            hertz_reference_speed: 100.0,
            rolling: "none".into(),
            rolling_stiffness: 1e8,
            rolling_damping: 0.3,
            rolling_friction: 0.1,
            steps_per_contact: 32.0,
            time_step: 0.0,
            skin: 0.1,
            max_overlap: 0.05,
            bed: BedConfig::default(),
            fluid: FluidConfig::default(),
            impact: ImpactConfig::default(),
            mobility: MobilityConfig::default(),
            calibrate: CalibrateConfig::default(),
        }
    }
}

/// `[dem.bed]`: the prepared bed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BedConfig {
    /// Periodic bed length along the wind (x) \[D\].
    pub width: f64,
    /// Periodic bed length across the wind (y, 3D only) \[D\].
    pub span: f64,
    /// Number of grain layers (mobile grains = layers x width (x span in 3D),
    /// before packing).
    pub layers: usize,
    /// Relative half-width of the uniform diameter distribution, `[D(1-p), D(1+p)]`;
    /// 0 = monodisperse (the seed paper's). The default 0.15 keeps 2D beds
    /// from crystallising: with monodisperse disks the splash statistics of
    /// the 40 D x 6-layer bed differ from an 80 D x 10-layer bed's by 45%
    /// (ejecta) and 30% (restitution); with 0.15 by 15% and 2% (docs/dem.md).
    pub polydispersity: f64,
    /// Vertical jitter of the fixed floor grains \[D\]: a rough floor keeps
    /// a monodisperse 2D bed from crystallising.
    pub floor_roughness: f64,
    /// Settled when every grain is slower than this \[sqrt(g D)\].
    pub settle_speed: f64,
    /// Give up settling after this long \[sqrt(D/g)\].
    pub settle_time: f64,
    /// Friction coefficient while the rained grains fall and settle \[-\];
    /// absent: `dem.friction` (the seed paper's preparation). The final
    /// relaxation always runs at `dem.friction`. Frictionless deposition
    /// (0) is the usual DEM way to a dense random packing with a smoother
    /// surface (grains slide into the pockets between their neighbours
    /// instead of sticking where they land); docs/splash-validation.md
    /// measures what the surface does to shallow impacts.
    pub settle_friction: Option<f64>,
    /// Level the settled bed \[D\]: take away the mobile grains whose centre
    /// lies above the mean surface minus this depth, as a blade levels a
    /// laboratory bed, and relax again (in [-1, 2]); absent:
    /// the bed as it settled (the seed paper's). A diagnostic of what the
    /// surface roughness does to the splash (docs/splash-validation.md).
    pub scrape_depth: Option<f64>,
}

impl Default for BedConfig {
    fn default() -> Self {
        Self {
            width: 40.0,
            span: 10.0,
            layers: 6,
            polydispersity: 0.15,
            floor_roughness: 0.5,
            settle_speed: 1e-3,
            settle_time: 40.0,
            settle_friction: None,
            scrape_depth: None,
        }
    }
}

/// `[dem.fluid]`: fluid forces on grains (docs/model.md §1.6).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FluidConfig {
    /// Drag coefficient `C_D` of bed grains and of grains in flight \[-\] (seed: 0.4).
    pub drag_coefficient: f64,
    /// Lift to drag coefficient ratio `C_L / C_D` \[-\] (seed: 0.85).
    pub lift_ratio: f64,
    /// Wind speed one diameter above the bed in units of `u*`, `A_r` \[-\] (seed: 8.5).
    pub reference_speed: f64,
    /// Centre-to-centre distance within which neighbours shield a grain
    /// \[D\]. The seed paper shields a grain by "the grains within 1.5 D of
    /// it"; read between grain surfaces that is 2.5 D between centres (the
    /// default). Read between centres (1.5) it leaves about a quarter of the
    /// grains deeper than 2 D partly exposed to the wind (docs/dem.md), which
    /// contradicts the paper's premise that only surface grains feel the fluid.
    pub shielding_radius: f64,
    /// Roughness length of the wind felt by grains in flight, `z0 / D` \[-\]
    /// (1/30: Nikuradse; then `u(D) = (u*/kappa) ln 30 = 8.5 u*`, consistent
    /// with `A_r`).
    pub roughness: f64,
}

impl Default for FluidConfig {
    fn default() -> Self {
        Self {
            drag_coefficient: 0.4,
            lift_ratio: 0.85,
            reference_speed: 8.5,
            shielding_radius: 2.5,
            roughness: 1.0 / 30.0,
        }
    }
}

/// How the impactor is started (`dem.impact.placement`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Placement {
    /// On the parabola that touches its first bed grain with exactly the
    /// requested impact velocity, a small gap before that contact
    /// (`experiments::placement`): the table's axes are the velocity at impact.
    Contact,
    /// The seed paper's set-up: released `release_height` above the surface
    /// with the requested velocity, on a straight line through the aim point;
    /// gravity then steepens slow shallow impacts before they touch the bed.
    Release,
}

/// `[dem.impact]`: one impact.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ImpactConfig {
    /// How the impactor is started: "contact" or "release" ([`Placement`]).
    pub placement: Placement,
    /// Height of the impactor's centre above the undisturbed surface at release \[D\]
    /// (`placement = "release"` only).
    pub release_height: f64,
    /// A grain is ejected (or the impactor rebounds) when, having lost its last
    /// contact, its centre rises this far above the undisturbed surface \[D\].
    pub ejection_height: f64,
    /// A lift-off must also have risen this far above the height of the
    /// grain's centre at its last contact \[D\] (its hop height in the frame
    /// of the trajectory crate, which launches every lift-off from the bed
    /// level z = 0); 0 = the seed paper's rule alone (`ejection_height` above
    /// the surface). See docs/splash-validation.md.
    pub liftoff_rise: f64,
    /// Longest simulated time after release \[sqrt(D/g)\].
    pub duration: f64,
    /// Time the bed spends under the wind before the impactor is released
    /// \[sqrt(D/g)\] (lets the bed adjust to the fluid force).
    pub prerelax: f64,
    /// The run stops early once every remaining grain is slower than this
    /// \[sqrt(g D)\] (and the impactor's fate is decided).
    pub rest_speed: f64,
    /// Run a control without the impact on the same bed and flag the grains
    /// the wind alone ejects (only when the Shields number is > 0).
    pub control: bool,
}

impl Default for ImpactConfig {
    fn default() -> Self {
        Self {
            placement: Placement::Contact,
            release_height: 1.5,
            ejection_height: 1.0,
            liftoff_rise: 1.0,
            duration: 4.0,
            prerelax: 0.25,
            rest_speed: 0.05,
            control: true,
        }
    }
}

/// `[dem.mobility]`: the no-impact mobility experiment (seed fig. 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MobilityConfig {
    /// Shields numbers of the sweep.
    pub shields: Vec<f64>,
    /// Simulated time per bed and Shields number \[sqrt(D/g)\].
    pub duration: f64,
    /// A grain has left its pocket when it has moved this far \[D\].
    pub displacement: f64,
    /// Independently prepared beds per Shields number.
    pub beds: usize,
}

impl Default for MobilityConfig {
    fn default() -> Self {
        Self {
            shields: vec![0.0, 0.01, 0.02, 0.025, 0.03, 0.035, 0.04, 0.05],
            duration: 10.0,
            displacement: 0.5,
            beds: 2,
        }
    }
}

/// `[dem.calibrate]`: fixed-bed restitution calibration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CalibrateConfig {
    /// Target restitution of a grain bouncing off a fixed bed (seed: 0.8).
    pub target: f64,
    /// Impact speed of the calibration impacts \[sqrt(g D)\].
    pub speed: f64,
    /// Impact angle \[deg\] (90 = vertical).
    pub angle: f64,
    /// Impacts (positions along the bed) per trial damping.
    pub impacts: usize,
    /// Absolute tolerance on the restitution.
    pub tolerance: f64,
}

impl Default for CalibrateConfig {
    fn default() -> Self {
        Self {
            target: 0.8,
            speed: 10.0,
            angle: 90.0,
            impacts: 16,
            tolerance: 2e-3,
        }
    }
}

impl DemConfig {
    /// Whether the normal law is Hertz's (else Hooke's).
    pub fn is_hertz(&self) -> bool {
        self.normal == "hertz"
    }

    /// Whether rolling resistance is on.
    pub fn has_rolling(&self) -> bool {
        self.rolling == "sds"
    }

    /// This config with the linear contact sub-models (Hooke, viscous,
    /// history) and everything else kept: bed preparation settles and
    /// stiffens its beds on linear springs whatever the run's law.
    pub fn with_hooke(&self) -> DemConfig {
        DemConfig {
            normal: "hooke".into(),
            damping: "viscous".into(),
            tangential: "history".into(),
            ..self.clone()
        }
    }

    /// The contact sub-models and their parameters; the pairing rules are
    /// those of the models' derivations (Tsuji's damping and Mindlin's
    /// stiffness are defined for the Hertz spring).
    fn validate_sub_models(&self) -> Valid {
        let hertz = match self.normal.as_str() {
            "hooke" => false,
            "hertz" => true,
            other => {
                return Err(ConfigError::new(
                    "dem.normal",
                    format!("\"{other}\""),
                    NORMAL_MODELS,
                ));
            }
        };
        let (damping, tangential) = if hertz {
            ("tsuji", "mindlin")
        } else {
            ("viscous", "history")
        };
        let with = |v: &str| format!("\"{v}\" (with dem.normal = \"{}\")", self.normal);
        if self.damping != damping {
            return Err(ConfigError::new(
                "dem.damping",
                format!("\"{}\"", self.damping),
                with(damping),
            ));
        }
        if self.tangential != tangential {
            return Err(ConfigError::new(
                "dem.tangential",
                format!("\"{}\"", self.tangential),
                with(tangential),
            ));
        }
        validate::positive("dem.young_modulus", self.young_modulus)?;
        validate::open("dem.poisson_ratio", self.poisson_ratio, -1.0, 0.5)?;
        validate::positive("dem.hertz_reference_speed", self.hertz_reference_speed)?;
        if !matches!(self.rolling.as_str(), "none" | "sds") {
            return Err(ConfigError::new(
                "dem.rolling",
                format!("\"{}\"", self.rolling),
                ROLLING_MODELS,
            ));
        }
        validate::non_negative("dem.rolling_stiffness", self.rolling_stiffness)?;
        validate::closed("dem.rolling_damping", self.rolling_damping, 0.0, 1.0)?;
        validate::closed("dem.rolling_friction", self.rolling_friction, 0.0, 10.0)?;
        Ok(())
    }

    /// Check every field; errors name `dem.<field>`.
    pub fn validate(&self, physics: &Physics) -> Valid {
        if self.dimension != 2 && self.dimension != 3 {
            return Err(ConfigError::new("dem.dimension", self.dimension, "2 or 3"));
        }
        validate::closed("dem.stiffness", self.stiffness, 1e3, 1e12)?;
        validate::closed(
            "dem.tangential_stiffness_ratio",
            self.tangential_stiffness_ratio,
            0.0,
            1.0,
        )?;
        validate::closed(
            "dem.restitution",
            self.restitution,
            crate::contact::MIN_RESTITUTION,
            1.0,
        )?;
        validate::closed(
            "dem.tangential_damping_ratio",
            self.tangential_damping_ratio,
            0.0,
            1.0,
        )?;
        validate::closed("dem.friction", self.friction, 0.0, 10.0)?;
        self.validate_sub_models()?;
        if !(self.steps_per_contact.is_finite() && self.steps_per_contact >= MIN_STEPS_PER_CONTACT)
        {
            return Err(ConfigError::new(
                "dem.steps_per_contact",
                self.steps_per_contact,
                format!(">= {MIN_STEPS_PER_CONTACT} (time step <= 1/20 of the contact duration)"),
            ));
        }
        validate::non_negative("dem.time_step", self.time_step)?;
        validate::closed("dem.skin", self.skin, 0.01, 1.0)?;
        validate::left_open("dem.max_overlap", self.max_overlap, 0.0, 0.5)?;
        let b = &self.bed;
        validate::closed("dem.bed.width", b.width, 5.0, 1e4)?;
        validate::closed("dem.bed.span", b.span, 5.0, 1e4)?;
        validate::count("dem.bed.layers", b.layers, 1, 1000)?;
        validate::closed("dem.bed.polydispersity", b.polydispersity, 0.0, 0.5)?;
        validate::closed("dem.bed.floor_roughness", b.floor_roughness, 0.0, 1.0)?;
        validate::positive("dem.bed.settle_speed", b.settle_speed)?;
        validate::positive("dem.bed.settle_time", b.settle_time)?;
        if let Some(mu) = b.settle_friction {
            validate::closed("dem.bed.settle_friction", mu, 0.0, 10.0)?;
        }
        if let Some(depth) = b.scrape_depth {
            validate::closed("dem.bed.scrape_depth", depth, -1.0, 2.0)?;
        }
        let f = &self.fluid;
        validate::non_negative("dem.fluid.drag_coefficient", f.drag_coefficient)?;
        validate::non_negative("dem.fluid.lift_ratio", f.lift_ratio)?;
        validate::non_negative("dem.fluid.reference_speed", f.reference_speed)?;
        validate::closed("dem.fluid.shielding_radius", f.shielding_radius, 1.0, 4.0)?;
        validate::open("dem.fluid.roughness", f.roughness, 0.0, 1.0)?;
        let i = &self.impact;
        validate::closed("dem.impact.release_height", i.release_height, 0.6, 20.0)?;
        validate::closed("dem.impact.ejection_height", i.ejection_height, 0.1, 10.0)?;
        validate::closed("dem.impact.liftoff_rise", i.liftoff_rise, 0.0, 10.0)?;
        validate::positive("dem.impact.duration", i.duration)?;
        validate::non_negative("dem.impact.prerelax", i.prerelax)?;
        validate::positive("dem.impact.rest_speed", i.rest_speed)?;
        let m = &self.mobility;
        validate::axis("dem.mobility.shields", &m.shields, 0.0, 1.0)?;
        validate::positive("dem.mobility.duration", m.duration)?;
        validate::positive("dem.mobility.displacement", m.displacement)?;
        validate::count("dem.mobility.beds", m.beds, 1, 1000)?;
        let c = &self.calibrate;
        validate::open("dem.calibrate.target", c.target, 0.0, 1.0)?;
        validate::positive("dem.calibrate.speed", c.speed)?;
        validate::left_open("dem.calibrate.angle", c.angle, 0.0, 90.0)?;
        validate::count("dem.calibrate.impacts", c.impacts, 1, 10_000)?;
        validate::positive("dem.calibrate.tolerance", c.tolerance)?;
        // an explicit time step against the run's contact duration, here
        // rather than when the first run starts
        if self.time_step > 0.0 {
            crate::setup::run_params(self, physics)?;
        }
        Ok(())
    }
}

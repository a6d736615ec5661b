//! Shared by `aeolian run` and `aeolian shields`: the splash function of a
//! config, the impact threshold, a Q(u*) sweep, and its HDF5 output.

use std::path::Path;

use anyhow::Context;
use steady::lawfit::{self, LawFit, QPoint};
use steady::uncertainty::{self, SplashSpread};
use steady::{Problem, SteadyConfig, SteadyState, Threshold};

use crate::config::Config;

pub use steady::config::resolve_table;

/// Why the table at `path` does not serve a run of `cfg`: its dimensionless
/// groups (density ratio, Galileo number, DEM dimension; from the config in
/// its provenance) against the run's, with the envelopes of
/// [`splash::groups`]. Empty when it serves the run.
pub fn table_mismatch(path: &Path, cfg: &Config) -> anyhow::Result<Vec<String>> {
    let f = hdf5::File::open(path).with_context(|| format!("opening {}", path.display()))?;
    let prov = aeolian_core::output::Provenance::read_hdf5(&f)
        .with_context(|| format!("reading the provenance of {}", path.display()))?;
    let table = splash::groups::Groups::of_provenance(&prov)
        .with_context(|| format!("the groups of {}", path.display()))?;
    let run = splash::groups::Groups::new(
        &cfg.physics,
        cfg.dem.dimension as u64,
        table.drag_coefficient,
    );
    Ok(table.mismatches(&run))
}

/// The splash function `[steady]` selects, with a clear error when the table
/// file is missing, and a refusal when the table does not serve `cfg`'s
/// grains, fluid and DEM dimension ([`table_mismatch`]), unless
/// `allow_mismatch` (then a warning on stderr).
pub fn splash_function(
    cfg: &Config,
    allow_mismatch: bool,
) -> anyhow::Result<Box<dyn splash::SplashFunction>> {
    let mut sc: SteadyConfig = cfg.steady.clone();
    if sc.splash.reads_table() {
        let p = resolve_table(&sc.table);
        if !p.exists() {
            anyhow::bail!(
                "splash table `{}` (steady.table) not found: build one with `aeolian table --out {}` or set steady.splash = \"synthetic\"",
                sc.table,
                sc.table
            );
        }
        let diff = table_mismatch(&p, cfg)?;
        if !diff.is_empty() {
            let msg = format!(
                "splash table {} does not serve this run's grains and fluid: {}",
                p.display(),
                diff.join("; ")
            );
            if !allow_mismatch {
                anyhow::bail!("{msg} (pass --allow-table-mismatch to run anyway)");
            }
            eprintln!("warning: {msg}");
        }
        sc.table = p.display().to_string();
    }
    steady::load_splash(&sc, &cfg.physics)
        .with_context(|| format!("loading the splash function ({})", sc.table))
}

/// A Q(u*) curve and its thresholds.
pub struct Transport {
    pub threshold: Option<Threshold>,
    /// Why no threshold was found, if so.
    pub threshold_error: Option<String>,
    pub fluid_threshold: f64,
    /// The measured impact threshold for the run's grains and fluid
    /// (`steady::measurements::bagnold_impact_threshold`) \[m/s\].
    pub measured_impact_threshold: f64,
    pub states: Vec<SteadyState>,
    /// Which splash function the curve was computed on (`SplashSource::describe`).
    pub splash_source: String,
    /// The spread over resampled splash functions (`steady.splash_replicas`
    /// bootstrap replicas of a table; `None` if not computed).
    pub splash_spread: Option<SplashSpread>,
    /// Fits of the converged `Q > 0` points to the Duran-Kok law and to
    /// Bagnold's (those that could be fitted), weighted by `Q_error`.
    pub law_fits: Vec<LawFit>,
}

impl Transport {
    /// A statistic of the spread over resampled splash functions (NaN if
    /// it was not computed).
    fn spread(&self, f: impl Fn(&SplashSpread) -> f64) -> f64 {
        self.splash_spread.as_ref().map(f).unwrap_or(f64::NAN)
    }

    /// Standard error of `Q` at point `i` \[kg/m/s\]: the trajectory-sampling
    /// error (`Q x transport_rate_error`) and, if computed, the spread over
    /// resampled splash functions, in quadrature (NaN without transport).
    pub fn q_error(&self, i: usize) -> f64 {
        let s = &self.states[i];
        if s.transport_rate <= 0.0 {
            return f64::NAN;
        }
        let splash = self.spread(|sp| sp.q_sd[i]);
        uncertainty::combine(s.transport_rate * s.transport_rate_error, splash)
    }

    /// Standard error of the flux e-folding height at point `i` \[m\]: the
    /// exponential fit's own error and, if computed, the spread over
    /// resampled splash functions, in quadrature (NaN without a fit).
    pub fn efold_error(&self, i: usize) -> f64 {
        let Some(f) = self.states[i].flux_efold else {
            return f64::NAN;
        };
        let splash = self.spread(|sp| sp.efold_sd[i]);
        uncertainty::combine(f.height_error, splash)
    }

    /// Spread of the saltation impact speed at point `i` over resampled
    /// splash functions \[m/s\] (NaN if not computed).
    pub fn saltation_speed_spread(&self, i: usize) -> f64 {
        self.spread(|sp| sp.saltation_impact_speed_sd[i])
    }

    /// Standard error of the impact threshold \[m/s\] (trajectory sampling and
    /// splash spread in quadrature; NaN without a threshold).
    pub fn threshold_uncertainty(&self) -> f64 {
        let Some(t) = &self.threshold else {
            return f64::NAN;
        };
        let splash = self.spread(|sp| sp.threshold_sd);
        uncertainty::combine(t.u_star_error, splash)
    }

    /// The converged points with their errors, for the law fits.
    pub fn q_points(&self) -> Vec<QPoint> {
        self.states
            .iter()
            .enumerate()
            .filter(|(_, s)| converged(s))
            .map(|(i, s)| QPoint {
                u_star: s.u_star,
                q: s.transport_rate,
                q_error: self.q_error(i),
            })
            .collect()
    }

    /// Refit the laws (after the errors changed).
    pub fn fit_laws(&mut self, physics: &aeolian_core::Physics) {
        let pts = self.q_points();
        self.law_fits = [
            lawfit::fit_duran_kok(physics, &pts),
            lawfit::fit_bagnold(physics, &pts),
        ]
        .into_iter()
        .flatten()
        .collect();
    }
}

/// Add the splash-sampling uncertainty to `tr` (`steady.splash_replicas`
/// bootstrap replicas of the table's stored impacts; nothing for analytic
/// splash functions or 0 replicas), and refit the laws.
pub fn add_splash_uncertainty(
    cfg: &Config,
    problem: &Problem<'_>,
    tr: &mut Transport,
) -> anyhow::Result<()> {
    let n = cfg.steady.splash_replicas;
    if n == 0 || cfg.steady.splash != steady::SplashSource::Table {
        return Ok(());
    }
    let path = resolve_table(&cfg.steady.table);
    let sc = steady::SteadyConfig {
        table: path.display().to_string(),
        ..cfg.steady.clone()
    };
    let table = steady::read_table(&sc)
        .with_context(|| format!("reading {} for the bootstrap", path.display()))?;
    let u: Vec<f64> = tr.states.iter().map(|s| s.u_star).collect();
    tr.splash_spread = Some(uncertainty::splash_spread(
        problem,
        &u,
        &uncertainty::TableBootstrap { table: &table },
        n,
    )?);
    tr.fit_laws(problem.physics);
    Ok(())
}

/// Thresholds and the steady states at `u_stars` for `problem`.
pub fn transport(
    problem: &Problem<'_>,
    u_stars: &[f64],
    on_point: impl Fn(),
) -> anyhow::Result<Transport> {
    let (threshold, threshold_error) = match steady::impact_threshold(problem) {
        Ok(t) => (Some(t), None),
        Err(e) => (None, Some(e.to_string())),
    };
    let mut states = Vec::with_capacity(u_stars.len());
    for &u in u_stars {
        states.push(
            problem
                .steady_state(u)
                .with_context(|| format!("steady state at u* = {u} m/s"))?,
        );
        on_point();
    }
    let fluid_threshold = steady::fluid_threshold(problem.physics, problem.steady.critical_shields);
    let mut tr = Transport {
        threshold,
        threshold_error,
        fluid_threshold,
        measured_impact_threshold: steady::measurements::bagnold_impact_threshold(problem.physics),
        states,
        splash_source: problem.steady.splash_description(),
        splash_spread: None,
        law_fits: vec![],
    };
    tr.fit_laws(problem.physics);
    Ok(tr)
}

/// Whether a state converged to a steady state (with or without transport).
pub fn converged(s: &SteadyState) -> bool {
    matches!(
        s.outcome,
        steady::Outcome::Converged | steady::Outcome::NoSustainedSaltation
    )
}

/// Root attribute `format` of `run.h5`.
pub const RUN_FORMAT: &str = "aeolian transport run";
/// Root attribute `format` of `shields.h5`.
pub const SHIELDS_FORMAT: &str = "aeolian shields study";
/// Version of the `run.h5` and `shields.h5` layouts (docs/hdf5.md).
pub const TRANSPORT_FORMAT_VERSION: u32 = 2;

/// `v` at a state with transport; NaN at `Q = 0` (no sustained saltation),
/// where the statistics of the transport layer (its impacts, its share in
/// reptation, the residual at a fixed point) are undefined (docs/hdf5.md,
/// "Undefined values (NaN)").
fn if_transport(x: &SteadyState, v: f64) -> f64 {
    if x.transport_rate > 0.0 { v } else { f64::NAN }
}

/// Write a curve into group `g` (layout in docs/hdf5.md, "Transport runs"):
/// every per-u* dataset over the coordinate `u_star`, the profiles over
/// `u_star` and the height bins `z` (coordinate: bin centres) or edges
/// `z_edge`.
pub fn write_transport(g: &hdf5::Group, t: &Transport) -> anyhow::Result<()> {
    use aeolian_core::h5;
    let s = &t.states;
    let col = |f: &dyn Fn(&SteadyState) -> f64| -> Vec<f64> { s.iter().map(f).collect() };
    let u = h5::coordinate(
        g,
        "u_star",
        &col(&|x| x.u_star),
        "m/s",
        "friction velocity u* of the sweep",
    )?;
    type Column<'a> = (&'a str, &'a str, &'a str, &'a dyn Fn(&SteadyState) -> f64);
    let per_u: [Column<'_>; 12] = [
        ("transport_rate", "kg/m/s", "transport rate Q", &|x| {
            x.transport_rate
        }),
        (
            "transport_rate_error",
            "1",
            "relative standard error of Q (NaN without transport)",
            &|x| if_transport(x, x.transport_rate_error),
        ),
        (
            "liftoff_rate",
            "1/m^2/s",
            "lift-off rate R per unit bed area",
            &|x| x.liftoff_rate,
        ),
        (
            "mean_impact_speed",
            "m/s",
            "mean impact speed (NaN without transport)",
            &|x| if_transport(x, x.mean_impact_speed),
        ),
        (
            "mean_impact_angle",
            "deg",
            "mean impact angle below horizontal (NaN without transport)",
            &|x| if_transport(x, x.mean_impact_angle_deg),
        ),
        (
            "bed_fluid_stress",
            "Pa",
            "fluid shear stress on the bed tau_f(0)",
            &|x| x.bed_fluid_stress,
        ),
        (
            "shields_bed",
            "1",
            "Shields number of the bed fluid stress",
            &|x| x.bed_shields,
        ),
        (
            "flux_decay_height",
            "m",
            "e-folding height of the mass flux (NaN without transport)",
            &|x| x.flux_height.unwrap_or(f64::NAN),
        ),
        (
            "apparent_roughness",
            "m",
            "apparent roughness length of the wind above the layer",
            &|x| x.apparent_roughness,
        ),
        (
            "replacement_residual",
            "1",
            "replacement residual Lambda - 1 at the fixed point (NaN without transport)",
            &|x| if_transport(x, x.replacement_residual),
        ),
        (
            "momentum_residual",
            "1",
            "largest relative momentum-balance residual",
            &|x| x.momentum_residual,
        ),
        (
            "splash_clamped_fraction",
            "1",
            "share of splash queries clamped onto the table boundary",
            &|x| x.splash_clamped as f64 / (x.splash_queries.max(1)) as f64,
        ),
    ];
    for (name, units, description, f) in per_u {
        h5::variable(g, name, &col(f), &[&u], units, description)?;
    }
    let q_error: Vec<f64> = (0..s.len()).map(|i| t.q_error(i)).collect();
    h5::variable(
        g,
        "transport_rate_abs_error",
        &q_error,
        &[&u],
        "kg/m/s",
        "standard error of Q (trajectory sampling and, with splash replicas, the table bootstrap)",
    )?;
    let diagnostics: [Column<'_>; 8] = [
        (
            "saltation_impact_speed",
            "m/s",
            "mean impact speed of hops with apex at or above the reptation height (NaN if none)",
            &|x| if_transport(x, x.split.saltation_impact_speed),
        ),
        (
            "saltation_impact_angle",
            "deg",
            "mean impact angle of those hops (NaN if none)",
            &|x| if_transport(x, x.split.saltation_impact_angle_deg),
        ),
        (
            "reptation_impact_speed",
            "m/s",
            "mean impact speed of hops below the reptation height (NaN if none)",
            &|x| if_transport(x, x.split.reptation_impact_speed),
        ),
        (
            "reptation_impact_angle",
            "deg",
            "mean impact angle of those hops (NaN if none)",
            &|x| if_transport(x, x.split.reptation_impact_angle_deg),
        ),
        (
            "reptation_fraction",
            "1",
            "share of Q carried in reptation (NaN without transport)",
            &|x| if_transport(x, x.split.reptation_fraction),
        ),
        (
            "flux_efold_height",
            "m",
            "e-folding height of an exponential fit of the flux profile (NaN if no fit)",
            &|x| x.flux_efold.map(|f| f.height).unwrap_or(f64::NAN),
        ),
        (
            "flux_efold_height_error",
            "m",
            "standard error of flux_efold_height",
            &|x| x.flux_efold.map(|f| f.height_error).unwrap_or(f64::NAN),
        ),
        ("bed_shear_fraction", "1", "tau_f(0) / (rho_f u*^2)", &|x| {
            1.0 - x.bed_stress_fraction
        }),
    ];
    for (name, units, description, f) in diagnostics {
        h5::variable(g, name, &col(f), &[&u], units, description)?;
    }
    aeolian_core::output::write_str_attr(g, "splash_source", &t.splash_source)?;
    h5::attr(g, "impact_threshold_error", &t.threshold_uncertainty())?;
    h5::attr(
        g,
        "reptation_height",
        &s.first()
            .map(|x| x.split.reptation_height)
            .unwrap_or(f64::NAN),
    )?;
    let fits = h5::group(g, "law_fit")?;
    for f in &t.law_fits {
        let name = if f.u_star_t.is_finite() {
            "duran_kok"
        } else {
            "bagnold"
        };
        let lg = h5::group(&fits, name)?;
        aeolian_core::output::write_str_attr(&lg, "formula", &f.formula)?;
        for (key, v) in [
            ("C", f.c),
            ("C_error", f.c_error),
            ("u_star_t", f.u_star_t),
            ("u_star_t_error", f.u_star_t_error),
            ("correlation", f.correlation),
            ("chi2_per_dof", f.chi2_per_dof),
            ("points", f.points as f64),
            ("at_bound", f64::from(u8::from(f.at_bound))),
        ] {
            h5::attr(&lg, key, &v)?;
        }
    }
    let conv: Vec<u8> = s.iter().map(|x| converged(x) as u8).collect();
    h5::variable(
        g,
        "converged",
        &conv,
        &[&u],
        "1",
        "1 if the point converged to a steady state (with or without transport)",
    )?;
    let dropped: Vec<u64> = s.iter().map(|x| x.discarded_liftoffs as u64).collect();
    h5::variable(
        g,
        "discarded_liftoffs",
        &dropped,
        &[&u],
        "1",
        "drawn lift-offs dropped (v_z <= 0 or non-finite)",
    )?;
    let outcome: Vec<String> = s.iter().map(|x| format!("{:?}", x.outcome)).collect();
    aeolian_core::output::write_str_attr(g, "outcomes", &outcome.join("\n"))?;
    let p = h5::group(g, "profiles")?;
    // the group's own u* coordinate (netCDF readers show a parent group's
    // dimension, but not its coordinate values)
    let u = h5::coordinate(
        &p,
        "u_star",
        &col(&|x| x.u_star),
        "m/s",
        "friction velocity u* of the sweep",
    )?;
    let edges0 = s
        .first()
        .map(|x| x.profiles.edges.clone())
        .unwrap_or_default();
    let same_grid = s.iter().all(|x| x.profiles.edges == edges0);
    let (ze, zb) = if same_grid && edges0.len() >= 2 {
        let centres: Vec<f64> = edges0.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
        (
            h5::coordinate(&p, "z_edge", &edges0, "m", "height of the bin edges")?,
            h5::coordinate(
                &p,
                "z",
                &centres,
                "m",
                "height of the bin centres (mean of the edges)",
            )?,
        )
    } else {
        let n = edges0.len();
        (
            h5::dimension(&p, "z_edge", n)?,
            h5::dimension(&p, "z", n.saturating_sub(1))?,
        )
    };
    let flat = |f: &dyn Fn(&SteadyState) -> &Vec<f64>| -> Vec<f64> {
        s.iter().flat_map(|x| f(x).iter().copied()).collect()
    };
    h5::variable(
        &p,
        "edges",
        &flat(&|x| &x.profiles.edges),
        &[&u, &ze],
        "m",
        "bin edges of each point",
    )?;
    type Profile<'a> = (
        &'a str,
        &'a str,
        &'a str,
        &'a dyn Fn(&SteadyState) -> &Vec<f64>,
    );
    let at_edges: [Profile<'_>; 3] = [
        ("wind", "m/s", "wind speed u(z) at the bin edges", &|x| {
            &x.profiles.wind
        }),
        (
            "fluid_stress",
            "Pa",
            "fluid shear stress tau_f(z) at the bin edges",
            &|x| &x.profiles.fluid_stress,
        ),
        (
            "grain_stress",
            "Pa",
            "grain-borne shear stress tau_g(z) at the bin edges",
            &|x| &x.profiles.grain_stress,
        ),
    ];
    for (name, units, description, f) in at_edges {
        h5::variable(&p, name, &flat(f), &[&u, &ze], units, description)?;
    }
    let per_bin: [Profile<'_>; 2] = [
        (
            "concentration",
            "kg/m^3",
            "grain mass concentration per bin",
            &|x| &x.profiles.concentration,
        ),
        (
            "mass_flux",
            "kg/m^2/s",
            "horizontal mass flux q(z) per bin",
            &|x| &x.profiles.mass_flux,
        ),
    ];
    for (name, units, description, f) in per_bin {
        h5::variable(&p, name, &flat(f), &[&u, &zb], units, description)?;
    }
    let th = t.threshold.as_ref().map(|t| t.u_star).unwrap_or(f64::NAN);
    h5::attr(g, "impact_threshold", &th)?;
    h5::attr(g, "fluid_threshold", &t.fluid_threshold)?;
    h5::attr(g, "impact_threshold_measured", &t.measured_impact_threshold)?;
    Ok(())
}

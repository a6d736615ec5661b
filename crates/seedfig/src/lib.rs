//! # seedfig
//!
//! The seed paper's figures 1-7 (Mishima, Akiyama & Tsuchiya; docs/model.md §1)
//! reproduced with the project's DEM, as one SVG per figure and all the data
//! in one HDF5 file (docs/seed-reproduction.md). `aeolian seed-figures`
//! parses its arguments into a [`Plan`], calls [`compute`], [`h5::write`]
//! and [`figures::write_all`], and prints.
//!
//! It owns the reproduction: which runs make each figure ([`compute`]), the
//! statistics behind them ([`analysis`]: standardised variables, KS
//! distances, the disturbed bed), the file layout ([`h5`]) and the figures'
//! composition ([`figures`], drawn with the `plot` crate). It owns no DEM
//! physics (crate `dem`) and no splash statistics (crate `splash`).
//!
//! Units. The paper scales speeds by the friction velocity `u*` of each
//! condition and times by `D / u*`; the DEM works in `sqrt(g D)` and
//! `sqrt(D / g)`. With `u* = sqrt(tau* (s - 1) g D)`
//! ([`aeolian_core::Physics::u_star_of_shields`]) an impact at `V / u*` and
//! Shields number `tau*` is fired at
//!
//! `V / sqrt(g D) = (V / u*) sqrt(tau* (s - 1))`,
//!
//! so at fixed `V / u*` the impact speed in `sqrt(gD)` grows with
//! `sqrt(tau*)` (`V / u* = 10` is 46, 80 and 104 `sqrt(gD)` at
//! `tau* = 0.01, 0.03, 0.05` for quartz in air). Ejection speeds are shown
//! in `u*` (the paper's) and stored in `sqrt(g D)`.
//!
//! What is run.
//! * Fig. 1: the mobility experiment ([`dem::experiments::mobility`]) on the
//!   first `dem.mobility.beds` beds at every `dem.mobility.shields`.
//! * Figs. 4-7: the impact grid [`Plan::grid`] (angles x speeds x Shields numbers),
//!   [`Plan::realizations`] impacts per condition, realization `r` on bed
//!   `r % beds` at an aim point from the random stream `(seed, STREAM_IMPACT,
//!   cell, r)` ([`splash::build::realization`]: control runs discount the
//!   grains the wind alone ejects). The conditions of fig. 7 (`alpha` nearest
//!   10 deg at `tau*` nearest 0.03 and, for comparison, 0.01) get
//!   [`Plan::pdf_realizations`] impacts instead.
//! * Figs. 2-3: the paper's four traced conditions ([`FIG2_PANELS`]),
//!   [`Plan::trace_realizations`] traced impacts each (cells
//!   [`TRACE_CELL_BASE`] + panel); realization 0 is drawn, the disturbed
//!   extent is averaged over all.
//!
//! Every run is an independent job of one rayon pool; each is deterministic
//! given its indices, so the output does not depend on the thread count.
//!
//!
//! The HDF5 layout is documented in docs/seed-reproduction.md.

pub mod analysis;
mod compute;
pub mod figures;
pub mod h5;

use std::path::{Path, PathBuf};

use dem::experiments::impact::{ImpactOutcome, ImpactSpec, Trace};
use dem::experiments::mobility::Mobility;
use splash::{CellStats, ImpactRecord};

pub use analysis::Disturbance;
pub use compute::compute;

/// What a reproduction runs on: the physics, the DEM config and the master
/// seed (the `[physics]` and `[dem]` sections and `seed` of the config).
#[derive(Debug, Clone, Copy)]
pub struct Inputs<'a> {
    pub physics: &'a aeolian_core::Physics,
    pub dem: &'a dem::DemConfig,
    pub seed: u64,
}

/// The paper's fig. 2 conditions: (alpha \[deg\], V/u*, tau*), panels (a)-(d).
pub const FIG2_PANELS: [(f64, f64, f64); 4] = [
    (10.0, 10.0, 0.03),
    (10.0, 10.0, 0.05),
    (30.0, 10.0, 0.03),
    (30.0, 15.0, 0.03),
];
/// Random-stream cell index of the traced impact of fig. 2 panel `k` is
/// `TRACE_CELL_BASE + k` (far from the grid's cells `0..conditions`).
pub const TRACE_CELL_BASE: usize = 1 << 20;
/// Fig. 7's condition: Shields number and impact angle \[deg\] (the grid
/// values nearest to these are used).
pub const PDF_SHIELDS: f64 = 0.03;
pub const PDF_ANGLE: f64 = 10.0;
/// Fig. 7's comparison Shields number (the paper: "at 0.01 both
/// distributions scatter").
pub const PDF_COMPARE_SHIELDS: f64 = 0.01;

/// The impact grid (angles x speeds x shields), cell `(a * nv + v) * ns + s`.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    pub angles: Vec<f64>,
    /// V/u* \[-\].
    pub speeds: Vec<f64>,
    pub shields: Vec<f64>,
}

impl Grid {
    /// Number of conditions (cells).
    pub fn len(&self) -> usize {
        self.angles.len() * self.speeds.len() * self.shields.len()
    }
    /// No condition at all (an empty axis).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    pub fn cell(&self, a: usize, v: usize, s: usize) -> usize {
        (a * self.speeds.len() + v) * self.shields.len() + s
    }
    /// `(a, v, s)` of a cell.
    pub fn index(&self, cell: usize) -> (usize, usize, usize) {
        let ns = self.shields.len();
        let nv = self.speeds.len();
        (cell / (nv * ns), (cell / ns) % nv, cell % ns)
    }
}

/// Index of the value of `xs` nearest to `x`.
pub(crate) fn nearest(xs: &[f64], x: f64) -> usize {
    (0..xs.len())
        .min_by(|&i, &j| (xs[i] - x).abs().total_cmp(&(xs[j] - x).abs()))
        .expect("non-empty axis")
}

/// Results of one impact condition.
#[derive(Debug, Clone)]
pub struct CellResult {
    /// `u* / sqrt(g D)` of the condition \[-\].
    pub u_ratio: f64,
    /// V / sqrt(g D) \[-\].
    pub speed_gd: f64,
    /// One record per realization (speeds in sqrt(gD)).
    pub records: Vec<ImpactRecord>,
    /// Ejecta left out because the control run ejects them too.
    pub wind_mobilized: usize,
    /// Realizations that ended because everything came to rest.
    pub came_to_rest: usize,
    pub stats: CellStats,
}

impl CellResult {
    /// Ejection speeds \[sqrt(gD)\] and angles \[deg\] of every ejectum.
    pub fn ejecta(&self) -> (Vec<f64>, Vec<f64>) {
        let e = self.records.iter().flat_map(|r| r.ejecta.iter());
        (
            e.clone().map(|v| splash::speed(*v)).collect(),
            e.map(|v| splash::lift_off_angle_deg(*v)).collect(),
        )
    }
    /// Mean ejection speed in u* \[-\].
    pub fn speed_mean_u(&self) -> f64 {
        self.stats.ejection_speed_mean / self.u_ratio
    }
    /// Variance of the ejection speed in u*^2 \[-\].
    pub fn speed_var_u(&self) -> f64 {
        self.stats.ejection_speed_var / (self.u_ratio * self.u_ratio)
    }
}

/// One traced impact of fig. 2-3.
#[derive(Debug, Clone)]
pub struct Traced<const D: usize> {
    pub panel: usize,
    pub realization: usize,
    pub bed: usize,
    pub spec: ImpactSpec,
    pub outcome: ImpactOutcome<D>,
    pub trace: Trace,
    /// Grains moved >= DISTURBED_DISPLACEMENT within EARLY_WINDOW of the impact.
    pub early: Disturbance,
    /// Grains moved >= POCKET_DISPLACEMENT by the end of the run.
    pub last: Disturbance,
    /// When the impactor's lowest point would reach the undisturbed surface
    /// on its straight path, from release \[s\].
    pub t_hit: f64,
}

/// Fig. 3: the contact forces of fig. 2 panel (a), realization 0, sampled
/// finely from release to `t_hit +` [`Plan::force_window`].
#[derive(Debug, Clone)]
pub struct ForceTrace {
    pub trace: Trace,
    pub t_hit: f64,
    /// Grain (index) and last time with a contact force inside the window,
    /// for the grains whose force ends inside it \[s\].
    pub outcome_ejecta: Vec<(usize, f64)>,
}

/// Fig. 7 samples of one Shields number: standardised ejection speeds and
/// angles pooled over the speeds (each standardised by its own condition's
/// mean and standard deviation), sorted ascending.
#[derive(Debug, Clone, Default)]
pub struct PdfSet {
    pub shields: f64,
    pub angle: f64,
    pub speed: Vec<f64>,
    pub angle_samples: Vec<f64>,
    /// KS distances of the speeds from the exponential, of the angles from
    /// the uniform law (and the crossed ones, for contrast).
    pub ks_speed_exp: f64,
    pub ks_speed_uniform: f64,
    pub ks_angle_uniform: f64,
    pub ks_angle_exp: f64,
    /// Coefficient of variation sigma/mean of the raw ejection speed, per
    /// speed of the grid (1 for an exponential law).
    pub speed_cv: Vec<f64>,
}

/// Everything the figures and the HDF5 file are made of.
pub struct Results<const D: usize> {
    pub grid: Grid,
    pub cells: Vec<CellResult>,
    /// Mobility: Shields numbers, per-bed results `[s][b]`, bed means.
    pub mob_shields: Vec<f64>,
    pub mob_runs: Vec<Vec<Mobility>>,
    pub mob_mean: Vec<f64>,
    pub critical: Option<f64>,
    pub traced: Vec<Traced<D>>,
    pub forces: Option<ForceTrace>,
    /// Fig. 7 at PDF_SHIELDS and PDF_COMPARE_SHIELDS (when distinct).
    pub pdfs: Vec<PdfSet>,
    /// Bed geometry: mobile grains per bed, period \[D\], surfaces \[D\].
    pub grains: usize,
    pub width: f64,
    pub beds: Vec<dem::bed::Bed<D>>,
    pub particle_steps: u64,
}

impl<const D: usize> Results<D> {
    /// Mean over the impact angles of `f` at speed `v`, Shields number `s`
    /// (finite values only; NaN if none).
    pub fn mean_over_angles(&self, v: usize, s: usize, f: &dyn Fn(&CellResult) -> f64) -> f64 {
        let g = &self.grid;
        finite_mean((0..g.angles.len()).map(|a| f(&self.cells[g.cell(a, v, s)])))
    }
    /// Mean over the Shields numbers of `f` at angle `a`, speed `v`.
    pub fn mean_over_shields(&self, a: usize, v: usize, f: &dyn Fn(&CellResult) -> f64) -> f64 {
        let g = &self.grid;
        finite_mean((0..g.shields.len()).map(|s| f(&self.cells[g.cell(a, v, s)])))
    }
}

/// What to run (the command's options, `--quick` already applied).
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The impact grid of figs. 4-7.
    pub grid: Grid,
    /// Impacts per condition of the grid.
    pub realizations: usize,
    /// Impacts per condition of fig. 7 (at least `realizations`).
    pub pdf_realizations: usize,
    /// Independently prepared beds (at least `dem.mobility.beds` are).
    pub beds: usize,
    /// Traced impacts per fig. 2 condition.
    pub trace_realizations: usize,
    /// Snapshot interval of the traced impacts of fig. 2 \[sqrt(D/g)\].
    pub trace_interval: f64,
    /// Snapshot interval of fig. 3's contact forces \[sqrt(D/g)\].
    pub force_interval: f64,
    /// Time after the impact that fig. 3 shows \[sqrt(D/g)\].
    pub force_window: f64,
}

/// The quick plan's coarsest snapshot intervals of figs. 2 and 3
/// \[sqrt(D/g)\]: finer requests are coarsened to these.
pub const QUICK_TRACE_INTERVAL: f64 = 2e-3;
pub const QUICK_FORCE_INTERVAL: f64 = 2e-5;
/// Longest mobility run of the quick plan \[sqrt(D/g)\].
pub const QUICK_MOBILITY_DURATION: f64 = 0.5;

impl Plan {
    /// A tiny run for tests: 1 angle, 1 speed, 2 Shields numbers (both fig.
    /// 7's), 1-2 impacts each, 1 bed, one traced impact per fig. 2 panel;
    /// the snapshot intervals no finer than the QUICK_* ones.
    pub fn quick(trace_interval: f64, force_interval: f64, force_window: f64) -> Self {
        Plan {
            grid: Grid {
                angles: vec![PDF_ANGLE],
                speeds: vec![10.0],
                shields: vec![PDF_COMPARE_SHIELDS, PDF_SHIELDS],
            },
            realizations: 1,
            pdf_realizations: 2,
            beds: 1,
            trace_realizations: 1,
            trace_interval: trace_interval.max(QUICK_TRACE_INTERVAL),
            force_interval: force_interval.max(QUICK_FORCE_INTERVAL),
            force_window,
        }
    }

    /// The quick plan's mobility sweep: two Shields numbers (0 and fig. 7's),
    /// one bed, at most [`QUICK_MOBILITY_DURATION`].
    pub fn quick_mobility(m: &mut dem::config::MobilityConfig) {
        m.shields = vec![0.0, PDF_SHIELDS];
        m.duration = m.duration.min(QUICK_MOBILITY_DURATION);
        m.beds = 1;
    }

    /// Check every option before any work; the error names the option (as
    /// the command-line flag) and the allowed range.
    pub fn validate(&self) -> anyhow::Result<()> {
        use aeolian_core::validate;
        let g = &self.grid;
        for (name, values, hi) in [
            ("--angles", &g.angles, 90.0),
            ("--speeds", &g.speeds, MAX_SPEED_OVER_U_STAR),
            ("--shields", &g.shields, MAX_SHIELDS),
        ] {
            validate::list(name, values, |f, v| validate::left_open(f, v, 0.0, hi))?;
        }
        for (name, n) in [
            ("--realizations", self.realizations),
            ("--pdf-realizations", self.pdf_realizations),
            ("--beds", self.beds),
            ("--trace-realizations", self.trace_realizations),
        ] {
            validate::count(name, n, 1, MAX_RUNS_PER_CONDITION)?;
        }
        validate::positive("--trace-interval", self.trace_interval)?;
        validate::positive("--force-window", self.force_window)?;
        // fig. 3 keeps every snapshot of its window (1e300 grew to 2.7 GB)
        let snapshots = self.force_window / self.force_interval;
        if snapshots > MAX_FORCE_SNAPSHOTS {
            return Err(aeolian_core::ConfigError::new(
                "--force-window",
                format!(
                    "{} ({} snapshots of --force-interval {})",
                    validate::number(self.force_window),
                    validate::number(snapshots),
                    validate::number(self.force_interval)
                ),
                format!(
                    "at most {MAX_FORCE_SNAPSHOTS} x --force-interval = {}",
                    validate::number(MAX_FORCE_SNAPSHOTS * self.force_interval)
                ),
            )
            .into());
        }
        // at least one snapshot of fig. 3's contact forces in its window
        validate::left_open(
            "--force-interval",
            self.force_interval,
            0.0,
            self.force_window,
        )?;
        Ok(())
    }

    /// The impacts this plan runs: the grid's, fig. 7's extra ones (at its
    /// two Shields numbers, every speed), fig. 2's traced ones.
    pub fn impacts(&self) -> f64 {
        let g = &self.grid;
        let grid = (g.angles.len() * g.speeds.len() * g.shields.len()) as f64;
        grid * self.realizations as f64
            + 2.0 * g.speeds.len() as f64 * self.pdf_realizations as f64
            + (FIG2_PANELS.len() * self.trace_realizations) as f64
    }

    /// The factors of [`Self::impacts`], for messages.
    pub fn impacts_described(&self) -> String {
        let g = &self.grid;
        format!(
            "{} angles x {} speeds x {} Shields numbers x --realizations {}, + fig. 7's 2 x {} \
             speeds x --pdf-realizations {}, + {} x --trace-realizations {}",
            g.angles.len(),
            g.speeds.len(),
            g.shields.len(),
            self.realizations,
            g.speeds.len(),
            self.pdf_realizations,
            FIG2_PANELS.len(),
            self.trace_realizations
        )
    }
}

/// Most snapshots of fig. 3's contact forces (`--force-window /
/// --force-interval`; the default 0.01 / 1e-5 is 1000).
pub const MAX_FORCE_SNAPSHOTS: f64 = 1e6;

/// Largest `--speeds` \[V/u*\]: the paper's grid is 5-15; at tau* = 1 (the
/// largest `--shields`) 1000 u* is about 1300 sqrt(gD), beyond the splash
/// table's 1000 sqrt(gD).
pub const MAX_SPEED_OVER_U_STAR: f64 = 1000.0;
/// Largest `--shields`: tau* = 1, far beyond the paper's 0.05 (sheet flow
/// sets in near 0.1-1).
pub const MAX_SHIELDS: f64 = 1.0;
/// Largest number of impacts (or beds, or traced impacts) per condition,
/// as `aeolian splash-validation --impacts`: 10^5 impacts of a condition
/// are months of DEM on one core (docs/performance.md).
pub const MAX_RUNS_PER_CONDITION: usize = 100_000;

/// Mean of the finite values (NaN if none).
pub fn finite_mean(x: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = x.filter(|v| v.is_finite()).collect();
    if v.is_empty() {
        f64::NAN
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

/// Figure files beside `out`: `<stem>_figN_<name>.svg`.
pub fn figure_path(out: &Path, name: &str) -> PathBuf {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().to_string())
        .unwrap_or_else(|| "seed_figures".into());
    out.with_file_name(format!("{stem}_{name}.svg"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> Grid {
        Grid {
            angles: vec![5.0, 10.0],
            speeds: vec![5.0, 10.0, 15.0],
            shields: vec![0.01, 0.03],
        }
    }

    #[test]
    fn grid_index_inverts_cell() {
        let g = grid();
        assert_eq!(g.len(), 12);
        let mut seen = vec![false; g.len()];
        for a in 0..2 {
            for v in 0..3 {
                for s in 0..2 {
                    let c = g.cell(a, v, s);
                    assert_eq!(g.index(c), (a, v, s));
                    seen[c] = true;
                }
            }
        }
        assert!(seen.iter().all(|x| *x));
    }

    #[test]
    fn plan_validation_names_the_option() {
        let ok = Plan::quick(1e-3, 1e-5, 0.01);
        ok.validate().unwrap();
        assert_eq!(ok.trace_interval, QUICK_TRACE_INTERVAL);
        let mut p = ok.clone();
        p.grid.angles = vec![0.0];
        assert!(p.validate().unwrap_err().to_string().contains("--angles"));
        let mut p = ok.clone();
        p.grid.speeds = vec![f64::NAN];
        assert!(p.validate().unwrap_err().to_string().contains("--speeds"));
        let mut p = ok.clone();
        p.grid.shields = vec![1.5];
        assert!(p.validate().unwrap_err().to_string().contains("--shields"));
        let mut p = ok.clone();
        p.beds = 0;
        assert!(p.validate().unwrap_err().to_string().contains("--beds"));
        // bounded above too, before any work: 10^8 impacts ran for years
        let mut p = ok.clone();
        p.pdf_realizations = 100_000_000;
        let e = p.validate().unwrap_err().to_string();
        assert!(
            e.contains("--pdf-realizations") && e.contains("100000]"),
            "{e}"
        );
        let mut p = ok.clone();
        p.grid.speeds = vec![5.0, 1e9];
        assert!(
            p.validate()
                .unwrap_err()
                .to_string()
                .contains("--speeds[1]")
        );
        let mut p = ok.clone();
        p.force_interval = 1e300;
        assert!(
            p.validate()
                .unwrap_err()
                .to_string()
                .contains("--force-interval")
        );
        let mut p = ok;
        p.force_window = f64::INFINITY;
        assert!(
            p.validate()
                .unwrap_err()
                .to_string()
                .contains("--force-window")
        );
    }

    #[test]
    fn finite_mean_skips_nan() {
        assert_eq!(finite_mean([1.0, f64::NAN, 3.0].into_iter()), 2.0);
        assert!(finite_mean([f64::NAN].into_iter()).is_nan());
    }

    #[test]
    fn figure_paths_sit_beside_the_file() {
        let p = figure_path(Path::new("/a/b/run.h5"), "fig1_mobility");
        assert_eq!(p, PathBuf::from("/a/b/run_fig1_mobility.svg"));
    }
}

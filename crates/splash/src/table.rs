//! The splash table: axes, per-cell statistics, raw samples, interpolation of
//! the moments and sampling from the empirical distributions.

use aeolian_core::output::Provenance;
use aeolian_core::validate;
use rand::{Rng, RngExt};

use crate::axes::{Axes, ClampCounter, ClampCounts, Corners, Side};
use crate::error::{Result, SplashError};
use crate::function::SplashFunction;
use crate::record::{ImpactRecord, SplashDraw};
use crate::stats::{CellStats, Moments};

/// The raw lift-off samples of every cell, flattened with offsets (the same
/// layout as the HDF5 group `/samples`, see docs/hdf5.md).
///
/// Impact `n` (global index) belongs to cell `c` when
/// `impact_offsets[c] <= n < impact_offsets[c + 1]`; its ejecta are
/// `ejecta[ejecta_offsets[n]..ejecta_offsets[n + 1]]`. Velocities in units of
/// `sqrt(g D)`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Samples {
    /// `n_cells + 1` offsets into `rebound`.
    pub impact_offsets: Vec<u64>,
    /// Per impact: the rebound lift-off velocity, or `None`.
    pub rebound: Vec<Option<[f64; 2]>>,
    /// `n_impacts + 1` offsets into `ejecta`.
    pub ejecta_offsets: Vec<u64>,
    /// Ejecta lift-off velocities of every impact, concatenated.
    pub ejecta: Vec<[f64; 2]>,
}

/// One impact of [`Samples`], borrowed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpactView<'a> {
    pub rebound: Option<[f64; 2]>,
    pub ejecta: &'a [[f64; 2]],
}

impl ImpactView<'_> {
    pub fn to_record(&self) -> ImpactRecord {
        ImpactRecord {
            rebound: self.rebound,
            ejecta: self.ejecta.to_vec(),
        }
    }
}

impl Samples {
    /// Flatten per-cell records.
    pub fn from_records(records: &[Vec<ImpactRecord>]) -> Self {
        let mut s = Samples {
            impact_offsets: vec![0],
            ejecta_offsets: vec![0],
            ..Default::default()
        };
        for cell in records {
            for r in cell {
                s.rebound.push(r.rebound);
                s.ejecta.extend_from_slice(&r.ejecta);
                s.ejecta_offsets.push(s.ejecta.len() as u64);
            }
            s.impact_offsets.push(s.rebound.len() as u64);
        }
        s
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.impact_offsets.len().saturating_sub(1)
    }

    /// Number of impacts of `cell`.
    pub fn impacts_in(&self, cell: usize) -> usize {
        (self.impact_offsets[cell + 1] - self.impact_offsets[cell]) as usize
    }

    /// Impact `k` of `cell`.
    pub fn impact(&self, cell: usize, k: usize) -> ImpactView<'_> {
        let n = self.impact_offsets[cell] as usize + k;
        let (a, b) = (
            self.ejecta_offsets[n] as usize,
            self.ejecta_offsets[n + 1] as usize,
        );
        ImpactView {
            rebound: self.rebound[n],
            ejecta: &self.ejecta[a..b],
        }
    }

    /// The records of `cell`, owned.
    pub fn records(&self, cell: usize) -> Vec<ImpactRecord> {
        (0..self.impacts_in(cell))
            .map(|k| self.impact(cell, k).to_record())
            .collect()
    }

    /// Offsets monotone and consistent with the data lengths, and every
    /// lift-off velocity finite?
    pub fn check(&self) -> Result<()> {
        let bad = |m: String| Err(SplashError::Invalid(m));
        let mono = |o: &[u64]| o.first() == Some(&0) && o.windows(2).all(|w| w[0] <= w[1]);
        if !mono(&self.impact_offsets)
            || *self.impact_offsets.last().unwrap() as usize != self.rebound.len()
        {
            return bad("impact_offsets are not monotone from 0 to the number of impacts".into());
        }
        if self.ejecta_offsets.len() != self.rebound.len() + 1
            || !mono(&self.ejecta_offsets)
            || *self.ejecta_offsets.last().unwrap() as usize != self.ejecta.len()
        {
            return bad(
                "ejecta_offsets are not monotone from 0 to the number of ejecta, one per impact"
                    .into(),
            );
        }
        let finite = |v: &[f64; 2]| v[0].is_finite() && v[1].is_finite();
        if let Some((n, v)) = self
            .rebound
            .iter()
            .enumerate()
            .find_map(|(n, r)| r.filter(|v| !finite(v)).map(|v| (n, v)))
        {
            return bad(format!(
                "rebound_velocity of impact {n} is {v:?}: lift-off velocities must be finite"
            ));
        }
        if let Some(k) = self.ejecta.iter().position(|v| !finite(v)) {
            return bad(format!(
                "ejecta_velocity of ejectum {k} is {:?}: lift-off velocities must be finite",
                self.ejecta[k]
            ));
        }
        Ok(())
    }
}

/// The splash-function table (issue 4): the contract between the DEM and the
/// trajectory side. Built from DEM impact records with
/// [`SplashTable::from_records`], stored with [`SplashTable::write_hdf5`] and
/// loaded with [`SplashTable::read_hdf5`] without any DEM code.
///
/// **Moments** ([`SplashFunction::moments`]) are interpolated multilinearly
/// between the cell nodes (exact at nodes); a query outside the grid is
/// clamped onto its boundary and counted ([`SplashTable::clamp_counts`]),
/// never extrapolated.
///
/// **Draws** ([`SplashFunction::draw`]) use stochastic multilinear
/// interpolation: one of the (up to) eight corner cells of the query is chosen
/// with probability equal to its multilinear weight, then one of that cell's
/// stored impacts is chosen uniformly and returned as is (velocities in
/// `sqrt(g D)`, not rescaled to the query speed). Hence the expectation of any
/// per-impact statistic under `draw` is the multilinear interpolation of the
/// cell means, the same as `moments` gives, and at a node `draw` is a
/// bootstrap resample of that cell's DEM impacts. (Conditional statistics
/// such as the mean restitution of rebounds are interpolated as conditional
/// means; under `draw` their expectation is weighted by the corners' rebound
/// probabilities instead, which differs only where those differ.)
#[derive(Debug)]
pub struct SplashTable {
    axes: Axes,
    cells: Vec<CellStats>,
    moments: Vec<Moments>,
    samples: Samples,
    provenance: Provenance,
    clamp: ClampCounter,
    /// The lowest speed row is dead ([`dead_lowest_speed_row`]): a query
    /// slower than it is answered exactly by it, not clamped.
    dead_lowest_row: bool,
}

impl PartialEq for SplashTable {
    /// Equal data and provenance (the clamp counters are not compared).
    /// NaN statistics compare equal to NaN.
    fn eq(&self, other: &Self) -> bool {
        let bits = |c: &[CellStats]| c.iter().map(|s| format!("{s:?}")).collect::<Vec<_>>();
        self.axes == other.axes
            && bits(&self.cells) == bits(&other.cells)
            && self.samples.rebound.len() == other.samples.rebound.len()
            && format!("{:?}", self.samples) == format!("{:?}", other.samples)
            && self.provenance == other.provenance
    }
}

/// Is the lowest speed row of the grid dead: in every one of its cells (every
/// angle and Shields number), no impact gave a rebound or an ejectum?
///
/// A slower impact carries less energy than the row's, so it lifts off no
/// more than the row: the row answers it exactly, and the table need not
/// extend below it. Where the row's speed is below `sqrt(2 g h)`, `h` the
/// lift-off rise (`sqrt(2) sqrt(g D)` for the default 1 D), no grain can rise
/// a lift-off height on the impact's energy at all, so the measured zero is
/// the energy bound and not a sampling accident (docs/model.md §1; the
/// wind's own work on the bed is discounted by the control runs). A row with
/// a single lift-off anywhere is not dead: below it the table is clamped.
pub fn dead_lowest_speed_row(axes: &Axes, cells: &[CellStats]) -> bool {
    let [_, na, nt] = axes.shape();
    (0..na)
        .flat_map(|j| (0..nt).map(move |k| (j, k)))
        .all(|(j, k)| {
            let c = &cells[axes.index(0, j, k)];
            c.n_impacts > 0 && c.n_rebounds == 0 && c.n_ejecta == 0
        })
}

/// Check that `axes` are usable grid axes (non-empty, finite, increasing).
fn check_axes(axes: &Axes) -> Result<()> {
    validate::axis("speeds", &axes.speeds, f64::MIN_POSITIVE, f64::MAX)?;
    validate::axis("angles", &axes.angles, -90.0, 90.0)?;
    validate::axis("shields", &axes.shields, 0.0, f64::MAX)?;
    Ok(())
}

impl SplashTable {
    /// Build the table from the impact records of every cell, in flat cell
    /// order ([`Axes::index`]). Every cell needs at least one impact and every
    /// velocity must be finite.
    pub fn from_records(
        axes: Axes,
        records: &[Vec<ImpactRecord>],
        provenance: Provenance,
    ) -> Result<Self> {
        check_axes(&axes)?;
        if records.len() != axes.len() {
            return Err(SplashError::Invalid(format!(
                "{} cells of records for a grid of {} cells",
                records.len(),
                axes.len()
            )));
        }
        for (c, recs) in records.iter().enumerate() {
            if recs.is_empty() {
                return Err(SplashError::Invalid(format!(
                    "cell {c} {:?} has no impacts",
                    axes.node(c)
                )));
            }
            if let Some(k) = recs.iter().position(|r| !r.is_finite()) {
                return Err(SplashError::Invalid(format!(
                    "cell {c} impact {k} has a non-finite velocity"
                )));
            }
        }
        Self::from_samples(axes, Samples::from_records(records), provenance)
    }

    /// Build the table from flattened samples (statistics are recomputed).
    /// Offsets must be consistent and every velocity finite
    /// ([`Samples::check`]).
    pub fn from_samples(axes: Axes, samples: Samples, provenance: Provenance) -> Result<Self> {
        check_axes(&axes)?;
        samples.check()?;
        if samples.cells() != axes.len() {
            return Err(SplashError::Invalid(format!(
                "samples of {} cells for a grid of {} cells",
                samples.cells(),
                axes.len()
            )));
        }
        let cells: Vec<CellStats> = (0..axes.len())
            .map(|c| CellStats::from_records(&samples.records(c), axes.node(c).0))
            .collect();
        if let Some(c) = cells.iter().position(|s| s.n_impacts == 0) {
            return Err(SplashError::Invalid(format!(
                "cell {c} {:?} has no impacts",
                axes.node(c)
            )));
        }
        let moments = cells.iter().map(CellStats::moments).collect();
        let dead_lowest_row = dead_lowest_speed_row(&axes, &cells);
        Ok(Self {
            axes,
            cells,
            moments,
            samples,
            provenance,
            clamp: ClampCounter::default(),
            dead_lowest_row,
        })
    }

    pub fn axes(&self) -> &Axes {
        &self.axes
    }

    /// Statistics of every cell, in flat cell order.
    pub fn cells(&self) -> &[CellStats] {
        &self.cells
    }

    /// Statistics of cell `(i, j, k)`.
    pub fn cell(&self, i: usize, j: usize, k: usize) -> &CellStats {
        &self.cells[self.axes.index(i, j, k)]
    }

    pub fn samples(&self) -> &Samples {
        &self.samples
    }

    pub fn provenance(&self) -> &Provenance {
        &self.provenance
    }

    /// Total number of impacts stored.
    pub fn n_impacts(&self) -> usize {
        self.samples.rebound.len()
    }

    /// The table of the first `k` impacts of every cell (all of a cell's
    /// impacts where it has fewer), with statistics recomputed: the table a
    /// build with `realizations = k` writes, since realization `r` of a cell
    /// does not depend on how many follow it (`crate::build`). For
    /// convergence studies (`steady.table_impacts`). `k` must be >= 1.
    pub fn first_impacts(&self, k: usize) -> Result<Self> {
        if k == 0 {
            return Err(SplashError::Invalid(
                "first_impacts: keep at least 1 impact per cell".into(),
            ));
        }
        let records: Vec<Vec<ImpactRecord>> = (0..self.samples.cells())
            .map(|c| {
                let n = self.samples.impacts_in(c).min(k);
                (0..n)
                    .map(|i| self.samples.impact(c, i).to_record())
                    .collect()
            })
            .collect();
        Self::from_samples(
            self.axes.clone(),
            Samples::from_records(&records),
            self.provenance.clone(),
        )
    }

    /// Is the lowest speed row dead ([`dead_lowest_speed_row`])? Then a
    /// query slower than that row is not counted as clamped.
    pub fn lowest_speed_row_is_dead(&self) -> bool {
        self.dead_lowest_row
    }

    /// The corners of a query, counted in the clamp counter. A query below
    /// a dead lowest speed row is answered exactly by that row (no lift-off),
    /// so its speed is not counted as clamped; the other axes are.
    fn counted_corners(&self, speed: f64, angle_deg: f64, shields: f64) -> Corners {
        let c = self.axes.corners(speed, angle_deg, shields);
        let mut counted = c;
        if self.dead_lowest_row && c.clamped[0] == Some(Side::Below) {
            counted.clamped[0] = None;
        }
        self.clamp.record(&counted);
        c
    }

    /// Reset the clamp counter (e.g. between the points of a sweep).
    pub fn reset_clamp_counts(&self) {
        self.clamp.reset();
    }
}

impl SplashFunction for SplashTable {
    fn draw(&self, speed: f64, angle_deg: f64, shields: f64, rng: &mut dyn Rng) -> SplashDraw {
        let corners = self.counted_corners(speed, angle_deg, shields);
        let u: f64 = rng.random();
        let mut acc = 0.0;
        // The last corner with positive weight takes any rounding remainder.
        let mut cell = corners
            .cells
            .iter()
            .rev()
            .find(|c| c.1 > 0.0)
            .map(|c| c.0)
            .unwrap_or(corners.cells[0].0);
        for &(c, w) in &corners.cells {
            if w > 0.0 {
                acc += w;
                if u < acc {
                    cell = c;
                    break;
                }
            }
        }
        let k = rng.random_range(0..self.samples.impacts_in(cell));
        self.samples.impact(cell, k).to_record()
    }

    fn moments(&self, speed: f64, angle_deg: f64, shields: f64) -> Moments {
        let corners = self.counted_corners(speed, angle_deg, shields);
        Moments::weighted_sum(corners.cells.iter().map(|&(c, w)| (w, &self.moments[c])))
    }

    fn clamp_counts(&self) -> ClampCounts {
        self.clamp.counts()
    }
}

//! Height-binned profiles of a population of hops.
//!
//! For a population lifting off at the rate `R` \[grains m^-2 s^-1\], every
//! grain in flight spends the time `T_k` in bin `k = [z_k, z_{k+1}]` and moves
//! `X_k` downwind while there. In a steady state the mass per unit bed area in
//! the bin is `R m T_k`, so (summing over the population, each sample with its
//! share `R_i` of the rate):
//!
//! * concentration `c_k = sum_i R_i m T_k,i / (z_{k+1} - z_k)` \[kg/m^3\];
//! * horizontal mass flux `q_k = sum_i R_i m X_k,i / (z_{k+1} - z_k)` \[kg m^-2 s^-1\]
//!   (`int q dz = sum_i R_i m L_i`, the transport rate `Q` \[kg/m/s\]);
//! * at each edge `z_k`, the ascending and descending horizontal momentum
//!   fluxes `M_up(z_k) = sum_i R_i m sum_{upward crossings} v_x` and `M_down`
//!   \[Pa\], and the number fluxes \[m^-2 s^-1\]; the grain-borne shear stress is
//!   the downward flux of horizontal grain momentum, `tau_g = M_down - M_up` \[Pa\].
//!   At the bed, `tau_g(0) = sum_i R_i m (v_x,impact - v_x,liftoff)`.
//!
//! Time above the top edge is kept as an overflow so that the totals are exact.
//! Crossing times come from root finding on the dense output of the integrator,
//! and `X_k` from the dense output of `x`, so the bookkeeping is exact to rounding.

use aeolian_core::ConfigError;
use serde::{Deserialize, Serialize};

use crate::rk::Dense;

/// How the bin edges are spaced (`trajectory.profile_spacing`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Spacing {
    /// Edges `0, z_1, ..., z_n` with `z_1 .. z_n` log-spaced from the lowest edge to the top.
    #[default]
    Log,
    /// Edges `0, top/n, 2 top/n, ..., top`.
    Uniform,
}

/// Bin edges `0 = z_0 < z_1 < ... < z_n` \[m\].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HeightGrid {
    edges: Vec<f64>,
}

impl HeightGrid {
    /// `bins` bins up to `top` \[m\]; for `Log` the first edge above the bed is `lowest` \[m\].
    pub fn new(spacing: Spacing, lowest: f64, top: f64, bins: usize) -> Result<Self, ConfigError> {
        aeolian_core::validate::positive("trajectory.profile_top", top)?;
        aeolian_core::validate::count("trajectory.profile_bins", bins, 1, usize::MAX)?;
        let edges = match spacing {
            Spacing::Uniform => (0..=bins).map(|k| top * k as f64 / bins as f64).collect(),
            Spacing::Log => {
                aeolian_core::validate::open("trajectory.profile_lowest_edge", lowest, 0.0, top)?;
                let mut e = vec![0.0];
                if bins == 1 {
                    e.push(top);
                } else {
                    let r = (top / lowest).ln();
                    for k in 0..bins {
                        e.push(lowest * (r * k as f64 / (bins - 1) as f64).exp());
                    }
                    *e.last_mut().unwrap() = top;
                }
                e
            }
        };
        Self::from_edges(edges)
    }

    /// From explicit edges: `edges[0] = 0`, strictly increasing, finite, at least two.
    pub fn from_edges(edges: Vec<f64>) -> Result<Self, ConfigError> {
        if edges.len() < 2 || edges[0] != 0.0 {
            return Err(ConfigError::new(
                "profile edges",
                format!("{edges:?}"),
                "at least two edges, the first 0",
            ));
        }
        aeolian_core::validate::axis("profile edges", &edges, 0.0, f64::MAX)?;
        Ok(Self { edges })
    }

    /// The edges \[m\].
    pub fn edges(&self) -> &[f64] {
        &self.edges
    }

    /// Number of bins.
    pub fn bins(&self) -> usize {
        self.edges.len() - 1
    }
}

/// Running sums of one or many hops' profile contributions, each weighted by
/// its lift-off rate `R_i` \[m^-2 s^-1\] (raw sums; [`Profiles::new`] turns
/// them into densities). Bin `n` (= the number of bins) is the overflow above the top.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileTally<'g> {
    grid: &'g HeightGrid,
    /// Weight of the hop being flown: its lift-off rate `R_i` \[m^-2 s^-1\].
    pub weight: f64,
    bin: usize,
    /// `sum R_i T_k` \[m^-2\] per bin (+ overflow).
    pub time: Vec<f64>,
    /// `sum R_i X_k` \[m^-1 s^-1\] per bin (+ overflow).
    pub distance: Vec<f64>,
    /// `sum R_i v_x` over upward / downward crossings of each edge \[m^-1 s^-2\].
    pub up_vx: Vec<f64>,
    pub down_vx: Vec<f64>,
    /// `sum R_i` over upward / downward crossings of each edge \[m^-2 s^-1\].
    pub up_count: Vec<f64>,
    pub down_count: Vec<f64>,
}

impl<'g> ProfileTally<'g> {
    /// Empty tally on `grid`.
    pub fn new(grid: &'g HeightGrid) -> Self {
        let (nb, ne) = (grid.bins() + 1, grid.edges.len());
        Self {
            grid,
            weight: 1.0,
            bin: 0,
            time: vec![0.0; nb],
            distance: vec![0.0; nb],
            up_vx: vec![0.0; ne],
            down_vx: vec![0.0; ne],
            up_count: vec![0.0; ne],
            down_count: vec![0.0; ne],
        }
    }

    /// Add `other` (same grid) term by term.
    pub fn add(&mut self, other: &ProfileTally<'_>) {
        let pairs = [
            (&mut self.time, &other.time),
            (&mut self.distance, &other.distance),
            (&mut self.up_vx, &other.up_vx),
            (&mut self.down_vx, &other.down_vx),
            (&mut self.up_count, &other.up_count),
            (&mut self.down_count, &other.down_count),
        ];
        for (a, b) in pairs {
            for (x, y) in a.iter_mut().zip(b) {
                *x += *y;
            }
        }
    }

    /// The grain leaves the bed (crosses edge 0 upward) with horizontal velocity `vx`.
    pub(crate) fn liftoff(&mut self, vx: f64) {
        self.bin = 0;
        self.up_vx[0] += self.weight * vx;
        self.up_count[0] += self.weight;
    }

    /// The grain lands (crosses edge 0 downward) with horizontal velocity
    /// `vx`; `dt`, `dx` are the (tiny) corrections of the landing time and
    /// position beyond the dense output's, spent in the lowest bin.
    pub(crate) fn landing(&mut self, vx: f64, dt: f64, dx: f64) {
        self.time[0] += self.weight * dt;
        self.distance[0] += self.weight * dx;
        self.down_vx[0] += self.weight * vx;
        self.down_count[0] += self.weight;
    }

    /// Account for the part `[ta, tb]` of a step (in units of the step, dense
    /// output `d`) on which `z` is monotone.
    #[allow(clippy::needless_range_loop)] // k is the edge index of several arrays
    pub(crate) fn piece(&mut self, d: &Dense, ta: f64, tb: f64) {
        if tb <= ta {
            return;
        }
        let (za, zb) = (d.value(1, ta), d.value(1, tb));
        let e = &self.grid.edges;
        let w = self.weight;
        let mut t = ta;
        let mut x = d.value(0, ta);
        // An edge e is crossed upward when z goes from <= e to > e, downward
        // when z goes from > e to <= e (edge 0, the bed, is handled by
        // liftoff/landing).
        if zb > za {
            let first = edges_below(e, za, self.bin + 1).max(1);
            let last = edges_below(e, zb, first);
            let mut z = za;
            for k in first..last {
                let tc = d.crossing_between(1, e[k], (t, z), (tb, zb));
                z = e[k];
                let xc = d.value(0, tc);
                self.time[self.bin] += w * (tc - t) * d.h;
                self.distance[self.bin] += w * (xc - x);
                let vx = d.value(2, tc);
                self.up_vx[k] += w * vx;
                self.up_count[k] += w;
                self.bin = k;
                t = tc;
                x = xc;
            }
        } else if zb < za {
            let last = edges_below(e, za, self.bin + 1);
            let first = edges_below(e, zb, last).max(1);
            let mut z = za;
            for k in (first..last).rev() {
                let tc = d.crossing_between(1, e[k], (t, z), (tb, zb));
                z = e[k];
                let xc = d.value(0, tc);
                self.time[self.bin] += w * (tc - t) * d.h;
                self.distance[self.bin] += w * (xc - x);
                let vx = d.value(2, tc);
                self.down_vx[k] += w * vx;
                self.down_count[k] += w;
                self.bin = k - 1;
                t = tc;
                x = xc;
            }
        }
        self.time[self.bin] += w * (tb - t) * d.h;
        self.distance[self.bin] += w * (d.value(0, tb) - x);
    }
}

/// The number of `edges` below `z` (`edges.partition_point(|&e| e < z)`),
/// found by walking from the guess `from` (clamped to the edges): a hop
/// crosses a few edges per step, so the walk from the bin it is in takes as
/// many comparisons as edges crossed, where a binary search over the grid
/// takes its logarithm every time. The result does not depend on `from`.
fn edges_below(edges: &[f64], z: f64, from: usize) -> usize {
    let mut k = from.min(edges.len());
    while k > 0 && edges[k - 1] >= z {
        k -= 1;
    }
    while k < edges.len() && edges[k] < z {
        k += 1;
    }
    k
}

/// Height profiles of a steady population of hops (see the module doc).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Profiles {
    /// Bin edges `z_k` \[m\], `edges[0] = 0` (the bed).
    pub edges: Vec<f64>,
    /// Mass concentration per bin \[kg/m^3\].
    pub concentration: Vec<f64>,
    /// Horizontal mass flux per bin \[kg m^-2 s^-1\].
    pub mass_flux: Vec<f64>,
    /// Ascending grains' horizontal momentum flux across each edge, `sum R m v_x` \[Pa\].
    pub momentum_flux_up: Vec<f64>,
    /// Descending grains' horizontal momentum flux across each edge \[Pa\].
    pub momentum_flux_down: Vec<f64>,
    /// Grains crossing each edge upward per unit area and time \[m^-2 s^-1\].
    pub number_flux_up: Vec<f64>,
    /// Grains crossing each edge downward per unit area and time \[m^-2 s^-1\].
    pub number_flux_down: Vec<f64>,
    /// Mass in flight above the top edge per unit bed area \[kg/m^2\].
    pub mass_above_top: f64,
    /// Horizontal transport above the top edge \[kg m^-1 s^-1\].
    pub transport_above_top: f64,
}

impl Profiles {
    /// Densities from a tally, for grains of mass `m` \[kg\].
    pub fn new(tally: &ProfileTally<'_>, grain_mass: f64) -> Self {
        let e = &tally.grid.edges;
        let n = e.len() - 1;
        let width = |k: usize| e[k + 1] - e[k];
        Self {
            edges: e.clone(),
            concentration: (0..n)
                .map(|k| grain_mass * tally.time[k] / width(k))
                .collect(),
            mass_flux: (0..n)
                .map(|k| grain_mass * tally.distance[k] / width(k))
                .collect(),
            momentum_flux_up: tally.up_vx.iter().map(|v| grain_mass * v).collect(),
            momentum_flux_down: tally.down_vx.iter().map(|v| grain_mass * v).collect(),
            number_flux_up: tally.up_count.clone(),
            number_flux_down: tally.down_count.clone(),
            mass_above_top: grain_mass * tally.time[n],
            transport_above_top: grain_mass * tally.distance[n],
        }
    }

    /// Grain-borne shear stress at each edge, `tau_g = M_down - M_up` \[Pa\].
    pub fn grain_stress(&self) -> Vec<f64> {
        self.momentum_flux_down
            .iter()
            .zip(&self.momentum_flux_up)
            .map(|(d, u)| d - u)
            .collect()
    }

    /// Transport rate `Q = int q dz` \[kg m^-1 s^-1\] (including the overflow above the top).
    pub fn transport_rate(&self) -> f64 {
        let mut q = 0.0;
        for (k, v) in self.mass_flux.iter().enumerate() {
            q += v * (self.edges[k + 1] - self.edges[k]);
        }
        q + self.transport_above_top
    }

    /// Mass in flight per unit bed area `int c dz` \[kg/m^2\] (including the overflow).
    pub fn mass_in_flight(&self) -> f64 {
        let mut m = 0.0;
        for (k, v) in self.concentration.iter().enumerate() {
            m += v * (self.edges[k + 1] - self.edges[k]);
        }
        m + self.mass_above_top
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The walk from any guess finds the binary search's count, including
    /// heights on an edge, below the bed and above the top.
    #[test]
    fn edge_walk_is_the_partition_point() {
        let g = HeightGrid::new(Spacing::Log, 1e-4, 1.0, 7).unwrap();
        let e = g.edges();
        let mut heights = vec![-1.0, 0.0, 5e-5, 2.0];
        for (k, v) in e.iter().enumerate() {
            heights.push(*v);
            if k + 1 < e.len() {
                heights.push(0.5 * (v + e[k + 1]));
            }
        }
        for z in heights {
            let expect = e.partition_point(|&v| v < z);
            for from in 0..e.len() + 3 {
                assert_eq!(edges_below(e, z, from), expect, "z {z}, from {from}");
            }
        }
    }

    #[test]
    fn grids() {
        let g = HeightGrid::new(Spacing::Log, 1e-4, 1.0, 5).unwrap();
        let e = g.edges();
        assert_eq!(e.len(), 6);
        assert_eq!(e[0], 0.0);
        assert!((e[1] - 1e-4).abs() < 1e-18 && e[5] == 1.0);
        assert!((e[3] / e[2] - 10.0).abs() < 1e-12);
        let g = HeightGrid::new(Spacing::Uniform, 0.5, 1.0, 4).unwrap();
        assert_eq!(g.edges(), &[0.0, 0.25, 0.5, 0.75, 1.0]);
        assert!(HeightGrid::from_edges(vec![0.0, 0.1, 0.1]).is_err());
        assert!(HeightGrid::from_edges(vec![0.1, 0.2]).is_err());
    }
}

//! The broad phase: a periodic cell grid feeding a Verlet list of the pairs
//! within the contact cutoff plus a skin, the contact history (each pair's
//! tangential spring, carried from list to list while the pair stays in it),
//! and, from the same neighbour search, the shielding factors of every
//! mobile grain ([`crate::shielding`]).
//!
//! Owns the pair list, the positions at the last build (the skin criterion)
//! and the rebuild counter. It reads the grain arrays ([`crate::grains`]) and
//! writes only two things there: the periodic coordinates, wrapped into
//! `[0, L)` at each build, and the shielding factors.

use nalgebra::Vector3;

use crate::grains::Grains;
pub use crate::kernel::Pair;
use crate::shielding::{uncovered_disk_fraction, uncovered_interval_fraction};
use crate::space::{Vect, from3, to3, up};

/// Silhouettes of a grain's neighbours for the shielding factors: chords
/// `(centre, radius)` in 2D, disks in 3D, upwind and above.
#[derive(Debug, Default)]
struct ShieldScratch {
    chords_upwind: Vec<(f64, f64)>,
    chords_above: Vec<(f64, f64)>,
    disks_upwind: Vec<([f64; 2], f64)>,
    disks_above: Vec<([f64; 2], f64)>,
}

/// The Verlet list with its contact history.
#[derive(Debug, Clone)]
pub struct Neighbours<const D: usize> {
    pub(crate) pairs: Vec<Pair<D>>,
    /// Positions at the last build.
    pub(crate) ref_pos: Vec<Vect<D>>,
    pub(crate) need_rebuild: bool,
    pub(crate) rebuilds: u64,
    /// Verlet skin \[m\].
    pub(crate) skin: f64,
    /// Radius of the shielding neighbourhood \[m\].
    pub(crate) shielding_radius: f64,
    /// Whether the last build computed the shielding factors (it does only
    /// when asked: without a wind on the bed nothing reads them).
    pub(crate) shielded: bool,
}

impl<const D: usize> Neighbours<D> {
    /// An empty list that is built at the first force evaluation.
    pub fn new(skin: f64, shielding_radius: f64) -> Self {
        Self {
            pairs: vec![],
            ref_pos: vec![],
            need_rebuild: true,
            rebuilds: 0,
            skin,
            shielding_radius,
            shielded: false,
        }
    }

    /// Rescale every stored tangential spring by `f` (a change of `k_t`).
    pub(crate) fn rescale_springs(&mut self, f: f64) {
        for p in self.pairs.iter_mut() {
            p.xi *= f;
        }
    }

    /// The tangential springs of the open contacts, `(i, j, xi)` sorted by
    /// `(i, j)` (for storing a bed with its frictional state).
    pub fn contact_history(&self) -> Vec<(u32, u32, [f64; 3])> {
        self.pairs
            .iter()
            .filter(|p| p.xi != Vect::<D>::zeros())
            .map(|p| {
                let xi = to3(&p.xi);
                (p.i, p.j, [xi[0], xi[1], xi[2]])
            })
            .collect()
    }

    /// Restore tangential springs saved by [`Self::contact_history`]; they are
    /// attached to their pairs at the next build (rolling springs are not
    /// stored with a bed: they restart from zero).
    pub fn seed_history(&mut self, history: &[(u32, u32, [f64; 3])]) {
        self.pairs = history
            .iter()
            .map(|&(i, j, xi)| Pair {
                i,
                j,
                shift: Vect::zeros(),
                xi: from3(&Vector3::new(xi[0], xi[1], xi[2])),
                xi_roll: Vect::zeros(),
            })
            .collect();
        self.pairs.sort_by_key(|p| (p.i, p.j));
        self.need_rebuild = true;
    }

    /// Rebuild the Verlet list on a periodic cell grid, and with `shield` the
    /// shielding factors of the mobile grains (the bed drag and lift are their
    /// only readers: without a wind on the bed the search skips the wider
    /// shielding neighbourhood; the pair list is the same either way).
    #[inline(never)]
    #[allow(clippy::needless_range_loop)] // index loops over several arrays
    pub(crate) fn rebuild(&mut self, g: &mut Grains<D>, period: [f64; 2], shield: bool) {
        self.rebuilds += 1;
        self.shielded = shield;
        let n = g.len();
        let np = D - 1;
        // wrap periodic coordinates into [0, L)
        for i in 0..n {
            for a in 0..np {
                let l = period[a];
                let x = g.pos[i][a];
                if !(0.0..l).contains(&x) {
                    g.pos[i][a] = x.rem_euclid(l);
                }
            }
        }
        let rmax = g.max_radius();
        let contact_cut = 2.0 * rmax + self.skin;
        // cells at least a contact cutoff wide and at least half the shielding
        // radius; the shielding neighbourhood then spans `reach` (<= 2) cells
        // each way, fewer candidates than cells as wide as the shielding radius
        let (cell, reach) = if shield {
            let cell = contact_cut.max(0.5 * self.shielding_radius);
            (cell, ((self.shielding_radius / cell).ceil() as i64).max(1))
        } else {
            (contact_cut, 1)
        };
        let mut ncell = [1usize; 3];
        for a in 0..np {
            ncell[a] = ((period[a] / cell).floor() as usize).max(1);
        }
        let zk = up::<D>();
        let (mut zmin, mut zmax) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..n {
            if g.active[i] {
                zmin = zmin.min(g.pos[i][zk]);
                zmax = zmax.max(g.pos[i][zk]);
            }
        }
        if !zmin.is_finite() {
            self.pairs.clear();
            self.ref_pos = g.pos.clone();
            self.need_rebuild = false;
            return;
        }
        ncell[np] = (((zmax - zmin) / cell).floor() as usize) + 1;
        let cell_w: [f64; 2] = [
            period[0] / ncell[0] as f64,
            if np > 1 {
                period[1] / ncell[1] as f64
            } else {
                1.0
            },
        ];
        let coords = |p: &Vect<D>| -> [usize; 3] {
            let mut c = [0usize; 3];
            for a in 0..np {
                c[a] = ((p[a] / cell_w[a]) as usize).min(ncell[a] - 1);
            }
            c[np] = (((p[zk] - zmin) / cell) as usize).min(ncell[np] - 1);
            c
        };
        let flat = |c: [usize; 3]| c[0] + ncell[0] * (c[1] + ncell[1] * c[2]);
        let total = ncell[0] * ncell[1] * ncell[2];
        // counting sort of active grains into cells
        let mut start = vec![0u32; total + 1];
        let mut cell_of = vec![usize::MAX; n];
        for i in 0..n {
            if g.active[i] {
                let c = flat(coords(&g.pos[i]));
                cell_of[i] = c;
                start[c + 1] += 1;
            }
        }
        for c in 0..total {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut items = vec![0u32; start[total] as usize];
        for i in 0..n {
            if cell_of[i] != usize::MAX {
                let c = cell_of[i];
                items[fill[c] as usize] = i as u32;
                fill[c] += 1;
            }
        }
        // neighbour search
        let old = std::mem::take(&mut self.pairs);
        let mut old_k = 0usize;
        let mut pairs: Vec<Pair<D>> = Vec::with_capacity(old.len().max(n * 4));
        let mut near: Vec<(usize, Vect<D>)> = Vec::with_capacity(32);
        let mut mine: Vec<(u32, Vect<D>)> = Vec::with_capacity(16);
        let shield2 = self.shielding_radius * self.shielding_radius;
        let offsets: Vec<[i64; 3]> = {
            let mut v = vec![];
            // in 2D the axes are (x, z): axis 1 of the grid (unused) stays 0
            for dz in -reach..=reach {
                for dy in if np > 1 { -reach..=reach } else { 0..=0 } {
                    for dx in -reach..=reach {
                        v.push([dx, dy, dz]);
                    }
                }
            }
            v
        };
        // with fewer than 2 reach + 1 cells along a periodic axis the same cell
        // can be reached twice; it is then visited once, and images are
        // handled by the minimum-image shift below
        let may_repeat = (0..np).any(|a| (ncell[a] as i64) < 2 * reach + 1);
        let mut seen_cells: Vec<usize> = Vec::with_capacity(offsets.len());
        let mut scratch = ShieldScratch::default();
        for i in 0..n {
            if !g.active[i] {
                continue;
            }
            let ci = coords(&g.pos[i]);
            near.clear();
            mine.clear();
            seen_cells.clear();
            for off in &offsets {
                let mut c = [0usize; 3];
                let mut shift = Vect::<D>::zeros();
                let mut ok = true;
                for a in 0..np {
                    let raw = ci[a] as i64 + off[a];
                    let m = ncell[a] as i64;
                    // (the integer division only for cells across the boundary)
                    let (wrapped, images) = if (0..m).contains(&raw) {
                        (raw, 0)
                    } else {
                        let w = raw.rem_euclid(m);
                        (w, (raw - w) / m)
                    };
                    shift[a] = images as f64 * period[a];
                    c[a] = wrapped as usize;
                }
                let rz = ci[np] as i64 + off[2];
                if rz < 0 || rz >= ncell[np] as i64 {
                    ok = false;
                }
                if !ok {
                    continue;
                }
                c[np] = rz as usize;
                let fc = flat(c);
                if may_repeat {
                    if seen_cells.contains(&fc) {
                        continue;
                    }
                    seen_cells.push(fc);
                }
                for &j in &items[start[fc] as usize..start[fc + 1] as usize] {
                    let j = j as usize;
                    if j == i {
                        continue;
                    }
                    // minimum image
                    let mut d = g.pos[j] - g.pos[i];
                    let mut sh = shift;
                    for a in 0..np {
                        let l = period[a];
                        let x = d[a] + sh[a];
                        // round(x / l) is 0 for |x| < l / 4: skip the division
                        if x.abs() >= 0.25 * l {
                            let k = (x / l).round();
                            sh[a] -= k * l;
                        }
                    }
                    d += sh;
                    let r2 = d.norm_squared();
                    if shield && r2 < shield2 {
                        near.push((j, sh));
                    }
                    let cut = g.radius[i] + g.radius[j] + self.skin;
                    if j > i && r2 < cut * cut && !(g.fixed[i] && g.fixed[j]) {
                        mine.push((j as u32, sh));
                    }
                }
            }
            mine.sort_by_key(|p| p.0);
            for &(j, sh) in &mine {
                // carry the tangential spring over from the old list (both sorted by (i, j))
                let key = (i as u32, j);
                while old_k < old.len() && (old[old_k].i, old[old_k].j) < key {
                    old_k += 1;
                }
                let (xi, xi_roll) = if old_k < old.len() && (old[old_k].i, old[old_k].j) == key {
                    (old[old_k].xi, old[old_k].xi_roll)
                } else {
                    (Vect::zeros(), Vect::zeros())
                };
                pairs.push(Pair {
                    i: i as u32,
                    j,
                    shift: sh,
                    xi,
                    xi_roll,
                });
            }
            if shield && g.mobile(i) {
                let (ed, el) = shielding_of(g, i, &near, &mut scratch);
                g.eps_drag[i] = ed;
                g.eps_lift[i] = el;
            }
        }
        self.pairs = pairs;
        self.ref_pos.clone_from(&g.pos);
        self.need_rebuild = false;
    }
}

/// Shielding factors of grain `i` from its neighbours within the
/// shielding radius (`near`: index and periodic shift); `scratch` holds
/// the silhouettes (reused from grain to grain).
fn shielding_of<const D: usize>(
    g: &Grains<D>,
    i: usize,
    near: &[(usize, Vect<D>)],
    scratch: &mut ShieldScratch,
) -> (f64, f64) {
    let zk = up::<D>();
    let pi = g.pos[i];
    let ri = g.radius[i];
    if D == 2 {
        let (upwind, above) = (&mut scratch.chords_upwind, &mut scratch.chords_above);
        upwind.clear();
        above.clear();
        // silhouettes that miss grain i's (centres at least r_i + r_j apart
        // in the plane) hide none of it and are left out
        for &(j, sh) in near {
            let pj = g.pos[j] + sh;
            let reach = ri + g.radius[j];
            if pj[0] < pi[0] && (pj[zk] - pi[zk]).abs() < reach {
                upwind.push((pj[zk], g.radius[j]));
            }
            if pj[zk] > pi[zk] && (pj[0] - pi[0]).abs() < reach {
                above.push((pj[0], g.radius[j]));
            }
        }
        (
            uncovered_interval_fraction(pi[zk], ri, upwind),
            uncovered_interval_fraction(pi[0], ri, above),
        )
    } else {
        let (upwind, above) = (&mut scratch.disks_upwind, &mut scratch.disks_above);
        upwind.clear();
        above.clear();
        // silhouettes that miss grain i's (centres at least r_i + r_j apart
        // in the plane) hide none of it and are left out
        let misses = |a: f64, b: f64, reach: f64| a * a + b * b >= reach * reach;
        for &(j, sh) in near {
            let pj = g.pos[j] + sh;
            let reach = ri + g.radius[j];
            if pj[0] < pi[0] && !misses(pj[1] - pi[1], pj[2] - pi[2], reach) {
                upwind.push(([pj[1], pj[2]], g.radius[j]));
            }
            if pj[2] > pi[2] && !misses(pj[0] - pi[0], pj[1] - pi[1], reach) {
                above.push(([pj[0], pj[1]], g.radius[j]));
            }
        }
        (
            uncovered_disk_fraction([pi[1], pi[2]], ri, upwind),
            uncovered_disk_fraction([pi[0], pi[1]], ri, above),
        )
    }
}

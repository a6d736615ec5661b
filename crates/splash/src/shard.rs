//! Splitting a table build into shards, and merging the shards' cell stores.
//!
//! Shard `K/N` owns the cells `c` with `c % N == K` (round robin over the
//! flat index, so that every shard gets a similar mix of cheap slow and
//! expensive fast impacts). Since a cell's records depend only on the seed
//! and the cell, [`merge`] of the stores of any set of shards that together
//! cover the grid gives the table of the one-machine build, bit for bit,
//! whatever the number of shards and the order in which they finished.
//!
//! A merge refuses a store or a cell of another build (other config, seed,
//! version or commit) and names the cell and the config keys that differ
//! ([`ProvenanceDiff`]); it refuses a grid with cells that no store holds,
//! naming them.

use std::fmt;
use std::path::{Path, PathBuf};

use aeolian_core::ConfigError;
use aeolian_core::output::Provenance;

use crate::axes::Axes;
use crate::error::{Result, SplashError};
use crate::record::ImpactRecord;
use crate::store::CellStore;
use crate::table::SplashTable;

/// Largest number of shards (a Slurm array is usually capped far below).
pub const MAX_SHARDS: usize = 1_000_000;

/// Shard `index` of `count`: the cells `c` with `c % count == index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// Which shard, in `[0, count)` (Slurm's `SLURM_ARRAY_TASK_ID`).
    pub index: usize,
    /// Number of shards, in `[1, MAX_SHARDS]`.
    pub count: usize,
}

impl Shard {
    /// The whole grid (a one-machine build).
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Shard `index` of `count`, checked.
    pub fn new(index: usize, count: usize) -> std::result::Result<Self, ConfigError> {
        if !(1..=MAX_SHARDS).contains(&count) {
            return Err(ConfigError::new(
                "shard count N",
                count,
                format!("[1, {MAX_SHARDS}]"),
            ));
        }
        if index >= count {
            return Err(ConfigError::new(
                "shard index K",
                index,
                format!("[0, {}] (K/N with 0 <= K < N)", count - 1),
            ));
        }
        Ok(Self { index, count })
    }

    /// Parse `K/N`.
    pub fn parse(s: &str) -> std::result::Result<Self, ConfigError> {
        let bad = || {
            ConfigError::new(
                "--shard",
                s,
                format!("K/N with integers 0 <= K < N <= {MAX_SHARDS}, e.g. 0/4"),
            )
        };
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let k = k.trim().parse().map_err(|_| bad())?;
        let n = n.trim().parse().map_err(|_| bad())?;
        Self::new(k, n).map_err(|_| bad())
    }

    /// Does this shard own `cell`?
    pub fn owns(&self, cell: usize) -> bool {
        cell % self.count == self.index
    }

    /// The cells of a grid of `n` cells this shard owns, ascending.
    pub fn cells(&self, n: usize) -> Vec<usize> {
        (self.index..n).step_by(self.count).collect()
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// Default cell store of a build writing the table `out`: `<out>.cells` for
/// the one-machine build (`None`), `<out>.shard-K-of-N.cells` for shard `K/N`.
pub fn default_cells_dir(out: &Path, shard: Option<Shard>) -> PathBuf {
    let mut s = out.as_os_str().to_owned();
    match shard {
        None => s.push(".cells"),
        Some(sh) => s.push(format!(".shard-{}-of-{}.cells", sh.index, sh.count)),
    }
    PathBuf::from(s)
}

/// How two provenances differ: the config keys (dotted, with both values)
/// and the other build fields (seed, crate version, git commit). The
/// creation time is not compared: a resumed or sharded build adopts it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ProvenanceDiff {
    /// `(key, value in a, value in b)`, keys sorted.
    pub entries: Vec<(String, String, String)>,
}

impl ProvenanceDiff {
    /// Compare `a` (e.g. the stored build) with `b` (e.g. this build).
    pub fn between(a: &Provenance, b: &Provenance) -> Self {
        let mut entries = config_differences(&a.config_toml, &b.config_toml);
        let mut field = |name: &str, x: String, y: String| {
            if x != y {
                entries.push((name.to_string(), x, y));
            }
        };
        field("seed", a.seed.to_string(), b.seed.to_string());
        field(
            "crate_version",
            a.crate_version.clone(),
            b.crate_version.clone(),
        );
        field("git_commit", a.git_commit.clone(), b.git_commit.clone());
        Self { entries }
    }

    /// No difference.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

/// At most this many differences are spelled out in a message.
const MAX_LISTED: usize = 8;

impl fmt::Display for ProvenanceDiff {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, (k, a, b)) in self.entries.iter().take(MAX_LISTED).enumerate() {
            if i > 0 {
                write!(f, "; ")?;
            }
            write!(f, "{k}: {a} vs {b}")?;
        }
        if self.entries.len() > MAX_LISTED {
            write!(f, "; and {} more", self.entries.len() - MAX_LISTED)?;
        }
        Ok(())
    }
}

/// The dotted keys whose values differ between two TOML texts (absent keys
/// shown as `(absent)`). Text that does not parse as TOML is compared whole.
fn config_differences(a: &str, b: &str) -> Vec<(String, String, String)> {
    let (Ok(ta), Ok(tb)) = (a.parse::<toml::Table>(), b.parse::<toml::Table>()) else {
        return if a == b {
            vec![]
        } else {
            vec![(
                "config_toml".into(),
                format!("{} bytes", a.len()),
                format!("{} bytes", b.len()),
            )]
        };
    };
    let (mut fa, mut fb) = (Vec::new(), Vec::new());
    flatten("", &toml::Value::Table(ta), &mut fa);
    flatten("", &toml::Value::Table(tb), &mut fb);
    let fa: std::collections::BTreeMap<_, _> = fa.into_iter().collect();
    let fb: std::collections::BTreeMap<_, _> = fb.into_iter().collect();
    let absent = || "(absent)".to_string();
    let mut keys: Vec<&String> = fa.keys().chain(fb.keys()).collect();
    keys.sort();
    keys.dedup();
    keys.into_iter()
        .filter_map(|k| {
            let (x, y) = (fa.get(k), fb.get(k));
            (x != y).then(|| {
                (
                    k.clone(),
                    x.cloned().unwrap_or_else(absent),
                    y.cloned().unwrap_or_else(absent),
                )
            })
        })
        .collect()
}

/// Leaves of a TOML value as `(dotted key, value as TOML text)`; arrays are
/// leaves.
fn flatten(prefix: &str, v: &toml::Value, out: &mut Vec<(String, String)>) {
    match v {
        toml::Value::Table(t) => {
            for (k, v) in t {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, v, out);
            }
        }
        leaf => out.push((prefix.to_string(), leaf.to_string())),
    }
}

/// Where the cells of a grid stand across a set of stores.
#[derive(Debug, Clone, PartialEq)]
pub struct Status {
    /// The grid.
    pub axes: Axes,
    /// Per store: its path, its shard, the cells of its shard and how many are done.
    pub stores: Vec<StoreStatus>,
    /// Cells that no store holds yet, ascending.
    pub missing: Vec<usize>,
}

/// One store of a [`Status`].
#[derive(Debug, Clone, PartialEq)]
pub struct StoreStatus {
    pub path: PathBuf,
    pub shard: Shard,
    /// Cells the shard owns.
    pub cells: usize,
    /// Of those, finished.
    pub done: usize,
}

impl Status {
    /// Cells finished in at least one store.
    pub fn done(&self) -> usize {
        self.axes.len() - self.missing.len()
    }
}

/// Open every store for reading and check that they belong to one build (same
/// provenance except the creation time, same grid) and that their finished
/// cells are sound ([`CellStore::verify`]). The first store is the
/// reference.
fn open_all(dirs: &[PathBuf]) -> Result<Vec<CellStore>> {
    let Some(first) = dirs.first() else {
        return Err(SplashError::Invalid("no cell store given".into()));
    };
    let reference = CellStore::open_read(first)?;
    let mut stores = vec![];
    for d in &dirs[1..] {
        let s = CellStore::open_read(d)?;
        check_same_build(&reference, &s)?;
        stores.push(s);
    }
    stores.insert(0, reference);
    for s in &stores {
        s.verify()?;
    }
    Ok(stores)
}

/// Refuse a store `s` of another build than `reference`, naming its cells.
fn check_same_build(reference: &CellStore, s: &CellStore) -> Result<()> {
    let diff = ProvenanceDiff::between(reference.provenance(), s.provenance());
    let (ra, sa) = (reference.axes(), s.axes());
    if diff.is_empty() && ra == sa {
        return Ok(());
    }
    let cells = s.manifest().shard.cells(sa.len());
    let differences = if ra != sa {
        let mut d = diff.to_string();
        if !d.is_empty() {
            d.push_str("; ");
        }
        d.push_str(&format!(
            "grid: {} x {} x {} vs {} x {} x {} cells (or other node values)",
            ra.speeds.len(),
            ra.angles.len(),
            ra.shields.len(),
            sa.speeds.len(),
            sa.angles.len(),
            sa.shields.len()
        ));
        d
    } else {
        diff.to_string()
    };
    Err(SplashError::ForeignStore {
        store: s.dir().to_path_buf(),
        reference: reference.dir().to_path_buf(),
        cells: describe_cells(&cells, sa),
        differences,
    })
}

/// `cell 3 (V = 20 sqrt(gD), alpha = 30 deg, tau* = 0)`, for at most a few
/// cells.
pub fn describe_cells(cells: &[usize], axes: &Axes) -> String {
    let mut s = cells
        .iter()
        .take(MAX_LISTED)
        .map(|&c| describe_cell(c, axes))
        .collect::<Vec<_>>()
        .join(", ");
    if cells.len() > MAX_LISTED {
        s.push_str(&format!(" and {} more", cells.len() - MAX_LISTED));
    }
    s
}

/// One cell with its node values.
pub fn describe_cell(cell: usize, axes: &Axes) -> String {
    if cell >= axes.len() {
        return format!("cell {cell}");
    }
    let (v, a, t) = axes.node(cell);
    format!("cell {cell} (V = {v} sqrt(gD), alpha = {a} deg, tau* = {t})")
}

/// Where the cells stand across `dirs` (stores of one build; read while the
/// shards run: nothing is locked).
pub fn status(dirs: &[PathBuf]) -> Result<Status> {
    let stores = open_all(dirs)?;
    let axes = stores[0].axes().clone();
    let per_store = stores
        .iter()
        .map(|s| {
            let own = s.manifest().shard.cells(axes.len());
            StoreStatus {
                path: s.dir().to_path_buf(),
                shard: s.manifest().shard,
                cells: own.len(),
                done: own.iter().filter(|&&c| s.is_done(c)).count(),
            }
        })
        .collect();
    let missing = (0..axes.len())
        .filter(|&c| !stores.iter().any(|s| s.is_done(c)))
        .collect();
    Ok(Status {
        axes,
        stores: per_store,
        missing,
    })
}

/// Assemble the table from the stores `dirs` of one build.
///
/// Every cell must be finished in at least one store; a cell present in
/// several stores must hold the same records in each (a build is
/// deterministic). Every cell file must carry the build's provenance. The
/// table carries the first store's provenance. Stores being written (a build
/// holds their lock) are refused.
pub fn merge(dirs: &[PathBuf]) -> Result<SplashTable> {
    let stores = open_all(dirs)?;
    for s in &stores {
        s.check_not_written()?;
    }
    merge_stores(&stores.iter().collect::<Vec<_>>())
}

/// [`merge`] of open stores of one build (checked by the caller).
pub(crate) fn merge_stores(stores: &[&CellStore]) -> Result<SplashTable> {
    let reference = stores[0];
    let axes = reference.axes().clone();
    let missing: Vec<usize> = (0..axes.len())
        .filter(|&c| !stores.iter().any(|s| s.is_done(c)))
        .collect();
    if !missing.is_empty() {
        return Err(SplashError::MissingCells {
            missing: missing.len(),
            total: axes.len(),
            cells: describe_cells(&missing, &axes),
            owners: owners(&missing, stores),
        });
    }
    let mut records: Vec<Vec<ImpactRecord>> = Vec::with_capacity(axes.len());
    for c in 0..axes.len() {
        let mut found: Option<(&Path, Vec<ImpactRecord>)> = None;
        for s in stores.iter().copied().filter(|s| s.is_done(c)) {
            let (recs, prov) = s.load_with_provenance(c)?;
            let diff = ProvenanceDiff::between(reference.provenance(), &prov);
            if !diff.is_empty() {
                return Err(SplashError::ForeignCell {
                    cell: describe_cell(c, &axes),
                    file: s.cell_path(c),
                    reference: reference.dir().to_path_buf(),
                    differences: diff.to_string(),
                });
            }
            match &found {
                None => found = Some((s.dir(), recs)),
                Some((first, r)) if *r != recs => {
                    return Err(SplashError::Invalid(format!(
                        "{} differs between the stores {} and {} (one build should give the same records)",
                        describe_cell(c, &axes),
                        first.display(),
                        s.dir().display()
                    )));
                }
                Some(_) => {}
            }
        }
        let (_, recs) = found.expect("every cell is in a store: checked above");
        records.push(recs);
    }
    SplashTable::from_records(axes, &records, reference.provenance().clone())
}

/// Which shards (of the stores given) own the missing cells, e.g.
/// `shard 2/4 (store a.cells)`; shards of no given store are named by the
/// first store's shard count.
fn owners(missing: &[usize], stores: &[&CellStore]) -> String {
    let mut names: Vec<String> = vec![];
    for &c in missing {
        let name = match stores.iter().find(|s| s.manifest().shard.owns(c)) {
            Some(s) => format!("shard {} (store {})", s.manifest().shard, s.dir().display()),
            None => {
                let n = stores[0].manifest().shard.count;
                format!("shard {}/{n} (no store given)", c % n)
            }
        };
        if !names.contains(&name) {
            names.push(name);
        }
    }
    names.join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_grid() {
        for n in 1..=7 {
            let mut all: Vec<usize> = (0..n)
                .flat_map(|k| Shard::new(k, n).unwrap().cells(23))
                .collect();
            all.sort();
            assert_eq!(all, (0..23).collect::<Vec<_>>(), "N = {n}");
        }
        assert_eq!(Shard::new(1, 3).unwrap().cells(8), vec![1, 4, 7]);
        assert!(Shard::new(1, 3).unwrap().owns(7));
    }

    #[test]
    fn shard_parse_and_errors() {
        assert_eq!(Shard::parse("2/4").unwrap(), Shard { index: 2, count: 4 });
        assert_eq!(Shard::parse("0/1").unwrap(), Shard::WHOLE);
        for bad in ["4/4", "1/0", "x/2", "3", "-1/2", "1/2/3", ""] {
            let e = Shard::parse(bad).unwrap_err();
            assert!(e.to_string().contains("K/N"), "{bad}: {e}");
        }
    }

    #[test]
    fn config_differences_name_dotted_keys() {
        let a = "seed = 7\n[table]\nspeeds = [1.0, 2.0]\nbeds = 2\n[dem.bed]\nwidth = 10.0\n";
        let b = "seed = 7\n[table]\nspeeds = [1.0, 3.0]\nbeds = 2\n[dem.bed]\nwidth = 12.0\nlayers = 3\n";
        let d = config_differences(a, b);
        let keys: Vec<&str> = d.iter().map(|e| e.0.as_str()).collect();
        assert_eq!(keys, ["dem.bed.layers", "dem.bed.width", "table.speeds"]);
        assert_eq!(d[0].1, "(absent)");
        assert_eq!(d[1], ("dem.bed.width".into(), "10.0".into(), "12.0".into()));
        assert!(config_differences(a, a).is_empty());
        assert_eq!(config_differences("= x", "= y")[0].0, "config_toml");
    }

    #[test]
    fn provenance_diff_ignores_the_creation_time() {
        let p = Provenance {
            config_toml: "a = 1\n".into(),
            crate_version: "0.1.0".into(),
            git_commit: "abc".into(),
            seed: 3,
            created: "then".into(),
        };
        let mut q = p.clone();
        q.created = "now".into();
        assert!(ProvenanceDiff::between(&p, &q).is_empty());
        q.seed = 4;
        q.config_toml = "a = 2\n".into();
        let d = ProvenanceDiff::between(&p, &q);
        assert_eq!(d.to_string(), "a: 1 vs 2; seed: 3 vs 4");
    }
}

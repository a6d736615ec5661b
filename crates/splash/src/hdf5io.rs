//! HDF5 files of the splash crate: the table, one finished cell of a build,
//! and the build manifest. The layout is documented in `docs/hdf5.md`; this
//! module is its only writer and reader.
//!
//! Every file is written through the project's HDF5 module
//! [`aeolian_core::h5`]: atomically (temporary file, then rename), with HDF5
//! object time tracking switched off, so that equal content gives equal bytes
//! (the resume guarantee), and with the axes as dimension scales (netCDF-4:
//! `xarray.open_dataset(path, engine="h5netcdf", group="stats")` works).

use std::path::Path;

use aeolian_core::h5::{self, Dim};
use aeolian_core::output::Provenance;
use hdf5::{File, Group, H5Type};

use crate::axes::Axes;
use crate::error::{Result, SplashError};
use crate::fit::SplashFit;
use crate::record::ImpactRecord;
use crate::shard::Shard;
use crate::stats::CellStats;
use crate::table::{Samples, SplashTable};

/// Value of the root attribute `format` of a table file.
pub const TABLE_FORMAT: &str = "aeolian splash table";
/// Value of the root attribute `format` of a cell file.
pub const CELL_FORMAT: &str = "aeolian splash cell";
/// Value of the root attribute `format` of a build manifest.
pub const MANIFEST_FORMAT: &str = "aeolian splash build manifest";
/// Version of the layout in docs/hdf5.md (root attribute `format_version`).
/// Version 2: the axes are the coordinates `stats/speed`, `stats/angle` and
/// `stats/shields` (HDF5 dimension scales, netCDF-4) of the gridded
/// statistics, instead of the group `/axes` of version 1, which is still read.
pub const FORMAT_VERSION: u32 = 2;
/// The version-1 table layout (axes in `/axes`), still read (the shipped
/// table was written in it).
const FORMAT_VERSION_AXES_GROUP: u32 = 1;

/// Units of the speed axis and of every stored velocity.
const SPEED_UNITS: &str = "sqrt(g D)";

/// Read a dataset as flat row-major data, checking its shape, and its size
/// against the machine's memory, before anything is allocated.
pub(crate) fn read_dataset<T: H5Type>(g: &Group, name: &str, shape: &[usize]) -> Result<Vec<T>> {
    let ds = g.dataset(name)?;
    if ds.shape() != shape {
        return Err(SplashError::Invalid(format!(
            "dataset {name} has shape {:?}, expected {shape:?}",
            ds.shape()
        )));
    }
    if shape.contains(&0) {
        return Ok(Vec::new());
    }
    let bytes = shape.iter().map(|&n| n as f64).product::<f64>() * std::mem::size_of::<T>() as f64;
    aeolian_core::memory::check(
        &format!("dataset {name}"),
        &format!("shape {shape:?}"),
        bytes,
    )?;
    Ok(ds.read_raw::<T>()?)
}

/// Read a dataset of floating-point values that must all be finite.
fn read_finite(g: &Group, name: &str, shape: &[usize]) -> Result<Vec<f64>> {
    let v: Vec<f64> = read_dataset(g, name, shape)?;
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(SplashError::Invalid(format!(
            "dataset {name} holds the non-finite value {} at flat index {i}",
            v[i]
        )));
    }
    Ok(v)
}

/// Length of a 1-D dataset (or first dimension).
fn dataset_len(g: &Group, name: &str) -> Result<usize> {
    Ok(g.dataset(name)?.shape().first().copied().unwrap_or(0))
}

/// The root's format, which must be `format` at one of `versions`; returns
/// the version.
fn check_format(root: &Group, format: &str, versions: &[u32]) -> Result<u32> {
    let (f, v) = h5::read_format(root)?;
    if f != format || !versions.contains(&v) {
        return Err(SplashError::Invalid(format!(
            "format {f:?} version {v}, expected {format:?} version {versions:?}"
        )));
    }
    Ok(v)
}

/// The root's format, which must be a table's (any version read); returns
/// the version.
pub(crate) fn check_table_format(root: &Group) -> Result<u32> {
    check_format(
        root,
        TABLE_FORMAT,
        &[FORMAT_VERSION_AXES_GROUP, FORMAT_VERSION],
    )
}

/// The per-impact sample datasets (`rebounded`, `rebound_velocity`,
/// `ejecta_offsets`, `ejecta_velocity`) of `s` into `g`, over the dimensions
/// `impact`, `impact_edge`, `ejectum` and `component` (`[vx, vz]`).
fn write_impacts(
    g: &Group,
    rebound: &[Option<[f64; 2]>],
    ejecta_offsets: &[u64],
    ejecta: &[[f64; 2]],
) -> hdf5::Result<()> {
    let n = rebound.len();
    let flags: Vec<u8> = rebound.iter().map(|r| u8::from(r.is_some())).collect();
    let vel: Vec<f64> = rebound
        .iter()
        .flat_map(|r| r.unwrap_or([f64::NAN; 2]))
        .collect();
    let ej: Vec<f64> = ejecta.iter().flatten().copied().collect();
    let impact = h5::dimension(g, "impact", n)?;
    let impact_edge = h5::dimension(g, "impact_edge", n + 1)?;
    let ejectum = h5::dimension(g, "ejectum", ejecta.len())?;
    let component = h5::dimension(g, "component", 2)?;
    h5::variable(
        g,
        "rebounded",
        &flags,
        &[&impact],
        "1",
        "1 if the impactor rebounded (left the bed), else 0",
    )?;
    h5::variable(
        g,
        "rebound_velocity",
        &vel,
        &[&impact, &component],
        SPEED_UNITS,
        "rebound lift-off velocity [vx downwind, vz up]; NaN where rebounded = 0",
    )?;
    h5::variable(
        g,
        "ejecta_offsets",
        ejecta_offsets,
        &[&impact_edge],
        "1",
        "ejecta of impact n are ejecta_velocity[ejecta_offsets[n]:ejecta_offsets[n+1]]",
    )?;
    h5::variable(
        g,
        "ejecta_velocity",
        &ej,
        &[&ejectum, &component],
        SPEED_UNITS,
        "ejecta lift-off velocity at last contact [vx downwind, vz up]",
    )?;
    Ok(())
}

/// `(rebound, ejecta_offsets, ejecta)` of [`read_impacts`].
type Impacts = (Vec<Option<[f64; 2]>>, Vec<u64>, Vec<[f64; 2]>);

/// Inverse of [`write_impacts`]. `impacts`: the number of impacts the
/// caller's offsets promise, if any. Every size is checked against the data
/// before it is read: the impact count against `impacts`, the ejecta count
/// against the last ejecta offset.
fn read_impacts(g: &Group, impacts: Option<usize>) -> Result<Impacts> {
    let n = dataset_len(g, "rebounded")?;
    if let Some(m) = impacts.filter(|&m| m != n) {
        return Err(SplashError::Invalid(format!(
            "dataset rebounded has {n} impacts, but the impact offsets promise {m}"
        )));
    }
    let offsets: Vec<u64> = read_dataset(g, "ejecta_offsets", &[n + 1])?;
    let ne = dataset_len(g, "ejecta_velocity")?;
    let last = offsets.last().copied().unwrap_or(0);
    if last != ne as u64 {
        return Err(SplashError::Invalid(format!(
            "dataset ejecta_velocity has {ne} rows, but ejecta_offsets ends at {last}"
        )));
    }
    let flags: Vec<u8> = read_dataset(g, "rebounded", &[n])?;
    if let Some(i) = flags.iter().position(|&f| f > 1) {
        return Err(SplashError::Invalid(format!(
            "dataset rebounded holds {} at impact {i}, expected 0 or 1",
            flags[i]
        )));
    }
    let vel: Vec<f64> = read_dataset(g, "rebound_velocity", &[n, 2])?;
    for (i, &f) in flags.iter().enumerate() {
        let v = [vel[2 * i], vel[2 * i + 1]];
        if f == 1 && !(v[0].is_finite() && v[1].is_finite()) {
            return Err(SplashError::Invalid(format!(
                "dataset rebound_velocity holds the non-finite {v:?} for rebounded impact {i}"
            )));
        }
    }
    let ej: Vec<f64> = read_finite(g, "ejecta_velocity", &[ne, 2])?;
    let rebound = flags
        .iter()
        .enumerate()
        .map(|(i, &f)| (f != 0).then(|| [vel[2 * i], vel[2 * i + 1]]))
        .collect();
    let ejecta = ej.chunks_exact(2).map(|c| [c[0], c[1]]).collect();
    Ok((rebound, offsets, ejecta))
}

/// One statistic of [`CellStats`] as a dataset of shape `[ns, na, nt]`.
struct StatField {
    name: &'static str,
    units: &'static str,
    description: &'static str,
    get: fn(&CellStats) -> f64,
}

/// The floating-point statistics stored under `/stats`, in file order.
const STAT_FIELDS: [StatField; 11] = [
    StatField {
        name: "rebound_probability",
        units: "1",
        description: "probability that the impactor rebounds",
        get: |s| s.rebound_probability,
    },
    StatField {
        name: "restitution_mean",
        units: "1",
        description: "mean |v_out|/|v_in| of rebounds",
        get: |s| s.restitution_mean,
    },
    StatField {
        name: "restitution_var",
        units: "1",
        description: "unbiased variance of |v_out|/|v_in|",
        get: |s| s.restitution_var,
    },
    StatField {
        name: "rebound_angle_mean",
        units: "deg",
        description: "mean rebound angle above horizontal",
        get: |s| s.rebound_angle_mean,
    },
    StatField {
        name: "rebound_angle_var",
        units: "deg^2",
        description: "unbiased variance of the rebound angle",
        get: |s| s.rebound_angle_var,
    },
    StatField {
        name: "ejecta_mean",
        units: "1",
        description: "mean number of ejecta per impact",
        get: |s| s.ejecta_mean,
    },
    StatField {
        name: "ejecta_var",
        units: "1",
        description: "unbiased variance of the number of ejecta",
        get: |s| s.ejecta_var,
    },
    StatField {
        name: "ejection_speed_mean",
        units: SPEED_UNITS,
        description: "mean ejection speed",
        get: |s| s.ejection_speed_mean,
    },
    StatField {
        name: "ejection_speed_var",
        units: "g D",
        description: "unbiased variance of the ejection speed",
        get: |s| s.ejection_speed_var,
    },
    StatField {
        name: "ejection_angle_mean",
        units: "deg",
        description: "mean ejection angle above horizontal",
        get: |s| s.ejection_angle_mean,
    },
    StatField {
        name: "ejection_angle_var",
        units: "deg^2",
        description: "unbiased variance of the ejection angle",
        get: |s| s.ejection_angle_var,
    },
];

impl SplashTable {
    /// The group `/groups`: the dimensionless groups the table was built at
    /// ([`crate::groups`]: density ratio, Galileo number, DEM dimension and
    /// in-flight drag coefficient), from the config in its provenance, for
    /// the reader; `aeolian run` derives them from the provenance itself, so
    /// a table without the group (or whose provenance holds no full config)
    /// is read the same.
    fn write_groups(&self, f: &File) -> hdf5::Result<()> {
        let Ok(g) = crate::groups::Groups::of_provenance(self.provenance()) else {
            return Ok(());
        };
        let grp = h5::group(f, "groups")?;
        h5::attr(&grp, "density_ratio", &g.density_ratio)?;
        h5::attr(&grp, "galileo_number", &g.galileo_number)?;
        h5::attr(&grp, "dimension", &g.dimension)?;
        h5::attr(&grp, "drag_coefficient", &g.drag_coefficient)?;
        Ok(())
    }

    /// Write the table to `path` (layout: docs/hdf5.md), atomically, through
    /// the project's HDF5 module (format attributes, provenance, dimension
    /// scales, equal content giving equal bytes).
    pub fn write_hdf5(&self, path: &Path) -> Result<()> {
        self.write_hdf5_with_fit(path, None)
    }

    /// [`Self::write_hdf5`] with the fitted law `fit` in the group `/fit`
    /// (docs/hdf5.md); `None` writes the table alone, byte for byte the file
    /// of [`Self::write_hdf5`].
    pub fn write_hdf5_with_fit(&self, path: &Path, fit: Option<&SplashFit>) -> Result<()> {
        h5::write_file(
            path,
            TABLE_FORMAT,
            FORMAT_VERSION,
            Some(self.provenance()),
            |f| -> Result<()> {
                self.write_into(f)?;
                if let Some(fit) = fit {
                    crate::fit::hdf5::write_fit(f, fit)?;
                }
                Ok(())
            },
        )
        .map_err(|e| e.in_file(path))
    }

    fn write_into(&self, f: &File) -> hdf5::Result<()> {
        self.write_groups(f)?;
        let ax = self.axes();
        let st = h5::group(f, "stats")?;
        let speed = h5::coordinate(
            &st,
            "speed",
            &ax.speeds,
            SPEED_UNITS,
            "impact speed V / sqrt(g D)",
        )?;
        let angle = h5::coordinate(
            &st,
            "angle",
            &ax.angles,
            "deg",
            "impact angle below horizontal",
        )?;
        let shields = h5::coordinate(&st, "shields", &ax.shields, "1", "bed Shields number tau*")?;
        let grid: [&Dim; 3] = [&speed, &angle, &shields];

        let cells = self.cells();
        let counts = |get: fn(&CellStats) -> u64| cells.iter().map(get).collect::<Vec<u64>>();
        h5::variable(
            &st,
            "n_impacts",
            &counts(|s| s.n_impacts),
            &grid,
            "1",
            "impacts simulated",
        )?;
        h5::variable(
            &st,
            "n_rebounds",
            &counts(|s| s.n_rebounds),
            &grid,
            "1",
            "impacts that rebounded",
        )?;
        h5::variable(
            &st,
            "n_ejecta",
            &counts(|s| s.n_ejecta),
            &grid,
            "1",
            "ejected grains, all impacts",
        )?;
        for field in &STAT_FIELDS {
            let v: Vec<f64> = cells.iter().map(field.get).collect();
            h5::variable(&st, field.name, &v, &grid, field.units, field.description)?;
        }
        let kmax = histogram_width(cells);
        let mut hist = vec![0u64; cells.len() * kmax];
        for (c, s) in cells.iter().enumerate() {
            hist[c * kmax..c * kmax + s.ejecta_histogram.len()]
                .copy_from_slice(&s.ejecta_histogram);
        }
        let ks: Vec<u64> = (0..kmax as u64).collect();
        let k = h5::coordinate(
            &st,
            "ejecta_count",
            &ks,
            "1",
            "number of ejecta k of an impact",
        )?;
        h5::variable(
            &st,
            "ejecta_histogram",
            &hist,
            &[&speed, &angle, &shields, &k],
            "1",
            "[..., k] = impacts that ejected exactly k grains",
        )?;

        let sm = h5::group(f, "samples")?;
        let s = self.samples();
        let cell_edge = h5::dimension(&sm, "cell_edge", s.impact_offsets.len())?;
        h5::variable(
            &sm,
            "impact_offsets",
            &s.impact_offsets,
            &[&cell_edge],
            "1",
            "impacts of flat cell c are rows impact_offsets[c]:impact_offsets[c+1]; c = (i_speed*n_angle + i_angle)*n_shields + i_shields",
        )?;
        write_impacts(&sm, &s.rebound, &s.ejecta_offsets, &s.ejecta)
    }

    /// Read a table written by [`Self::write_hdf5`]. Every size is checked
    /// against the data (and the machine) before it is read, every velocity
    /// and axis value must be finite, and the statistics (the floating-point
    /// ones, the counts and the ejecta histogram) are recomputed from the
    /// samples and checked against the stored ones. Errors name the file and
    /// the dataset.
    pub fn read_hdf5(path: &Path) -> Result<Self> {
        Self::read_from(path).map_err(|e| e.in_file(path))
    }

    fn read_from(path: &Path) -> Result<Self> {
        let f = File::open(path)?;
        let version = check_table_format(&f)?;
        let provenance = Provenance::read_hdf5(&f)?;
        let (ag, axes_prefix) = if version == FORMAT_VERSION_AXES_GROUP {
            (f.group("axes")?, "axes/")
        } else {
            (f.group("stats")?, "stats/")
        };
        let read_axis = |name: &str| -> Result<Vec<f64>> {
            read_finite(&ag, name, &[dataset_len(&ag, name)?]).map_err(|e| prefix(e, axes_prefix))
        };
        let axes = Axes::new(
            read_axis("speed")?,
            read_axis("angle")?,
            read_axis("shields")?,
        );
        let cells = axes
            .shape()
            .iter()
            .try_fold(1usize, |a, &n| a.checked_mul(n))
            .ok_or_else(|| SplashError::Invalid(format!("axes of shape {:?}", axes.shape())))?;
        aeolian_core::memory::check(
            "axes",
            &format!("a grid of {cells} cells"),
            cells as f64 * std::mem::size_of::<CellStats>() as f64,
        )?;
        let sm = f.group("samples")?;
        let impact_offsets: Vec<u64> = read_dataset(&sm, "impact_offsets", &[axes.len() + 1])
            .map_err(|e| prefix(e, "samples/"))?;
        let promised = impact_offsets.last().copied().unwrap_or(0) as usize;
        let (rebound, ejecta_offsets, ejecta) =
            read_impacts(&sm, Some(promised)).map_err(|e| prefix(e, "samples/"))?;
        let table = SplashTable::from_samples(
            axes,
            Samples {
                impact_offsets,
                rebound,
                ejecta_offsets,
                ejecta,
            },
            provenance,
        )?;

        // The stored statistics must be those of the samples.
        let st = f.group("stats")?;
        let shape = table.axes().shape();
        for field in &STAT_FIELDS {
            let stored: Vec<f64> =
                read_dataset(&st, field.name, &shape).map_err(|e| prefix(e, "stats/"))?;
            for (c, (s, x)) in table.cells().iter().zip(&stored).enumerate() {
                let y = (field.get)(s);
                let same = (x.is_nan() && y.is_nan()) || (x - y).abs() <= 1e-12 * y.abs().max(1.0);
                if !same {
                    return Err(SplashError::Invalid(format!(
                        "stats/{} of cell {c} is {x}, but its samples give {y}",
                        field.name
                    )));
                }
            }
        }
        type Count = (&'static str, fn(&CellStats) -> u64);
        let counts: [Count; 3] = [
            ("n_impacts", |s| s.n_impacts),
            ("n_rebounds", |s| s.n_rebounds),
            ("n_ejecta", |s| s.n_ejecta),
        ];
        for (name, get) in counts {
            let n: Vec<u64> = read_dataset(&st, name, &shape).map_err(|e| prefix(e, "stats/"))?;
            if let Some(c) = n.iter().zip(table.cells()).position(|(a, s)| *a != get(s)) {
                return Err(SplashError::Invalid(format!(
                    "stats/{name} of cell {c} is {}, but its samples give {}",
                    n[c],
                    get(&table.cells()[c])
                )));
            }
        }
        let kmax = histogram_width(table.cells());
        let hshape = [shape[0], shape[1], shape[2], kmax];
        let hist: Vec<u64> =
            read_dataset(&st, "ejecta_histogram", &hshape).map_err(|e| prefix(e, "stats/"))?;
        for (c, s) in table.cells().iter().enumerate() {
            let row = &hist[c * kmax..(c + 1) * kmax];
            let mut want = s.ejecta_histogram.clone();
            want.resize(kmax, 0);
            if row != want.as_slice() {
                return Err(SplashError::Invalid(format!(
                    "stats/ejecta_histogram of cell {c} is {row:?}, but its samples give {want:?}"
                )));
            }
        }
        Ok(table)
    }
}

/// Width of the stored ejecta histogram: the longest histogram of any cell.
fn histogram_width(cells: &[CellStats]) -> usize {
    cells
        .iter()
        .map(|s| s.ejecta_histogram.len())
        .max()
        .unwrap_or(1)
}

/// `e` with the group prefix on the dataset it names (`samples/rebounded`).
fn prefix(e: SplashError, group: &str) -> SplashError {
    match e {
        SplashError::Invalid(m) => SplashError::Invalid(match m.strip_prefix("dataset ") {
            Some(rest) => format!("dataset {group}{rest}"),
            None => m,
        }),
        SplashError::Config(c) => SplashError::Config(aeolian_core::ConfigError {
            field: c.field.replacen("dataset ", &format!("dataset {group}"), 1),
            ..c
        }),
        e => e,
    }
}

/// One finished cell of a table build, as persisted for resuming.
#[derive(Debug, Clone, PartialEq)]
pub struct CellFile {
    /// Flat cell index ([`Axes::index`]).
    pub cell: usize,
    /// The cell's node `(speed [sqrt(g D)], angle [deg], shields [-])`.
    pub node: (f64, f64, f64),
    /// The cell's impact records, in realization order.
    pub records: Vec<ImpactRecord>,
    /// The provenance of the build that simulated the cell (its manifest's),
    /// so that a merge recognises a cell of another build.
    pub provenance: Provenance,
}

impl CellFile {
    /// Write atomically to `path` (layout: docs/hdf5.md, "cell files").
    pub fn write(&self, path: &Path) -> Result<()> {
        let samples = Samples::from_records(std::slice::from_ref(&self.records));
        h5::write_file(
            path,
            CELL_FORMAT,
            FORMAT_VERSION,
            Some(&self.provenance),
            |f| -> Result<()> {
                h5::attr(f, "cell", &(self.cell as u64))?;
                let (v, a, t) = self.node;
                for (name, x) in [("speed", v), ("angle", a), ("shields", t)] {
                    h5::attr(f, name, &x)?;
                }
                write_impacts(
                    f,
                    &samples.rebound,
                    &samples.ejecta_offsets,
                    &samples.ejecta,
                )?;
                Ok(())
            },
        )
        .map_err(|e| e.in_file(path))
    }

    /// Read a file written by [`Self::write`]; errors name the file.
    pub fn read(path: &Path) -> Result<Self> {
        Self::read_from(path).map_err(|e| e.in_file(path))
    }

    fn read_from(path: &Path) -> Result<Self> {
        let f = File::open(path)?;
        check_format(&f, CELL_FORMAT, &[FORMAT_VERSION])?;
        let provenance = Provenance::read_hdf5(&f)?;
        let cell = f.attr("cell")?.read_scalar::<u64>()? as usize;
        let at = |name: &str| -> Result<f64> { Ok(f.attr(name)?.read_scalar::<f64>()?) };
        let node = (at("speed")?, at("angle")?, at("shields")?);
        let (rebound, ejecta_offsets, ejecta) = read_impacts(&f, None)?;
        let samples = Samples {
            impact_offsets: vec![0, rebound.len() as u64],
            rebound,
            ejecta_offsets,
            ejecta,
        };
        samples.check()?;
        Ok(Self {
            cell,
            node,
            records: samples.records(0),
            provenance,
        })
    }
}

/// The manifest of a table build (one cell store): what was built and by
/// which build.
#[derive(Debug, Clone, PartialEq)]
pub struct Manifest {
    /// The build's provenance (config, seed, version, commit, start time).
    pub provenance: Provenance,
    /// The grid of the whole table.
    pub axes: Axes,
    /// The cells this store is responsible for.
    pub shard: Shard,
}

/// Names of the axis datasets of a manifest.
const MANIFEST_AXES: [&str; 3] = ["speed", "angle", "shields"];

/// Write a build manifest atomically.
pub(crate) fn write_manifest(path: &Path, m: &Manifest) -> Result<()> {
    h5::write_file(
        path,
        MANIFEST_FORMAT,
        FORMAT_VERSION,
        Some(&m.provenance),
        |f| -> Result<()> {
            h5::attr(f, "cells", &(m.axes.len() as u64))?;
            h5::attr(f, "shard_index", &(m.shard.index as u64))?;
            h5::attr(f, "shard_count", &(m.shard.count as u64))?;
            let ax = &m.axes;
            for (name, v) in MANIFEST_AXES
                .iter()
                .zip([&ax.speeds, &ax.angles, &ax.shields])
            {
                f.new_dataset_builder()
                    .obj_track_times(false)
                    .with_data(v.as_slice())
                    .create(*name)?;
            }
            Ok(())
        },
    )
    .map_err(|e| e.in_file(path))
}

/// Read a build manifest.
pub(crate) fn read_manifest(path: &Path) -> Result<Manifest> {
    let read = || -> Result<Manifest> {
        let f = File::open(path)?;
        check_format(&f, MANIFEST_FORMAT, &[FORMAT_VERSION])?;
        let u = |name: &str| -> Result<usize> { Ok(f.attr(name)?.read_scalar::<u64>()? as usize) };
        let axis =
            |name: &str| -> Result<Vec<f64>> { read_finite(&f, name, &[dataset_len(&f, name)?]) };
        let axes = Axes::new(axis("speed")?, axis("angle")?, axis("shields")?);
        let cells = u("cells")?;
        if cells != axes.len() {
            return Err(SplashError::Invalid(format!(
                "{cells} cells declared, but the axes have {}",
                axes.len()
            )));
        }
        Ok(Manifest {
            provenance: Provenance::read_hdf5(&f)?,
            axes,
            shard: Shard::new(u("shard_index")?, u("shard_count")?)?,
        })
    };
    read().map_err(|e| e.in_file(path))
}

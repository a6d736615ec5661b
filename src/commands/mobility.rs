//! `aeolian mobility`: the no-impact mobility experiment (docs/model.md §1.1,
//! experiment 1; seed fig. 1).
//!
//! `dem.mobility.beds` beds are prepared independently (bed `b` from the
//! random stream `(seed, STREAM_BED, b)`), and every bed is put under the
//! wind of every Shields number of `dem.mobility.shields` for
//! `dem.mobility.duration`. A grain has left its pocket when it has moved
//! more than `dem.mobility.displacement` from where it sat; the mobility
//! probability is the count per unit time and unit bed length (area in 3D),
//!
//! `P(tau*) = N_moved / (T L)`  in `1 / (sqrt(D/g) D)` (`1 / (sqrt(D/g) D^2)` in 3D),
//!
//! averaged over beds. The (bed, Shields number) runs are independent and run
//! in parallel; each is deterministic and the averages are summed in bed
//! order, so the results are bit-identical for any thread count. The critical
//! Shields number is the lowest swept `tau*` with `P > 0`
//! ([`dem::experiments::mobility::critical_shields`]).
//!
//! JSON keys (a contract): `shields` (array), `probability` (array, the bed
//! mean at each `shields`), `critical_shields` (number, or null when no swept
//! value mobilises a grain); also `moved` (array over Shields numbers of
//! arrays over beds), `grains` (mobile grains per bed), `beds`, `duration`
//! (sqrt(D/g)), `dimension`, `seconds`, `file` (HDF5) and `plot` (SVG).
//!
//! HDF5 layout at `--out` (default `out/mobility.h5`): datasets `shields`
//! (S), `probability` (S), `moved` (S x B), `grains` (B), each with `units`
//! and `description` attributes; root attributes `critical_shields` (NaN
//! when none), `duration` (sqrt(D/g)), `displacement` (D), `dimension`, and
//! the provenance (docs/hdf5.md). The SVG plot of `P(tau*)` is written
//! beside it (same name, extension `.svg`).

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::Args;
use dem::experiments::mobility::{Mobility, critical_shields, mobility};
use rayon::prelude::*;
use serde_json::json;

use crate::Common;
use crate::config::Config;

/// Plot size of the SVG \[px\].
const PLOT_SIZE: (u32, u32) = (720, 480);

#[derive(Debug, Clone, Args)]
pub struct MobilityArgs {}

/// The sweep's result.
struct Sweep {
    shields: Vec<f64>,
    /// Bed mean of the mobility probability at each Shields number.
    probability: Vec<f64>,
    /// `moved[s][b]`: grains of bed `b` that left their pocket at `shields[s]`.
    moved: Vec<Vec<usize>>,
    /// Mobile grains of each bed.
    grains: Vec<usize>,
    critical: Option<f64>,
}

fn sweep<const D: usize>(cfg: &Config, quiet: bool) -> anyhow::Result<Sweep> {
    let p = &cfg.physics;
    let m = &cfg.dem.mobility;
    let nb = m.beds;
    let ns = m.shields.len();
    let beds = dem::bed::prepare_many::<D>(&cfg.dem, p, cfg.seed, nb)?;
    let bar = crate::progress::bar((nb * ns) as u64, "runs", quiet);
    bar.set_message("mobility");
    // job k = (shields s = k / nb, bed b = k % nb); `collect` keeps the order
    let runs: Vec<Mobility> = (0..nb * ns)
        .into_par_iter()
        .map(|k| {
            let (s, b) = (k / nb, k % nb);
            let r = mobility(&beds[b], m.shields[s], &cfg.dem, p)
                .with_context(|| format!("bed {b} at tau* = {}", m.shields[s]));
            bar.inc(1);
            r
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    bar.finish_and_clear();
    let probability: Vec<f64> = (0..ns)
        .map(|s| (0..nb).map(|b| runs[s * nb + b].probability).sum::<f64>() / nb as f64)
        .collect();
    let moved = (0..ns)
        .map(|s| (0..nb).map(|b| runs[s * nb + b].moved).collect())
        .collect();
    let grains = (0..nb).map(|b| runs[b].grains).collect();
    let critical = critical_shields(&m.shields, &probability);
    Ok(Sweep {
        shields: m.shields.clone(),
        probability,
        moved,
        grains,
        critical,
    })
}

/// Root attribute `format` of `mobility.h5`.
pub const MOBILITY_FORMAT: &str = "aeolian bed mobility";
/// Where the sweep goes without `--out` (its plot beside it, `.svg`).
pub const DEFAULT_OUT: &str = "out/mobility.h5";

/// Version of the layout (docs/hdf5.md).
pub const MOBILITY_FORMAT_VERSION: u32 = 1;

fn write_hdf5<const D: usize>(path: &Path, cfg: &Config, s: &Sweep) -> anyhow::Result<()> {
    use aeolian_core::h5;
    let m = &cfg.dem.mobility;
    let prov = crate::provenance(cfg);
    h5::write_file(
        path,
        MOBILITY_FORMAT,
        MOBILITY_FORMAT_VERSION,
        Some(&prov),
        |f| -> anyhow::Result<()> {
            let sh = h5::coordinate(
                f,
                "shields",
                &s.shields,
                "1",
                "Shields number tau* of the sweep",
            )?;
            let bed = h5::dimension(f, "bed", s.grains.len())?;
            let unit = if D == 2 {
                "1 / (sqrt(D/g) D)"
            } else {
                "1 / (sqrt(D/g) D^2)"
            };
            h5::variable(
                f,
                "probability",
                &s.probability,
                &[&sh],
                unit,
                "mobility probability: grains leaving their pocket per unit time and bed length (area in 3D), mean over beds",
            )?;
            let moved: Vec<u64> = s.moved.iter().flatten().map(|&n| n as u64).collect();
            h5::variable(
                f,
                "moved",
                &moved,
                &[&sh, &bed],
                "1",
                "grains of each bed (column) that moved more than dem.mobility.displacement at each tau* (row)",
            )?;
            let grains: Vec<u64> = s.grains.iter().map(|&n| n as u64).collect();
            h5::variable(
                f,
                "grains",
                &grains,
                &[&bed],
                "1",
                "mobile grains of each bed",
            )?;
            h5::attr(f, "critical_shields", &s.critical.unwrap_or(f64::NAN))?;
            h5::attr(f, "duration", &m.duration)?;
            h5::attr(f, "displacement", &m.displacement)?;
            h5::attr(f, "dimension", &(D as u64))?;
            Ok(())
        },
    )
}

/// `P(tau*)` as an SVG line plot with the critical Shields number marked.
fn write_svg<const D: usize>(path: &Path, s: &Sweep) -> anyhow::Result<()> {
    use plot::{BED, Chart, Curve};
    use plotters::prelude::{BLUE, RED, SeriesLabelPosition};
    let smax = s.shields.iter().cloned().fold(0.0, f64::max).max(1e-3);
    let pmax = s.probability.iter().cloned().fold(0.0, f64::max);
    let ptop = if pmax > 0.0 { 1.1 * pmax } else { 1.0 };
    let ylabel = if D == 2 {
        "P [1/(sqrt(D/g) D)]"
    } else {
        "P [1/(sqrt(D/g) D^2)]"
    };
    let pts: Vec<(f64, f64)> = s
        .shields
        .iter()
        .cloned()
        .zip(s.probability.iter().cloned())
        .collect();
    let unlabelled = |c: Curve| Curve { label: None, ..c };
    let mut curves = vec![
        unlabelled(Curve::line("", pts.clone(), BLUE).width(1)),
        unlabelled(Curve::markers("", pts, BLUE)),
    ];
    if let Some(c) = s.critical {
        curves.push(
            Curve::line(
                format!("critical tau* = {c}"),
                vec![(c, 0.0), (c, ptop)],
                RED,
            )
            .width(1),
        );
    }
    let caption = format!("Bed mobility ({D}D)");
    let chart = Chart {
        x_range: Some((0.0, 1.05 * smax)),
        y_range: Some((0.0, ptop)),
        legend_at: SeriesLabelPosition::MiddleRight,
        style: BED,
        ..Chart::new(&caption, "Shields number tau*", ylabel, &curves)
    };
    Ok(plot::svg(path, PLOT_SIZE, |root| {
        plot::panel(root, &chart)
    })?)
}

fn go<const D: usize>(cfg: &Config, common: &Common) -> anyhow::Result<()> {
    let t = std::time::Instant::now();
    let s = sweep::<D>(cfg, common.json)?;
    let out = common.out_or(DEFAULT_OUT);
    write_hdf5::<D>(&out, cfg, &s)?;
    let plot: PathBuf = out.with_extension("svg");
    write_svg::<D>(&plot, &s)?;
    let secs = t.elapsed().as_secs_f64();
    let m = &cfg.dem.mobility;
    if common.json {
        super::print_json(&json!({
            "shields": s.shields,
            "probability": s.probability,
            "critical_shields": s.critical,
            "moved": s.moved,
            "grains": s.grains,
            "beds": m.beds,
            "duration": m.duration,
            "dimension": D,
            "seconds": secs,
            "file": out.display().to_string(),
            "plot": plot.display().to_string(),
        }));
    } else {
        let unit = if D == 2 {
            "1/(sqrt(D/g) D)"
        } else {
            "1/(sqrt(D/g) D^2)"
        };
        println!(
            "mobility ({D}D): {} beds x {} sqrt(D/g), displacement > {} D",
            m.beds, m.duration, m.displacement
        );
        println!("  {:>8}  {:>12}  moved per bed", "tau*", "P");
        println!("  {:>8}  {:>12}", "", unit);
        for (k, (sh, pr)) in s.shields.iter().zip(&s.probability).enumerate() {
            println!("  {sh:>8.4}  {pr:>12.4e}  {:?}", s.moved[k]);
        }
        match s.critical {
            Some(c) => println!("critical Shields number {c}"),
            None => println!("critical Shields number: none in the sweep (nothing moved)"),
        }
        println!(
            "written to {} and {}; {secs:.1} s",
            out.display(),
            plot.display()
        );
    }
    Ok(())
}

pub fn run(common: &Common, _args: &MobilityArgs) -> anyhow::Result<()> {
    let cfg = common.load_config()?;
    crate::with_dimension!(cfg.dem.dimension, go(&cfg, common))
}

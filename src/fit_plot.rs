//! Plots of the fitted splash law beside the table's cells (`aeolian table
//! fit --plots DIR`): rebound probability against impact speed, restitution
//! and rebound angle against impact angle, number of ejecta against impact
//! speed. Cells are markers with one-standard-error bars (the errors the
//! fit weighted them with, `splash::fit::uncertainty`), laws are lines.
//! Colours and axis extents from the plotting crate `plot`; the chart with
//! error bars is its own (the crate has none yet).

use std::path::Path;

use plotters::prelude::*;
use splash::fit::forms::Condition;
use splash::fit::uncertainty;
use splash::{CellStats, Quantity, SplashFit, SplashTable};

/// Colour of series `j` (one per impact angle): the plotting crate's palette
/// after its black, which draws the law over all angles ([`LAW`]).
fn colour(j: usize) -> RGBColor {
    let series = &plot::style::PALETTE[1..];
    series[j % series.len()]
}
/// Colour of the law drawn over all angles.
const LAW: RGBColor = plot::style::PALETTE[0];
/// Points of a law's line.
const LINE_POINTS: usize = 200;
/// Marker radius and error-bar line width \[px\].
const MARKER: i32 = 4;
const ERROR_BAR_WIDTH: u32 = 1;

/// One series: cells with errors `(x, y, se)` and the law's line.
struct Series {
    label: String,
    colour: RGBColor,
    cells: Vec<(f64, f64, f64)>,
    line: Vec<(f64, f64)>,
}

/// The finite extent of `v` (the plotting crate's rule), `(0, 1)` when it
/// is empty or a single value.
fn extent(v: impl Iterator<Item = f64>) -> (f64, f64) {
    match plot::range::finite_extent(v) {
        Some((lo, hi)) if hi > lo => (lo, hi),
        _ => (0.0, 1.0),
    }
}

fn chart(
    path: &Path,
    title: &str,
    xl: &str,
    yl: &str,
    series: &[Series],
    log_x: bool,
) -> anyhow::Result<()> {
    let xs = series.iter().flat_map(|s| {
        s.cells
            .iter()
            .map(|c| c.0)
            .chain(s.line.iter().map(|p| p.0))
    });
    let (x0, x1) = extent(xs);
    let ys = series.iter().flat_map(|s| {
        s.cells
            .iter()
            .flat_map(|c| [c.1 - c.2, c.1 + c.2])
            .chain(s.line.iter().map(|p| p.1))
    });
    let (y0, y1) = extent(ys);
    let pad = 0.05 * (y1 - y0);
    let e = |e: DrawingAreaErrorKind<std::io::Error>| anyhow::anyhow!("{e}");
    aeolian_core::output::write_atomically(path, |tmp| -> anyhow::Result<()> {
        let root = SVGBackend::new(tmp, (900, 620)).into_drawing_area();
        root.fill(&WHITE).map_err(e)?;
        let mut b = ChartBuilder::on(&root);
        b.caption(title, ("sans-serif", 22))
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(80);
        macro_rules! draw {
            ($chart:expr) => {{
                let mut chart = $chart;
                chart
                    .configure_mesh()
                    .x_desc(xl)
                    .y_desc(yl)
                    .draw()
                    .map_err(e)?;
                for s in series {
                    let c = s.colour;
                    chart
                        .draw_series(s.cells.iter().map(|&(x, y, se)| {
                            PathElement::new(
                                vec![(x, y - se), (x, y + se)],
                                c.stroke_width(ERROR_BAR_WIDTH),
                            )
                        }))
                        .map_err(e)?;
                    let dots = chart
                        .draw_series(
                            s.cells
                                .iter()
                                .map(|&(x, y, _)| Circle::new((x, y), MARKER, c.filled())),
                        )
                        .map_err(e)?;
                    if !s.cells.is_empty() {
                        dots.label(s.label.clone())
                            .legend(move |(x, y)| Circle::new((x + 10, y), MARKER, c.filled()));
                    }
                    let line = chart
                        .draw_series(LineSeries::new(s.line.clone(), c.stroke_width(2)))
                        .map_err(e)?;
                    if s.cells.is_empty() {
                        line.label(s.label.clone()).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                        });
                    }
                }
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .draw()
                    .map_err(e)?;
            }};
        }
        if log_x {
            draw!(
                b.build_cartesian_2d((x0..x1).log_scale(), (y0 - pad)..(y1 + pad))
                    .map_err(e)?
            );
        } else {
            draw!(
                b.build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
                    .map_err(e)?
            );
        }
        root.present().map_err(e)?;
        Ok(())
    })
}

/// `n` points from `lo` to `hi` (geometric if `log`).
fn grid(lo: f64, hi: f64, log: bool) -> Vec<f64> {
    (0..LINE_POINTS)
        .map(|k| {
            let t = k as f64 / (LINE_POINTS - 1) as f64;
            if log {
                lo * (hi / lo).powf(t)
            } else {
                lo + (hi - lo) * t
            }
        })
        .collect()
}

/// The four plots [`write_all`] writes.
pub const FILES: [&str; 4] = [
    "rebound_probability_vs_speed.svg",
    "restitution_vs_angle.svg",
    "rebound_angle_vs_angle.svg",
    "ejecta_vs_speed.svg",
];

/// Write the four plots ([`FILES`]) into `dir`.
pub fn write_all(dir: &Path, table: &SplashTable, fit: &SplashFit) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir)?;
    let ax = table.axes();
    let t0 = ax.shields[0];
    let at = |speed, angle_deg, shields| Condition {
        speed,
        angle_deg,
        shields,
    };
    let cells_of = |j: usize| -> Vec<(f64, &CellStats)> {
        (0..ax.speeds.len())
            .flat_map(|i| (0..ax.shields.len()).map(move |k| (i, k)))
            .map(|(i, k)| (ax.speeds[i], table.cell(i, j, k)))
            .collect()
    };
    let (vlo, vhi) = (ax.speeds[0], *ax.speeds.last().unwrap_or(&1.0));
    let (alo, ahi) = (ax.angles[0], *ax.angles.last().unwrap_or(&90.0));
    let mean_error = |q: Quantity, x: &Condition, s: &CellStats| {
        let var = fit.value(q.variance().expect("a mean"), x);
        uncertainty::mean(var, q.count(s))
    };

    // P_reb(V): cells of every angle and Shields number, a law per angle.
    let mut series: Vec<Series> = (0..ax.angles.len())
        .map(|j| Series {
            label: format!("table, alpha = {} deg", ax.angles[j]),
            colour: colour(j),
            cells: cells_of(j)
                .into_iter()
                .map(|(v, s)| {
                    // the error at the cell's own (adjusted) proportion
                    let p = (s.n_rebounds as f64 + uncertainty::HALF_COUNT)
                        / (s.n_impacts as f64 + 1.0);
                    (
                        v,
                        s.rebound_probability,
                        uncertainty::binomial(p, s.n_impacts),
                    )
                })
                .collect(),
            line: Vec::new(),
        })
        .collect();
    // one law per angle (the rebound-speed form depends on it)
    for (j, &alpha) in ax.angles.iter().enumerate() {
        series.push(Series {
            label: format!("fit, alpha = {alpha} deg"),
            colour: colour(j),
            cells: Vec::new(),
            line: grid(vlo, vhi, true)
                .into_iter()
                .map(|v| {
                    (
                        v,
                        fit.value(Quantity::ReboundProbability, &at(v, alpha, t0)),
                    )
                })
                .collect(),
        });
    }
    chart(
        &dir.join(FILES[0]),
        "Rebound probability: table cells and fitted law",
        "impact speed V [sqrt(g D)]",
        "P_reb",
        &series,
        true,
    )?;

    // e(alpha) and theta_re(alpha): one series per speed, one law each.
    let by_speed =
        |q: Quantity, title: &str, yl: &str, file: &str, law: &str| -> anyhow::Result<()> {
            let mut series: Vec<Series> = (0..ax.speeds.len())
                .map(|i| Series {
                    label: format!("table, V = {}", ax.speeds[i]),
                    colour: colour(i),
                    cells: (0..ax.angles.len())
                        .flat_map(|j| (0..ax.shields.len()).map(move |k| (j, k)))
                        .filter_map(|(j, k)| {
                            let s = table.cell(i, j, k);
                            let x = at(ax.speeds[i], ax.angles[j], ax.shields[k]);
                            (q.count(s) > 0).then(|| (ax.angles[j], q.of(s), mean_error(q, &x, s)))
                        })
                        .collect(),
                    line: Vec::new(),
                })
                .filter(|s| !s.cells.is_empty())
                .collect();
            series.push(Series {
                label: law.into(),
                colour: LAW,
                cells: Vec::new(),
                line: grid(alo, ahi, false)
                    .into_iter()
                    .map(|a| (a, fit.value(q, &at(vlo, a, t0))))
                    .collect(),
            });
            chart(
                &dir.join(file),
                title,
                "impact angle alpha [deg]",
                yl,
                &series,
                false,
            )
        };
    by_speed(
        Quantity::RestitutionMean,
        "Restitution: table cells and fitted law",
        "e = |v_out| / |v_in|",
        FILES[1],
        "fit: a - b sin(alpha)",
    )?;
    by_speed(
        Quantity::ReboundAngleMean,
        "Rebound angle: table cells and fitted law",
        "rebound angle [deg]",
        FILES[2],
        "fit: asin((c - d sin alpha)/(a - b sin alpha))",
    )?;

    // N_ej(V): one series and one law (at each Shields number) per angle.
    let mut series = Vec::new();
    for j in 0..ax.angles.len() {
        let colour = colour(j);
        let cells = cells_of(j)
            .into_iter()
            .zip((0..ax.speeds.len()).flat_map(|i| (0..ax.shields.len()).map(move |k| (i, k))))
            .map(|((v, s), (_, k))| {
                let x = at(v, ax.angles[j], ax.shields[k]);
                // the variance law at the mean floored at half a count, as the fit weights
                let m = fit
                    .value(Quantity::EjectaMean, &x)
                    .max(uncertainty::HALF_COUNT / s.n_impacts as f64);
                let var = fit.variance_at_mean(Quantity::EjectaVar, &x, m);
                (v, s.ejecta_mean, uncertainty::mean(var, s.n_impacts))
            })
            .collect();
        series.push(Series {
            label: format!("table, alpha = {} deg", ax.angles[j]),
            colour,
            cells,
            line: Vec::new(),
        });
        for &t in &ax.shields {
            series.push(Series {
                label: format!("fit, alpha = {} deg, tau* = {t}", ax.angles[j]),
                colour,
                cells: Vec::new(),
                line: grid(vlo, vhi, true)
                    .into_iter()
                    .map(|v| (v, fit.value(Quantity::EjectaMean, &at(v, ax.angles[j], t))))
                    .collect(),
            });
        }
    }
    chart(
        &dir.join(FILES[3]),
        "Number of ejecta: table cells and fitted law",
        "impact speed V [sqrt(g D)]",
        "N_ej per impact",
        &series,
        true,
    )
}

//! The SVG figures of `aeolian seed-figures`: the composition of each
//! figure (what is plotted against what, captions, legends), drawn with the
//! `plot` crate.

use std::path::{Path, PathBuf};

use plot::{Chart, Curve, Marker, PANEL, PlotError, Point, Style, TAB10, svg};
use plotters::prelude::*;

use crate::analysis::{
    self, DISTURBED_DISPLACEMENT, exponential_cdf, exponential_pdf, uniform_cdf, uniform_pdf,
};
use crate::{CellResult, FIG2_PANELS, PdfSet, Results, figure_path};

/// A reference PDF or CDF.
type RealFn = fn(f64) -> f64;

/// Most points drawn per trajectory (fig. 2).
const MAX_PATH_POINTS: usize = 40;
/// Most points drawn per force history (fig. 3).
const FIG3_MAX_POINTS: usize = 1200;
/// Grains shown in fig. 3: the impactor and the most loaded bed grains.
const FIG3_GRAINS: usize = 6;
/// Lowest force shown on fig. 3's log axis \[m g'\].
const FIG3_FORCE_FLOOR: f64 = 0.1;
/// Vertices of a grain outline.
const OUTLINE_VERTICES: usize = 14;
/// The critical Shields number the paper reads off its fig. 1 (dashed).
const PAPER_CRITICAL_SHIELDS: f64 = 0.03;
/// Room above the surface in fig. 2 \[D\].
const FIG2_ABOVE: f64 = 5.0;
/// Font sizes of the panels \[px\].
const CAPTION_FONT: u32 = PANEL.caption_font;
const LABEL_FONT: u32 = match PANEL.label_font {
    Some(f) => f,
    None => 14,
};

/// Layouts of fig. 2's tight panels and of fig. 3's charts (wider y labels).
const FIG2_LAYOUT: Style = Style {
    margin: 8,
    x_label_area: 30,
    y_label_area: 40,
    ..PANEL
};
const FIG3_LAYOUT: Style = Style {
    y_label_area: 70,
    ..PANEL
};

/// Colour of series `i` (the tab10 cycle).
fn color(i: usize) -> RGBColor {
    TAB10[i % TAB10.len()]
}

/// A seed-figure panel (y from zero, [`PANEL`] layout) of `curves`, the
/// scatter `points` and a legend of the marker shapes `markers`.
fn chart<'a>(
    caption: &'a str,
    x_label: &'a str,
    y_label: &'a str,
    points: &'a [Point],
    curves: &'a [Curve],
    markers: &'a [(Marker, String)],
    legend_at: SeriesLabelPosition,
) -> Chart<'a> {
    Chart {
        points,
        marker_legend: markers,
        y_from_zero: true,
        legend_at,
        style: PANEL,
        ..Chart::new(caption, x_label, y_label, curves)
    }
}

/// The figure names, `fig1_mobility` to `fig7_pdf_cdf`.
pub const FIGURES: [&str; 7] = [
    "fig1_mobility",
    "fig2_grain_positions",
    "fig3_contact_forces",
    "fig4_ejecta_number",
    "fig5_ejection_speed",
    "fig6_ejection_angle",
    "fig7_pdf_cdf",
];

/// The paths of every figure beside `out` (see [`figure_path`]).
pub fn figure_paths(out: &Path) -> [PathBuf; 7] {
    FIGURES.map(|name| figure_path(out, name))
}

/// Every figure beside `out` (see [`figure_paths`]); the paths written.
pub fn write_all<const D: usize>(
    out: &Path,
    p: &aeolian_core::Physics,
    r: &Results<D>,
) -> Result<Vec<PathBuf>, PlotError> {
    let files = figure_paths(out);
    fig1::<D>(&files[0], r)?;
    fig2::<D>(&files[1], p, r)?;
    fig3::<D>(&files[2], p, r)?;
    fig4::<D>(&files[3], r)?;
    fig5::<D>(&files[4], r)?;
    fig6::<D>(&files[5], r)?;
    fig7::<D>(&files[6], r)?;
    Ok(files.to_vec())
}

fn fig1<const D: usize>(path: &Path, r: &Results<D>) -> Result<(), PlotError> {
    let mut lines = vec![];
    let nb = r.mob_runs.first().map_or(0, |v| v.len());
    let mut points = vec![];
    for b in 0..nb {
        let pts: Vec<(f64, f64)> = r
            .mob_shields
            .iter()
            .zip(&r.mob_runs)
            .map(|(s, runs)| (*s, runs[b].probability))
            .collect();
        points.extend(pts.iter().map(|&(x, y)| Point {
            x,
            y,
            color: color(b),
            marker: Marker::nth(b),
        }));
        lines.push(Curve::line(format!("bed {b}"), pts, color(b)).width(1));
    }
    let pts: Vec<(f64, f64)> = r
        .mob_shields
        .iter()
        .cloned()
        .zip(r.mob_mean.iter().cloned())
        .collect();
    lines.push(Curve::line("mean over beds", pts, BLACK));
    let pmax = r.mob_mean.iter().cloned().fold(0.0, f64::max).max(
        r.mob_runs
            .iter()
            .flatten()
            .map(|m| m.probability)
            .fold(0.0, f64::max),
    );
    let top = if pmax > 0.0 { pmax } else { 1e-3 };
    if let Some(c) = r.critical {
        lines.push(Curve::line(
            format!("critical tau* = {c} (first P > 0)"),
            vec![(c, 0.0), (c, top)],
            color(3),
        ));
    }
    let pc = PAPER_CRITICAL_SHIELDS;
    lines.push(
        Curve::line(
            format!("paper: ~{pc}"),
            vec![(pc, 0.0), (pc, top)],
            color(7),
        )
        .dashed(),
    );
    let unit = if D == 2 {
        "P [1/(sqrt(D/g) D)]"
    } else {
        "P [1/(sqrt(D/g) D^2)]"
    };
    let caption = format!(
        "Fig. 1: mobility probability ({} grains, {} D, {D}D)",
        r.grains, r.width
    );
    svg(path, (760, 500), |root| {
        plot::panel(
            root,
            &chart(
                &caption,
                "Shields number tau*",
                unit,
                &points,
                &lines,
                &[],
                SeriesLabelPosition::UpperLeft,
            ),
        )
    })
}

/// A grain outline at `(x, z)` of radius `rad` (same units).
fn outline(x: f64, z: f64, rad: f64) -> Vec<(f64, f64)> {
    (0..=OUTLINE_VERTICES)
        .map(|k| {
            let t = 2.0 * std::f64::consts::PI * k as f64 / OUTLINE_VERTICES as f64;
            (x + rad * t.cos(), z + rad * t.sin())
        })
        .collect()
}

/// Pieces of `pts` inside `[x0, x1] x [z0, z1]`, thinned to at most
/// [`MAX_PATH_POINTS`] points overall.
fn clipped(pts: &[(f64, f64)], x0: f64, x1: f64, z0: f64, z1: f64) -> Vec<Vec<(f64, f64)>> {
    let step = pts.len().div_ceil(MAX_PATH_POINTS).max(1);
    let thinned = pts.iter().enumerate().filter_map(|(k, &(x, z))| {
        let inside = x >= x0 && x <= x1 && z >= z0 && z <= z1;
        if !inside {
            Some(None) // a gap
        } else if k % step == 0 || k + 1 == pts.len() {
            Some(Some((x, z)))
        } else {
            None // thinned out, no gap
        }
    });
    plot::range::runs(thinned)
}

fn fig2<const D: usize>(
    path: &Path,
    p: &aeolian_core::Physics,
    r: &Results<D>,
) -> Result<(), PlotError> {
    let d = p.diameter;
    let half = 0.5 * r.width + 0.6;
    let top = r.beds.iter().map(|b| b.surface / d).fold(0.0, f64::max) + FIG2_ABOVE;
    // panel size: equal scales on both axes
    let pw = 620u32;
    let ph = ((pw as f64 - 70.0) * top / (2.0 * half) + 80.0).round() as u32;
    let (rows, cols) = if r.width > 24.0 { (4, 1) } else { (2, 2) };
    svg(path, (pw * cols, ph * rows + 44), |root| {
        let (title, body) = root.split_vertically(44);
        for (k, line) in [
            "Fig. 2: grains during impacts; x relative to the aim point. Grey: bed at release;",
            "blue: paths of grains moved >= 0.1 D; red: ejecta (path; outline when recorded \
             1 D above the surface); black: impactor.",
        ]
        .into_iter()
        .enumerate()
        {
            title.draw(&Text::new(
                line,
                (10, 4 + 18 * k as i32),
                ("sans-serif", LABEL_FONT),
            ))?;
        }
        let panels = body.split_evenly((rows as usize, cols as usize));
        for (k, area) in panels.iter().enumerate() {
            let Some(t) = r.traced.iter().find(|t| t.panel == k && t.realization == 0) else {
                continue;
            };
            let (a, v, tau) = FIG2_PANELS[k];
            let bed = &r.beds[t.bed];
            let l = bed.period[0];
            let aim = t.spec.aim_x * l;
            let tr = &t.trace;
            let caption = format!(
                "({}) alpha {a} deg, V {v} u* ({:.0} sqrt(gD)), tau* {tau}: {} ejecta",
                (b'a' + k as u8) as char,
                t.spec.speed,
                t.outcome.ejecta.len()
            );
            let mut chart = plot::frame(area, &caption, LABEL_FONT + 1, &FIG2_LAYOUT)
                .build_cartesian_2d(-half..half, 0.0..top)?;
            chart
                .configure_mesh()
                .x_desc("x / D")
                .y_desc("z / D")
                .disable_mesh()
                .label_style(("sans-serif", LABEL_FONT - 2))
                .draw()?;
            let ejected: Vec<usize> = t.outcome.ejecta.iter().map(|e| e.grain).collect();
            let imp = bed.pos.len();
            for i in 0..tr.n_grains {
                let pth: Vec<(f64, f64)> = analysis::path::<D>(tr, i, l, aim)
                    .into_iter()
                    .map(|(x, z)| (x / d, z / d))
                    .collect();
                let rad = if i < imp { bed.radius[i] / d } else { 0.5 };
                let (x0, z0) = pth[0];
                let (xe, ze) = *pth.last().expect("a trace has snapshots");
                let moved = pth
                    .iter()
                    .any(|&(x, z)| (x - x0).hypot(z - z0) >= DISTURBED_DISPLACEMENT);
                let (c, w) = if i == imp {
                    (BLACK, 2)
                } else if ejected.contains(&i) {
                    (color(3), 2)
                } else {
                    (color(0), 1)
                };
                if i < imp {
                    let grey = if bed.fixed[i] {
                        RGBColor(120, 120, 120)
                    } else {
                        RGBColor(190, 190, 190)
                    };
                    let o = outline(x0, z0, rad);
                    if bed.fixed[i] {
                        chart.draw_series(std::iter::once(Polygon::new(o, grey.mix(0.5))))?;
                    } else {
                        chart.draw_series(std::iter::once(PathElement::new(o, grey)))?;
                    }
                }
                if moved || i == imp {
                    for seg in clipped(&pth, -half, half, 0.0, top) {
                        chart.draw_series(std::iter::once(PathElement::new(
                            seg,
                            c.mix(0.8).stroke_width(w),
                        )))?;
                    }
                    if (i == imp || ejected.contains(&i)) && xe.abs() <= half && ze <= top {
                        chart.draw_series(std::iter::once(PathElement::new(
                            outline(xe, ze, rad),
                            c.stroke_width(1),
                        )))?;
                    }
                }
            }
            // the undisturbed surface
            let s = bed.surface / d;
            chart.draw_series(DashedLineSeries::new(
                vec![(-half, s), (half, s)],
                4,
                4,
                RGBColor(120, 120, 120).stroke_width(1),
            ))?;
        }
        Ok(())
    })
}

/// Runs of two or more consecutive `Some` values as polylines (single
/// samples are drawn as dots).
fn runs(pts: &[Option<(f64, f64)>]) -> Vec<Vec<(f64, f64)>> {
    let mut r = plot::range::runs(pts.iter().copied());
    r.retain(|r| r.len() > 1);
    r
}

fn fig3<const D: usize>(
    file: &Path,
    p: &aeolian_core::Physics,
    r: &Results<D>,
) -> Result<(), PlotError> {
    let Some(ft) = &r.forces else {
        return svg(file, (400, 100), |_| Ok(()));
    };
    let (a, v, tau) = FIG2_PANELS[0];
    let tr = &ft.trace;
    let ng = tr.grains.len();
    let nt = tr.times.len();
    let force = |k: usize, c: usize| tr.force[k * ng + c];
    let f_unit = p.grain_mass() * p.reduced_gravity();
    let t_unit = p.diameter / p.u_star_of_shields(tau); // D/u* [s]
    // time origin: the impactor's first contact (else the nominal t_hit)
    let t0 = (0..nt)
        .find(|&k| force(k, 0) > 0.0)
        .map_or(ft.t_hit, |k| tr.times[k]);
    let k0 = tr.times.partition_point(|&t| t < t0).saturating_sub(1);
    // the impactor (column 0) and the most loaded bed grains
    let peak = |c: usize| (k0..nt).map(|k| force(k, c)).fold(0.0, f64::max);
    let mut cols: Vec<usize> = (1..ng).collect();
    cols.sort_by(|&x, &y| peak(y).total_cmp(&peak(x)));
    cols.truncate(FIG3_GRAINS - 1);
    cols.insert(0, 0);
    let fmax = cols.iter().map(|&c| peak(c)).fold(10.0 * f_unit, f64::max) / f_unit;
    let x = |k: usize| (tr.times[k] - t0) / t_unit;
    let x1 = x(nt - 1);
    let leaves = |c: usize| {
        ft.outcome_ejecta
            .iter()
            .find(|e| e.0 == tr.grains[c])
            .map(|e| (e.1 - t0) / t_unit)
    };
    svg(file, (960, 820), |root| {
        let (up, down) = root.split_vertically(410);
        let caption = format!(
            "Fig. 3(a): contact-force resultant F_s; alpha {a} deg, V {v} u*, tau* {tau} (fig. 2a)"
        );
        let mut ch = plot::frame(&up, &caption, CAPTION_FONT - 2, &FIG3_LAYOUT)
            .build_cartesian_2d(x(k0)..x1, (FIG3_FORCE_FLOOR..2.0 * fmax).log_scale())?;
        ch.configure_mesh()
            .x_desc("t u*/D from the impactor's first contact")
            .y_desc("F_s / (m g')")
            .label_style(("sans-serif", LABEL_FONT))
            .draw()?;
        let mut ch2 = plot::frame(
            &down,
            "Fig. 3(b): direction psi of F_s (deg from +x towards +z); x: last contact in the window",
            CAPTION_FONT - 2,
            &FIG3_LAYOUT,
        )
            .build_cartesian_2d(x(k0)..x1, -180.0..180.0)?;
        ch2.configure_mesh()
            .x_desc("t u*/D from the impactor's first contact")
            .y_desc("psi [deg]")
            .label_style(("sans-serif", LABEL_FONT))
            .draw()?;
        let step = (nt - k0).div_ceil(FIG3_MAX_POINTS).max(1);
        for (n, &c) in cols.iter().enumerate() {
            let col = color(n);
            let name = if c == 0 {
                "impactor".to_string()
            } else {
                format!("grain {}", tr.grains[c])
            };
            let lab = match leaves(c) {
                Some(tl) => format!("{name} (last contact {tl:.3} D/u*)"),
                None => name,
            };
            let ks: Vec<usize> = (k0..nt).step_by(step).collect();
            let fpts: Vec<Option<(f64, f64)>> = ks
                .iter()
                .map(|&k| {
                    let f = force(k, c) / f_unit;
                    (f >= FIG3_FORCE_FLOOR).then_some((x(k), f))
                })
                .collect();
            let ppts: Vec<Option<(f64, f64)>> = ks
                .iter()
                .map(|&k| (force(k, c) > 0.0).then_some((x(k), tr.direction[k * ng + c])))
                .collect();
            for seg in runs(&fpts) {
                ch.draw_series(std::iter::once(PathElement::new(seg, col.stroke_width(1))))?;
            }
            // isolated samples (a contact caught by one snapshot) as dots
            let isolated = |v: &[Option<(f64, f64)>]| -> Vec<(f64, f64)> {
                (0..v.len())
                    .filter_map(|i| {
                        let prev = i > 0 && v[i - 1].is_some();
                        let next = i + 1 < v.len() && v[i + 1].is_some();
                        v[i].filter(|_| !prev && !next)
                    })
                    .collect()
            };
            ch.draw_series(
                isolated(&fpts)
                    .into_iter()
                    .map(|q| Circle::new(q, 2, col.filled())),
            )?
            .label(lab)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], col.stroke_width(2)));
            for seg in runs(&ppts) {
                ch2.draw_series(std::iter::once(PathElement::new(seg, col.stroke_width(1))))?;
            }
            ch2.draw_series(
                isolated(&ppts)
                    .into_iter()
                    .map(|q| Circle::new(q, 2, col.filled())),
            )?;
            if let Some(tl) = leaves(c) {
                let kl = ks.iter().rposition(|&k| x(k) <= tl + 1e-12);
                if let Some(q) = kl.and_then(|i| ppts[i]) {
                    ch2.draw_series(std::iter::once(Cross::new(q, 6, col.stroke_width(2))))?;
                }
                if let Some(q) = kl.and_then(|i| fpts[i]) {
                    ch.draw_series(std::iter::once(Cross::new(q, 6, col.stroke_width(2))))?;
                }
            }
        }
        plot::draw_legend(&mut ch, &PANEL, SeriesLabelPosition::UpperRight)
    })
}

/// The grid axis a panel of figs. 4-6 plots against: its points are
/// coloured and marked by the other two axes, and its lines are means over
/// one of them.
#[derive(Clone, Copy)]
enum Against {
    /// x: tau*; colour: V; marker: alpha; lines per V, mean over alpha.
    Shields,
    /// x: V; colour: alpha; marker: tau*; lines per alpha, mean over tau*.
    Speed,
    /// x: alpha; colour: V; marker: tau*; lines per V, mean over tau*.
    Angle,
}

/// The legend label of a line of a grid panel, from its series value.
type SeriesLabel = fn(f64) -> String;

/// A panel of `f(cell)` over the grid against `x`.
fn grid_panel<const D: usize>(
    area: &plot::Area,
    r: &Results<D>,
    x: Against,
    (caption, x_label, y_label): (&str, &str, &str),
    f: &dyn Fn(&CellResult) -> f64,
) -> Result<(), PlotError> {
    let g = &r.grid;
    let mut points = vec![];
    for a in 0..g.angles.len() {
        for v in 0..g.speeds.len() {
            for s in 0..g.shields.len() {
                let (px, col, mk) = match x {
                    Against::Shields => (g.shields[s], v, a),
                    Against::Speed => (g.speeds[v], a, s),
                    Against::Angle => (g.angles[a], v, s),
                };
                points.push(Point {
                    x: px,
                    y: f(&r.cells[g.cell(a, v, s)]),
                    color: color(col),
                    marker: Marker::nth(mk),
                });
            }
        }
    }
    // lines: one per series value, over the x axis, a mean over the third
    let (series, xs, label): (&[f64], &[f64], SeriesLabel) = match x {
        Against::Shields => (&g.speeds, &g.shields, |v| {
            format!("V = {v} u* (mean over alpha)")
        }),
        Against::Speed => (&g.angles, &g.speeds, |a| {
            format!("alpha = {a} deg (mean over tau*)")
        }),
        Against::Angle => (&g.speeds, &g.angles, |v| {
            format!("V = {v} u* (mean over tau*)")
        }),
    };
    let mean = |i: usize, j: usize| match x {
        Against::Shields => r.mean_over_angles(i, j, f),
        Against::Speed => r.mean_over_shields(i, j, f),
        Against::Angle => r.mean_over_shields(j, i, f),
    };
    let lines: Vec<Curve> = (0..series.len())
        .map(|i| {
            let pts = (0..xs.len()).map(|j| (xs[j], mean(i, j))).collect();
            Curve::line(label(series[i]), pts, color(i))
        })
        .collect();
    let markers: Vec<(Marker, String)> = match x {
        Against::Shields => (0..g.angles.len())
            .map(|a| (Marker::nth(a), format!("alpha = {} deg", g.angles[a])))
            .collect(),
        Against::Speed | Against::Angle => (0..g.shields.len())
            .map(|s| (Marker::nth(s), format!("tau* = {}", g.shields[s])))
            .collect(),
    };
    plot::panel(
        area,
        &chart(
            caption,
            x_label,
            y_label,
            &points,
            &lines,
            &markers,
            SeriesLabelPosition::UpperLeft,
        ),
    )
}

const TAU: &str = "Shields number tau*";
const SPEED: &str = "impact speed V / u*";

fn fig4<const D: usize>(path: &Path, r: &Results<D>) -> Result<(), PlotError> {
    let n = r.cells.iter().map(|c| c.records.len());
    let caption = format!(
        "Fig. 4: ejecta per impact ({} grains; {}-{} impacts per condition)",
        r.grains,
        n.clone().min().unwrap_or(0),
        n.max().unwrap_or(0)
    );
    svg(path, (820, 560), |root| {
        let labels = (caption.as_str(), TAU, "N_ej (mean per impact)");
        grid_panel(root, r, Against::Shields, labels, &|c| c.stats.ejecta_mean)
    })
}

fn fig5<const D: usize>(path: &Path, r: &Results<D>) -> Result<(), PlotError> {
    svg(path, (1650, 560), |root| {
        let p = root.split_evenly((1, 3));
        grid_panel(
            &p[0],
            r,
            Against::Shields,
            ("Fig. 5(a): mean ejection speed V_m", TAU, "V_m / u*"),
            &|c| c.speed_mean_u(),
        )?;
        grid_panel(
            &p[1],
            r,
            Against::Speed,
            (
                "Fig. 5(b): ejection speed variance",
                SPEED,
                "Sigma_V^2 / u*^2",
            ),
            &|c| c.speed_var_u(),
        )?;
        grid_panel(
            &p[2],
            r,
            Against::Shields,
            (
                "(c) V_m in sqrt(gD) (no 1/sqrt(tau*) of the u* unit)",
                TAU,
                "V_m / sqrt(g D)",
            ),
            &|c| c.stats.ejection_speed_mean,
        )
    })
}

fn fig6<const D: usize>(path: &Path, r: &Results<D>) -> Result<(), PlotError> {
    svg(path, (1250, 560), |root| {
        let p = root.split_evenly((1, 2));
        grid_panel(
            &p[0],
            r,
            Against::Angle,
            (
                "Fig. 6(a): mean ejection angle beta_m",
                "impact angle alpha [deg]",
                "beta_m [deg above horizontal]",
            ),
            &|c| c.stats.ejection_angle_mean,
        )?;
        grid_panel(
            &p[1],
            r,
            Against::Speed,
            (
                "Fig. 6(b): ejection angle variance",
                SPEED,
                "Sigma_beta^2 [deg^2]",
            ),
            &|c| c.stats.ejection_angle_var,
        )
    })
}

/// Empirical CDF of ascending `x` as a staircase.
fn ecdf(x: &[f64]) -> Vec<(f64, f64)> {
    let n = x.len() as f64;
    let mut out = Vec::with_capacity(2 * x.len());
    for (i, &v) in x.iter().enumerate() {
        out.push((v, i as f64 / n));
        out.push((v, (i + 1) as f64 / n));
    }
    out
}

fn curve(f: RealFn, lo: f64, hi: f64) -> Vec<(f64, f64)> {
    let n = 200;
    (0..=n)
        .map(|k| {
            let x = lo + (hi - lo) * k as f64 / n as f64;
            (x, f(x))
        })
        .collect()
}

fn fig7<const D: usize>(path: &Path, r: &Results<D>) -> Result<(), PlotError> {
    /// Ranges and bins of the standardised variables.
    const SPEED_RANGE: (f64, f64) = (-1.5, 4.5);
    const ANGLE_RANGE: (f64, f64) = (-3.0, 3.0);
    const BINS: usize = 24;
    let label = |s: &PdfSet| {
        format!(
            "tau* = {} ({} ejecta, {})",
            s.shields,
            s.speed.len(),
            if s.shields == r.pdfs[0].shields {
                "fig. 7"
            } else {
                "comparison"
            }
        )
    };
    let hist_lines = |speed: bool| -> Vec<Curve> {
        let (lo, hi) = if speed { SPEED_RANGE } else { ANGLE_RANGE };
        let mut ls = vec![];
        for (k, s) in r.pdfs.iter().enumerate() {
            let x = if speed { &s.speed } else { &s.angle_samples };
            let (c, dens) = analysis::histogram(x, lo, hi, BINS);
            ls.push(Curve::line(
                label(s),
                c.into_iter().zip(dens).collect(),
                color(k),
            ));
        }
        ls
    };
    let refs = |pdf: bool, lo: f64, hi: f64| -> Vec<Curve> {
        let (e, u): (RealFn, RealFn) = if pdf {
            (exponential_pdf, uniform_pdf)
        } else {
            (exponential_cdf, uniform_cdf)
        };
        vec![
            Curve::line("exponential", curve(e, lo, hi), BLACK).dashed(),
            Curve::line("uniform", curve(u, lo, hi), color(7)).dashed(),
        ]
    };
    let cdf_lines = |speed: bool| -> Vec<Curve> {
        r.pdfs
            .iter()
            .enumerate()
            .map(|(k, s)| {
                let x = if speed { &s.speed } else { &s.angle_samples };
                Curve::line(label(s), ecdf(x), color(k))
            })
            .collect()
    };
    let a = r.pdfs.first().map_or(f64::NAN, |s| s.angle);
    svg(path, (1200, 900), |root| {
        let p = root.split_evenly((2, 2));
        let ks = |s: &PdfSet, speed: bool| {
            if speed {
                format!(
                    "KS exp {:.2}, unif {:.2}",
                    s.ks_speed_exp, s.ks_speed_uniform
                )
            } else {
                format!(
                    "KS unif {:.2}, exp {:.2}",
                    s.ks_angle_uniform, s.ks_angle_exp
                )
            }
        };
        let ks_all = |speed: bool| {
            r.pdfs
                .iter()
                .map(|s| format!("tau* {}: {}", s.shields, ks(s, speed)))
                .collect::<Vec<_>>()
                .join("; ")
        };
        for (k, (speed, pdf)) in [(true, true), (true, false), (false, true), (false, false)]
            .into_iter()
            .enumerate()
        {
            let (lo, hi) = if speed { SPEED_RANGE } else { ANGLE_RANGE };
            let mut lines = if pdf {
                hist_lines(speed)
            } else {
                cdf_lines(speed)
            };
            lines.extend(refs(pdf, lo, hi));
            let var = if speed {
                "(V - V_m) / Sigma_V"
            } else {
                "(beta - beta_m) / Sigma_beta"
            };
            let what = if speed { "speed" } else { "angle" };
            let kind = if pdf { "PDF" } else { "CDF" };
            let caption = if pdf {
                format!("Fig. 7: ejection {what} {kind}, alpha = {a} deg")
            } else {
                format!("{kind}: {}", ks_all(speed))
            };
            plot::panel(
                &p[k],
                &chart(
                    &caption,
                    var,
                    kind,
                    &[],
                    &lines,
                    &[],
                    if pdf {
                        SeriesLabelPosition::UpperRight
                    } else {
                        SeriesLabelPosition::UpperLeft
                    },
                ),
            )?;
        }
        Ok(())
    })?;
    Ok(())
}

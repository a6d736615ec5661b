//! Curves, scatter points and the x-y panel that draws them.

use std::path::Path;

use plotters::chart::SeriesAnno;
use plotters::prelude::*;

use crate::style::{MARKER_SIZE, Marker, OUTLINE_WIDTH, PAGE, Style};
use crate::{Area, PlotError, range, svg};

/// A curve's points.
pub type Points = Vec<(f64, f64)>;

/// How a curve is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Draw {
    /// A polyline of `width` \[px\], broken at non-finite and invalid points.
    Line { width: u32, dashed: bool },
    /// Filled circles (data).
    Markers,
}

/// Stroke width of a line \[px\].
pub const LINE_WIDTH: u32 = 2;
/// Stroke width of an error bar \[px\].
const ERROR_BAR_WIDTH: u32 = 1;
/// Dash and gap lengths of a dashed line \[px\].
const DASH: (u32, u32) = (6, 4);
/// Where an error bar that reaches zero starts on a logarithmic axis, as a
/// fraction of its point's value.
pub const LOG_BAR_FLOOR: f64 = 0.1;
/// Length of a line's sample in the legend \[px\].
const LEGEND_LINE: i32 = 20;

/// One curve: a line (a law, a mean) or markers (data).
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Its legend entry (`None`: not in the legend).
    pub label: Option<String>,
    pub points: Points,
    pub draw: Draw,
    pub color: RGBColor,
    /// Per point: a trustworthy value (e.g. a converged steady state)? Points
    /// flagged `false` are drawn as hollow markers and break the line.
    pub valid: Option<Vec<bool>>,
    /// Per point: the standard error of `y`, drawn as a vertical bar
    /// `y +- error` (`None`, or a non-finite entry: no bar).
    pub errors: Option<Vec<f64>>,
}

impl Curve {
    /// A solid line of [`LINE_WIDTH`].
    pub fn line(label: impl Into<String>, points: Points, color: RGBColor) -> Self {
        Self {
            label: Some(label.into()),
            points,
            draw: Draw::Line {
                width: LINE_WIDTH,
                dashed: false,
            },
            color,
            valid: None,
            errors: None,
        }
    }

    /// Filled circles.
    pub fn markers(label: impl Into<String>, points: Points, color: RGBColor) -> Self {
        Self {
            draw: Draw::Markers,
            ..Self::line(label, points, color)
        }
    }

    /// The same line dashed.
    pub fn dashed(mut self) -> Self {
        if let Draw::Line { dashed, .. } = &mut self.draw {
            *dashed = true;
        }
        self
    }

    /// The same line `width` \[px\] wide.
    pub fn width(mut self, w: u32) -> Self {
        if let Draw::Line { width, .. } = &mut self.draw {
            *width = w;
        }
        self
    }

    /// Flag each point as valid or not (same length as the points): invalid
    /// points get a hollow marker and a gap in the line, and the label says so.
    pub fn flagged(mut self, valid: Vec<bool>) -> Self {
        debug_assert_eq!(valid.len(), self.points.len());
        if valid.iter().any(|v| !v)
            && let Some(l) = &mut self.label
        {
            l.push_str(" (hollow: not converged)");
        }
        self.valid = Some(valid);
        self
    }

    /// Give each point a vertical error bar `y +- errors[i]` (same length as
    /// the points; a non-finite entry draws none).
    pub fn with_errors(mut self, errors: Vec<f64>) -> Self {
        debug_assert_eq!(errors.len(), self.points.len());
        self.errors = Some(errors);
        self
    }

    /// The error bars `(x, y - e, y + e)` of the finite points with a finite
    /// error `e > 0`. On a logarithmic y axis (`log_y`) a bar reaching zero
    /// or below starts at [`LOG_BAR_FLOOR`] times the value instead.
    pub fn error_bars(&self, log_y: bool) -> Vec<(f64, f64, f64)> {
        let Some(errors) = &self.errors else {
            return vec![];
        };
        self.points
            .iter()
            .zip(errors)
            .filter(|((x, y), e)| x.is_finite() && y.is_finite() && e.is_finite() && **e > 0.0)
            .map(|(&(x, y), &e)| {
                let lo = y - e;
                let lo = if log_y && lo <= 0.0 {
                    y * LOG_BAR_FLOOR
                } else {
                    lo
                };
                (x, lo, y + e)
            })
            .collect()
    }

    /// The valid points split into runs between invalid or non-finite ones
    /// (the line's pieces), and the invalid points.
    pub fn pieces(&self) -> (Vec<Points>, Points) {
        self.pieces_where(|p| p.0.is_finite() && p.1.is_finite())
    }

    /// [`Curve::pieces`] of the points `shown` (the others break the line
    /// and are not listed).
    fn pieces_where(&self, shown: impl Fn((f64, f64)) -> bool) -> (Vec<Points>, Points) {
        let ok = |i: usize| self.valid.as_ref().is_none_or(|v| v[i]);
        let pts = || self.points.iter().copied().enumerate();
        let runs = range::runs(pts().map(|(i, p)| (shown(p) && ok(i)).then_some(p)));
        let invalid = pts()
            .filter(|&(i, p)| shown(p) && !ok(i))
            .map(|(_, p)| p)
            .collect();
        (runs, invalid)
    }

    fn name(&self) -> String {
        self.label.clone().unwrap_or_else(|| "(unlabelled)".into())
    }
}

/// One scatter point with its own colour and marker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    pub x: f64,
    pub y: f64,
    pub color: RGBColor,
    pub marker: Marker,
}

/// The scale of an axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    Linear,
    /// Logarithmic; a value `<= 0` is an error ([`PlotError::NonPositive`]).
    Log,
    /// Logarithmic; points with a value `<= 0` are left out (and break the
    /// line).
    LogOmitNonPositive,
}

impl Scale {
    fn is_log(self) -> bool {
        self != Scale::Linear
    }
}

/// An x-y chart: curves, then scatter points, and a legend of the labelled
/// curves and of the marker shapes in `marker_legend` (drawn in black).
#[derive(Clone)]
pub struct Chart<'a> {
    pub caption: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub curves: &'a [Curve],
    pub points: &'a [Point],
    pub marker_legend: &'a [(Marker, String)],
    pub x_scale: Scale,
    pub y_scale: Scale,
    /// A linear y axis starts at 0 (when the data are `>= 0`).
    pub y_from_zero: bool,
    /// Fixed axis ranges instead of the data's.
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    pub legend_at: SeriesLabelPosition,
    pub style: Style,
}

impl<'a> Chart<'a> {
    /// A chart of `curves` on linear axes, [`PAGE`] layout, legend upper left.
    pub fn new(caption: &'a str, x_label: &'a str, y_label: &'a str, curves: &'a [Curve]) -> Self {
        Self {
            caption,
            x_label,
            y_label,
            curves,
            points: &[],
            marker_legend: &[],
            x_scale: Scale::Linear,
            y_scale: Scale::Linear,
            y_from_zero: false,
            x_range: None,
            y_range: None,
            legend_at: SeriesLabelPosition::UpperLeft,
            style: PAGE,
        }
    }

    /// Check the data against logarithmic axes: a [`Scale::Log`] axis
    /// refuses a finite value `<= 0`.
    fn check(&self) -> Result<(), PlotError> {
        for (scale, axis, coord) in [(self.x_scale, "x", 0usize), (self.y_scale, "y", 1usize)] {
            if scale != Scale::Log {
                continue;
            }
            let get = |p: &(f64, f64)| if coord == 0 { p.0 } else { p.1 };
            for c in self.curves {
                if let Some(v) = c.points.iter().map(get).find(|v| *v <= 0.0) {
                    return Err(PlotError::NonPositive {
                        axis,
                        curve: c.name(),
                        value: v,
                    });
                }
            }
            let bad = self.points.iter().map(|p| (p.x, p.y)).map(|p| get(&p));
            if let Some(v) = bad.into_iter().find(|v| *v <= 0.0) {
                return Err(PlotError::NonPositive {
                    axis,
                    curve: "scatter points".into(),
                    value: v,
                });
            }
        }
        Ok(())
    }

    /// Is `p` drawable on the axes (finite, and `> 0` on a log axis)?
    fn shows(&self, p: (f64, f64)) -> bool {
        p.0.is_finite()
            && p.1.is_finite()
            && (!self.x_scale.is_log() || p.0 > 0.0)
            && (!self.y_scale.is_log() || p.1 > 0.0)
    }

    fn axis(
        &self,
        (scale, fixed): (Scale, Option<(f64, f64)>),
        name: &'static str,
        vals: Vec<f64>,
        pad: f64,
        from_zero: bool,
    ) -> Result<(f64, f64), PlotError> {
        if let Some(r) = fixed {
            Ok(r)
        } else if scale.is_log() {
            range::logarithmic(vals).ok_or(PlotError::NoPositive { axis: name })
        } else {
            Ok(range::linear(vals, pad, from_zero))
        }
    }
}

/// Draw `chart` on `area`.
pub fn panel(area: &Area, chart: &Chart<'_>) -> Result<(), PlotError> {
    chart.check()?;
    // each axis spans its own coordinate of every point (the range helpers
    // skip what the axis cannot show)
    let all = || {
        chart
            .points
            .iter()
            .map(|p| (p.x, p.y))
            .chain(chart.curves.iter().flat_map(|c| c.points.iter().cloned()))
    };
    let st = &chart.style;
    let (x0, x1) = chart.axis(
        (chart.x_scale, chart.x_range),
        "x",
        all().map(|p| p.0).collect(),
        st.x_pad,
        false,
    )?;
    let (y0, y1) = chart.axis(
        (chart.y_scale, chart.y_range),
        "y",
        all().map(|p| p.1).collect(),
        st.y_pad,
        chart.y_from_zero,
    )?;
    let mut b = frame(area, chart.caption, st.caption_font, st);
    macro_rules! draw {
        ($x:expr, $y:expr) => {{
            let mut ctx = b.build_cartesian_2d($x, $y)?;
            let mut mesh = ctx.configure_mesh();
            mesh.x_desc(chart.x_label).y_desc(chart.y_label);
            if let Some(f) = st.label_font {
                mesh.label_style(("sans-serif", f));
            }
            mesh.draw()?;
            draw_data(&mut ctx, chart)?;
        }};
    }
    match (chart.x_scale.is_log(), chart.y_scale.is_log()) {
        (false, false) => draw!(x0..x1, y0..y1),
        (false, true) => draw!(x0..x1, (y0..y1).log_scale()),
        (true, false) => draw!((x0..x1).log_scale(), y0..y1),
        (true, true) => draw!((x0..x1).log_scale(), (y0..y1).log_scale()),
    }
    Ok(())
}

/// The curves, the scatter points and the legend of `chart` on `ctx`.
fn draw_data<'b, CT>(
    ctx: &mut ChartContext<'b, SVGBackend<'b>, CT>,
    chart: &Chart<'_>,
) -> Result<(), PlotError>
where
    CT: plotters::coord::CoordTranslate<From = (f64, f64)>,
{
    let st = &chart.style;
    let mut legend = false;
    for c in chart.curves {
        let col = c.color;
        // points the axes cannot show (non-finite, <= 0 on a log axis) break
        // the line
        let (mut runs, invalid) = c.pieces_where(|p| chart.shows(p));
        match c.draw {
            Draw::Markers => {
                let pts: Points = runs.into_iter().flatten().collect();
                let s = ctx.draw_series(
                    pts.iter()
                        .map(|&p| Circle::new(p, MARKER_SIZE, col.filled())),
                )?;
                if let Some(l) = &c.label {
                    legend = true;
                    s.label(l.clone()).legend(move |(x, y)| {
                        Circle::new((x + LEGEND_LINE / 2, y), MARKER_SIZE, col.filled())
                    });
                }
            }
            Draw::Line { width, dashed } => {
                let style = col.stroke_width(width);
                let mut first = true;
                if runs.is_empty() {
                    // nothing to draw: still listed in the legend
                    runs.push(vec![]);
                }
                for run in runs {
                    let s = if dashed {
                        ctx.draw_series(DashedLineSeries::new(run, DASH.0, DASH.1, style))?
                    } else {
                        ctx.draw_series(LineSeries::new(run, style))?
                    };
                    if first && let Some(l) = &c.label {
                        legend = true;
                        s.label(l.clone()).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + LEGEND_LINE, y)], style)
                        });
                    }
                    first = false;
                }
            }
        }
        let bars = c.error_bars(chart.y_scale.is_log());
        if !bars.is_empty() {
            ctx.draw_series(bars.into_iter().map(|(x, lo, hi)| {
                PathElement::new(vec![(x, lo), (x, hi)], col.stroke_width(ERROR_BAR_WIDTH))
            }))?;
        }
        if !invalid.is_empty() {
            ctx.draw_series(
                invalid
                    .iter()
                    .map(|&p| Circle::new(p, MARKER_SIZE, col.stroke_width(OUTLINE_WIDTH))),
            )?;
        }
    }
    // scatter points, one series per marker shape
    for m in Marker::ALL {
        let pts: Vec<((f64, f64), RGBColor)> = chart
            .points
            .iter()
            .filter(|p| p.marker == m && chart.shows((p.x, p.y)))
            .map(|p| ((p.x, p.y), p.color))
            .collect();
        scatter(ctx, m, &pts)?;
    }
    for (m, label) in chart.marker_legend {
        legend = true;
        let anno = ctx.draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?;
        anno.label(label.clone());
        legend_marker(anno, *m);
    }
    if legend {
        draw_legend(ctx, st, chart.legend_at.clone())?;
    }
    Ok(())
}

/// A chart builder on `area` with `style`'s margin and label areas and a
/// caption of `caption_font` \[px\] (for figures drawn element by element).
pub fn frame<'a, 'b>(
    area: &'a Area<'b>,
    caption: &str,
    caption_font: u32,
    style: &Style,
) -> ChartBuilder<'a, 'b, SVGBackend<'b>> {
    let mut b = ChartBuilder::on(area);
    b.caption(caption, ("sans-serif", caption_font))
        .margin(style.margin)
        .x_label_area_size(style.x_label_area)
        .y_label_area_size(style.y_label_area);
    b
}

/// The legend of the labelled series of `ctx` at `at`, in `style` (white
/// background of its opacity, black border, its label font).
pub fn draw_legend<'b, CT>(
    ctx: &mut ChartContext<'b, SVGBackend<'b>, CT>,
    style: &Style,
    at: SeriesLabelPosition,
) -> Result<(), PlotError>
where
    CT: plotters::coord::CoordTranslate,
{
    let mut labels = ctx.configure_series_labels();
    labels
        .position(at)
        .background_style(WHITE.mix(style.legend_opacity))
        .border_style(BLACK);
    if let Some(f) = style.label_font {
        labels.label_font(("sans-serif", f));
    }
    labels.draw()?;
    Ok(())
}

/// Markers of shape `m` at `pts` (position, colour), one series.
fn scatter<'b, CT>(
    ctx: &mut ChartContext<'b, SVGBackend<'b>, CT>,
    m: Marker,
    pts: &[((f64, f64), RGBColor)],
) -> Result<(), PlotError>
where
    CT: plotters::coord::CoordTranslate<From = (f64, f64)>,
{
    let r = MARKER_SIZE;
    let sq = [(-r, -r), (r, r)];
    let it = pts.iter().copied();
    match m {
        Marker::Circle => ctx.draw_series(it.map(|(p, c)| Circle::new(p, r, c.filled())))?,
        Marker::Triangle => {
            ctx.draw_series(it.map(|(p, c)| TriangleMarker::new(p, r + 1, c.filled())))?
        }
        Marker::Cross => {
            ctx.draw_series(it.map(|(p, c)| Cross::new(p, r, c.stroke_width(OUTLINE_WIDTH))))?
        }
        Marker::Square => {
            ctx.draw_series(it.map(|(p, c)| EmptyElement::at(p) + Rectangle::new(sq, c.filled())))?
        }
        Marker::HollowCircle => {
            ctx.draw_series(it.map(|(p, c)| Circle::new(p, r, c.stroke_width(OUTLINE_WIDTH))))?
        }
        Marker::HollowSquare => ctx.draw_series(it.map(|(p, c)| {
            EmptyElement::at(p) + Rectangle::new(sq, c.stroke_width(OUTLINE_WIDTH))
        }))?,
    };
    Ok(())
}

/// The legend sample of marker shape `m` (black) for `anno`.
fn legend_marker<DB: DrawingBackend>(anno: &mut SeriesAnno<'_, DB>, m: Marker) {
    let r = MARKER_SIZE;
    let dx = LEGEND_LINE / 2;
    let outline = BLACK.stroke_width(OUTLINE_WIDTH);
    match m {
        Marker::Circle => anno.legend(move |(x, y)| Circle::new((x + dx, y), r, BLACK.filled())),
        Marker::Triangle => {
            anno.legend(move |(x, y)| TriangleMarker::new((x + dx, y), r + 1, BLACK.filled()))
        }
        Marker::Cross => anno.legend(move |(x, y)| Cross::new((x + dx, y), r, outline)),
        Marker::Square => anno.legend(move |(x, y)| {
            Rectangle::new([(x + dx - r, y - r), (x + dx + r, y + r)], BLACK.filled())
        }),
        Marker::HollowCircle => anno.legend(move |(x, y)| Circle::new((x + dx, y), r, outline)),
        Marker::HollowSquare => anno.legend(move |(x, y)| {
            Rectangle::new([(x + dx - r, y - r), (x + dx + r, y + r)], outline)
        }),
    };
}

/// Size of a one-chart figure \[px\].
pub const PAGE_SIZE: (u32, u32) = (900, 620);

/// An x-y chart of `curves` written as SVG to `path` (atomically), with a
/// logarithmic x axis if `log_x` (then every x must be `> 0`).
pub fn xy_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    curves: &[Curve],
    log_x: bool,
) -> Result<(), PlotError> {
    let mut c = Chart::new(title, x_label, y_label, curves);
    if log_x {
        c.x_scale = Scale::Log;
    }
    svg(path, PAGE_SIZE, |root| panel(root, &c))
}

/// A semilog chart (linear x, logarithmic y) of `curves` written as SVG to
/// `path`: an exponential decay in x is a straight line. Points with `y <= 0`
/// are left out (and break the line).
pub fn semilog_y_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    curves: &[Curve],
) -> Result<(), PlotError> {
    let mut c = Chart::new(title, x_label, y_label, curves);
    c.y_scale = Scale::LogOmitNonPositive;
    svg(path, PAGE_SIZE, |root| panel(root, &c))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PALETTE;

    #[test]
    fn invalid_points_break_the_line_and_are_listed() {
        let c = Curve::line(
            "q",
            vec![
                (0.0, 0.0),
                (1.0, 1.0),
                (2.0, 5.0),
                (3.0, 3.0),
                (4.0, f64::NAN),
                (5.0, 5.0),
            ],
            PALETTE[0],
        )
        .flagged(vec![true, true, false, true, true, true]);
        let (runs, invalid) = c.pieces();
        assert_eq!(
            runs,
            vec![
                vec![(0.0, 0.0), (1.0, 1.0)],
                vec![(3.0, 3.0)],
                vec![(5.0, 5.0)]
            ]
        );
        assert_eq!(invalid, vec![(2.0, 5.0)]);
        assert!(c.label.as_deref().unwrap().contains("not converged"));
    }

    #[test]
    fn error_bars_span_y_plus_minus_the_error_and_skip_undefined_ones() {
        let c = Curve::markers(
            "q",
            vec![(1.0, 2.0), (2.0, 1.0), (3.0, 4.0), (4.0, f64::NAN)],
            PALETTE[0],
        )
        .with_errors(vec![0.5, 3.0, f64::NAN, 1.0]);
        assert_eq!(c.error_bars(false), vec![(1.0, 1.5, 2.5), (2.0, -2.0, 4.0)]);
        // on a log axis the bar through zero starts at a tenth of the value
        assert_eq!(c.error_bars(true), vec![(1.0, 1.5, 2.5), (2.0, 0.1, 4.0)]);
        assert!(
            Curve::markers("q", vec![(1.0, 1.0)], PALETTE[0])
                .error_bars(false)
                .is_empty()
        );
    }

    #[test]
    fn a_log_axis_names_the_offending_scatter_and_curve() {
        let curves = [Curve::line("fine", vec![(1.0, 1.0)], PALETTE[0])];
        let pts = [Point {
            x: 1.0,
            y: -3.0,
            color: PALETTE[1],
            marker: Marker::Cross,
        }];
        let c = Chart {
            points: &pts,
            y_scale: Scale::Log,
            ..Chart::new("t", "x", "y", &curves)
        };
        let e = c.check().unwrap_err();
        assert!(matches!(
            e,
            PlotError::NonPositive { axis: "y", value, .. } if value == -3.0
        ));
        // leaving them out is not an error
        let c = Chart {
            y_scale: Scale::LogOmitNonPositive,
            ..c
        };
        c.check().unwrap();
        assert!(!c.shows((1.0, -3.0)) && c.shows((1.0, 3.0)));
    }
}

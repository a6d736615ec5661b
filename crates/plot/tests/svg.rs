//! SVGs written for known series: captions, axis labels and legend entries
//! are in the text; lines, markers and hollow markers are counted; log axes
//! refuse or leave out non-positive values as documented, and an error
//! writes no file.

use plot::{
    Chart, Curve, Marker, PALETTE, PANEL, PlotError, Point, Scale, panel, semilog_y_chart, svg,
    xy_chart,
};

/// Count of `<tag ` elements in `svg`.
fn count(svg: &str, tag: &str) -> usize {
    svg.matches(&format!("<{tag} ")).count()
}

/// The SVG text of a circle of radius `r` with a fill of `fill` (plotters'
/// output for filled and hollow markers).
fn circles(svg: &str, filled: bool) -> usize {
    svg.split("<circle ")
        .skip(1)
        .filter(|c| {
            let head = c.split("/>").next().unwrap_or("");
            head.contains("fill=\"none\"") != filled
        })
        .count()
}

fn read(p: &std::path::Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Each error bar is one more two-point path than the chart without them.
#[test]
fn error_bars_are_drawn_one_path_each() {
    let dir = tempfile::tempdir().unwrap();
    let data: Vec<(f64, f64)> = (1..5).map(|i| (i as f64, (i * i) as f64)).collect();
    let plain = dir.path().join("plain.svg");
    let bars = dir.path().join("bars.svg");
    let curve = Curve::markers("data points", data, PALETTE[0]);
    xy_chart(&plain, "t", "x", "y", &[curve.clone()], false).unwrap();
    let with = curve.with_errors(vec![0.5, f64::NAN, 1.0, 2.0]);
    xy_chart(&bars, "t", "x", "y", &[with], false).unwrap();
    let paths = |p: &std::path::Path| count(&read(p), "polyline") + count(&read(p), "path");
    assert_eq!(paths(&bars), paths(&plain) + 3);
}

#[test]
fn chart_has_labels_lines_and_markers() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("c.svg");
    let data: Vec<(f64, f64)> = (0..5).map(|i| (i as f64, (i * i) as f64)).collect();
    let law: Vec<(f64, f64)> = (0..=10).map(|i| (0.4 * i as f64, 1.5 * i as f64)).collect();
    xy_chart(
        &path,
        "Known title",
        "u* [m/s]",
        "Q [kg/m/s]",
        &[
            Curve::markers("data points", data, PALETTE[0]),
            Curve::line("a law", law, PALETTE[1]),
        ],
        false,
    )
    .unwrap();
    let s = read(&path);
    assert!(s.starts_with("<svg"));
    for text in [
        "Known title",
        "u* [m/s]",
        "Q [kg/m/s]",
        "data points",
        "a law",
    ] {
        assert!(s.contains(text), "missing `{text}`");
    }
    // 5 data markers + 1 in the legend, all filled; no hollow ones
    assert_eq!(circles(&s, true), 6);
    assert_eq!(circles(&s, false), 0);
    // one polyline for the law (its 11 points) and one legend sample
    let law_line = s
        .split("<polyline ")
        .skip(1)
        .filter(|p| p.contains("stroke=\"#D62728\""))
        .map(|p| {
            let pts = p
                .split("points=\"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap();
            pts.split_whitespace().count()
        })
        .collect::<Vec<_>>();
    assert_eq!(law_line.len(), 2, "{law_line:?}");
    assert!(law_line.contains(&11), "{law_line:?}");
}

#[test]
fn invalid_points_are_hollow_and_break_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("f.svg");
    let pts: Vec<(f64, f64)> = (0..6).map(|i| (i as f64, i as f64)).collect();
    let c = Curve::line("Q", pts, PALETTE[2]).flagged(vec![true, true, false, true, true, false]);
    xy_chart(&path, "t", "x", "y", &[c], false).unwrap();
    let s = read(&path);
    assert!(s.contains("hollow: not converged"));
    // two invalid points, hollow
    assert_eq!(circles(&s, false), 2);
    // the line in two pieces (0-1 and 3-4) plus the legend sample
    let blue = s
        .split("<polyline ")
        .skip(1)
        .filter(|p| p.contains("stroke=\"#1F77B4\""))
        .count();
    assert_eq!(blue, 3);
}

#[test]
fn log_x_refuses_non_positive_values_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("log.svg");
    let c = Curve::line("bad curve", vec![(0.0, 1.0), (1.0, 2.0)], PALETTE[0]);
    let e = xy_chart(&path, "t", "x", "y", &[c], true).unwrap_err();
    match &e {
        PlotError::NonPositive { axis, curve, value } => {
            assert_eq!(*axis, "x");
            assert_eq!(curve, "bad curve");
            assert_eq!(*value, 0.0);
        }
        other => panic!("wrong error {other:?}"),
    }
    let msg = e.to_string();
    assert!(
        msg.contains("bad curve") && msg.contains("logarithmic"),
        "{msg}"
    );
    assert!(!path.exists());
    // positive values draw
    let c = Curve::line("good", vec![(0.1, 1.0), (10.0, 2.0)], PALETTE[0]);
    xy_chart(&path, "t", "x", "y", &[c], true).unwrap();
    assert!(read(&path).contains("good"));
}

#[test]
fn semilog_y_leaves_out_non_positive_values() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("semi.svg");
    let pts = vec![(0.0, 1.0), (1.0, 0.1), (2.0, 0.0), (3.0, 0.01), (4.0, -1.0)];
    semilog_y_chart(
        &path,
        "t",
        "z",
        "q",
        &[Curve::markers("q", pts, PALETTE[0])],
    )
    .unwrap();
    // the three positive points and the legend sample
    assert_eq!(circles(&read(&path), true), 4);
    // nothing positive at all: an error, no file
    let none = dir.path().join("none.svg");
    let e = semilog_y_chart(
        &none,
        "t",
        "z",
        "q",
        &[Curve::markers(
            "q",
            vec![(0.0, 0.0), (1.0, -2.0)],
            PALETTE[0],
        )],
    )
    .unwrap_err();
    assert!(matches!(e, PlotError::NoPositive { axis: "y" }), "{e}");
    assert!(!none.exists());
}

#[test]
fn scatter_panel_draws_each_marker_shape_and_its_legend() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("p.svg");
    let points: Vec<Point> = (0..4)
        .map(|k| Point {
            x: k as f64,
            y: 1.0 + k as f64,
            color: PALETTE[1 + k],
            marker: Marker::nth(k),
        })
        .collect();
    let legend: Vec<(Marker, String)> = (0..4)
        .map(|k| (Marker::nth(k), format!("shape {k}")))
        .collect();
    let curves = [Curve::line("mean", vec![(0.0, 1.0), (3.0, 4.0)], PALETTE[0]).dashed()];
    svg(&path, (600, 400), |root| {
        let (l, r) = root.split_horizontally(300);
        let c = Chart {
            points: &points,
            marker_legend: &legend,
            y_from_zero: true,
            style: PANEL,
            ..Chart::new("Panel caption", "V / u*", "N_ej", &curves)
        };
        panel(&l, &c)?;
        panel(
            &r,
            &Chart {
                y_scale: Scale::Log,
                ..c.clone()
            },
        )
    })
    .unwrap();
    let s = read(&path);
    for text in [
        "Panel caption",
        "V / u*",
        "N_ej",
        "mean",
        "shape 0",
        "shape 3",
    ] {
        assert_eq!(s.matches(text).count(), 2, "`{text}` once per panel");
    }
    // per panel: a filled circle and its legend sample
    assert_eq!(circles(&s, true), 4);
    // per panel: a filled triangle and its legend sample (polygons)
    assert_eq!(count(&s, "polygon"), 4);
    // the dashed mean line is drawn as dashes: several polylines of its colour
    let dashes = s
        .split("<polyline ")
        .skip(1)
        .filter(|p| p.contains("stroke=\"#000000\""))
        .count();
    assert!(dashes > 4, "{dashes}");
}

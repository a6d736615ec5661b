//! # plot
//!
//! The one plotting module of `aeolian`: every SVG figure of the binary's
//! commands (`run`, `shields`, `splash-validation`) and of the seed-paper
//! reproduction (crate `seedfig`) is drawn with these helpers, on plotters'
//! SVG backend (text is left to the viewer, so no font rasterisation is
//! needed to write them).
//!
//! It owns the presentation, not the science:
//!
//! * [`style`]: the palettes, the marker shapes and the layouts ([`PAGE`]:
//!   one chart per file; [`BED`]: the same, a little tighter, of `aeolian
//!   mobility`; [`PANEL`]: a panel of a multi-panel figure);
//! * [`range`]: axis ranges from the data (padding, from zero, logarithmic);
//! * [`chart`]: [`Curve`]s (lines or markers, with points flagged as not
//!   trustworthy drawn hollow), scatter [`Point`]s, legends, and the x-y
//!   [`panel`] that draws them on linear or logarithmic axes;
//! * [`svg`]: an SVG of a given size drawn by a closure and written
//!   atomically (`aeolian_core::output`).
//!
//! A logarithmic axis refuses a non-positive value with
//! [`PlotError::NonPositive`] (naming the curve and the value), unless it is
//! told to leave such points out ([`Scale::LogOmitNonPositive`]).

pub mod chart;
pub mod range;
pub mod style;

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

pub use chart::{
    Chart, Curve, Draw, Point, Points, Scale, draw_legend, frame, panel, semilog_y_chart, xy_chart,
};
pub use style::{BED, Marker, PAGE, PALETTE, PANEL, Style, TAB10};

/// A drawing area of an SVG being written.
pub type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// Why a figure could not be drawn or written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// plotters failed to draw (a backend or layout error).
    #[error("drawing failed: {0}")]
    Draw(String),
    /// The SVG could not be written (the I/O error is part of the message,
    /// not a separate source, so that `{:#}` does not print it twice).
    #[error("writing {}: {error}", path.display())]
    Write {
        path: PathBuf,
        error: std::io::Error,
    },
    /// A value a logarithmic axis cannot show.
    #[error(
        "the {axis} axis is logarithmic, but curve `{curve}` has {axis} = {value}: \
         a log axis shows values > 0 only"
    )]
    NonPositive {
        axis: &'static str,
        curve: String,
        value: f64,
    },
    /// Nothing left to draw on a logarithmic axis.
    #[error("nothing to draw on the logarithmic {axis} axis: no finite value > 0")]
    NoPositive { axis: &'static str },
}

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for PlotError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        PlotError::Draw(e.to_string())
    }
}

/// Render an SVG of `size` \[px\] with `draw` and write it atomically to
/// `path`.
pub fn svg(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&Area) -> Result<(), PlotError>,
) -> Result<(), PlotError> {
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, size).into_drawing_area();
        root.fill(&WHITE)?;
        draw(&root)?;
        root.present()?;
    }
    aeolian_core::output::write_text_atomically(path, &text).map_err(|error| PlotError::Write {
        path: path.to_path_buf(),
        error,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A write error prints its I/O error in the message and does not also
    /// return it as `source()`, so that the chain `aeolian` prints (`{:#}`)
    /// does not repeat it.
    #[test]
    fn a_write_error_prints_its_cause_once() {
        let e = PlotError::Write {
            path: "/x/q.svg".into(),
            error: std::io::Error::other("disk full"),
        };
        assert!(std::error::Error::source(&e).is_none());
        assert_eq!(e.to_string(), "writing /x/q.svg: disk full");
    }
}

//! Colours, marker shapes and layouts.

use plotters::prelude::*;

/// The matplotlib "tab10" colour cycle (the default colours of matplotlib
/// since 2.0, from Tableau): distinguishable and colour-blind tolerant.
pub const TAB10: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The palette of the single-chart figures: black (this model) first, then
/// tab10's red, blue, green, orange, purple, brown and cyan.
pub const PALETTE: [RGBColor; 8] = [
    BLACK, TAB10[3], TAB10[0], TAB10[2], TAB10[1], TAB10[4], TAB10[5], TAB10[9],
];

/// Radius (half-width) of a data marker \[px\].
pub const MARKER_SIZE: i32 = 4;

/// Width of a hollow marker's outline and of a cross \[px\].
pub const OUTLINE_WIDTH: u32 = 2;

/// The shape of a data marker.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Marker {
    Circle,
    Triangle,
    Cross,
    Square,
    HollowCircle,
    HollowSquare,
}

impl Marker {
    /// Every shape, in the order [`Marker::nth`] cycles through them (and
    /// the order a panel draws them in).
    pub const ALL: [Marker; 6] = [
        Marker::Circle,
        Marker::Triangle,
        Marker::Cross,
        Marker::Square,
        Marker::HollowCircle,
        Marker::HollowSquare,
    ];

    /// The `k`-th shape, cycling.
    pub fn nth(k: usize) -> Marker {
        Self::ALL[k % Self::ALL.len()]
    }
}

/// The layout of a chart: fonts, margins, legend and range padding.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Style {
    /// Caption font size \[px\].
    pub caption_font: u32,
    /// Font size of tick labels and legend \[px\]; `None`: plotters' default.
    pub label_font: Option<u32>,
    /// Margin around the chart \[px\].
    pub margin: u32,
    /// Height of the x label area and width of the y label area \[px\].
    pub x_label_area: u32,
    pub y_label_area: u32,
    /// Opacity of the legend's white background.
    pub legend_opacity: f64,
    /// Padding of a linear axis beyond the data, as a fraction of its span.
    pub x_pad: f64,
    pub y_pad: f64,
}

/// One chart per file (`aeolian run`, `shields`, `splash-validation`): x
/// spans the data exactly, y is padded by 5 %.
pub const PAGE: Style = Style {
    caption_font: 22,
    label_font: None,
    margin: 15,
    x_label_area: 50,
    y_label_area: 80,
    legend_opacity: 0.85,
    x_pad: 0.0,
    y_pad: 0.05,
};

/// A single chart of a bed experiment (`aeolian mobility`, which fixes its
/// axis ranges itself: no padding).
pub const BED: Style = Style {
    caption_font: 22,
    label_font: None,
    margin: 12,
    x_label_area: 40,
    y_label_area: 70,
    legend_opacity: 0.8,
    x_pad: 0.0,
    y_pad: 0.0,
};

/// A panel of a multi-panel figure (the seed figures): smaller fonts, both
/// axes padded by 8 %.
pub const PANEL: Style = Style {
    caption_font: 18,
    label_font: Some(14),
    margin: 10,
    x_label_area: 40,
    y_label_area: 60,
    legend_opacity: 0.8,
    x_pad: 0.08,
    y_pad: 0.08,
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn palette_is_black_then_distinct_tab10_colours() {
        assert_eq!(PALETTE[0], BLACK);
        for (i, a) in PALETTE.iter().enumerate() {
            for b in &PALETTE[i + 1..] {
                assert_ne!(a, b);
            }
        }
        assert!(PALETTE[1..].iter().all(|c| TAB10.contains(c)));
    }

    #[test]
    fn markers_cycle() {
        assert_eq!(Marker::nth(0), Marker::Circle);
        assert_eq!(Marker::nth(7), Marker::Triangle);
    }
}

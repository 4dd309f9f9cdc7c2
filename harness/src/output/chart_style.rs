//! The look every Zulu chart shares (`plots/*.png` and the timing histograms), so the two
//! sets read alike: a light grid, sans-serif axis labels and descriptions, a framed legend at
//! the upper right, and legend swatches drawn as short thick lines.

use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::CoordTranslate;
use plotters::prelude::*;

/// Grid lines: light enough that the data stands out.
const GRID: RGBColor = RGBColor(235, 235, 235);

/// Draws the axes, grid and their descriptions; `font_px` is the tick label size (the
/// descriptions are 2 px larger).
pub fn draw_axes<DB, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, Y>>,
    x_desc: &str,
    y_desc: &str,
    font_px: u32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend,
    Y: Ranged + ValueFormatter<Y::ValueType>,
{
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(("sans-serif", font_px))
        .axis_desc_style(("sans-serif", font_px + 2))
        .light_line_style(GRID)
        .draw()
}

/// Draws the legend of every labelled series, framed, at the upper right.
pub fn draw_legend<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    font_px: u32,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate,
{
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font(("sans-serif", font_px))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
}

/// A legend swatch for a line series of `color`.
pub fn line_swatch(color: RGBColor) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(3))
}

//! The marks and legends the figures share: an interval bar that shows where the axis cuts
//! it, a legend strip for marks that are not series, a label centred above a point.

use plotters::prelude::*;

use super::{plot_err, FONT_FAMILY};
use crate::error::Result;

/// A text style anchored at the middle of its bottom edge: a label centred above a point.
pub(crate) fn centred_above(font: (&str, u32)) -> TextStyle<'_> {
    use plotters::style::text_anchor::{HPos, Pos, VPos};
    TextStyle::from(font.into_font()).pos(Pos::new(HPos::Center, VPos::Bottom))
}

/// A 95 % interval bar at `x` cut to the axis `0..hi`; a bar cut at the top ends in ▲ with
/// its upper end written beside it.
pub(crate) fn interval_bar<
    DB: DrawingBackend,
    X: plotters::coord::ranged1d::Ranged<ValueType = f64>,
>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, plotters::coord::types::RangedCoordf64>>,
    x: f64,
    m: crate::experiment::MeanCi,
    hi: f64,
    c: RGBColor,
    width: u32,
) -> Result<()> {
    let upper = m.mean + m.ci95;
    chart
        .draw_series(std::iter::once(ErrorBar::new_vertical(
            x,
            (m.mean - m.ci95).max(0.0),
            m.mean.min(hi),
            upper.min(hi),
            c.filled(),
            width,
        )))
        .map_err(plot_err)?;
    if upper > hi {
        chart
            .draw_series([EmptyElement::at((x, hi))
                + TriangleMarker::new((0, 0), 6, c.filled())
                + Text::new(
                    format!("{upper:.0}"),
                    (6, 0),
                    (FONT_FAMILY, 12).into_font().color(&c),
                )])
            .map_err(plot_err)?;
    }
    Ok(())
}

/// A mark of a figure's legend strip ([`legend_strip`]).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Mark {
    /// A filled disc.
    Disc(RGBColor),
    /// A ring (an unfilled circle).
    Ring(RGBColor),
    /// A ×.
    Cross(RGBColor),
    /// A filled triangle, point up.
    Triangle(RGBColor),
    /// A filled square.
    Square(RGBColor),
    /// A line.
    Line(RGBColor),
}

/// A row (wrapping to more rows when needed) of marks and what each means, on `area`, from
/// its top left: the legend of a figure whose marks are not series.
pub(crate) fn legend_strip<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    items: &[(Mark, String)],
) -> Result<()> {
    let font = TextStyle::from((FONT_FAMILY, 14).into_font());
    let (w, _) = area.dim_in_pixel();
    let (mut x, mut y) = (12i32, 14i32);
    for (mark, text) in items {
        let tw = area.estimate_text_size(text, &font).map_err(plot_err)?.0 as i32;
        if x > 12 && x + 28 + tw > w as i32 - 8 {
            x = 12;
            y += 24;
        }
        let c = (x + 8, y);
        match *mark {
            Mark::Disc(colour) => area.draw(&Circle::new(c, 6, colour.filled())),
            Mark::Ring(colour) => area.draw(&Circle::new(c, 7, colour.stroke_width(2))),
            Mark::Cross(colour) => area.draw(&Cross::new(c, 6, colour.stroke_width(2))),
            Mark::Triangle(colour) => area.draw(&TriangleMarker::new(c, 7, colour.filled())),
            Mark::Square(colour) => area.draw(&Rectangle::new(
                [(c.0 - 7, c.1 - 7), (c.0 + 7, c.1 + 7)],
                colour.filled(),
            )),
            Mark::Line(colour) => area.draw(&PathElement::new(
                [(c.0 - 9, c.1), (c.0 + 9, c.1)],
                colour.stroke_width(2),
            )),
        }
        .map_err(plot_err)?;
        area.draw(&Text::new(text.as_str(), (x + 22, y - 8), font.clone()))
            .map_err(plot_err)?;
        x += 22 + tw + 26;
    }
    Ok(())
}

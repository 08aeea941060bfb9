//! The robustness figure: actions per target of fixed, random and learned against sensor noise
//! and against actuation noise (mean ± 95 % CI over the seeds).

use std::path::Path;

use plotters::prelude::*;

use super::{
    check_output, legend_upper_left, pattern_colour, plot_err, register_font, Format, FONT_FAMILY,
};
use crate::error::Result;
use crate::experiment::spark::robustness::{Condition, RobustnessReport};
use crate::experiment::spark::TableCell;

/// The figure's file name and alt text.
pub const FIGURE: (&str, &str) = (
    "robustness.png",
    "Robustness: actions per target of fixed, random and learned against sensor noise and \
     actuation noise, mean ± 95 % CI",
);

/// Draw the figure to `path` (.png or .svg).
pub fn draw(path: &Path, r: &RobustnessReport) -> Result<()> {
    // (panel title, x axis, points: (noise %, row index))
    // The rows where `other` is 0, at `noise` %.
    let points = |noise: fn(&Condition) -> f32, other: fn(&Condition) -> f32| {
        r.rows
            .iter()
            .enumerate()
            .filter(|(_, row)| other(&row.condition) == 0.0)
            .map(|(i, row)| (100.0 * f64::from(noise(&row.condition)), i))
            .collect::<Vec<(f64, usize)>>()
    };
    let sensor = points(|c| c.sensor_noise, |c| c.actuation_noise);
    let actuation = points(|c| c.actuation_noise, |c| c.sensor_noise);
    let hi = r
        .rows
        .iter()
        .flat_map(|row| [row.table.fixed, row.table.random, row.table.learned])
        .map(|c| c.actions.mean + c.actions.ci95)
        .filter(|v| v.is_finite())
        .fold(1.0f64, f64::max)
        * 1.15;
    // A few seeds' wide intervals would flatten the means: the axis stops at twice the
    // largest mean (a bar above it is cut at the top).
    let top_mean = r
        .rows
        .iter()
        .flat_map(|row| [row.table.fixed, row.table.random, row.table.learned])
        .map(|c| c.actions.mean)
        .filter(|v| v.is_finite())
        .fold(1.0f64, f64::max);
    let hi = hi.min(2.0 * top_mean);
    on_backend!(path, (1200, 520), |root| {
        root.fill(&WHITE).map_err(plot_err)?;
        let root = root
            .titled(
                &format!(
                    "Actions per target under noise (learned clean, tested noisy), mean ± 95 % CI over {} seed(s)",
                    r.seeds.len()
                ),
                (FONT_FAMILY, 18),
            )
            .map_err(plot_err)?;
        let (left, right) = root.split_horizontally(600);
        for (area, x_name, pts) in [
            (&left, "sensor noise, % of each sensor's range", &sensor),
            (
                &right,
                "actuation noise, % of the commanded turn and step",
                &actuation,
            ),
        ] {
            let x_max = pts.iter().map(|p| p.0).fold(1.0f64, f64::max);
            let pad = 0.05 * x_max;
            let mut chart = ChartBuilder::on(area)
                .margin(15)
                .x_label_area_size(40)
                .y_label_area_size(55)
                .build_cartesian_2d(-pad..x_max + pad, 0.0..hi)
                .map_err(plot_err)?;
            chart
                .configure_mesh()
                .x_desc(x_name)
                .y_desc("actions per target")
                .x_label_formatter(&super::tick::<f64>)
                .y_label_formatter(&super::tick::<f64>)
                .label_style((FONT_FAMILY, 13))
                .draw()
                .map_err(plot_err)?;
            type Get = fn(&crate::experiment::spark::Table73) -> TableCell;
            let mixes: [(&str, Get, RGBColor); 3] = [
                ("fixed (1/3 each)", |t| t.fixed, pattern_colour(0)),
                ("random", |t| t.random, pattern_colour(1)),
                ("learned", |t| t.learned, pattern_colour(2)),
            ];
            for (k, (label, get, c)) in mixes.into_iter().enumerate() {
                // The three mixes side by side at each level, so their bars do not overlap.
                let dx = (k as f64 - 1.0) * 0.012 * x_max;
                let at = |&(x, i): &(f64, usize)| (x + dx, get(&r.rows[i].table).actions);
                chart
                    .draw_series(LineSeries::new(
                        pts.iter().map(|p| {
                            let (x, m) = at(p);
                            (x, m.mean)
                        }),
                        c.stroke_width(2),
                    ))
                    .map_err(plot_err)?
                    .label(label)
                    .legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2))
                    });
                chart
                    .draw_series(pts.iter().map(|p| {
                        let (x, m) = at(p);
                        ErrorBar::new_vertical(
                            x,
                            (m.mean - m.ci95).max(0.0),
                            m.mean,
                            (m.mean + m.ci95).min(hi),
                            c.filled(),
                            6,
                        )
                    }))
                    .map_err(plot_err)?;
            }
            legend_upper_left(&mut chart)?;
        }
    })
}

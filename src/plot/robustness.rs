//! The robustness figure: actions per target of fixed, random and learned against sensor noise
//! and against actuation noise (mean ± 95 % CI over the seeds).

use std::path::Path;

use plotters::prelude::*;

use super::{
    check_output, legend_upper_left, pattern_colour, plot_err, register_font, Format, FONT_FAMILY,
};
use crate::error::Result;
use crate::experiment::spark::robustness::{Condition, RobustnessReport, RobustnessRow};
use crate::experiment::spark::TableCell;

/// The figure's file name and alt text.
pub const FIGURE: (&str, &str) = (
    "robustness.png",
    "Robustness: actions per target of fixed, random and learned against sensor noise, \
     actuation noise and on the generated arenas, mean ± 95 % CI",
);

type Get = fn(&crate::experiment::spark::Table73) -> TableCell;

/// The three mixes: legend label, the cell of a row, colour.
fn mixes() -> [(&'static str, Get, RGBColor); 3] {
    [
        ("fixed (1/3 each)", |t| t.fixed, pattern_colour(0)),
        ("random", |t| t.random, pattern_colour(1)),
        ("learned", |t| t.learned, pattern_colour(2)),
    ]
}

/// The top of a y axis for `rows`: 1.15 × the highest interval's upper end, but at most twice
/// the largest mean, since a few seeds' wide intervals would flatten the means (a bar above
/// it ends in ▲ with its value).
fn top_of<'a>(rows: impl Iterator<Item = &'a RobustnessRow> + Clone) -> f64 {
    let cells = rows.flat_map(|row| [row.table.fixed, row.table.random, row.table.learned]);
    let hi = cells
        .clone()
        .map(|c| c.actions.mean + c.actions.ci95)
        .filter(|v| v.is_finite())
        .fold(1.0f64, f64::max)
        * 1.15;
    let top_mean = cells
        .map(|c| c.actions.mean)
        .filter(|v| v.is_finite())
        .fold(1.0f64, f64::max);
    hi.min(2.0 * top_mean)
}

/// Draw the figure to `path` (.png or .svg): a panel against sensor noise, one against
/// actuation noise (each at the other noise 0) and one on the generated arenas, with one y
/// axis for all three.
pub fn draw(path: &Path, r: &RobustnessReport) -> Result<()> {
    // The rows where `other` is 0, at `noise` %: (noise %, row index).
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
    // The noise panels share a y axis; the generated arenas, a harder task, have their own.
    let hi = top_of(r.rows.iter());
    let hi_generated = top_of(std::iter::once(&r.generated));
    let n = r.seeds.len();
    on_backend!(path, (1400, 560), |root| {
        root.fill(&WHITE).map_err(plot_err)?;
        let root = root
            .titled(
                &format!(
                    "Actions per target, brains learned clean and tested under noise and on new arenas: mean ± 95 % CI over {n} seed{}",
                    if n == 1 { "" } else { "s" }
                ),
                (FONT_FAMILY, 18),
            )
            .map_err(plot_err)?;
        let (top, foot) = root.split_vertically(510);
        foot.draw(&Text::new(
            "An interval that reaches past the top ends in ▲ with its upper end; intervals stop at 0 (no count is negative).",
            (15, 12),
            (FONT_FAMILY, 13),
        ))
        .map_err(plot_err)?;
        let (noise, generated) = top.split_horizontally(1120);
        let (left, right) = noise.split_horizontally(560);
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
                .margin_right(25)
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
            for (k, (label, get, c)) in mixes().into_iter().enumerate() {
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
                for p in pts {
                    let (x, m) = at(p);
                    super::interval_bar(&mut chart, x, m, hi, c, 6)?;
                }
            }
            legend_upper_left(&mut chart)?;
        }
        // The generated arenas: one point per mix, no noise.
        let mut chart = ChartBuilder::on(&generated)
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(-0.6f64..2.6, 0.0..hi_generated)
            .map_err(plot_err)?;
        let names = ["fixed", "random", "learned"];
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(3)
            .x_label_formatter(&|v| {
                let i = v.round();
                if (v - i).abs() < 1e-6 && (0.0..=2.0).contains(&i) {
                    names[i as usize].to_string()
                } else {
                    String::new()
                }
            })
            .x_desc(format!(
                "{n} generated arena{}, no noise",
                if n == 1 { "" } else { "s" }
            ))
            .y_desc("actions per target (own axis)")
            .y_label_formatter(&super::tick::<f64>)
            .label_style((FONT_FAMILY, 13))
            .draw()
            .map_err(plot_err)?;
        for (k, (_, get, c)) in mixes().into_iter().enumerate() {
            let m = get(&r.generated.table).actions;
            let x = k as f64;
            chart
                .draw_series(std::iter::once(Circle::new(
                    (x, m.mean.min(hi_generated)),
                    4,
                    c.filled(),
                )))
                .map_err(plot_err)?;
            super::interval_bar(&mut chart, x, m, hi_generated, c, 6)?;
        }
    })
}

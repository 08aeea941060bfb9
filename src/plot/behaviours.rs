//! The behaviour-weights figure: for a set of basic behaviours, each behaviour's mean weight in
//! the learned mix's final tests (± 95 % CI over the seeds) beside the fixed mix's 1/N.

use std::path::Path;

use plotters::prelude::*;

use super::{check_output, pattern_colour, plot_err, register_font, Format, FONT_FAMILY};
use crate::error::Result;
use crate::experiment::spark::BehaviourWeights;

/// The figure's file name (in an `--out` folder) and alt text.
pub const FIGURE: (&str, &str) = (
    "behaviour_weights.png",
    "Behaviour weights: each basic behaviour's mean weight in the learned mix's tests, \
     ± 95 % CI, beside the fixed mix's 1/N",
);

/// Draw the figure of `w` to `path` (.png or .svg).
pub fn draw(path: &Path, w: &BehaviourWeights, seeds: usize) -> Result<()> {
    let n = w.behaviours.len();
    let hi = w
        .behaviours
        .iter()
        .map(|b| b.learned.mean + b.learned.ci95)
        .filter(|v| v.is_finite())
        .fold(w.fixed_weight, f64::max)
        .min(1.0)
        * 1.15;
    on_backend!(path, (240 + 150 * n as u32, 480), |root| {
        root.fill(&WHITE).map_err(plot_err)?;
        let root = root
            .titled(
                &format!("Behaviour weights in the tests, {seeds} seed(s): learned (± 95 % CI) and fixed 1/{n}"),
                (FONT_FAMILY, 17),
            )
            .map_err(plot_err)?;
        let mut chart = ChartBuilder::on(&root)
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(-0.5f64..n as f64 - 0.5, 0.0..hi)
            .map_err(plot_err)?;
        let names: Vec<String> = w.behaviours.iter().map(|b| b.name.clone()).collect();
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(n)
            .x_label_formatter(&|x: &f64| {
                let i = x.round();
                if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < names.len() {
                    names[i as usize].clone()
                } else {
                    String::new()
                }
            })
            .y_desc("mean weight in the tests")
            .y_label_formatter(&super::tick::<f64>)
            .label_style((FONT_FAMILY, 13))
            .draw()
            .map_err(plot_err)?;
        let fixed = pattern_colour(0);
        let learned = pattern_colour(2);
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(-0.5, w.fixed_weight), (n as f64 - 0.5, w.fixed_weight)],
                fixed.stroke_width(2),
            )))
            .map_err(plot_err)?
            .label(format!("fixed 1/{n}"))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], fixed.stroke_width(2)));
        chart
            .draw_series(w.behaviours.iter().enumerate().map(|(i, b)| {
                let x = i as f64;
                Rectangle::new(
                    [(x - 0.3, 0.0), (x + 0.3, b.learned.mean.max(0.0))],
                    learned.mix(0.7).filled(),
                )
            }))
            .map_err(plot_err)?
            .label("learned")
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 20, y + 5)], learned.filled()));
        chart
            .draw_series(w.behaviours.iter().enumerate().map(|(i, b)| {
                let m = b.learned;
                ErrorBar::new_vertical(
                    i as f64,
                    (m.mean - m.ci95).max(0.0),
                    m.mean,
                    (m.mean + m.ci95).min(hi),
                    BLACK.filled(),
                    10,
                )
            }))
            .map_err(plot_err)?;
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT_FAMILY, 13))
            .draw()
            .map_err(plot_err)?;
    })
}

/// Draw one figure per report of `runs` with behaviour weights into `dir`, named
/// `behaviour_weights_<last behaviour>.png` (its `-` written `_`), each with its alt text.
pub fn draw_sets(
    dir: &Path,
    runs: &[crate::experiment::spark::SparkReport],
) -> Result<Vec<crate::experiment::report::Figure>> {
    let mut figures = Vec::new();
    for r in runs {
        let Some(w) = &r.behaviours else { continue };
        let last = w.set.names().last().cloned().unwrap_or_default();
        let file = format!("behaviour_weights_{}.png", last.replace('-', "_"));
        draw(&dir.join(&file), w, r.seeds.len())?;
        figures.push(crate::experiment::report::Figure::new(
            &file,
            &format!(
                "Behaviour weights of the set {}: each behaviour's mean weight in the learned \
                 mix's tests, ± 95 % CI, beside the fixed mix's 1/{}",
                w.set,
                w.behaviours.len()
            ),
        ));
    }
    Ok(figures)
}

//! The figures of the Turing analysis: the dispersion curves (Figs. 7.3, 7.7), the corner
//! subsets' pattern shares (Fig. 7.6) and the basin map (Fig. 7.8, and Fig. 7.15's maps).

use std::path::Path;

use plotters::prelude::*;

use super::{
    centred_above, check_output, pattern_colour, plot_err, register_font, tick, Format, FONT_FAMILY,
};
use crate::cnn::trials::{BasinMap, PatternCount};
use crate::cnn::turing::{self, Mode, Spectrum};
use crate::cnn::RdCnnParams;
use crate::error::Result;

/// The colours of a basin map's patterns, most frequent first: twenty that stay apart side by
/// side (after Trubetskoy's "20 simple distinct colours", white and black left out).
const BASIN_PALETTE: [RGBColor; 20] = [
    RGBColor(230, 25, 75),
    RGBColor(60, 180, 75),
    RGBColor(255, 225, 25),
    RGBColor(67, 99, 216),
    RGBColor(245, 130, 49),
    RGBColor(145, 30, 180),
    RGBColor(66, 212, 244),
    RGBColor(240, 50, 230),
    RGBColor(191, 239, 69),
    RGBColor(250, 190, 212),
    RGBColor(70, 153, 144),
    RGBColor(220, 190, 255),
    RGBColor(154, 99, 36),
    RGBColor(255, 250, 200),
    RGBColor(128, 0, 0),
    RGBColor(170, 255, 195),
    RGBColor(128, 128, 0),
    RGBColor(255, 216, 177),
    RGBColor(0, 0, 117),
    RGBColor(169, 169, 169),
];

/// The colour of a basin map's patterns beyond [`BASIN_PALETTE`]: grouped, one colour for all.
const BASIN_OTHERS: RGBColor = RGBColor(0, 0, 0);

/// A share as a legend prints it: one decimal, "< 0.1 %" below that.
fn share_text(fraction: f64) -> String {
    if fraction > 0.0 && fraction < 0.0005 {
        "< 0.1 %".into()
    } else {
        format!("{:.1} %", 100.0 * fraction)
    }
}

/// Fig. 7.8: the basin map: the 20 most frequent patterns one colour each (a palette whose colours
/// stay apart), the rest grouped in black, with a legend of every colour.
pub fn basin_map(path: &Path, map: &BasinMap, title: &str) -> Result<()> {
    basin_map_labelled(
        path,
        map,
        title,
        "x1 of C(1,4) (Right)",
        "x1 of C(4,1) (Left)",
    )
}

/// [`basin_map`] with other axis labels (Fig. 7.15 sweeps sensor inputs, not cell states).
pub fn basin_map_labelled(
    path: &Path,
    map: &BasinMap,
    title: &str,
    x_desc: &str,
    y_desc: &str,
) -> Result<()> {
    let rank: std::collections::HashMap<u64, usize> = map
        .histogram
        .patterns
        .iter()
        .enumerate()
        .map(|(i, p)| (p.code, i))
        .collect();
    let res = map.res;
    on_backend!(path, (900, 680), |root| {
        root.fill(&WHITE).map_err(plot_err)?;
        let (left, right) = root.split_horizontally(680);
        let mut chart = ChartBuilder::on(&left)
            .caption(title, (FONT_FAMILY, 20))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(-1.0f64..1.0, -1.0f64..1.0)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(x_desc)
            .y_desc(y_desc)
            .x_label_formatter(&tick::<f64>)
            .y_label_formatter(&tick::<f64>)
            .label_style((FONT_FAMILY, 14))
            .draw()
            .map_err(plot_err)?;
        let half = 1.0 / (res - 1) as f64;
        let colour_of = |rank: usize| BASIN_PALETTE.get(rank).copied().unwrap_or(BASIN_OTHERS);
        chart
            .draw_series((0..res * res).map(|k| {
                let (r, c) = (k / res, k % res);
                let x = crate::cnn::trials::sweep_value(c, res);
                let y = -crate::cnn::trials::sweep_value(r, res);
                let colour = colour_of(rank[&map.codes[k]]);
                Rectangle::new(
                    [(x - half, y - half), (x + half, y + half)],
                    colour.filled(),
                )
            }))
            .map_err(plot_err)?;
        let all = map.histogram.patterns.len();
        let shown = all.min(BASIN_PALETTE.len());
        let heading = if all > shown {
            format!("{all} patterns, {shown} in colour")
        } else {
            format!("{all} patterns")
        };
        right
            .draw(&Text::new(heading, (10, 12), (FONT_FAMILY, 16)))
            .map_err(plot_err)?;
        right
            .draw(&Text::new(
                "code, share of the samples",
                (10, 32),
                (FONT_FAMILY, 13),
            ))
            .map_err(plot_err)?;
        let swatch = |i: i32, colour: RGBColor, text: String| -> Result<()> {
            let y = 55 + i * 25;
            right
                .draw(&Rectangle::new([(10, y), (28, y + 16)], colour.filled()))
                .map_err(plot_err)?;
            right
                .draw(&Rectangle::new([(10, y), (28, y + 16)], BLACK.mix(0.4)))
                .map_err(plot_err)?;
            right
                .draw(&Text::new(text, (36, y + 2), (FONT_FAMILY, 14)))
                .map_err(plot_err)?;
            Ok(())
        };
        for (i, p) in map.histogram.patterns.iter().take(shown).enumerate() {
            swatch(
                i as i32,
                colour_of(i),
                format!("{:>6}  {}", p.code, share_text(p.fraction)),
            )?;
        }
        if all > shown {
            let rest: f64 = map.histogram.patterns[shown..]
                .iter()
                .map(|p| p.fraction)
                .sum();
            swatch(
                shown as i32,
                BASIN_OTHERS,
                format!("{} others, {}", all - shown, share_text(rest)),
            )?;
        }
    })
}

/// One dispersion curve of Figs. 7.3 / 7.7: γ, the curve Re λ(k²), and the grid's modes.
pub struct DispersionCurve {
    pub gamma: f64,
    pub curve: Vec<(f64, f64)>,
    pub modes: Vec<Mode>,
}

impl DispersionCurve {
    /// At `p`'s γ: Re λ(k²) (7.38) at 401 points from 0 to 1.05 × the largest k² of the grid's
    /// modes (`spectrum`), and the modes.
    pub fn of(p: &RdCnnParams, spectrum: Spectrum) -> Self {
        let modes = turing::modes(p, spectrum);
        let k2_max = modes.iter().map(|m| m.k2).fold(0.0, f64::max) * 1.05;
        let curve = (0..=400)
            .map(|i| {
                let k2 = k2_max * i as f64 / 400.0;
                (k2, turing::dispersion(p, k2))
            })
            .collect();
        Self {
            gamma: p.gamma,
            curve,
            modes,
        }
    }
}

/// Figs. 7.3 and 7.7: Re λ against k², the spatial eigenvalues marked, unstable ones filled.
pub fn dispersion(path: &Path, curves: &[DispersionCurve]) -> Result<()> {
    let k2_max = curves
        .iter()
        .flat_map(|c| c.curve.iter().map(|p| p.0))
        .fold(0.0f64, f64::max);
    let (lo, hi) = curves
        .iter()
        .flat_map(|c| c.curve.iter().map(|p| p.1))
        .fold((0.0f64, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let lo = lo.max(-3.0 * hi.max(0.5));
    on_backend!(path, (900, 600), |root| {
        root.fill(&WHITE).map_err(plot_err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "Dispersion curve Re λ(k²) (7.38); ● unstable mode, ○ stable (modes of one k² share a dot)",
                (FONT_FAMILY, 20),
            )
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..k2_max, lo * 1.05..hi * 1.15 + 0.05)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_desc("k², the spatial eigenvalue of a grid mode (7.30)")
            .y_desc("Re λ, the mode's growth rate")
            .x_label_formatter(&tick::<f64>)
            .y_label_formatter(&tick::<f64>)
            .label_style((FONT_FAMILY, 14))
            .draw()
            .map_err(plot_err)?;
        chart
            .draw_series(LineSeries::new(
                [(0.0, 0.0), (k2_max, 0.0)],
                BLACK.stroke_width(1),
            ))
            .map_err(plot_err)?;
        for (i, c) in curves.iter().enumerate() {
            let colour = pattern_colour(i);
            chart
                .draw_series(LineSeries::new(
                    c.curve.iter().copied().filter(|p| p.1 >= lo),
                    colour.stroke_width(2),
                ))
                .map_err(plot_err)?
                .label(format!(
                    "γ = {} ({} unstable modes)",
                    c.gamma,
                    c.modes
                        .iter()
                        .filter(|m| (m.m, m.n) != (0, 0) && m.re_lambda > 0.0)
                        .count()
                ))
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2))
                });
            chart
                .draw_series(c.modes.iter().filter(|m| m.re_lambda >= lo).map(|m| {
                    let unstable = (m.m, m.n) != (0, 0) && m.re_lambda > 0.0;
                    let style = if unstable {
                        colour.filled()
                    } else {
                        colour.stroke_width(2)
                    };
                    Circle::new((m.k2, m.re_lambda), 5, style)
                }))
                .map_err(plot_err)?;
        }
        // Lower left: below the curves, where no mode lies.
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerLeft)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .label_font((FONT_FAMILY, 14))
            .draw()
            .map_err(plot_err)?;
    })
}

/// One panel of Fig. 7.6: a subset's name and its most frequent patterns (code, fraction).
pub struct SubsetBars {
    pub title: String,
    pub bars: Vec<(u64, f64)>,
}

impl SubsetBars {
    /// Subset `subset` (1-based) with its `corners` and the chapter's pattern `expected`: its
    /// six most frequent `patterns`.
    pub fn of(subset: usize, corners: &[f64; 4], expected: u64, patterns: &[PatternCount]) -> Self {
        Self {
            title: format!("Subset {subset} (corners {corners:?}) → {expected}"),
            bars: patterns
                .iter()
                .take(6)
                .map(|q| (q.code, q.fraction))
                .collect(),
        }
    }
}

/// Fig. 7.6: per subset, the frequencies of its most frequent patterns, each bar labelled with
/// its share. A pattern has one colour in every panel: each panel's most frequent pattern its
/// own, every other pattern grey.
pub fn subset_bars(path: &Path, panels: &[SubsetBars]) -> Result<()> {
    let mut named: Vec<u64> = Vec::new();
    for p in panels {
        if let Some(&(code, _)) = p.bars.first() {
            if !named.contains(&code) {
                named.push(code);
            }
        }
    }
    let colour_of = |code: u64| match named.iter().position(|&c| c == code) {
        Some(i) => pattern_colour(i),
        None => RGBColor(150, 150, 150),
    };
    on_backend!(path, (1000, 760), |root| {
        root.fill(&WHITE).map_err(plot_err)?;
        let root = root
            .titled(
                "Fig. 7.6: the most frequent patterns of each corner subset (grey: a pattern no subset names)",
                (FONT_FAMILY, 18),
            )
            .map_err(plot_err)?;
        let cols = 2usize;
        let rows = panels.len().div_ceil(cols).max(1);
        let areas = root.split_evenly((rows, cols));
        for (panel, area) in panels.iter().zip(areas.iter()) {
            let n = panel.bars.len().max(1);
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, (FONT_FAMILY, 16))
                .margin(10)
                .x_label_area_size(45)
                .y_label_area_size(50)
                // A discrete range includes its end: 0..n-1 is n slots, one per bar.
                .build_cartesian_2d((0usize..n - 1).into_segmented(), 0.0f64..105.0)
                .map_err(plot_err)?;
            let labels: Vec<String> = panel.bars.iter().map(|b| b.0.to_string()).collect();
            chart
                .configure_mesh()
                .disable_x_mesh()
                .x_labels(n)
                .x_label_formatter(&|v| match v {
                    SegmentValue::CenterOf(i) => labels.get(*i).cloned().unwrap_or_default(),
                    _ => String::new(),
                })
                .x_desc("pattern code (most frequent first)")
                .y_desc("% of trials")
                .y_label_formatter(&tick::<f64>)
                .label_style((FONT_FAMILY, 12))
                .axis_desc_style((FONT_FAMILY, 13))
                .draw()
                .map_err(plot_err)?;
            chart
                .draw_series(panel.bars.iter().enumerate().map(|(i, (code, f))| {
                    let mut r = Rectangle::new(
                        [
                            (SegmentValue::Exact(i), 0.0),
                            (SegmentValue::Exact(i + 1), 100.0 * f),
                        ],
                        colour_of(*code).filled(),
                    );
                    r.set_margin(0, 0, 6, 6);
                    r
                }))
                .map_err(plot_err)?;
            chart
                .draw_series(panel.bars.iter().enumerate().map(|(i, (_, f))| {
                    Text::new(
                        format!("{:.1} %", 100.0 * f),
                        (SegmentValue::CenterOf(i), 100.0 * f + 1.5),
                        centred_above((FONT_FAMILY, 12)),
                    )
                }))
                .map_err(plot_err)?;
        }
    })
}

//! The representation experiment's figures (§7.4): Fig. 7.13 (new patterns per 5-cycle
//! interval), Fig. 7.14 (the learned sensing neurons), Fig. 7.16 (the learned action of every
//! pattern), Fig. 7.17 (a cycle's trajectory with its most frequent patterns). Fig. 7.15 is
//! [`super::basin_map_labelled`]. [`figures`] draws them all from the experiment's results.

use std::collections::HashMap;
use std::path::Path;

use plotters::prelude::*;

use super::{check_output, pattern_colour, plot_err, register_font, Format, Mark, FONT_FAMILY};
use crate::error::Result;
use crate::experiment::repr_figures::ReprFigures;
use crate::perception::{ActionElement, MotorAction, PatternSlot, SensingNeuron};
use crate::sim::Arena;

/// The figures [`figures`] may write into its folder, in the chapter's order, with their alt
/// texts (REPORT.md).
pub const FIGURES: [(&str, &str); 6] = [
    (
        "fig_7_13_new_patterns.png",
        "Fig. 7.13: new patterns per cycle during learning, the mean over seeds with its 95 % CI, on a log axis",
    ),
    (
        "fig_7_14_sensing_neurons.png",
        "Fig. 7.14: the learned sensing neurons, output against sensor input",
    ),
    (
        "fig_7_15_basins_before.png",
        "Fig. 7.15, before: the untrained basins of the raw inputs C(1,4) × C(4,1)",
    ),
    (
        "fig_7_15_basins_after.png",
        "Fig. 7.15: the basins after learning, right × left sensor input through the sensing neurons",
    ),
    (
        "fig_7_16_actions.png",
        "Fig. 7.16: the learned action of each pattern",
    ),
    (
        "fig_7_17_trajectory.png",
        "Fig. 7.17: a phase-2 trajectory, coloured by pattern",
    ),
];

/// Draw the figures of `data` into `dir` ([`FIGURES`]'s names; a figure without its data is
/// not drawn), Fig. 7.17 in the `learning` arena.
pub fn figures(dir: &Path, learning: &Arena, data: &ReprFigures) -> Result<()> {
    if let Some((mean, per_seed)) = &data.new_patterns {
        new_patterns_per_interval(&dir.join(FIGURES[0].0), mean, per_seed)?;
    }
    let Some(r) = &data.first else { return Ok(()) };
    if let Some(brain) = &r.brain {
        sensing_neurons(&dir.join(FIGURES[1].0), &brain.sensing)?;
        actions_map(&dir.join(FIGURES[4].0), brain.slots, brain.max_step_px)?;
        super::basin_map(
            &dir.join(FIGURES[2].0),
            &brain.basins_before,
            &format!(
                "Fig. 7.15, before learning: raw C(1,4), C(4,1), {} patterns",
                brain.basins_before.distinct()
            ),
        )?;
    }
    if let Some(map) = r.basins_after {
        super::basin_map_labelled(
            &dir.join(FIGURES[3].0),
            map,
            &format!(
                "Fig. 7.15 — after learning (seed {}): {} patterns",
                r.seed,
                map.distinct()
            ),
            "Right sensor input (through its SN)",
            "Left sensor input (through its SN)",
        )?;
    }
    if let Some(t) = &r.trajectory {
        trajectory(
            &dir.join(FIGURES[5].0),
            learning,
            &t.points,
            &format!(
                "Fig. 7.17 — phase 2, seed {}, cycle {} ({} iterations)",
                r.seed,
                t.cycle + 1,
                t.points.len() - 1
            ),
        )?;
    }
    Ok(())
}

/// Fig. 7.13's log axis starts here: an interval with no new pattern (0) is drawn on it.
const NEW_PATTERNS_FLOOR: f64 = 0.005;

/// Fig. 7.13: mean new patterns per cycle in each 5-cycle interval; `mean` over seeds (bold)
/// and the 95 % CI of the seeds' mean (a band, from `per_seed`), on a log axis so that the
/// chapter's "below 0.1 after 200 cycles" (dashed) can be read against it; a 0 is drawn on
/// the axis' floor.
pub fn new_patterns_per_interval(path: &Path, mean: &[f64], per_seed: &[Vec<f64>]) -> Result<()> {
    let n = mean.len().max(1);
    let top = per_seed
        .iter()
        .flatten()
        .chain(mean)
        .copied()
        .filter(|v| v.is_finite())
        .fold(1.0f64, f64::max);
    let at_floor = |v: f64| v.max(NEW_PATTERNS_FLOOR);
    let x_end = (5 * n) as f64;
    on_backend!(path, (900, 540), |root| {
        root.fill(&WHITE).map_err(plot_err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "Fig. 7.13 — new patterns per cycle, in 5-cycle intervals (log scale; 0 on the bottom edge)",
                (FONT_FAMILY, 18),
            )
            .margin(12)
            // Room on the right for the last x tick's label (centred on the plot's edge).
            .margin_right(30)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0f64..x_end, (NEW_PATTERNS_FLOOR..top * 2.0).log_scale())
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_label_formatter(&super::tick::<f64>)
            .y_label_formatter(&|v| {
                if *v <= NEW_PATTERNS_FLOOR * 1.0001 {
                    "0".into()
                } else {
                    super::tick(v)
                }
            })
            .x_desc("learning cycle")
            .y_desc("new patterns per cycle (mean of the interval)")
            .label_style((FONT_FAMILY, 14))
            .draw()
            .map_err(plot_err)?;
        // The seeds' spread as the 95 % CI of the mean (a band): single seeds jump between 0
        // and a few new patterns, which a log axis would draw as a thicket.
        let band: Vec<(f64, f64, f64)> = (0..n)
            .map(|i| {
                let values: Vec<f64> = per_seed.iter().filter_map(|s| s.get(i).copied()).collect();
                let m = crate::experiment::mean_ci95(&values);
                let x = 5.0 * i as f64 + 2.5;
                (x, at_floor(m.mean - m.ci95), at_floor(m.mean + m.ci95))
            })
            .collect();
        let faint = RGBColor(180, 195, 225);
        if per_seed.len() > 1 {
            chart
                .draw_series(std::iter::once(Polygon::new(
                    band.iter()
                        .map(|b| (b.0, b.2))
                        .chain(band.iter().rev().map(|b| (b.0, b.1)))
                        .collect::<Vec<_>>(),
                    faint.mix(0.7).filled(),
                )))
                .map_err(plot_err)?
                .label("95 % CI of the mean")
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 20, y + 5)], faint.mix(0.7).filled())
                });
        }
        let bold = RGBColor(20, 60, 160);
        chart
            .draw_series(LineSeries::new(
                mean.iter()
                    .enumerate()
                    .map(|(i, v)| (5.0 * i as f64 + 2.5, at_floor(*v))),
                bold.stroke_width(2),
            ))
            .map_err(plot_err)?
            .label(format!("mean over the {} seeds", per_seed.len()))
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], bold.stroke_width(2)));
        let red = RGBColor(200, 30, 30);
        chart
            .draw_series(DashedLineSeries::new(
                [(0.0, 0.1), (x_end, 0.1)],
                8,
                5,
                red.stroke_width(2),
            ))
            .map_err(plot_err)?
            .label("the chapter: below 0.1 after cycle 200")
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], red.stroke_width(2)));
        if x_end > 200.0 {
            chart
                .draw_series(DashedLineSeries::new(
                    [(200.0, NEW_PATTERNS_FLOOR), (200.0, top * 2.0)],
                    8,
                    5,
                    red.mix(0.6).stroke_width(1),
                ))
                .map_err(plot_err)?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .label_font((FONT_FAMILY, 13))
            .draw()
            .map_err(plot_err)?;
    })
}

/// Fig. 7.14: the six learned staircases (F, R / L, B / T, O).
pub fn sensing_neurons(path: &Path, neurons: &[(String, SensingNeuron)]) -> Result<()> {
    on_backend!(path, (900, 900), |root| {
        root.fill(&WHITE).map_err(plot_err)?;
        let root = root
            .titled(
                "Fig. 7.14 — learned sensing-neuron activations (output θ, the level of the input's bin)",
                (FONT_FAMILY, 20),
            )
            .map_err(plot_err)?;
        let panels = root.split_evenly((3, 2));
        for (panel, (name, sn)) in panels.iter().zip(neurons) {
            let (lo, hi) = sn
                .levels
                .iter()
                .fold((0.0f64, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
            let pad = ((hi - lo) * 0.1).max(0.1);
            let mut chart = ChartBuilder::on(panel)
                .caption(name.as_str(), (FONT_FAMILY, 16))
                .margin(8)
                .x_label_area_size(38)
                .y_label_area_size(58)
                .build_cartesian_2d(-1f64..1f64, (lo - pad)..(hi + pad))
                .map_err(plot_err)?;
            chart
                .configure_mesh()
                .x_label_formatter(&super::tick::<f64>)
                .y_label_formatter(&super::tick::<f64>)
                .x_desc("sensor input, scaled to [−1, 1]")
                .y_desc("output θ")
                .axis_desc_style((FONT_FAMILY, 12))
                .label_style((FONT_FAMILY, 12))
                .draw()
                .map_err(plot_err)?;
            let mut pts = Vec::new();
            for (i, &l) in sn.levels.iter().enumerate() {
                let x0 = -1.0 + 0.2 * i as f64;
                pts.push((x0, l));
                pts.push((x0 + 0.2, l));
            }
            chart
                .draw_series(LineSeries::new(pts, RGBColor(20, 60, 160).stroke_width(2)))
                .map_err(plot_err)?;
            chart
                .draw_series(LineSeries::new([(-1.0, 0.0), (1.0, 0.0)], BLACK.mix(0.3)))
                .map_err(plot_err)?;
        }
    })
}

/// Fig. 7.16: each stored pattern's learned action as the displacement it makes from the origin
/// (forward = up, a left turn = left), `max_step_px` for module 1; point size grows with how
/// often the pattern emerged.
pub fn actions_map(
    path: &Path,
    slots: &[PatternSlot<ActionElement<MotorAction>>],
    max_step_px: f64,
) -> Result<()> {
    let r = max_step_px * 1.1;
    let max_count = slots.iter().map(|s| s.count).max().unwrap_or(1).max(1);
    // A dot's radius grows with the square root of how often its pattern emerged: its area
    // with the count.
    let radius = move |count: u64| (2.0 + 6.0 * (count as f64 / max_count as f64).sqrt()) as i32;
    on_backend!(path, (700, 700), |root| {
        root.fill(&WHITE).map_err(plot_err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "Fig. 7.16 — learned actions of the {} stored patterns",
                    slots.len()
                ),
                (FONT_FAMILY, 18),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(-r..r, -r * 0.2..r)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_label_formatter(&super::tick::<f64>)
            .y_label_formatter(&super::tick::<f64>)
            .x_desc("sideways displacement of the action, px (left < 0)")
            .y_desc("forward displacement of the action, px")
            .label_style((FONT_FAMILY, 14))
            .draw()
            .map_err(plot_err)?;
        let xy = |a: &MotorAction| {
            let d = a.module * max_step_px;
            (-d * a.phase_rad.sin(), d * a.phase_rad.cos())
        };
        chart
            .draw_series(
                slots.iter().map(|s| {
                    PathElement::new([(0.0, 0.0), xy(&s.data.w)], RGBColor(150, 170, 210))
                }),
            )
            .map_err(plot_err)?;
        chart
            .draw_series(
                slots
                    .iter()
                    .map(|s| Circle::new(xy(&s.data.w), radius(s.count), BLUE.filled())),
            )
            .map_err(plot_err)?;
        chart
            .draw_series(std::iter::once(Circle::new((0.0, 0.0), 4, BLACK.filled())))
            .map_err(plot_err)?
            .label("the rover before the action")
            .legend(|(x, y)| Circle::new((x + 10, y), 4, BLACK.filled()));
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
            .map_err(plot_err)?
            .label("a pattern's action, the line from the rover")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], RGBColor(150, 170, 210)));
        // The dot sizes of the legend: the most frequent pattern's count, a quarter of it, once.
        let mut sizes = vec![max_count, max_count / 4, 1];
        sizes.dedup();
        sizes.retain(|&c| c > 0);
        for c in sizes {
            let rr = radius(c);
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .map_err(plot_err)?
                .label(if c == 1 {
                    "dot: its pattern emerged once".to_string()
                } else {
                    format!("dot: its pattern emerged {c} times")
                })
                .legend(move |(x, y)| Circle::new((x + 10, y), rr, BLUE.filled()));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerLeft)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .label_font((FONT_FAMILY, 13))
            .draw()
            .map_err(plot_err)?;
    })
}

/// Fig. 7.17: the arena, one cycle's trajectory coloured by the pattern that drove each action
/// (grey: random search or memory), and the 4×4 layouts of the most frequent patterns.
pub fn trajectory(
    path: &Path,
    arena: &Arena,
    points: &[(f32, f32, Option<u64>)],
    title: &str,
) -> Result<()> {
    let mut counts: HashMap<u64, usize> = HashMap::new();
    for (_, _, c) in points {
        if let Some(c) = c {
            *counts.entry(*c).or_default() += 1;
        }
    }
    let mut ranked: Vec<(u64, usize)> = counts.into_iter().collect();
    ranked.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    let shown = ranked.len().min(6);
    let rank: HashMap<u64, usize> = ranked
        .iter()
        .take(shown)
        .enumerate()
        .map(|(i, (c, _))| (*c, i))
        .collect();
    let colour_of = |c: &Option<u64>| match c.and_then(|c| rank.get(&c)) {
        Some(&r) => pattern_colour(r),
        None => RGBColor(160, 160, 160),
    };
    let (w, h) = (f64::from(arena.size_px.0), f64::from(arena.size_px.1));
    let target_radii = arena
        .targets
        .first()
        .map(|t| (t.reach_radius_px, t.visibility_radius_px));
    on_backend!(path, (1000, 770), |root| {
        root.fill(&WHITE).map_err(plot_err)?;
        let (top, strip) = root.split_vertically(712);
        let (left, right) = top.split_horizontally(700);
        let mut chart = ChartBuilder::on(&left)
            .caption(title, (FONT_FAMILY, 16))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(0f64..w, 0f64..h)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_label_formatter(&super::tick::<f64>)
            .y_label_formatter(&super::tick::<f64>)
            .x_desc("x, px")
            .y_desc("y, px")
            .disable_mesh()
            .label_style((FONT_FAMILY, 12))
            .axis_desc_style((FONT_FAMILY, 13))
            .draw()
            .map_err(plot_err)?;
        let mut marks = vec![];
        if let Some((reach, seen)) = target_radii {
            marks.push((
                Mark::Disc(RGBColor(230, 120, 20)),
                format!("a target (reached within {reach} px)"),
            ));
            marks.push((
                Mark::Ring(RGBColor(230, 160, 40)),
                format!("where it is sensed ({seen} px)"),
            ));
        }
        marks.extend([
            (Mark::Cross(BLACK), "the cycle's start".to_string()),
            (
                Mark::Square(RGBColor(90, 90, 90)),
                "an obstacle".to_string(),
            ),
            (
                Mark::Line(pattern_colour(0)),
                "a step, coloured by the pattern that chose it (right)".to_string(),
            ),
            (
                Mark::Line(RGBColor(160, 160, 160)),
                "a step of the random search, the memory or a rarer pattern".to_string(),
            ),
        ]);
        super::legend_strip(&strip, &marks)?;
        let obstacle = RGBColor(90, 90, 90).filled();
        for o in &arena.obstacles {
            chart
                .draw_series(std::iter::once(Polygon::new(
                    super::obstacle_outline(&o.shape),
                    obstacle,
                )))
                .map_err(plot_err)?;
        }
        for t in &arena.targets {
            let c = (f64::from(t.position_px.0), f64::from(t.position_px.1));
            let ring = |r: f64| -> Vec<(f64, f64)> {
                (0..=64)
                    .map(|k| {
                        let a = k as f64 / 64.0 * std::f64::consts::TAU;
                        (c.0 + r * a.cos(), c.1 + r * a.sin())
                    })
                    .collect()
            };
            chart
                .draw_series(std::iter::once(PathElement::new(
                    ring(f64::from(t.visibility_radius_px)),
                    RGBColor(230, 160, 40).mix(0.6),
                )))
                .map_err(plot_err)?;
            chart
                .draw_series(std::iter::once(Polygon::new(
                    ring(f64::from(t.reach_radius_px)),
                    RGBColor(230, 120, 20).filled(),
                )))
                .map_err(plot_err)?;
        }
        chart
            .draw_series(points.windows(2).map(|p| {
                PathElement::new(
                    [
                        (f64::from(p[0].0), f64::from(p[0].1)),
                        (f64::from(p[1].0), f64::from(p[1].1)),
                    ],
                    colour_of(&p[0].2).stroke_width(2),
                )
            }))
            .map_err(plot_err)?;
        chart
            .draw_series(points.iter().map(|p| {
                Circle::new(
                    (f64::from(p.0), f64::from(p.1)),
                    2,
                    colour_of(&p.2).filled(),
                )
            }))
            .map_err(plot_err)?;
        if let Some(p) = points.first() {
            chart
                .draw_series(std::iter::once(Cross::new(
                    (f64::from(p.0), f64::from(p.1)),
                    6,
                    BLACK.stroke_width(2),
                )))
                .map_err(plot_err)?;
        }
        right
            .draw(&Text::new(
                "most frequent patterns",
                (10, 20),
                (FONT_FAMILY, 16),
            ))
            .map_err(plot_err)?;
        right
            .draw(&Text::new(
                "code (steps it chose); black: cell on",
                (10, 40),
                (FONT_FAMILY, 12),
            ))
            .map_err(plot_err)?;
        for (i, (code, n)) in ranked.iter().take(shown).enumerate() {
            let y0 = 62 + i as i32 * 105;
            right
                .draw(&Rectangle::new(
                    [(10, y0), (24, y0 + 14)],
                    pattern_colour(i).filled(),
                ))
                .map_err(plot_err)?;
            right
                .draw(&Text::new(
                    format!("{code} ({n}×)"),
                    (30, y0),
                    (FONT_FAMILY, 14),
                ))
                .map_err(plot_err)?;
            // The 4×4 layout, bit c = 4(i−1) + (j−1) (7.6): black = y1 > 0.
            for cell in 0..16 {
                let (r, c) = (cell / 4, cell % 4);
                let on = code >> cell & 1 == 1;
                let (x, y) = (30 + c * 18, y0 + 20 + r * 18);
                right
                    .draw(&Rectangle::new(
                        [(x, y), (x + 17, y + 17)],
                        if on { BLACK.filled() } else { WHITE.filled() },
                    ))
                    .map_err(plot_err)?;
                right
                    .draw(&Rectangle::new([(x, y), (x + 17, y + 17)], BLACK.mix(0.5)))
                    .map_err(plot_err)?;
            }
        }
    })
}

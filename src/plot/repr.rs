//! The representation experiment's figures (§7.4): Fig. 7.13 (new patterns per 5-cycle
//! interval), Fig. 7.14 (the learned sensing neurons), Fig. 7.16 (the learned action of every
//! pattern), Fig. 7.17 (a cycle's trajectory with its most frequent patterns). Fig. 7.15 is
//! [`super::basin_map_labelled`]. [`figures`] draws them all from the experiment's results.

use std::collections::HashMap;
use std::path::Path;

use plotters::prelude::*;

use super::{check_output, pattern_colour, plot_err, register_font, Format, FONT_FAMILY};
use crate::error::Result;
use crate::experiment::repr_figures::ReprFigures;
use crate::perception::{ActionElement, MotorAction, PatternSlot, SensingNeuron};
use crate::sim::Arena;

/// The figures [`figures`] may write into its folder, in the chapter's order, with their alt
/// texts (REPORT.md).
pub const FIGURES: [(&str, &str); 6] = [
    (
        "fig_7_13_new_patterns.png",
        "Fig. 7.13: new patterns per cycle during learning, mean and per seed",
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

/// Fig. 7.13: mean new patterns per cycle in each 5-cycle interval; `mean` over seeds (bold)
/// and each seed's series (faint).
pub fn new_patterns_per_interval(path: &Path, mean: &[f64], per_seed: &[Vec<f64>]) -> Result<()> {
    let n = mean.len().max(1);
    let top = per_seed
        .iter()
        .flatten()
        .chain(mean)
        .copied()
        .filter(|v| v.is_finite())
        .fold(0.1f64, f64::max);
    on_backend!(path, (900, 500), |root| {
        root.fill(&WHITE).map_err(plot_err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "Fig. 7.13 — new patterns per cycle, 5-cycle intervals ({} seeds; bold = mean)",
                    per_seed.len()
                ),
                (FONT_FAMILY, 18),
            )
            .margin(12)
            // Room on the right for the last x tick's label (centred on the plot's edge).
            .margin_right(30)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(0f64..(5 * n) as f64, 0f64..top * 1.05)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_label_formatter(&super::tick::<f64>)
            .y_label_formatter(&super::tick::<f64>)
            .x_desc("learning cycle")
            .y_desc("mean new patterns per cycle")
            .label_style((FONT_FAMILY, 14))
            .draw()
            .map_err(plot_err)?;
        for s in per_seed {
            chart
                .draw_series(LineSeries::new(
                    s.iter()
                        .enumerate()
                        .map(|(i, v)| (5.0 * i as f64 + 2.5, *v)),
                    RGBColor(150, 170, 210).stroke_width(1),
                ))
                .map_err(plot_err)?;
        }
        chart
            .draw_series(LineSeries::new(
                mean.iter()
                    .enumerate()
                    .map(|(i, v)| (5.0 * i as f64 + 2.5, *v)),
                RGBColor(20, 60, 160).stroke_width(2),
            ))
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
                .x_desc("sensor input (scaled)")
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
    let max_count = slots.iter().map(|s| s.count).max().unwrap_or(1).max(1) as f64;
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
            .x_desc("sideways, px (left < 0)")
            .y_desc("forward, px")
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
            .draw_series(slots.iter().map(|s| {
                let size = 2.0 + 6.0 * (s.count as f64 / max_count).sqrt();
                Circle::new(xy(&s.data.w), size as i32, BLUE.filled())
            }))
            .map_err(plot_err)?;
        chart
            .draw_series(std::iter::once(Circle::new((0.0, 0.0), 4, BLACK.filled())))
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
    on_backend!(path, (1000, 700), |root| {
        root.fill(&WHITE).map_err(plot_err)?;
        let (left, right) = root.split_horizontally(700);
        let mut chart = ChartBuilder::on(&left)
            .caption(title, (FONT_FAMILY, 16))
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(40)
            .build_cartesian_2d(0f64..w, 0f64..h)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .x_label_formatter(&super::tick::<f64>)
            .y_label_formatter(&super::tick::<f64>)
            .disable_mesh()
            .label_style((FONT_FAMILY, 12))
            .draw()
            .map_err(plot_err)?;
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
        for (i, (code, n)) in ranked.iter().take(shown).enumerate() {
            let y0 = 45 + i as i32 * 105;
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

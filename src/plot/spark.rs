//! The SPARK figures (§7.7): Fig. 7.20 (modulations used early and late in learning), Fig.
//! 7.21 (test trajectories of fixed, random and learned), and the test curve.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use plotters::prelude::*;

use super::{
    check_output, legend_upper_left, pattern_colour, plot_err, register_font, Format, Mark,
    FONT_FAMILY,
};
use crate::error::{Error, Result};
use crate::experiment::spark::{ModulationSample, SparkReport, TestOutcome};
use crate::sim::Arena;

/// The figures' default names ([`FigurePaths::in_dir`]) and their alt texts (REPORT.md): the
/// chapter's as `fig_7_N_what.png`, ours without a chapter number as `what.png`.
pub const FIGURES: [(&str, &str); 3] = [
    (
        "fig_7_20_modulation.png",
        "Fig. 7.20: the modulation of each pattern, at the start and the end of learning",
    ),
    (
        "fig_7_21_trajectories.png",
        "Fig. 7.21: SPARK test trajectories, fixed / random / learned",
    ),
    (
        "test_curve.png",
        "SPARK's test curve: actions and collisions per target of each test during learning, \
         against the fixed and random baselines",
    ),
];

/// Where the SPARK figures go.
#[derive(Debug, Clone)]
pub struct FigurePaths {
    /// Fig. 7.20.
    pub modulation: PathBuf,
    /// Fig. 7.21.
    pub trajectories: PathBuf,
    /// The test curve.
    pub test_curve: PathBuf,
}

impl FigurePaths {
    /// The default names in `dir`.
    pub fn in_dir(dir: &Path) -> Self {
        Self {
            modulation: dir.join(FIGURES[0].0),
            trajectories: dir.join(FIGURES[1].0),
            test_curve: dir.join(FIGURES[2].0),
        }
    }

    /// Check every path before any work.
    pub fn check(&self) -> Result<()> {
        check_output(&self.modulation)?;
        check_output(&self.trajectories)?;
        check_output(&self.test_curve)?;
        Ok(())
    }
}

/// Draw the three figures from the report (Figs. 7.20 and 7.21 of its first seed).
pub fn draw_all(paths: &FigurePaths, report: &SparkReport, testing: &Arena) -> Result<()> {
    let first = report
        .per_seed
        .first()
        .ok_or_else(|| Error::Plot("no seed in the report".into()))?;
    modulation_ternary(
        &paths.modulation,
        &first.first_modulations,
        &first.last_modulations,
        first.seed,
    )?;
    trajectories(
        &paths.trajectories,
        testing,
        [
            ("fixed", &first.fixed),
            ("random", &first.random),
            ("learned", &first.learned),
        ],
        first.seed,
    )?;
    test_curve(&paths.test_curve, report)
}

/// (k_o, k_a, k_p) → the triangle with k_o = 1 at (0, 0), k_a = 1 at (1, 0), k_p = 1 at the top.
fn ternary(k: [f32; 3]) -> (f64, f64) {
    let (a, p) = (f64::from(k[1]), f64::from(k[2]));
    (a + 0.5 * p, p * 3f64.sqrt() / 2.0)
}

/// Fig. 7.20: the modulations executed in the first and in the last actions of learning, on
/// the simplex, coloured by pattern (ranked by frequency in the last window).
pub fn modulation_ternary(
    path: &Path,
    first: &[ModulationSample],
    last: &[ModulationSample],
    seed: u64,
) -> Result<()> {
    let mut freq: HashMap<u64, usize> = HashMap::new();
    for s in last {
        *freq.entry(s.code).or_default() += 1;
    }
    let mut ranked: Vec<(u64, usize)> = freq.into_iter().collect();
    ranked.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    let rank: HashMap<u64, usize> = ranked.iter().enumerate().map(|(i, p)| (p.0, i)).collect();
    // Rank 7's colour is grey: stop before it, grey is for the other patterns.
    const SHOWN: usize = 7;
    let colour = |code: u64| match rank.get(&code) {
        Some(&r) if r < SHOWN => pattern_colour(r),
        _ => RGBColor(170, 170, 170),
    };
    let h = 3f64.sqrt() / 2.0;
    on_backend!(path, (1300, 700), |root| {
        root.fill(&WHITE).map_err(plot_err)?;
        let root = root
            .titled(
                &format!(
                    "Fig. 7.20: modulation (k_o, k_a, k_p) executed in the first and the last {} actions (seed {seed})",
                    last.len().max(first.len())
                ),
                (FONT_FAMILY, 20),
            )
            .map_err(plot_err)?;
        let (left, rest) = root.split_horizontally(540);
        let (mid, legend) = rest.split_horizontally(540);
        for (area, samples, name) in [
            (&left, first, "(a) first actions"),
            (&mid, last, "(b) last actions"),
        ] {
            let mut chart = ChartBuilder::on(area)
                .caption(name, (FONT_FAMILY, 18))
                .margin(20)
                .build_cartesian_2d(-0.08f64..1.08, -0.08f64..h + 0.08)
                .map_err(plot_err)?;
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(0.0, 0.0), (1.0, 0.0), (0.5, h), (0.0, 0.0)],
                    BLACK.stroke_width(2),
                )))
                .map_err(plot_err)?;
            for (xy, label) in [
                ((-0.06, -0.05), "k_o = 1"),
                ((0.93, -0.05), "k_a = 1"),
                ((0.45, h + 0.06), "k_p = 1"),
            ] {
                chart
                    .draw_series(std::iter::once(Text::new(label, xy, (FONT_FAMILY, 15))))
                    .map_err(plot_err)?;
            }
            // Draw the rare patterns first so the frequent ones stay visible.
            let mut order: Vec<&ModulationSample> = samples.iter().collect();
            order.sort_by_key(|s| {
                std::cmp::Reverse(rank.get(&s.code).copied().unwrap_or(usize::MAX))
            });
            chart
                .draw_series(
                    order
                        .into_iter()
                        .map(|s| Circle::new(ternary(s.k), 2, colour(s.code).mix(0.35).filled())),
                )
                .map_err(plot_err)?;
            // Each frequent pattern's mean modulation in this window, as a ring: in the last
            // window a converged pattern's points all coincide.
            for (code, _) in ranked.iter().take(SHOWN) {
                let pts: Vec<(f64, f64)> = samples
                    .iter()
                    .filter(|s| s.code == *code)
                    .map(|s| ternary(s.k))
                    .collect();
                if pts.is_empty() {
                    continue;
                }
                let n = pts.len() as f64;
                let m = (
                    pts.iter().map(|p| p.0).sum::<f64>() / n,
                    pts.iter().map(|p| p.1).sum::<f64>() / n,
                );
                let c = colour(*code);
                chart
                    .draw_series([
                        Circle::new(m, 9, c.stroke_width(3)),
                        Circle::new(m, 3, c.filled()),
                    ])
                    .map_err(plot_err)?;
            }
        }
        legend
            .draw(&Text::new(
                "patterns (last window)",
                (5, 60),
                (FONT_FAMILY, 15),
            ))
            .map_err(plot_err)?;
        let total = last.len().max(1) as f64;
        for (i, (code, n)) in ranked.iter().take(SHOWN).enumerate() {
            let y = 90 + i as i32 * 26;
            legend
                .draw(&Rectangle::new(
                    [(8, y), (24, y + 16)],
                    pattern_colour(i).filled(),
                ))
                .map_err(plot_err)?;
            legend
                .draw(&Text::new(
                    format!("{code:>6}  {:.1} %", 100.0 * *n as f64 / total),
                    (30, y + 1),
                    (FONT_FAMILY, 14),
                ))
                .map_err(plot_err)?;
        }
        legend
            .draw(&Text::new(
                "grey: other patterns",
                (8, 100 + SHOWN as i32 * 26),
                (FONT_FAMILY, 14),
            ))
            .map_err(plot_err)?;
        legend
            .draw(&Text::new(
                "ring: a pattern's mean",
                (8, 126 + SHOWN as i32 * 26),
                (FONT_FAMILY, 14),
            ))
            .map_err(plot_err)?;
        legend
            .draw(&Text::new(
                "dot: one action's mix",
                (8, 152 + SHOWN as i32 * 26),
                (FONT_FAMILY, 14),
            ))
            .map_err(plot_err)?;
        legend
            .draw(&Text::new(
                "k_o, k_a, k_p: the weights of",
                (8, 190 + SHOWN as i32 * 26),
                (FONT_FAMILY, 13),
            ))
            .map_err(plot_err)?;
        legend
            .draw(&Text::new(
                "the optomotor reflex (o), obstacle",
                (8, 208 + SHOWN as i32 * 26),
                (FONT_FAMILY, 13),
            ))
            .map_err(plot_err)?;
        legend
            .draw(&Text::new(
                "avoidance (a) and phonotaxis (p)",
                (8, 226 + SHOWN as i32 * 26),
                (FONT_FAMILY, 13),
            ))
            .map_err(plot_err)?;
    })
}

/// Fig. 7.21: the test trajectories of the three controllers in the testing arena.
pub fn trajectories(
    path: &Path,
    arena: &Arena,
    runs: [(&str, &TestOutcome); 3],
    seed: u64,
) -> Result<()> {
    let (w, h) = (f64::from(arena.size_px.0), f64::from(arena.size_px.1));
    on_backend!(path, (1500, 620), |root| {
        root.fill(&WHITE).map_err(plot_err)?;
        let root = root
            .titled(
                &format!(
                    "Fig. 7.21: test trajectories in {} (seed {seed})",
                    arena.name
                ),
                (FONT_FAMILY, 20),
            )
            .map_err(plot_err)?;
        let (panels, strip) = root.split_vertically(560);
        let mut marks = vec![
            (Mark::Line(pattern_colour(0)), "fixed's path".to_string()),
            (Mark::Line(pattern_colour(1)), "random's".to_string()),
            (Mark::Line(pattern_colour(2)), "learned's".to_string()),
            (Mark::Triangle(BLUE), "the start".to_string()),
            (
                Mark::Disc(RED),
                "a target, numbered in the order the test seeks them".to_string(),
            ),
            (
                Mark::Cross(BLACK),
                "a collision (an action taken in contact)".to_string(),
            ),
            (
                Mark::Square(RGBColor(90, 90, 90)),
                "an obstacle".to_string(),
            ),
        ];
        if !arena.walls.is_empty() {
            marks.push((Mark::Line(BLACK), "a wall".to_string()));
        }
        super::legend_strip(&strip, &marks)?;
        let areas = panels.split_evenly((1, 3));
        for (k, (area, (name, out))) in areas.iter().zip(runs).enumerate() {
            let collisions: u64 = out.targets.iter().map(|t| t.collisions).sum();
            let actions: u64 = out.targets.iter().map(|t| t.actions).sum();
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!(
                        "({}) {name}: {actions} actions, {collisions} collisions, {} found",
                        ["a", "b", "c"][k],
                        out.targets.iter().filter(|t| t.found).count()
                    ),
                    (FONT_FAMILY, 15),
                )
                .margin(10)
                .x_label_area_size(38)
                .y_label_area_size(50)
                .build_cartesian_2d(0.0..w, 0.0..h)
                .map_err(plot_err)?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_label_formatter(&super::tick::<f64>)
                .y_label_formatter(&super::tick::<f64>)
                .x_desc("x, px")
                .y_desc("y, px")
                .label_style((FONT_FAMILY, 11))
                .axis_desc_style((FONT_FAMILY, 12))
                .draw()
                .map_err(plot_err)?;
            for o in &arena.obstacles {
                chart
                    .draw_series(std::iter::once(Polygon::new(
                        super::obstacle_outline(&o.shape),
                        RGBColor(90, 90, 90).filled(),
                    )))
                    .map_err(plot_err)?;
            }
            for wall in &arena.walls {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![
                            (f64::from(wall.from_px.0), f64::from(wall.from_px.1)),
                            (f64::from(wall.to_px.0), f64::from(wall.to_px.1)),
                        ],
                        BLACK.stroke_width(3),
                    )))
                    .map_err(plot_err)?;
            }
            chart
                .draw_series(LineSeries::new(
                    out.trajectory
                        .iter()
                        .map(|p| (f64::from(p.0), f64::from(p.1))),
                    pattern_colour(k).stroke_width(1),
                ))
                .map_err(plot_err)?;
            for t in &arena.targets {
                let p = (f64::from(t.position_px.0), f64::from(t.position_px.1));
                chart
                    .draw_series(std::iter::once(Circle::new(p, 5, RED.filled())))
                    .map_err(plot_err)?;
                chart
                    .draw_series(std::iter::once(Text::new(
                        t.number.to_string(),
                        (p.0 + 5.0, p.1 + 5.0),
                        (FONT_FAMILY, 13),
                    )))
                    .map_err(plot_err)?;
            }
            chart
                .draw_series(out.collision_points.iter().map(|p| {
                    Cross::new((f64::from(p.0), f64::from(p.1)), 6, BLACK.stroke_width(2))
                }))
                .map_err(plot_err)?;
            let s = (
                f64::from(arena.rover.position_px.0),
                f64::from(arena.rover.position_px.1),
            );
            chart
                .draw_series(std::iter::once(TriangleMarker::new(s, 7, BLUE.filled())))
                .map_err(plot_err)?;
        }
    })
}

/// The test curve: actions and collisions per target (mean ± 95 % CI over seeds) against
/// the actions learned, with the fixed and random baselines.
pub fn test_curve(path: &Path, report: &SparkReport) -> Result<()> {
    let pts = &report.tests;
    let x_max = pts
        .iter()
        .map(|p| p.after_actions as f64)
        .chain([report.learning.actions.mean])
        .fold(1.0f64, f64::max);
    let t = &report.table_7_3;
    on_backend!(path, (1200, 520), |root| {
        root.fill(&WHITE).map_err(plot_err)?;
        let root = root
            .titled(
                &format!(
                    "SPARK test curve: per target, mean ± 95 % CI over {} seed(s)",
                    report.seeds.len()
                ),
                (FONT_FAMILY, 20),
            )
            .map_err(plot_err)?;
        let (left, right) = root.split_horizontally(600);
        type Get = fn(&crate::experiment::spark::CurvePoint) -> crate::experiment::MeanCi;
        let final_x = report.learning.actions.mean;
        let panels: [(
            &DrawingArea<_, _>,
            &str,
            Get,
            f64,
            f64,
            crate::experiment::MeanCi,
        ); 2] = [
            (
                &left,
                "actions per target",
                |p| p.actions,
                t.fixed.actions.mean,
                t.random.actions.mean,
                t.learned.actions,
            ),
            (
                &right,
                "collisions per target",
                |p| p.collisions,
                t.fixed.collisions.mean,
                t.random.collisions.mean,
                t.learned.collisions,
            ),
        ];
        for (area, name, get, fixed, random, learned) in panels {
            let hi = pts
                .iter()
                .map(|p| {
                    let m = get(p);
                    m.mean + m.ci95
                })
                .chain([fixed, random, learned.mean + learned.ci95])
                .filter(|v| v.is_finite())
                .fold(0.0f64, f64::max)
                * 1.4
                + 1e-3;
            // A failed test target costs the whole action cap and would flatten the rest of
            // the curve: the axis stops at 3× the baselines and the failures are written out.
            let is_actions = name.starts_with("actions");
            let hi = if is_actions {
                hi.min(3.0 * fixed.max(random).max(1e-3))
            } else {
                hi
            };
            let mut chart = ChartBuilder::on(area)
                .margin(15)
                .x_label_area_size(40)
                .y_label_area_size(55)
                // Room on both sides for the error bars at 0 (the test before learning) and at
                // the stop (the final test), which would otherwise sit on the plot's edges.
                .build_cartesian_2d(-0.03 * x_max..x_max * 1.05, 0.0..hi)
                .map_err(plot_err)?;
            chart
                .configure_mesh()
                .x_desc("actions learned")
                .x_label_formatter(&|v| match super::tick(&(v / 1000.0)) {
                    zero if zero == "0" => zero,
                    k => format!("{k}k"),
                })
                .y_desc(name)
                .y_label_formatter(&super::tick::<f64>)
                .label_style((FONT_FAMILY, 13))
                .draw()
                .map_err(plot_err)?;
            for (v, label, c) in [
                (fixed, "fixed (1/3 each)", pattern_colour(0)),
                (random, "random", pattern_colour(1)),
            ] {
                chart
                    .draw_series(LineSeries::new([(0.0, v), (x_max, v)], c.stroke_width(2)))
                    .map_err(plot_err)?
                    .label(label)
                    .legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2))
                    });
            }
            let c = pattern_colour(2);
            chart
                .draw_series(LineSeries::new(
                    pts.iter()
                        .map(|p| (p.after_actions as f64, get(p).mean.min(hi))),
                    c.stroke_width(2),
                ))
                .map_err(plot_err)?
                .label("learned (tests)")
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(2)));
            for p in pts {
                super::interval_bar(&mut chart, p.after_actions as f64, get(p), hi, c, 6)?;
            }
            chart
                .draw_series(
                    pts.iter()
                        .filter(|p| is_actions && p.failures > 0)
                        .map(|p| {
                            Text::new(
                                format!("← {} target failed (mean {:.0})", p.failures, get(p).mean),
                                (p.after_actions as f64 + 0.01 * x_max, hi * 0.6),
                                (FONT_FAMILY, 13).into_font().color(&RED),
                            )
                        }),
                )
                .map_err(plot_err)?;
            let f = pattern_colour(3);
            super::interval_bar(&mut chart, final_x, learned, hi, f, 10)?;
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .map_err(plot_err)?
                .label("learned, final test at the stop (Table 7.3)")
                .legend(move |(x, y)| Circle::new((x + 10, y), 4, f.filled()));
            chart
                .draw_series(std::iter::once(Circle::new(
                    (final_x, learned.mean.min(hi)),
                    5,
                    f.filled(),
                )))
                .map_err(plot_err)?;
            legend_upper_left(&mut chart)?;
        }
    })
}

//! `spark-rover arena generate`: a seeded arena with every target reachable
//! ([`crate::sim::generate`]); and the `--sensor-noise` / `--actuation-noise` flags that `run`
//! and `experiment spark` share ([`NoiseArgs`], [`crate::sim::noise`]).

use std::path::PathBuf;

use clap::{Args, Subcommand};

use crate::error::{Error, Result};
use crate::sim::{generate, Arena, ArenaKind, GenerateParams, NoiseSpec};

/// The subcommands of `arena`.
#[derive(Debug, Subcommand)]
pub enum ArenaCommand {
    /// Write a generated arena (RON): obstacles, a start and targets that never overlap, every
    /// target reachable by the rover; the same arguments give the same bytes.
    Generate(GenerateArgs),
}

/// Arguments of `arena generate`.
#[derive(Debug, Args)]
#[command(after_help = "\
Examples:
  spark-rover arena generate --seed 5 --out a.ron
  spark-rover run --arena a.ron --controller basic --targets 10
  spark-rover arena generate --seed 6 --size 400x300 --obstacles 12 --out b.ron
  spark-rover arena generate --seed 7 --kind representation --out r.ron
  spark-rover experiment spark --testing-arena a.ron --seeds 4

--kind spark (default): ten numbered targets visited in order, the SPARK sensors, 7 obstacles;
--kind representation: three targets seen within 100 px, the representation sensors, 3
obstacles. Obstacles are circles, rotated rectangles and convex polygons, 12-28 px in radius
(scaled by the smaller side over 300 px), at least 16 px apart and from the border. Every target
is checked reachable by a flood fill of the rover's disc on a 2 px grid. Add a `noise: (…)`
section by hand, or pass --sensor-noise / --actuation-noise to run and experiment spark.
Exit codes: 0 ok; 2 bad input (size, count, no layout fits, --out exists without --force).")]
pub struct GenerateArgs {
    /// Seed of the layout (the same seed and arguments give the same file).
    #[arg(long, value_name = "S")]
    pub seed: u64,
    /// Width × height, px: `300x300`, `400×300` (each side in 100..=3000).
    #[arg(long, value_name = "W×H", default_value = "300x300", value_parser = parse_size)]
    pub size: (f32, f32),
    /// Obstacles to place [default: 7 for spark, 3 for representation].
    #[arg(long, value_name = "N")]
    pub obstacles: Option<usize>,
    /// What the arena is for: spark | representation.
    #[arg(long, value_enum, value_name = "KIND", default_value = "spark")]
    pub kind: ArenaKind,
    /// The arena file to write.
    #[arg(long, value_name = "FILE.ron")]
    pub out: PathBuf,
    /// Replace --out if it exists.
    #[arg(long)]
    pub force: bool,
}

/// `W×H` or `WxH` in px.
fn parse_size(s: &str) -> std::result::Result<(f32, f32), String> {
    let parts: Vec<&str> = s.split(['x', 'X', '×']).map(str::trim).collect();
    let bad = || format!("{s:?} is not W×H in px, e.g. 300x300");
    let [w, h] = parts.as_slice() else {
        return Err(bad());
    };
    let (w, h): (f32, f32) = (w.parse().map_err(|_| bad())?, h.parse().map_err(|_| bad())?);
    let range = generate::MIN_SIDE_PX..=generate::MAX_SIDE_PX;
    if !(range.contains(&w) && range.contains(&h)) {
        return Err(format!(
            "{s}: each side must be in {}..={} px",
            generate::MIN_SIDE_PX,
            generate::MAX_SIDE_PX
        ));
    }
    Ok((w, h))
}

/// The generator's parameters from the command line.
pub fn params(args: &GenerateArgs) -> GenerateParams {
    GenerateParams {
        seed: args.seed,
        size_px: args.size,
        obstacles: args.obstacles.unwrap_or(args.kind.default_obstacles()),
        kind: args.kind,
    }
}

/// Runs `arena …`.
pub fn run(cmd: ArenaCommand) -> Result<()> {
    match cmd {
        ArenaCommand::Generate(args) => {
            crate::output::Outputs::new(args.force)
                .file(Some(&args.out))
                .check()?;
            let p = params(&args);
            let arena = generate::generate(&p)?;
            let text = generate::to_ron(&arena, &p)
                .map_err(|e| Error::Io(std::io::Error::other(e.to_string())))?;
            // What is written must read back as the same arena.
            let back = Arena::from_ron_str(&text, &arena.name)?;
            if back != arena {
                return Err(Error::Io(std::io::Error::other(
                    "the generated arena does not read back as written",
                )));
            }
            crate::output::write_atomic(&args.out, args.force, text.as_bytes())?;
            outln!(
                "wrote {} ({}: {} × {} px, {} obstacles, {} targets, all reachable)",
                args.out.display(),
                arena.name,
                arena.size_px.0,
                arena.size_px.1,
                arena.obstacles.len(),
                arena.targets.len()
            );
            Ok(())
        }
    }
}

/// `--sensor-noise SIGMA` and `--actuation-noise SIGMA`: override the arena's `noise` section.
#[derive(Debug, Clone, Copy, Default, Args)]
pub struct NoiseArgs {
    /// Gaussian noise on each distance ray, std as a fraction of the sensor's range (0.05 =
    /// 5 %; overrides the arena's noise.range_sigma).
    #[arg(long, value_name = "SIGMA", value_parser = crate::sim::noise::parse_fraction)]
    pub sensor_noise: Option<f32>,
    /// Heading noise on each turn and length noise on each step (wheels slip), std as a
    /// fraction of the commanded turn and step (overrides noise.turn_sigma and step_sigma).
    #[arg(long, value_name = "SIGMA", value_parser = crate::sim::noise::parse_fraction)]
    pub actuation_noise: Option<f32>,
}

impl NoiseArgs {
    /// `arena` with the overrides applied (unchanged without them).
    pub fn apply(&self, arena: &mut Arena) {
        if self.sensor_noise.is_some() || self.actuation_noise.is_some() {
            arena.noise =
                NoiseSpec::with_overrides(arena.noise, self.sensor_noise, self.actuation_noise);
        }
    }
}

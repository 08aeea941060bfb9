//! The reproduction's recordings: one MCAP file per controller on the testing arenas.

use std::path::Path;

use crate::control::{
    controller_by_name, Controller, Episode, EpisodeLimits, ReprMode, RepresentationBrain,
    RepresentationController, SparkBrain, SparkController,
};
use crate::error::Result;
use crate::record::layout::{LayoutSpec, Viewer};
use crate::record::{McapObserver, RecordOptions, RunMetadata};
use crate::sim::{Arena, World};

use super::arena_path;

/// One recording per controller on the testing arenas: basic, random and the learned SPARK
/// brain on `spark-testing.ron` (10 targets), the learned representation brain on
/// `representation-unknown.ron` (a fixed number of ticks). Returns the files written (names in
/// `out`). `progress` is called after each episode.
pub fn record_episodes(
    out: &Path,
    repr: Option<RepresentationBrain>,
    spark: Option<SparkBrain>,
    progress: &dyn Fn(),
) -> Result<Vec<String>> {
    let mut done = Vec::new();
    let mut episode = |file: &str,
                       arena_file: &str,
                       controller: &mut dyn Controller,
                       limits: EpisodeLimits|
     -> Result<()> {
        let arena = Arena::load(arena_path(arena_file))?;
        let mut world = World::new(&arena, 1)?;
        let meta = RunMetadata {
            arena: arena.name.clone(),
            controller: controller.name().to_string(),
            seed: 1,
            version: env!("CARGO_PKG_VERSION").to_string(),
            parameters: [("made_by".to_string(), "spark-rover reproduce".to_string())].into(),
        };
        let mut rec = McapObserver::create(
            &out.join(file),
            true,
            &meta,
            &arena,
            &world,
            RecordOptions::default(),
        )?;
        Episode::run(&mut world, controller, limits, &mut rec)?;
        done.push(file.to_string());
        progress();
        Ok(())
    };
    for name in ["basic", "random"] {
        let mut c = controller_by_name(name, 1)?;
        episode(
            &format!("{name}-spark-testing.mcap"),
            "spark-testing.ron",
            c.as_mut(),
            EpisodeLimits::targets(10),
        )?;
    }
    if let Some(brain) = spark {
        let mut c = SparkController::from_brain(brain, 1)?;
        c.set_learning(false);
        episode(
            "spark-learned-spark-testing.mcap",
            "spark-testing.ron",
            &mut c,
            EpisodeLimits::targets(10),
        )?;
    }
    if let Some(brain) = repr {
        let mut c = RepresentationController::with_brain(brain, ReprMode::Frozen, 1)?;
        episode(
            "representation-learned-unknown.mcap",
            "representation-unknown.ron",
            &mut c,
            EpisodeLimits::ticks(3000),
        )?;
    }
    Ok(done)
}

/// The episodes [`record_episodes`] records: basic and random, and one per learned brain given.
pub fn recorded_episodes(repr: bool, spark: bool) -> u64 {
    2 + u64::from(repr) + u64::from(spark)
}

/// Writes each viewer's layout beside the recordings (`foxglove-layout.json`,
/// `lichtblick-layout.json`, as `spark-rover layout --viewer V` prints them); the names
/// written.
pub fn write_layouts(out: &Path) -> Result<Vec<String>> {
    let spec = LayoutSpec::default();
    Viewer::ALL
        .iter()
        .map(|&viewer| {
            let name = viewer.file_name();
            crate::output::write_atomic(&out.join(name), true, spec.json(viewer).as_bytes())?;
            Ok(name.to_string())
        })
        .collect()
}

/// The report's preamble line naming the recordings and the layout to import in each viewer.
pub fn recordings_line(files: &[String]) -> String {
    format!(
        "Recordings (open them in Foxglove with the layout `{}`, in Lichtblick with `{}`, both \
         beside them): {}.",
        Viewer::Foxglove.file_name(),
        Viewer::Lichtblick.file_name(),
        files
            .iter()
            .map(|r| format!("`{r}`"))
            .collect::<Vec<_>>()
            .join(", ")
    )
}

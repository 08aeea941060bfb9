//! `spark-rover layout`: the viewer layout for the recordings and the live stream, made by the
//! binary (`record::layout`), so that an installed `spark-rover` gives it from any folder.

use std::path::PathBuf;

use clap::{Args, ValueEnum};

use crate::error::Result;
use crate::record::layout::{LayoutSpec, Viewer};

/// The viewers `--viewer` names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ViewerArg {
    /// Foxglove Studio 1.x and the current Foxglove (2.x).
    Foxglove,
    /// Lichtblick.
    Lichtblick,
}

impl From<ViewerArg> for Viewer {
    fn from(v: ViewerArg) -> Self {
        match v {
            ViewerArg::Foxglove => Viewer::Foxglove,
            ViewerArg::Lichtblick => Viewer::Lichtblick,
        }
    }
}

/// Arguments of `spark-rover layout`.
#[derive(Debug, Args)]
#[command(after_help = "\
Examples:
  spark-rover layout > foxglove-layout.json
  spark-rover layout --viewer lichtblick --out lichtblick-layout.json
  spark-rover layout --behaviours optomotor,avoidance,phonotaxis,wander > layout-wander.json

Import it in the viewer: Layouts → Import from file (assets/FOXGLOVE.md says what each panel
shows). The two layouts have the same panels; each uses the panel types and title key its
viewer reads. Exit codes: 0 ok; 2 bad input (--out exists without --force, an unwritable
folder).")]
pub struct LayoutArgs {
    /// The viewer the layout is for.
    #[arg(long, value_enum, default_value = "foxglove")]
    pub viewer: ViewerArg,
    /// Write the layout to this file (under the output rules) instead of standard output.
    #[arg(long, value_name = "FILE.json")]
    pub out: Option<PathBuf>,
    /// The basic behaviours of the runs to view (a comma-separated list, as `experiment spark
    /// --behaviours` takes): the modulation plot gets one series per behaviour. Default: the
    /// chapter's optomotor,avoidance,phonotaxis. A recording names a set other than the
    /// chapter's in its metadata (`param.behaviours`, see `spark-rover inspect`).
    #[arg(long, value_name = "LIST", value_parser = crate::behaviour::parse_behaviour_list)]
    pub behaviours: Option<crate::behaviour::BehaviourSet>,
    /// Replace --out if it exists.
    #[arg(long, requires = "out")]
    pub force: bool,
}

/// Runs `layout`.
pub fn run(args: LayoutArgs) -> Result<()> {
    let viewer = Viewer::from(args.viewer);
    let spec = match &args.behaviours {
        Some(set) => {
            set.check_known()?;
            LayoutSpec::for_set(set)
        }
        None => LayoutSpec::default(),
    };
    let json = spec.json(viewer);
    match &args.out {
        None => {
            out!("{json}");
            Ok(())
        }
        Some(path) => {
            crate::output::Outputs::new(args.force)
                .file(Some(path))
                .check()?;
            crate::output::write_atomic(path, args.force, json.as_bytes())?;
            eprintln!("wrote the {} layout to {}", viewer.as_str(), path.display());
            Ok(())
        }
    }
}

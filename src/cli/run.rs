//! `spark-rover run`: one headless episode (issue 3).

use clap::Args;

use crate::error::{Error, Result};

/// Arguments of `spark-rover run`.
#[derive(Debug, Args)]
pub struct RunArgs {}

/// Run one episode.
pub fn run(_args: RunArgs) -> Result<()> {
    Err(Error::InvalidParam("`run` is not implemented yet".into()))
}

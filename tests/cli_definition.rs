//! The command line's definition is consistent: every argument id that `conflicts_with`,
//! `requires` or a group names exists in the command that flattens it, defaults parse, no two
//! arguments share a name. clap checks this with debug assertions, which Cargo.toml enables
//! for `clap_builder` in the release profile, so this test means something under
//! `cargo test --release`.

use clap::CommandFactory;
use spark_rover::cli::Cli;

#[test]
fn every_subcommand_s_arguments_are_consistent() {
    Cli::command().debug_assert();
}

/// The check is live: a definition that names a missing argument must fail it.
#[test]
#[should_panic]
fn the_check_rejects_a_requires_of_a_missing_argument() {
    clap::Command::new("x")
        .arg(clap::Arg::new("a").long("a").requires("missing"))
        .debug_assert();
}

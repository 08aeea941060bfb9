//! `spark-rover arenas [--json]` and `spark-rover arenas show NAME`: the built-in arenas
//! ([`crate::sim::BuiltinArena`]). Each one's description is its file's leading comment; which
//! command uses it comes from the command line's own definition (a default `arenas/NAME.ron`,
//! or a flag the arena's comment names), so there is no second list to keep.

use clap::{Args, Subcommand};
use serde::Serialize;

use crate::error::{Error, Result};
use crate::sim::BuiltinArena;

/// Arguments of `arenas`.
#[derive(Debug, Args)]
#[command(
    args_conflicts_with_subcommands = true,
    after_help = "\
Examples:
  spark-rover arenas                                   name, size, targets, what for, used by
  spark-rover arenas --json
  spark-rover arenas show spark-testing > my-arena.ron # copy, edit, then:
  spark-rover run --arena my-arena.ron --controller basic --targets 10

The shipped arenas are built into the binary: `arenas/NAME.ron` names one from any folder (a
file of that path in the current folder comes first). Exit codes: 0 ok; 2 for an unknown NAME
(the message lists the known ones)."
)]
pub struct ArenasArgs {
    #[command(subcommand)]
    pub command: Option<ArenasCommand>,
    /// Print the listing as one JSON document instead of text.
    #[arg(long)]
    pub json: bool,
}

/// The subcommands of `arenas`.
#[derive(Debug, Subcommand)]
pub enum ArenasCommand {
    /// Print a built-in arena's RON text, comments included (to copy and edit).
    Show {
        /// The arena's name, as `spark-rover arenas` lists it (`spark-testing`; `arenas/` and
        /// `.ron` may be given too).
        name: String,
    },
}

/// One command-line flag that takes a built-in arena.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ArenaUse {
    /// The subcommand, e.g. `experiment spark`.
    pub command: String,
    /// The flag, e.g. `--testing-arena`.
    pub flag: String,
    /// Whether the arena is that flag's default.
    pub default: bool,
}

/// One row of the listing.
#[derive(Debug, Clone, Serialize)]
pub struct ArenaEntry {
    /// The name (`arenas show NAME`, `arenas/NAME.ron`).
    pub name: String,
    /// The path that names it from any folder.
    pub path: String,
    /// Width and height, px.
    pub size_px: (f32, f32),
    /// How many targets it holds.
    pub targets: usize,
    /// What it is for (its file's leading comment, first clause).
    pub description: String,
    /// Its file's whole leading comment.
    pub comment: String,
    /// The commands and flags that use it.
    pub used_by: Vec<ArenaUse>,
}

/// Every flag of every subcommand whose default is a built-in arena's path:
/// `(command, flag, default path)`.
fn arena_flags(cli: &clap::Command) -> Vec<(String, String, String)> {
    fn walk(cmd: &clap::Command, path: &str, out: &mut Vec<(String, String, String)>) {
        for arg in cmd.get_arguments() {
            let Some(long) = arg.get_long() else { continue };
            for default in arg.get_default_values() {
                let default = default.to_string_lossy();
                if default.starts_with("arenas/") && default.ends_with(".ron") {
                    out.push((path.to_string(), format!("--{long}"), default.into_owned()));
                }
            }
        }
        for sub in cmd.get_subcommands() {
            let name = if path.is_empty() {
                sub.get_name().to_string()
            } else {
                format!("{path} {}", sub.get_name())
            };
            walk(sub, &name, out);
        }
    }
    let mut out = Vec::new();
    walk(cli, "", &mut out);
    out
}

/// The first `-`-separated word of an arena name (`spark`, `representation`).
fn family(name: &str) -> &str {
    name.split('-').next().unwrap_or(name)
}

/// Which flags use `arena`: those whose default it is, and those its comment names with its
/// path (`--unknown-arena arenas/NAME.ron`) in a command of its family.
fn used_by(arena: &BuiltinArena, flags: &[(String, String, String)]) -> Vec<ArenaUse> {
    let path = format!("arenas/{}.ron", arena.name);
    let comment = arena.comment();
    let mut uses = Vec::new();
    for (command, flag, default) in flags {
        let is_default = *default == path;
        let named = comment.contains(&format!("{flag} {path}"))
            && default
                .strip_prefix("arenas/")
                .is_some_and(|d| family(d) == family(arena.name));
        if is_default || named {
            let used = ArenaUse {
                command: command.clone(),
                flag: flag.clone(),
                default: is_default,
            };
            if !uses.contains(&used) {
                uses.push(used);
            }
        }
    }
    uses
}

/// The listing: every built-in arena, in name order, with the flags of `cli` (the whole
/// command line's definition) that use it.
pub fn entries(cli: &clap::Command) -> Result<Vec<ArenaEntry>> {
    let flags = arena_flags(cli);
    BuiltinArena::all()
        .iter()
        .map(|b| {
            let arena = b.arena()?;
            Ok(ArenaEntry {
                name: b.name.to_string(),
                path: format!("arenas/{}.ron", b.name),
                size_px: arena.size_px,
                targets: arena.targets.len(),
                description: b.summary(),
                comment: b.comment(),
                used_by: used_by(b, &flags),
            })
        })
        .collect()
}

/// The built-in arena `name` names (`NAME`, `NAME.ron` or `arenas/NAME.ron`), or a bad-input
/// error listing the known names.
pub fn find(name: &str) -> Result<BuiltinArena> {
    let stem = name.strip_prefix("arenas/").unwrap_or(name);
    let stem = stem.strip_suffix(".ron").unwrap_or(stem);
    BuiltinArena::find(stem).ok_or_else(|| {
        let known: Vec<&str> = BuiltinArena::all().iter().map(|a| a.name).collect();
        Error::InvalidParam(format!(
            "no built-in arena {name:?}; the built-in arenas are: {}",
            known.join(", ")
        ))
    })
}

/// Runs `arenas`; `cli` is the whole command line's definition, whose flags name the arenas.
pub fn run(args: ArenasArgs, cli: &clap::Command) -> Result<()> {
    if let Some(ArenasCommand::Show { name }) = args.command {
        out!("{}", find(&name)?.text);
        return Ok(());
    }
    let entries = entries(cli)?;
    if args.json {
        return super::emit::print_json(&entries);
    }
    let width = entries.iter().map(|e| e.name.len()).max().unwrap_or(4);
    outln!("{:width$}  size (px)  targets  used by", "name");
    for e in &entries {
        let uses = if e.used_by.is_empty() {
            "— (your own runs: run --arena)".to_string()
        } else {
            e.used_by
                .iter()
                .map(|u| {
                    let role = if u.default { "default" } else { "option" };
                    format!("{} {} ({role})", u.command, u.flag)
                })
                .collect::<Vec<_>>()
                .join("; ")
        };
        let size = format!("{} × {}", e.size_px.0, e.size_px.1);
        outln!("{:width$}  {size:9}  {:7}  {uses}", e.name, e.targets);
        outln!("{:width$}  {}", "", e.description);
    }
    outln!();
    outln!("`spark-rover arenas show NAME` prints one's RON; `arenas/NAME.ron` loads it from any folder.");
    Ok(())
}

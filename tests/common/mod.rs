//! Helpers shared by the end-to-end tests: the binary, run in the crate's folder, and its JSON.
#![allow(dead_code)]

use std::process::{Command, Output};

/// The `spark-rover` binary, run in the crate's folder (so `arenas/…` resolves).
pub fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_spark-rover"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

/// Run `cmd`, asserting it succeeded (showing its stderr otherwise).
pub fn succeed(cmd: &mut Command) -> Output {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Run `cmd`, asserting it succeeded, and parse its stdout as one JSON document.
pub fn json_of(cmd: &mut Command) -> serde_json::Value {
    serde_json::from_slice(&succeed(cmd).stdout).unwrap()
}

/// `spark-rover ARGS…`'s JSON output.
pub fn json(args: &[&str]) -> serde_json::Value {
    json_of(bin().args(args))
}

/// The absolute path of `arenas/NAME`.
pub fn arena(name: &str) -> String {
    format!("{}/arenas/{name}", env!("CARGO_MANIFEST_DIR"))
}

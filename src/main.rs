//! The `spark-rover` binary: parse, dispatch, map errors to exit codes (0 ok, 1 failure, 2 bad input,
//! 130 / 143 after SIGINT / SIGTERM).

use clap::Parser;
use std::error::Error as _;

fn main() {
    // Die quietly on a closed pipe (`spark-rover … | head`) instead of panicking in println!.
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of SIGPIPE before any other thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = spark_rover::cli::Cli::parse();
    let result = spark_rover::cli::dispatch(cli);
    if let Err(err) = &result {
        let mut said = err.to_string();
        eprintln!("error: {said}");
        let mut source = err.source();
        while let Some(cause) = source {
            // A cause the message already quotes is not printed again.
            let text = cause.to_string();
            if !said.contains(&text) {
                eprintln!("  caused by: {text}");
                said.push_str(&text);
            }
            source = cause.source();
        }
    }
    // Stopped by SIGINT / SIGTERM: 130 / 143, whatever the work returned.
    if let Some(code) = spark_rover::interrupt::exit_code() {
        std::process::exit(code);
    }
    if let Err(err) = result {
        std::process::exit(err.exit_code());
    }
}

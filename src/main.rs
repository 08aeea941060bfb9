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
        eprintln!("error: {err}");
        let mut source = err.source();
        while let Some(cause) = source {
            eprintln!("  caused by: {cause}");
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

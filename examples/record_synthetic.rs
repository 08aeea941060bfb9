//! Writes the recorder's synthetic episode (no physics) to an MCAP file, to try the Foxglove
//! layout or check the file with other tools:
//! `cargo run --release --example record_synthetic -- /tmp/synthetic.mcap [TICKS]`.

use spark_rover::record::{synthetic, McapRecorder, RunMetadata};

fn main() -> Result<(), spark_rover::Error> {
    let mut args = std::env::args().skip(1);
    let path = args.next().unwrap_or_else(|| "synthetic.mcap".to_string());
    let ticks: u64 = match args.next() {
        Some(t) => t
            .parse()
            .map_err(|_| spark_rover::Error::InvalidParam(format!("TICKS = {t}")))?,
        None => 2000,
    };
    spark_rover::interrupt::install()?;
    let metadata = RunMetadata {
        arena: "synthetic".into(),
        controller: "synthetic".into(),
        seed: 0,
        version: env!("CARGO_PKG_VERSION").into(),
        parameters: Default::default(),
    };
    let mut recorder = McapRecorder::create(&path, true, &metadata, &synthetic::scene())?;
    for tick in 0..ticks {
        if spark_rover::interrupt::interrupted() {
            break;
        }
        recorder.record(&synthetic::frame(tick))?;
    }
    let summary = recorder.finish()?;
    println!(
        "{}: {} ticks, {} messages, {} bytes ({:.0} bytes/tick)",
        summary.path.display(),
        summary.ticks,
        summary.messages,
        summary.bytes,
        summary.bytes as f64 / summary.ticks.max(1) as f64
    );
    Ok(())
}

//! Times the generation of every preset traverse and prints its event counts.
//!
//! `cargo run --release -p eventlab-dataset-synthetic --example traverse_bench [--write] [names...]`
//!
//! Without `--write` events are only counted (the simulator alone); with it each traverse
//! is written through [`generate`] (standard HDF5 events, track CSV, metadata) into a
//! temporary folder, which adds the writer's compression and the checksum.

use eventlab_core::{EventChunk, EventSource};
use eventlab_dataset_synthetic::{generate, Simulator, SyntheticConfig};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let cfg = SyntheticConfig::embedded()?;
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let write = args.iter().any(|a| a == "--write");
    args.retain(|a| a != "--write");
    let names = if args.is_empty() { cfg.names() } else { args };
    let dir = tempfile::tempdir()?;
    println!(
        "{:<8} {:>7} {:>9} {:>9} {:>9} {:>7} {:>7} {:>9}",
        "traverse", "span_s", "events", "signal", "noise", "hot", "gen_s", "file_MB"
    );
    for name in names {
        let p = cfg.traverse(&name)?;
        let start = Instant::now();
        let (counts, span_s, file_mb) = if write {
            let g = generate(&name, &p, &dir.path().join(&name))?;
            let mb = std::fs::metadata(&g.events_path)?.len() as f64 / 1e6;
            (g.metadata.counts, g.metadata.duration_s, mb)
        } else {
            let mut sim = Simulator::new(&p);
            let mut chunk = EventChunk::default();
            while sim.next_chunk(&mut chunk, 1 << 18)? {}
            (sim.counts(), sim.drive().duration_us() / 1e6, f64::NAN)
        };
        let secs = start.elapsed().as_secs_f64();
        println!(
            "{:<8} {:>7.1} {:>9} {:>9} {:>9} {:>7} {:>7.2} {:>9.1}",
            name,
            span_s,
            counts.total(),
            counts.signal,
            counts.background,
            counts.hot_pixel,
            secs,
            file_mb
        );
    }
    Ok(())
}

//! Times the generation of every preset traverse and prints its event counts.
//!
//! `cargo run --release -p eventlab-dataset-synthetic --example traverse_bench [names...]`
//! (events are counted, not written: this measures the simulator alone).

use eventlab_core::{EventChunk, EventSource};
use eventlab_dataset_synthetic::{Simulator, SyntheticConfig};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let cfg = SyntheticConfig::embedded()?;
    let args: Vec<String> = std::env::args().skip(1).collect();
    let names = if args.is_empty() { cfg.names() } else { args };
    println!(
        "{:<8} {:>9} {:>10} {:>10} {:>10} {:>9} {:>8} {:>10}",
        "traverse", "span_s", "events", "signal", "noise", "hot", "gen_s", "Mev/s"
    );
    for name in names {
        let p = cfg.traverse(&name)?;
        let start = Instant::now();
        let mut sim = Simulator::new(&p);
        let mut chunk = EventChunk::default();
        let mut last_t = i64::MIN;
        let mut rows = vec![0u64; 12];
        let h = usize::from(p.camera.height);
        while sim.next_chunk(&mut chunk, 1 << 20)? {
            assert!(
                chunk.t.first().is_none_or(|&t| t >= last_t),
                "events out of order"
            );
            last_t = *chunk.t.last().unwrap_or(&last_t);
            for &y in &chunk.y {
                rows[usize::from(y) * 12 / h] += 1;
            }
        }
        let secs = start.elapsed().as_secs_f64();
        let c = sim.counts();
        println!(
            "{:<8} {:>9.1} {:>10} {:>10} {:>10} {:>9} {:>8.2} {:>10.2}",
            name,
            sim.drive().duration_us() / 1e6,
            c.total(),
            c.signal,
            c.background,
            c.hot_pixel,
            secs,
            c.total() as f64 / secs / 1e6
        );
        println!("rows: {rows:?}");
    }
    Ok(())
}

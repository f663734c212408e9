//! Benchmark: a whole Sparse-Event-VPR run on a QCR-Event-VPR-sized pair (default 1,600
//! reference and 700 query places of 346x260), with the time per stage.
//!
//! Frames are synthesised on the fly by a deterministic `FrameAccess` (so the benchmark
//! needs neither data nor GBs of RAM); the cost of producing them is measured separately
//! as the "read floor" (one pass over every frame doing nothing else) and reported beside
//! the method's stages, so the method's own cost is visible. Pass two frames files
//! (`-- REF.h5 QRY.h5`) to time the same run on real frames read through FramesFile.
//!
//! Run: `cargo run --release -p eventlab-baseline-sparse-event --example bench_qcr [-- N_REF N_QUERY | REF.h5 QRY.h5]`

use std::time::Instant;

use eventlab_baseline_sparse_event::{run, SparseEventParams};
use eventlab_core::{FrameAccess, FrameAccessError, Place, SensorSize};

/// Frames of `n` places: a fixed per-place pattern of activity plus per-traverse noise,
/// from a cheap counter-based hash (splitmix64), so frame i is the same every time it is read.
struct SyntheticFrames {
    n: usize,
    traverse_salt: u64,
    sensor: SensorSize,
}

fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl FrameAccess for SyntheticFrames {
    fn len(&self) -> usize {
        self.n
    }
    fn sensor(&self) -> SensorSize {
        self.sensor
    }
    fn channels(&self) -> usize {
        1
    }
    fn place(&self, i: usize) -> Place {
        Place {
            id: i as u32,
            t_start: i as i64 * 1_000_000,
            t_end: (i as i64 + 1) * 1_000_000,
            n_events: 0,
        }
    }
    fn read_frame(&mut self, i: usize, out: &mut Vec<u32>) -> Result<(), FrameAccessError> {
        let (w, h) = (self.sensor.width as usize, self.sensor.height as usize);
        // Place i of the query corresponds to reference place 2.3·i (a faster traverse).
        let place = if self.traverse_salt == 0 {
            i as u64
        } else {
            (i as f64 * 2.3) as u64
        };
        out.clear();
        out.reserve(w * h);
        for y in 0..h {
            for x in 0..w {
                let block =
                    splitmix(place.wrapping_mul(1 << 20) ^ ((y / 16) * 64 + x / 16) as u64) % 6;
                let noise = splitmix(self.traverse_salt ^ ((i * w * h + y * w + x) as u64)) % 3;
                out.push((block + noise) as u32 * u32::from(block > 1));
            }
        }
        Ok(())
    }
}

fn secs(d: std::time::Duration) -> f64 {
    d.as_secs_f64()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let params = SparseEventParams::default();
    let sensor = SensorSize::new(346, 260);
    let (mut reference, mut query): (Box<dyn FrameAccess>, Box<dyn FrameAccess>) =
        if args.len() == 2 && args[0].ends_with(".h5") {
            (
                Box::new(eventlab_frames::FramesFile::open(args[0].as_ref())?),
                Box::new(eventlab_frames::FramesFile::open(args[1].as_ref())?),
            )
        } else {
            let n_ref = args.first().map(|s| s.parse()).transpose()?.unwrap_or(1600);
            let n_query = args.get(1).map(|s| s.parse()).transpose()?.unwrap_or(700);
            (
                Box::new(SyntheticFrames {
                    n: n_ref,
                    traverse_salt: 0,
                    sensor,
                }),
                Box::new(SyntheticFrames {
                    n: n_query,
                    traverse_salt: 0xABCD,
                    sensor,
                }),
            )
        };
    println!(
        "sparse_event bench: {} reference x {} query frames of {}, {} threads",
        reference.len(),
        query.len(),
        reference.sensor(),
        rayon::current_num_threads()
    );

    // Read floor: one pass over every frame (the reference is read twice by the method).
    let t = Instant::now();
    let mut buf = Vec::new();
    for i in 0..reference.len() {
        reference.read_summed(i, &mut buf)?;
    }
    for i in 0..query.len() {
        query.read_summed(i, &mut buf)?;
    }
    let floor = secs(t.elapsed());

    let t = Instant::now();
    let out = run(reference.as_mut(), query.as_mut(), &params)?;
    let total = secs(t.elapsed());
    let s = out.timings;
    println!("whole run: {total:.3} s  (read floor, one pass over both traverses: {floor:.3} s)");
    let rows = [
        ("reference pass 1: activity map", secs(s.activity)),
        ("outlier correction + pixel sampling", secs(s.selection)),
        (
            "reference pass 2: sparse descriptors",
            secs(s.reference_descriptors),
        ),
        ("query pass: sparse descriptors", secs(s.query_descriptors)),
        ("L1 distance matrix", secs(s.distances)),
        ("sequence filter (valid, L=10)", secs(s.sequence)),
    ];
    for (name, v) in rows {
        println!("  {name:<40} {v:>8.3} s  {:>5.1} %", 100.0 * v / total);
    }
    let reading = secs(s.activity + s.reference_descriptors + s.query_descriptors);
    println!(
        "frame passes: {reading:.3} s = {:.2}x the read floor (the reference is read twice: ideal 1.0x + reference share)",
        reading / floor
    );
    let m = &out.matrices;
    println!(
        "matrices: {} {}x{}, {} {}x{}; {} pixels, seed {}",
        m[0].name,
        m[0].n_ref,
        m[0].n_query,
        m[1].name,
        m[1].n_ref,
        m[1].n_query,
        out.pixels.len(),
        out.seed
    );
    let kept = (m[0].n_ref + m[0].n_query) * out.pixels.len() * 4;
    let upstream = (m[0].n_ref + m[0].n_query) * sensor.pixels() * 8;
    println!(
        "memory for frames: {:.1} MiB of sparse vectors (upstream stacks full int64 frames: {:.0} MiB)",
        kept as f64 / 1048576.0,
        upstream as f64 / 1048576.0
    );
    Ok(())
}

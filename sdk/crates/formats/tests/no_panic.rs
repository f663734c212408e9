//! Damaged copies of every real sample (cut at many lengths, bytes overwritten at seeded
//! random places) must end in `Ok` or a `FormatError`, never a panic or a hang.

mod support;

use eventlab_core::{EventChunk, EventSource};
use eventlab_formats::{open, OpenOptions, TimeOrder};
use std::path::Path;
use support::samples;

/// A tiny seeded generator (SplitMix64), so failures reproduce from the printed seed.
struct SplitMix(u64);
impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

fn decode_all(path: &Path) {
    for order in [TimeOrder::Reject, TimeOrder::Count] {
        if let Ok(mut r) = open(path, &OpenOptions::new().time_order(order)) {
            let mut c = EventChunk::default();
            let mut guard = 0u64;
            while let Ok(true) = r.next_chunk(&mut c, 50_000) {
                guard += 1;
                assert!(guard < 1_000_000, "{} never ends", path.display());
            }
        }
    }
}

#[test]
fn damaged_samples_never_panic() {
    const SEED: u64 = 20_261_214;
    eprintln!("seed {SEED}");
    let mut rng = SplitMix(SEED);
    let dir = tempfile::tempdir().unwrap();
    for rel in [
        "ecd_slider_depth/events.txt",
        "prophesee/evt2_gen3_640x480.raw",
        "rosbag/event_camera_msgs_evt3_640x480.bag",
        "aedat4/davis346.aedat4",
        "aedat4/dvxplorer_320x240.aedat4",
    ] {
        let bytes = std::fs::read(samples().join(rel)).unwrap();
        let name = Path::new(rel).file_name().unwrap();
        let target = dir.path().join(name);
        // Cuts: in the header region byte by byte, then spread over the file.
        let mut cuts: Vec<usize> = (0..64)
            .chain((1..24).map(|k| k * bytes.len() / 24))
            .collect();
        cuts.extend((0..8).map(|_| (rng.next() % bytes.len() as u64) as usize));
        for cut in cuts {
            std::fs::write(&target, &bytes[..cut]).unwrap();
            decode_all(&target);
        }
        // Overwrites: 12 damaged copies, each with a few runs of random bytes.
        for _ in 0..12 {
            let mut b = bytes.clone();
            for _ in 0..3 {
                let at = (rng.next() % b.len() as u64) as usize;
                let len = 1 + (rng.next() % 64) as usize;
                for i in at..(at + len).min(b.len()) {
                    b[i] = rng.next() as u8;
                }
            }
            std::fs::write(&target, &b).unwrap();
            decode_all(&target);
        }
    }
}

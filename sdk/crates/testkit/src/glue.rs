//! Building blocks for a baseline's own in-process tests ("plugin glue": events → the
//! host's frames files → `Baseline::run` → `parse_results`), so each plugin does not carry
//! its own copy of the traverse generator, the frames writer and the run context.
//!
//! The traverses are places of [`WINDOW_US`] each on a [`SENSOR`]-sized sensor; a place's
//! appearance is a per-pixel event rate, so two traverses drawn from the same rates with
//! different noise show the same places.

use std::path::Path;

use eventlab_core::{EventChunk, MemorySource, SensorSize, TimeUnit};
use eventlab_events::{write_standard, EventFileMeta};
use eventlab_frames::{build_frames_file, FrameParams};
use eventlab_plugin_api::types::{RunContext, TimeUnitName, TraverseInput};
use rand::Rng;

/// The sensor of the glue traverses.
pub const SENSOR: SensorSize = SensorSize::new(64, 48);
/// One place per window of this many microseconds.
pub const WINDOW_US: i64 = 100_000;

/// Per-pixel event rates of `places` places: 8x8-pixel blocks of random brightness.
pub fn block_rates(rng: &mut impl Rng, places: usize) -> Vec<Vec<f32>> {
    let (w, blocks_x) = (SENSOR.width as usize, SENSOR.width as usize / 8);
    let n_blocks = blocks_x * (SENSOR.height as usize / 8);
    (0..places)
        .map(|_| {
            let blocks: Vec<f32> = (0..n_blocks).map(|_| rng.gen_range(0.0f32..3.0)).collect();
            (0..SENSOR.pixels())
                .map(|k| blocks[(k / w / 8) * blocks_x + (k % w) / 8])
                .collect()
        })
        .collect()
}

/// A traverse that visits the places of `rates` in order, one per window, each pixel
/// firing about its rate (±1 of noise) at random times within the window; the first
/// window also holds an event at t = 0 so every traverse starts at 0.
pub fn place_events(rates: &[Vec<f32>], rng: &mut impl Rng) -> EventChunk {
    let w = SENSOR.width as usize;
    let mut ev = EventChunk::default();
    for (i, r) in rates.iter().enumerate() {
        let mut window: Vec<(i64, u16, u16, u8)> = Vec::new();
        for (k, &rate) in r.iter().enumerate() {
            let n = (rate + rng.gen_range(-1.0f32..1.0)).round().max(0.0) as usize;
            for _ in 0..n {
                let t = i as i64 * WINDOW_US + rng.gen_range(0..WINDOW_US);
                window.push((t, (k % w) as u16, (k / w) as u16, rng.gen_range(0..2)));
            }
        }
        if i == 0 {
            window.push((0, 0, 0, 1));
        }
        window.sort_unstable();
        for (t, x, y, p) in window {
            ev.push(t, x, y, p);
        }
    }
    ev
}

/// The frame parameters of the glue traverses: one frame per place window.
pub fn frame_params() -> FrameParams {
    FrameParams::time_window(WINDOW_US as f64 / 1000.0)
}

/// Writes `ev`'s frames file at `dest` as the host does.
pub fn write_frames(ev: &EventChunk, dest: &Path) -> Result<(), String> {
    build_frames_file(
        &mut || Ok(MemorySource::new(ev.clone(), TimeUnit::Us, Some(SENSOR))),
        &frame_params(),
        "glue-source",
        "glue-key",
        dest,
    )
    .map(|_| ())
    .map_err(|e| format!("{}: {e}", dest.display()))
}

/// Writes `ev` as a standard event file at `dest`.
pub fn write_events(ev: &EventChunk, dest: &Path) -> Result<(), String> {
    let meta = EventFileMeta {
        time_unit: TimeUnit::Us,
        sensor: SENSOR,
        camera: String::new(),
        source_file: String::new(),
        source_sha256: String::new(),
    };
    let mut src = MemorySource::new(ev.clone(), TimeUnit::Us, Some(SENSOR));
    write_standard(&mut src, dest, &meta)
        .map(|_| ())
        .map_err(|e| format!("{}: {e}", dest.display()))
}

/// Writes a reference and a query traverse over the places `rates` into `dir` under the
/// names [`run_context`] reads (`ref_frames.h5`, `qry_frames.h5`, and with `events` also
/// `ref_events.h5`, `qry_events.h5`), each traverse its own draw of [`place_events`].
pub fn write_traverses(
    dir: &Path,
    rates: &[Vec<f32>],
    rng: &mut impl Rng,
    events: bool,
) -> Result<(), String> {
    for name in ["ref", "qry"] {
        let ev = place_events(rates, rng);
        write_frames(&ev, &dir.join(format!("{name}_frames.h5")))?;
        if events {
            write_events(&ev, &dir.join(format!("{name}_events.h5")))?;
        }
    }
    Ok(())
}

/// A run context over `<dir>/{ref,qry}_{events,frames}.h5` with outputs in
/// `<dir>/out<seed>` (created), so runs with different seeds never share an output folder.
pub fn run_context(dir: &Path, seed: u64) -> Result<RunContext, String> {
    let traverse = |name: &str| TraverseInput {
        sequence: name.into(),
        events_path: dir.join(format!("{name}_events.h5")),
        frames_path: dir.join(format!("{name}_frames.h5")),
        time_unit: TimeUnitName::Us,
        sensor: [SENSOR.width, SENSOR.height],
    };
    let output_dir = dir.join(format!("out{seed}"));
    std::fs::create_dir_all(&output_dir)
        .map_err(|e| format!("cannot create {}: {e}", output_dir.display()))?;
    Ok(RunContext {
        run_key: "glue".into(),
        dataset: "glue".into(),
        reference: traverse("ref"),
        query: traverse("qry"),
        frame_params: serde_json::to_value(frame_params()).map_err(|e| e.to_string())?,
        work_dir: dir.join("work"),
        output_dir,
        cache_dir: dir.join("cache"),
        seed,
        threads: 1,
        extra: Default::default(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn traverses_visit_one_place_per_window_and_frames_match() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let rates = block_rates(&mut rng, 4);
        assert_eq!(rates.len(), 4);
        assert!(rates.iter().all(|r| r.len() == SENSOR.pixels()));
        // Pixels of one 8x8 block share a rate.
        assert_eq!(rates[0][0], rates[0][7 + 7 * SENSOR.width as usize]);
        let ev = place_events(&rates, &mut rng);
        assert_eq!(ev.t[0], 0);
        assert!(ev.t.windows(2).all(|w| w[0] <= w[1]));
        assert!(*ev.t.last().unwrap() < 4 * WINDOW_US);
        let dir = tempfile::tempdir().unwrap();
        write_frames(&ev, &dir.path().join("ref_frames.h5")).unwrap();
        let f = eventlab_frames::FramesFile::open(&dir.path().join("ref_frames.h5")).unwrap();
        // `(t_last - 0) // window` frames: the partial last window is dropped.
        let expected = (*ev.t.last().unwrap() / WINDOW_US) as usize;
        assert!(expected == 3, "the last event lies in window {expected}");
        assert_eq!(f.places().len(), expected);
        let ctx = run_context(dir.path(), 7).unwrap();
        assert!(ctx.output_dir.ends_with("out7") && ctx.output_dir.is_dir());
        assert_eq!(ctx.reference.frames_path, dir.path().join("ref_frames.h5"));
    }
}

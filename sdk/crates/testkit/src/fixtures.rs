//! Small deterministic inputs for the suites: two traverses over the same "places".

use std::path::{Path, PathBuf};

use eventlab_core::{EventChunk, MemorySource, SensorSize, TimeUnit};
use eventlab_frames::{build_frames_file, FrameParams, FramesError};

/// Sensor of the fixture traverses.
pub const SENSOR: SensorSize = SensorSize::new(48, 36);
/// Places per traverse.
pub const PLACES: usize = 12;
/// Window per place, microseconds.
const WINDOW_US: i64 = 100_000;

fn lcg(state: &mut u64) -> u64 {
    *state = state
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    *state >> 33
}

/// Events of one traverse: each place lights a place-specific blob pattern; `noise_seed`
/// changes the noise between traverses.
pub fn traverse(noise_seed: u64) -> EventChunk {
    let mut c = EventChunk::default();
    let mut noise = noise_seed.wrapping_add(17);
    for place in 0..PLACES as u64 {
        let mut pattern = place.wrapping_mul(2654435761).wrapping_add(99);
        let centres: Vec<(u16, u16)> = (0..4)
            .map(|_| {
                (
                    (lcg(&mut pattern) % SENSOR.width as u64) as u16,
                    (lcg(&mut pattern) % SENSOR.height as u64) as u16,
                )
            })
            .collect();
        let t0 = place as i64 * WINDOW_US;
        for k in 0..600i64 {
            let (cx, cy) = centres[(k % 4) as usize];
            let dx = (lcg(&mut noise) % 5) as i32 - 2;
            let dy = (lcg(&mut noise) % 5) as i32 - 2;
            let x = (cx as i32 + dx).clamp(0, SENSOR.width as i32 - 1) as u16;
            let y = (cy as i32 + dy).clamp(0, SENSOR.height as i32 - 1) as u16;
            c.push(t0 + k * WINDOW_US / 600, x, y, (lcg(&mut noise) & 1) as u8);
        }
    }
    c
}

/// Writes a frames file for a fixture traverse into `dir`.
pub fn frames_file(
    dir: &Path,
    name: &str,
    noise_seed: u64,
    params: &FrameParams,
) -> Result<PathBuf, String> {
    let events = traverse(noise_seed);
    let dest = dir.join(format!("{name}.frames.h5"));
    let mut open = || -> Result<MemorySource, FramesError> {
        Ok(MemorySource::new(
            events.clone(),
            TimeUnit::Us,
            Some(SENSOR),
        ))
    };
    build_frames_file(
        &mut open,
        params,
        &format!("fixture-{noise_seed}"),
        name,
        &dest,
    )
    .map(|(p, _)| p)
    .map_err(|e| format!("cannot build the fixture frames: {e}"))
}

/// Writes a standard events file for a fixture traverse into `dir`.
pub fn events_file(dir: &Path, name: &str, noise_seed: u64) -> Result<PathBuf, String> {
    let dest = dir.join(format!("{name}.events.h5"));
    let meta = eventlab_events::EventFileMeta {
        time_unit: TimeUnit::Us,
        sensor: SENSOR,
        camera: "fixture".into(),
        source_file: "generated".into(),
        source_sha256: String::new(),
    };
    let mut w = eventlab_events::StandardWriter::create(&dest, &meta).map_err(|e| e.to_string())?;
    w.append(&traverse(noise_seed)).map_err(|e| e.to_string())?;
    w.finish().map_err(|e| e.to_string())?;
    Ok(dest)
}

/// The frame parameters the suite uses: 100 ms windows, polarity summed.
pub fn params() -> FrameParams {
    let mut p = FrameParams::time_window(100.0);
    p.polarity = eventlab_frames::PolarityMode::Summed;
    p
}

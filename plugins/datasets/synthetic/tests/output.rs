//! Generation to disk: the standard event file and track read back exactly, determinism,
//! and the cache (reuse on equal parameters, regeneration on any change or damage).

mod common;

use eventlab_core::{EventChunk, EventSource};
use eventlab_dataset_synthetic::{generate, Simulator, TraverseParams};
use eventlab_events::EventReader;
use eventlab_groundtruth::{read_track_csv, TrackPositions};

/// A short traverse so these tests take well under a second of simulation each.
fn short(name: &str) -> TraverseParams {
    common::preset(name, Some(60.0))
}

fn simulate_all(p: &TraverseParams, max: usize) -> EventChunk {
    let mut sim = Simulator::new(p);
    let mut all = EventChunk::default();
    let mut chunk = EventChunk::default();
    while sim.next_chunk(&mut chunk, max).unwrap() {
        assert!(chunk.len() <= max && !chunk.is_empty());
        all.extend_from(&chunk);
    }
    all
}

fn read_all(path: &std::path::Path) -> EventChunk {
    let mut r = EventReader::open(path).unwrap();
    let mut all = EventChunk::default();
    let mut chunk = EventChunk::default();
    while r.next_chunk(&mut chunk, 1 << 16).unwrap() {
        all.extend_from(&chunk);
    }
    all
}

#[test]
fn same_seed_gives_the_same_events_bit_for_bit_and_other_seeds_differ() {
    let p = short("day");
    let a = simulate_all(&p, 1 << 20);
    // Chunk size does not change the stream.
    let b = simulate_all(&p, 777);
    assert!(a.len() > 10_000, "only {} events", a.len());
    assert_eq!(a, b);
    let mut other_noise = p.clone();
    other_noise.noise_seed += 1;
    let c = simulate_all(&other_noise, 1 << 20);
    assert_ne!(a, c);
    let mut other_world = p.clone();
    other_world.seed += 1;
    let d = simulate_all(&other_world, 1 << 20);
    assert_ne!(a, d);
    // Thread count does not change the stream either.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let e = pool.install(|| simulate_all(&p, 1 << 20));
    assert_eq!(a, e);
}

#[test]
fn events_are_sorted_inside_the_sensor_and_mix_signal_noise_and_hot_pixels() {
    let p = short("night");
    let mut sim = Simulator::new(&p);
    let mut chunk = EventChunk::default();
    let mut last = i64::MIN;
    let mut n = 0u64;
    while sim.next_chunk(&mut chunk, 1 << 16).unwrap() {
        for i in 0..chunk.len() {
            assert!(chunk.t[i] >= last);
            last = chunk.t[i];
            assert!(chunk.x[i] < p.camera.width && chunk.y[i] < p.camera.height && chunk.p[i] <= 1);
        }
        n += chunk.len() as u64;
    }
    let c = sim.counts();
    assert_eq!(c.total(), n);
    assert_eq!(c.on + c.off, n);
    assert!(c.signal > 0 && c.background > 0 && c.hot_pixel > 0, "{c:?}");
    // Background activity matches its rate: 0.5 Hz per pixel over the drive.
    let expected = p.sensor.background_rate_hz * 160.0 * 120.0 * sim.drive().duration_us() / 1e6;
    let got = c.background as f64;
    assert!(
        (got - expected).abs() < 5.0 * expected.sqrt(),
        "background {got} vs {expected}"
    );
    assert!(last as f64 <= sim.drive().duration_us());
}

#[test]
fn generated_files_read_back_exactly_and_the_cache_reuses_or_regenerates() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("day");
    let p = short("day");
    let g = generate("day", &p, &out).unwrap();
    assert!(!g.reused);
    let events = read_all(&g.events_path);
    assert_eq!(events, simulate_all(&p, 1 << 20));
    assert_eq!(events.len() as u64, g.metadata.n_events);
    assert_eq!(g.metadata.counts.total(), g.metadata.n_events);
    assert_eq!(g.metadata.seed, p.seed);
    assert_eq!(g.metadata.params, p);

    // The track reads with eventlab-groundtruth and covers every event.
    let track = read_track_csv(&g.track_path).unwrap();
    assert_eq!(track.t.len(), g.metadata.track_samples);
    assert_eq!(track.t[0], 0);
    assert!(*track.t.last().unwrap() >= *events.t.last().unwrap());
    let TrackPositions::Metric { x, y, z, .. } = &track.pos else {
        panic!("not a metric track")
    };
    let walked: f64 = (1..x.len())
        .map(|i| ((x[i] - x[i - 1]).powi(2) + (y[i] - y[i - 1]).powi(2)).sqrt())
        .sum();
    assert!((walked - 60.0).abs() < 1.0, "track walks {walked} m");
    assert!(z.iter().all(|&v| v == p.camera.mount_height_m));

    // Same parameters: reused, nothing rewritten.
    let modified = std::fs::metadata(&g.events_path)
        .unwrap()
        .modified()
        .unwrap();
    let again = generate("day", &p, &out).unwrap();
    assert!(again.reused);
    assert_eq!(again.metadata, g.metadata);
    assert_eq!(
        std::fs::metadata(&g.events_path)
            .unwrap()
            .modified()
            .unwrap(),
        modified
    );

    // Any parameter change regenerates.
    let mut q = p.clone();
    q.sensor.refractory_us += 1;
    let changed = generate("day", &q, &out).unwrap();
    assert!(!changed.reused);
    assert_ne!(changed.metadata.cache_key, g.metadata.cache_key);

    // A damaged events file is regenerated, not served.
    std::fs::write(&changed.events_path, b"not hdf5").unwrap();
    let repaired = generate("day", &q, &out).unwrap();
    assert!(!repaired.reused);
    assert_eq!(
        repaired.metadata.events_sha256,
        changed.metadata.events_sha256
    );
    // No temporary files are left behind.
    let names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let mut sorted = names.clone();
    sorted.sort();
    assert_eq!(
        sorted,
        ["events.h5", "metadata.json", "track.csv"],
        "{names:?}"
    );
}

#[test]
fn invalid_parameters_are_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let mut p = short("day");
    p.motion.speed_mps = 0.0;
    let e = generate("day", &p, &dir.path().join("x"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("motion.speed_mps"), "{e}");
    assert!(!dir.path().join("x").exists());
}

#[test]
fn night_gives_fewer_noisier_events_and_fast_is_shorter() {
    let counts = |name: &str| {
        let p = common::preset(name, Some(150.0));
        let mut sim = Simulator::new(&p);
        let mut chunk = EventChunk::default();
        while sim.next_chunk(&mut chunk, 1 << 18).unwrap() {}
        (sim.counts(), sim.drive().duration_us())
    };
    let (day, day_us) = counts("day");
    let (night, _) = counts("night");
    let (fast, fast_us) = counts("fast");
    assert!(night.total() < day.total(), "{night:?} vs {day:?}");
    assert!(night.signal * 2 < day.signal, "{night:?} vs {day:?}");
    assert!(
        night.background > 3 * day.background,
        "{night:?} vs {day:?}"
    );
    let noise_share =
        |c: &eventlab_dataset_synthetic::EventCounts| c.background as f64 / c.total() as f64;
    assert!(noise_share(&night) > 4.0 * noise_share(&day));
    // Same route, faster: shorter in time, about as many signal events (they follow the
    // distance travelled, not the time).
    assert!(fast_us < 0.75 * day_us);
    let ratio = fast.signal as f64 / day.signal as f64;
    assert!(
        (0.8..1.25).contains(&ratio),
        "fast/day signal events {ratio}"
    );
}

//! The event camera: pixels that fire when their log intensity moves by a threshold.
//!
//! Model (in the spirit of ESIM/v2e, kept cheap):
//! - each pixel remembers the log intensity at its last event; between two rendered frames
//!   its log intensity is taken as linear in time, and every crossing of the memorised level
//!   ± its threshold emits an event at the interpolated crossing time (several per frame
//!   interval if the change is large);
//! - thresholds are per pixel, drawn once per sensor (normal around the mean with the
//!   configured sigma): the fixed pattern is the same camera for every traverse;
//! - after an event a pixel is refractory: crossings within the refractory period move the
//!   memorised level but emit nothing;
//! - background activity: a Poisson process over the whole array (uniform pixel, random
//!   polarity), seeded per traverse;
//! - hot pixels: a few fixed pixels (per sensor) firing as Poisson processes at a high rate
//!   with a fixed polarity.
//!
//! The simulator is an [`EventSource`]: it renders frames only as the consumer pulls
//! chunks, so a traverse of any length is generated in bounded memory. Rows are rendered
//! and converted in parallel; their events are merged in row order and stably sorted by
//! time, so the output does not depend on the number of threads.

use crate::hash::derive_seed;
use crate::motion::Drive;
use crate::params::TraverseParams;
use crate::render::Renderer;
use crate::route::Route;
use crate::world::World;
use eventlab_core::{EventChunk, EventSource, SensorSize, StreamInfo, TimeUnit};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Rows per parallel work item.
const ROWS_PER_BAND: usize = 8;

#[derive(Debug, Clone, Copy)]
struct Pixel {
    /// Log intensity at the previous frame.
    prev: f32,
    /// Memorised log intensity (level at the last event).
    level: f32,
    c_on: f32,
    c_off: f32,
    /// Time of the last emitted event, µs.
    last_t: i64,
}

impl Pixel {
    /// Moves the pixel from its previous log intensity to `now` over the interval
    /// [`t0`, `t0 + dt`) µs, calling `emit(t, polarity)` for every threshold crossing that
    /// falls outside the refractory period. Crossings are timed by linear interpolation of
    /// the log intensity; each moves the memorised level by one threshold, emitted or not.
    #[inline]
    fn advance(
        &mut self,
        now: f32,
        t0: f64,
        dt: f64,
        refractory_us: i64,
        mut emit: impl FnMut(i64, u8),
    ) {
        let prev = self.prev;
        self.prev = now;
        let change = now - prev;
        if change == 0.0 {
            return;
        }
        loop {
            let (cross, p) = if now - self.level >= self.c_on {
                (self.level + self.c_on, 1)
            } else if self.level - now >= self.c_off {
                (self.level - self.c_off, 0)
            } else {
                return;
            };
            self.level = cross;
            let frac = f64::from(((cross - prev) / change).clamp(0.0, 1.0));
            let t = (t0 + frac * dt).floor() as i64;
            if t - self.last_t >= refractory_us {
                self.last_t = t;
                emit(t, p);
            }
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct HotPixel {
    x: u16,
    y: u16,
    p: u8,
    rate_hz: f64,
    next_us: f64,
}

#[derive(Debug, Clone, Copy)]
struct Ev {
    t: i64,
    x: u16,
    y: u16,
    p: u8,
}

/// Events emitted so far, by origin.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct EventCounts {
    /// From intensity changes.
    pub signal: u64,
    /// Background activity.
    pub background: u64,
    /// From hot pixels.
    pub hot_pixel: u64,
    /// ON events (all origins).
    pub on: u64,
    /// OFF events (all origins).
    pub off: u64,
}

impl EventCounts {
    /// All events.
    pub fn total(&self) -> u64 {
        self.signal + self.background + self.hot_pixel
    }
}

/// One traverse's event stream, generated on demand.
pub struct Simulator {
    drive: Drive,
    renderer: Renderer,
    width: usize,
    pixels: Vec<Pixel>,
    /// Scratch: the new frame's log intensities.
    band_log: Vec<f32>,
    band_events: Vec<Vec<Ev>>,
    frame_events: Vec<Ev>,
    hot: Vec<HotPixel>,
    rng: ChaCha8Rng,
    background_rate_hz: f64,
    next_background_us: f64,
    refractory_us: i64,
    next_frame: usize,
    pending: EventChunk,
    counts: EventCounts,
    info: StreamInfo,
}

/// A standard normal draw (Box–Muller), so no distribution crate is needed.
fn normal(rng: &mut impl Rng) -> f64 {
    let u1: f64 = 1.0 - rng.gen::<f64>();
    let u2: f64 = rng.gen::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// An exponential waiting time, microseconds, for a process of `rate_hz`.
fn wait_us(rng: &mut impl Rng, rate_hz: f64) -> f64 {
    if rate_hz <= 0.0 {
        return f64::INFINITY;
    }
    -(1.0 - rng.gen::<f64>()).ln() / rate_hz * 1e6
}

impl Simulator {
    /// Prepares the traverse `params` (scene, route and drive are built here; no frame is
    /// rendered until events are pulled).
    pub fn new(params: &TraverseParams) -> Self {
        let route = Route::generate(params.seed, params.route_length_m);
        let mut world = World::generate(params.seed, &route);
        world.add_parked_cars(
            params.noise_seed,
            &route,
            params.scene_changes.parked_cars_per_km,
        );
        let drive = Drive::plan(params, route);
        let renderer = Renderer::new(world, &params.camera, &params.lighting, &params.sensor);
        let (w, h) = (
            usize::from(params.camera.width),
            usize::from(params.camera.height),
        );
        let s = &params.sensor;

        // The sensor's fixed pattern: the same for every traverse of this seed.
        let mut fixed = ChaCha8Rng::seed_from_u64(derive_seed(params.seed, "sensor-thresholds"));
        let pixels = (0..w * h)
            .map(|_| {
                let z_on = normal(&mut fixed);
                let z_off = normal(&mut fixed);
                Pixel {
                    prev: 0.0,
                    level: 0.0,
                    c_on: (s.contrast_on + s.contrast_sigma * z_on).max(0.01) as f32,
                    c_off: (s.contrast_off + s.contrast_sigma * z_off).max(0.01) as f32,
                    last_t: i64::MIN / 2,
                }
            })
            .collect();
        let mut hot_rng = ChaCha8Rng::seed_from_u64(derive_seed(params.seed, "sensor-hot-pixels"));
        let n_hot = (s.hot_pixel_fraction * (w * h) as f64).round() as usize;
        let mut chosen = std::collections::BTreeSet::new();
        while chosen.len() < n_hot.min(w * h) {
            chosen.insert(hot_rng.gen_range(0..w * h));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(derive_seed(params.noise_seed, "noise"));
        let hot = chosen
            .into_iter()
            .map(|i| {
                let rate_hz = s.hot_pixel_rate_hz * hot_rng.gen_range(0.5..1.5);
                HotPixel {
                    x: (i % w) as u16,
                    y: (i / w) as u16,
                    p: hot_rng.gen_range(0..2u8),
                    rate_hz,
                    next_us: wait_us(&mut rng, rate_hz),
                }
            })
            .collect();
        let background_rate_hz = s.background_rate_hz * (w * h) as f64;
        let next_background_us = wait_us(&mut rng, background_rate_hz);
        let bands = h.div_ceil(ROWS_PER_BAND);
        let info = StreamInfo {
            time_unit: TimeUnit::Us,
            sensor: Some(SensorSize::new(params.camera.width, params.camera.height)),
            n_events: None,
            t_range: None,
        };
        Self {
            drive,
            renderer,
            width: w,
            band_log: vec![0.0; w * h],
            pixels,
            band_events: vec![Vec::new(); bands],
            frame_events: Vec::new(),
            hot,
            rng,
            background_rate_hz,
            next_background_us,
            refractory_us: i64::from(s.refractory_us),
            next_frame: 0,
            pending: EventChunk::default(),
            counts: EventCounts::default(),
            info,
        }
    }

    /// The planned drive (positions over time: the ground truth).
    pub fn drive(&self) -> &Drive {
        &self.drive
    }

    /// Events emitted so far, by origin.
    pub fn counts(&self) -> EventCounts {
        self.counts
    }

    /// Whether every frame has been rendered and every event handed out.
    pub fn is_done(&self) -> bool {
        self.next_frame >= self.drive.frames() && self.pending.is_empty()
    }

    /// Renders the next frame and appends its interval's events to `pending`.
    fn step(&mut self) {
        let k = self.next_frame;
        self.next_frame += 1;
        self.renderer.prepare(&self.drive.frame_pose(k));
        let w = self.width;
        let renderer = &self.renderer;
        if k == 0 {
            self.pixels
                .par_chunks_mut(w * ROWS_PER_BAND)
                .zip(self.band_log.par_chunks_mut(w * ROWS_PER_BAND))
                .enumerate()
                .for_each(|(b, (band, log))| {
                    let log = &mut log[..band.len()];
                    renderer.render_rows(b * ROWS_PER_BAND, log);
                    for (px, &v) in band.iter_mut().zip(log.iter()) {
                        px.prev = v;
                        px.level = v;
                    }
                });
            return;
        }
        let t0 = self.drive.frame_time_us(k - 1);
        let t1 = self.drive.frame_time_us(k);
        let dt = t1 - t0;
        let refractory = self.refractory_us;
        self.pixels
            .par_chunks_mut(w * ROWS_PER_BAND)
            .zip(self.band_log.par_chunks_mut(w * ROWS_PER_BAND))
            .zip(self.band_events.par_iter_mut())
            .enumerate()
            .for_each(|(b, ((band, log), out))| {
                out.clear();
                let log = &mut log[..band.len()];
                renderer.render_rows(b * ROWS_PER_BAND, log);
                for (i, (px, &now)) in band.iter_mut().zip(log.iter()).enumerate() {
                    let (row, col) = (b * ROWS_PER_BAND + i / w, i % w);
                    px.advance(now, t0, dt, refractory, |t, p| {
                        out.push(Ev {
                            t,
                            x: col as u16,
                            y: row as u16,
                            p,
                        })
                    });
                }
            });
        self.frame_events.clear();
        for band in &self.band_events {
            self.frame_events.extend_from_slice(band);
        }
        let signal = self.frame_events.len() as u64;
        // Background activity over the whole array.
        let (w16, h16) = (w as u16, (self.pixels.len() / w) as u16);
        while self.next_background_us < t1 {
            let t = self.next_background_us.floor() as i64;
            let x = self.rng.gen_range(0..w16);
            let y = self.rng.gen_range(0..h16);
            let p = self.rng.gen_range(0..2u8);
            self.frame_events.push(Ev { t, x, y, p });
            self.counts.background += 1;
            self.next_background_us += wait_us(&mut self.rng, self.background_rate_hz);
        }
        for hp in &mut self.hot {
            while hp.next_us < t1 {
                self.frame_events.push(Ev {
                    t: hp.next_us.floor() as i64,
                    x: hp.x,
                    y: hp.y,
                    p: hp.p,
                });
                self.counts.hot_pixel += 1;
                hp.next_us += wait_us(&mut self.rng, hp.rate_hz);
            }
        }
        self.counts.signal += signal;
        self.frame_events.sort_by_key(|e| e.t);
        for e in &self.frame_events {
            self.pending.push(e.t, e.x, e.y, e.p);
            if e.p == 1 {
                self.counts.on += 1;
            } else {
                self.counts.off += 1;
            }
        }
    }
}

impl EventSource for Simulator {
    type Error = std::convert::Infallible;

    fn info(&self) -> &StreamInfo {
        &self.info
    }

    fn next_chunk(&mut self, out: &mut EventChunk, max: usize) -> Result<bool, Self::Error> {
        out.clear();
        let max = max.max(1);
        while self.pending.len() < max && self.next_frame < self.drive.frames() {
            self.step();
        }
        if self.pending.is_empty() {
            return Ok(false);
        }
        let n = max.min(self.pending.len());
        out.t.extend(self.pending.t.drain(..n));
        out.x.extend(self.pending.x.drain(..n));
        out.y.extend(self.pending.y.drain(..n));
        out.p.extend(self.pending.p.drain(..n));
        Ok(true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pixel(level: f32, c_on: f32, c_off: f32) -> Pixel {
        Pixel {
            prev: level,
            level,
            c_on,
            c_off,
            last_t: i64::MIN / 2,
        }
    }

    fn run(px: &mut Pixel, now: f32, t0: f64, dt: f64, refractory: i64) -> Vec<(i64, u8)> {
        let mut out = Vec::new();
        px.advance(now, t0, dt, refractory, |t, p| out.push((t, p)));
        out
    }

    #[test]
    fn a_ramp_crosses_the_threshold_at_interpolated_times() {
        // Log intensity rises by 1.0 over 1000 µs with a 0.25 threshold: crossings at
        // 0.25, 0.5, 0.75 and 1.0 of the interval.
        let mut px = pixel(0.0, 0.25, 0.25);
        assert_eq!(
            run(&mut px, 1.0, 5000.0, 1000.0, 0),
            [(5250, 1), (5500, 1), (5750, 1), (6000, 1)]
        );
        assert!((px.level - 1.0).abs() < 1e-6);
        // Falling back by 0.5 with an OFF threshold of 0.25: two OFF events, at half and at
        // the end of the interval.
        assert_eq!(run(&mut px, 0.5, 6000.0, 800.0, 0), [(6400, 0), (6800, 0)]);
        // Timestamps are truncated to whole microseconds.
        let mut odd = pixel(0.0, 0.25, 0.25);
        assert_eq!(
            run(&mut odd, 0.75, 0.0, 1000.0, 0),
            [(333, 1), (666, 1), (1000, 1)]
        );
        // A change below threshold emits nothing and keeps the memorised level.
        let level = px.level;
        assert!(run(&mut px, 0.55, 6800.0, 100.0, 0).is_empty());
        assert_eq!(px.level, level);
    }

    #[test]
    fn crossings_within_the_refractory_period_are_dropped_but_move_the_level() {
        let mut px = pixel(0.0, 0.25, 0.25);
        // Crossings at 250, 500, 750, 1000 µs; refractory 400 µs keeps 250 and 750.
        assert_eq!(run(&mut px, 1.0, 0.0, 1000.0, 400), [(250, 1), (750, 1)]);
        assert!((px.level - 1.0).abs() < 1e-6);
        // The next crossing is far enough from 750.
        assert_eq!(run(&mut px, 1.25, 1000.0, 1000.0, 400), [(2000, 1)]);
    }
}

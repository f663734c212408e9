//! The drive: where the camera is at each rendered frame, and when.
//!
//! Frames are spaced evenly in distance (not time), so image motion between two frames is
//! bounded by the step whatever the speed; the time between frames follows from the speed
//! profile. Speed varies smoothly along the route and drops in bends; the lateral position
//! wanders a little around the lane offset; the camera shakes slightly in yaw and pitch.
//! Each of these is a seeded smooth signal, so `day` and `day2` differ as two real drives
//! do, while the scene they see is the same.

use crate::hash::{derive_seed, SmoothNoise};
use crate::params::TraverseParams;
use crate::route::Route;

/// The camera at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraPose {
    /// Arc length along the route, metres.
    pub s: f64,
    /// Optical centre, metres (local frame).
    pub x: f64,
    /// Optical centre, metres (local frame).
    pub y: f64,
    /// Viewing direction (world angle of the optical axis), radians.
    pub yaw: f64,
    /// Pitch, radians (positive = up).
    pub pitch: f64,
}

/// The planned drive of one traverse.
#[derive(Debug, Clone)]
pub struct Drive {
    route: Route,
    frame_s: Vec<f64>,
    frame_t_us: Vec<f64>,
    lane_offset_m: f64,
    lane_wander_m: f64,
    shake_rad: f64,
    yaw_offset: f64,
    wander: SmoothNoise,
    shake_yaw: SmoothNoise,
    shake_pitch: SmoothNoise,
}

impl Drive {
    /// Plans the drive of `params` along `route`.
    pub fn plan(params: &TraverseParams, route: Route) -> Self {
        let m = &params.motion;
        let seed = m.profile_seed;
        let speed = SmoothNoise::new(
            derive_seed(seed, "speed"),
            &[370.0, 210.0, 90.0],
            &[1.0, 0.8, 0.5],
        );
        let n = (route.length_m() / params.render_step_m).ceil().max(1.0) as usize;
        let ds = route.length_m() / n as f64;
        let mut frame_s = Vec::with_capacity(n + 1);
        let mut frame_t_us = Vec::with_capacity(n + 1);
        let mut t = 0.0;
        for k in 0..=n {
            let s = k as f64 * ds;
            if k > 0 {
                let mid = s - 0.5 * ds;
                let v = m.speed_mps * (1.0 + m.speed_variation * speed.at(mid))
                    / (1.0 + m.bend_slowdown_m * route.curvature(mid).abs());
                t += ds / v * 1e6;
            }
            frame_s.push(s);
            frame_t_us.push(t);
        }
        Self {
            route,
            frame_s,
            frame_t_us,
            lane_offset_m: m.lane_offset_m,
            lane_wander_m: m.lane_wander_m,
            shake_rad: m.shake_deg.to_radians(),
            yaw_offset: params.camera.yaw_deg.to_radians(),
            wander: SmoothNoise::new(derive_seed(seed, "wander"), &[140.0, 60.0], &[1.0, 0.6]),
            shake_yaw: SmoothNoise::new(
                derive_seed(seed, "yaw"),
                &[8.9, 5.3, 3.1],
                &[1.0, 0.7, 0.4],
            ),
            shake_pitch: SmoothNoise::new(
                derive_seed(seed, "pitch"),
                &[7.7, 4.1, 2.3],
                &[1.0, 0.7, 0.4],
            ),
        }
    }

    /// The route driven.
    pub fn route(&self) -> &Route {
        &self.route
    }

    /// Number of rendered frames (the first one only initialises the pixels).
    pub fn frames(&self) -> usize {
        self.frame_s.len()
    }

    /// Time of frame `k`, microseconds (fractional).
    pub fn frame_time_us(&self, k: usize) -> f64 {
        self.frame_t_us[k]
    }

    /// Duration of the drive, microseconds.
    pub fn duration_us(&self) -> f64 {
        self.frame_t_us.last().copied().unwrap_or(0.0)
    }

    /// The camera at frame `k`.
    pub fn frame_pose(&self, k: usize) -> CameraPose {
        self.pose_at_s(self.frame_s[k])
    }

    /// The camera at arc length `s`.
    pub fn pose_at_s(&self, s: f64) -> CameraPose {
        let p = self.route.pose(s);
        let lateral = self.lane_offset_m + self.lane_wander_m * self.wander.at(s);
        let r = p.right();
        CameraPose {
            s,
            x: p.x - lateral * r[0],
            y: p.y - lateral * r[1],
            yaw: p.heading + self.yaw_offset + self.shake_rad * self.shake_yaw.at(s),
            pitch: self.shake_rad * self.shake_pitch.at(s),
        }
    }

    /// The camera at time `t_us` (clamped to the drive), interpolated between frames.
    pub fn pose_at_time(&self, t_us: f64) -> CameraPose {
        let k = self.frame_t_us.partition_point(|&t| t <= t_us);
        if k == 0 {
            return self.frame_pose(0);
        }
        if k >= self.frame_t_us.len() {
            return self.frame_pose(self.frame_t_us.len() - 1);
        }
        let (t0, t1) = (self.frame_t_us[k - 1], self.frame_t_us[k]);
        let w = (t_us - t0) / (t1 - t0);
        self.pose_at_s(self.frame_s[k - 1] + w * (self.frame_s[k] - self.frame_s[k - 1]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::SyntheticConfig;

    #[test]
    fn speed_sets_duration_and_frames_are_evenly_spaced() {
        let cfg = SyntheticConfig::embedded().unwrap();
        let plan = |name: &str| {
            let p = cfg.traverse(name).unwrap();
            Drive::plan(&p, Route::generate(p.seed, p.route_length_m))
        };
        let (day, fast, slow) = (plan("day"), plan("fast"), plan("slow"));
        let secs = |d: &Drive| d.duration_us() / 1e6;
        // 1000 m at 15 m/s nominal, slower in bends.
        assert!(
            secs(&day) > 1000.0 / 15.0 / 1.3 && secs(&day) < 1000.0 / 15.0 * 1.5,
            "{}",
            secs(&day)
        );
        assert!(secs(&fast) < secs(&day) && secs(&day) < secs(&slow));
        assert_eq!(day.frames(), 6_668);
        // Poses along time are continuous and end where the route ends.
        let end = day.pose_at_time(day.duration_us() + 1.0);
        assert!((end.s - 1000.0).abs() < 1e-9);
        let a = day.pose_at_time(10e6);
        let b = day.pose_at_time(10e6 + 1000.0);
        let step = ((a.x - b.x).powi(2) + (a.y - b.y).powi(2)).sqrt();
        assert!(step > 0.005 && step < 0.03, "{step} m in 1 ms");
    }
}

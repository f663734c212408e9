//! The road: an open, winding route of known length in a local metric frame.
//!
//! The heading is a smooth seeded signal kept within ±75° of the route's mean direction,
//! so the road makes real bends (left and right, at radii of tens of metres) but always
//! progresses along x: it never crosses itself, and no two stretches of it look at the
//! same buildings. Every traverse drives the same route, which is what makes the places
//! of one traverse findable in another.

use crate::hash::{derive_seed, SmoothNoise};

/// Spacing of the stored polyline, metres.
const STEP_M: f64 = 0.25;
/// Largest heading deviation from the mean direction, radians (75°).
const MAX_HEADING_RAD: f64 = 1.309;

/// A pose on the route: position (metres) and heading (radians, counter-clockwise from +x).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoutePose {
    /// East, metres.
    pub x: f64,
    /// North, metres.
    pub y: f64,
    /// Direction of travel, radians.
    pub heading: f64,
}

impl RoutePose {
    /// The unit vector to the right of the direction of travel.
    pub fn right(&self) -> [f64; 2] {
        [self.heading.sin(), -self.heading.cos()]
    }
}

/// The route, sampled every 0.25 m of arc length.
#[derive(Debug, Clone)]
pub struct Route {
    xs: Vec<f64>,
    ys: Vec<f64>,
    headings: Vec<f64>,
    length_m: f64,
}

impl Route {
    /// The route of `length_m` metres that `seed` describes.
    pub fn generate(seed: u64, length_m: f64) -> Self {
        let bends = SmoothNoise::new(
            derive_seed(seed, "route-heading"),
            &[420.0, 230.0, 140.0],
            &[1.0, 0.7, 0.45],
        );
        let n = (length_m / STEP_M).ceil() as usize + 1;
        let (mut xs, mut ys, mut headings) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        let (mut x, mut y) = (0.0f64, 0.0f64);
        for i in 0..n {
            let s = i as f64 * STEP_M;
            let h = MAX_HEADING_RAD * bends.at(s);
            xs.push(x);
            ys.push(y);
            headings.push(h);
            // Midpoint rule for the next sample.
            let hm = MAX_HEADING_RAD * bends.at(s + STEP_M / 2.0);
            x += STEP_M * hm.cos();
            y += STEP_M * hm.sin();
        }
        Self {
            xs,
            ys,
            headings,
            length_m,
        }
    }

    /// Length of the route, metres.
    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// The pose at arc length `s` (clamped to the route), linearly interpolated.
    pub fn pose(&self, s: f64) -> RoutePose {
        let last = self.xs.len() - 1;
        let f = (s / STEP_M).clamp(0.0, last as f64);
        let i = (f.floor() as usize).min(last.saturating_sub(1));
        let w = f - i as f64;
        let j = (i + 1).min(last);
        RoutePose {
            x: self.xs[i] + w * (self.xs[j] - self.xs[i]),
            y: self.ys[i] + w * (self.ys[j] - self.ys[i]),
            heading: self.headings[i] + w * (self.headings[j] - self.headings[i]),
        }
    }

    /// The curvature (1/m, positive turning left) at arc length `s`.
    pub fn curvature(&self, s: f64) -> f64 {
        let d = 1.0;
        let a = self.pose((s - d).max(0.0)).heading;
        let b = self.pose((s + d).min(self.length_m)).heading;
        (b - a) / (2.0 * d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn route_has_its_length_and_never_turns_back() {
        let r = Route::generate(5, 1000.0);
        let mut walked = 0.0;
        let mut prev = r.pose(0.0);
        for i in 1..=1000 {
            let p = r.pose(i as f64);
            walked += ((p.x - prev.x).powi(2) + (p.y - prev.y).powi(2)).sqrt();
            assert!(p.x > prev.x, "route turned back at {i} m");
            prev = p;
        }
        assert!((walked - 1000.0).abs() < 1.0, "walked {walked}");
        let max_k = (0..1000)
            .map(|i| r.curvature(i as f64).abs())
            .fold(0.0, f64::max);
        assert!(
            max_k < 1.0 / 20.0,
            "bend radius below 20 m: {}",
            1.0 / max_k
        );
        assert!(max_k > 1.0 / 400.0, "route is almost straight");
    }
}

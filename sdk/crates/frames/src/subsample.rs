//! Place subsampling (`filter_places_sec`).
//!
//! Rule: frames are visited in time order; the first frame is kept, and every later frame is
//! kept if and only if its start tick is at least `gap` ticks after the start of the last
//! *kept* frame. So kept places are never closer than `gap`, and the first place of a
//! traverse never moves.
//!
//! Why not the original's rules: v0.1.0 bucketed mid-times into `floor(t / gap)` bins and
//! kept the first frame of each bin, so two kept frames could be almost adjacent across a
//! bin edge (a frame at 0.99 s and one at 1.00 s both survive a 1 s filter), the result
//! depended on where the clock's zero lies, and it was silently skipped for time-window
//! frames. The latest EventCV wrapper's greedy `i*dt - last_kept ≥ gap` is this rule for
//! time windows; eventlab applies it to the real start ticks so it also works for
//! event-count frames, whose spans are irregular.

/// Streaming keep/drop decision for place subsampling.
#[derive(Debug, Clone)]
pub struct PlaceSubsampler {
    gap_ticks: i64,
    last_kept_start: Option<i64>,
}

impl PlaceSubsampler {
    /// A subsampler keeping places at least `gap_ticks` apart (0 or less keeps every place).
    pub fn new(gap_ticks: i64) -> Self {
        Self {
            gap_ticks,
            last_kept_start: None,
        }
    }

    /// Decides for the next frame (in time order) starting at `t_start`.
    pub fn keep(&mut self, t_start: i64) -> bool {
        let keep = match self.last_kept_start {
            None => true,
            Some(last) => self.gap_ticks <= 0 || t_start.saturating_sub(last) >= self.gap_ticks,
        };
        if keep {
            self.last_kept_start = Some(t_start);
        }
        keep
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_places_at_least_gap_apart() {
        let mut s = PlaceSubsampler::new(100);
        let kept: Vec<i64> = [0, 33, 66, 99, 132, 165, 198, 231, 264]
            .into_iter()
            .filter(|&t| s.keep(t))
            .collect();
        assert_eq!(kept, vec![0, 132, 264]);
        let mut s = PlaceSubsampler::new(0);
        assert!((0..5).all(|t| s.keep(t)));
    }
}

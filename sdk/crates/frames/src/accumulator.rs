//! The open frame's counts, in 16 bits while no count can overflow them.
//!
//! Why: a frame of at most 65,535 events cannot hold a count above 65,535 in any cell, and
//! most frames are that small (a 33 ms window of a 346x260 camera is some 25,000 events).
//! Counting them in `u16` halves the accumulator the counting loop scatters into and the
//! memory cleared after every frame — clearing a 2-channel 346x260 frame of `u32` was 8%
//! of all the CPU time of framing the benchmark's compressed file — and sinks that store
//! 16-bit frames get them without a conversion. When a frame grows past 65,535 events its
//! counts move to `u32` once and it goes on there; the values are the same either way.

use eventlab_core::Place;

use crate::generate::FrameSink;
use crate::FramesError;

/// Counts of one frame: `narrow` until more than 65,535 events were added, `wide` after.
#[derive(Debug)]
pub(crate) struct Accumulator {
    narrow: Vec<u16>,
    /// Allocated on the first frame that needs it.
    wide: Vec<u32>,
    is_wide: bool,
    /// Increments since the frame was opened (hot pixels' included): a bound on every count.
    added: u64,
}

impl Accumulator {
    /// Zeroed counts for frames of `len` cells.
    pub(crate) fn new(len: usize) -> Self {
        Self {
            narrow: vec![0; len],
            wide: Vec::new(),
            is_wide: false,
            added: 0,
        }
    }

    /// Makes room for `more` increments: moves the counts to 32 bits when 16 could overflow.
    fn reserve(&mut self, more: usize) {
        self.added += more as u64;
        if !self.is_wide && self.added > u64::from(u16::MAX) {
            if self.wide.len() != self.narrow.len() {
                self.wide = vec![0; self.narrow.len()];
            }
            for (w, n) in self.wide.iter_mut().zip(self.narrow.iter_mut()) {
                *w = u32::from(std::mem::take(n));
            }
            self.is_wide = true;
        }
    }

    /// Adds one to every cell in `cells` (each below the frame length).
    pub(crate) fn add_cells(&mut self, cells: &[u32]) {
        self.reserve(cells.len());
        if self.is_wide {
            for &c in cells {
                self.wide[c as usize] += 1;
            }
        } else {
            for &c in cells {
                self.narrow[c as usize] += 1;
            }
        }
    }

    /// [`Self::add_cells`] without bounds checks, for cells that
    /// [`kernels::cell_indices`](crate::kernels::cell_indices) accepted (the parallel
    /// workers' loop, about 3% faster on the frame benchmark without the test).
    ///
    /// # Safety
    /// Every cell must be below the frame length given to [`Self::new`].
    pub(crate) unsafe fn add_cells_unchecked(&mut self, cells: &[u32]) {
        debug_assert!(cells.iter().all(|&c| (c as usize) < self.narrow.len()));
        self.reserve(cells.len());
        if self.is_wide {
            for &c in cells {
                // SAFETY: the caller guarantees c < len, and `wide` has len cells once wide.
                unsafe { *self.wide.get_unchecked_mut(c as usize) += 1 };
            }
        } else {
            for &c in cells {
                // SAFETY: the caller guarantees c < len = narrow.len().
                unsafe { *self.narrow.get_unchecked_mut(c as usize) += 1 };
            }
        }
    }

    /// Zeroes the cells of the hot pixels `hot_linear` (row-major pixel indices) in each of
    /// `channels` channels of `pixels` pixels; returns the events they held.
    pub(crate) fn remove_hot(
        &mut self,
        hot_linear: &[usize],
        channels: usize,
        pixels: usize,
    ) -> u64 {
        let mut removed = 0;
        for c in 0..channels {
            for &pix in hot_linear {
                removed += self.take(c * pixels + pix);
            }
        }
        removed
    }

    /// Adds one to `cell`.
    pub(crate) fn add_one(&mut self, cell: usize) {
        self.reserve(1);
        if self.is_wide {
            self.wide[cell] += 1;
        } else {
            self.narrow[cell] += 1;
        }
    }

    /// The count of `cell`.
    #[cfg(test)]
    pub(crate) fn get(&self, cell: usize) -> u64 {
        if self.is_wide {
            u64::from(self.wide[cell])
        } else {
            u64::from(self.narrow[cell])
        }
    }

    /// Zeroes `cell`; returns what it held.
    pub(crate) fn take(&mut self, cell: usize) -> u64 {
        if self.is_wide {
            u64::from(std::mem::take(&mut self.wide[cell]))
        } else {
            u64::from(std::mem::take(&mut self.narrow[cell]))
        }
    }

    /// Gives the counts to `sink` as frame `window_index` at `place`.
    pub(crate) fn give(
        &self,
        place: Place,
        window_index: u64,
        sink: &mut dyn FrameSink,
    ) -> Result<(), FramesError> {
        if self.is_wide {
            sink.frame(place, window_index, &self.wide)
        } else {
            sink.frame_u16(place, window_index, &self.narrow)
        }
    }

    /// Zeroes the counts for the next frame (which starts in 16 bits).
    pub(crate) fn clear(&mut self) {
        if self.is_wide {
            self.wide.fill(0);
        } else {
            self.narrow.fill(0);
        }
        self.is_wide = false;
        self.added = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Default)]
    struct Seen {
        narrow: Vec<Vec<u16>>,
        wide: Vec<Vec<u32>>,
    }

    impl FrameSink for Seen {
        fn frame(&mut self, _: Place, _: u64, counts: &[u32]) -> Result<(), FramesError> {
            self.wide.push(counts.to_vec());
            Ok(())
        }
        fn frame_u16(&mut self, _: Place, _: u64, counts: &[u16]) -> Result<(), FramesError> {
            self.narrow.push(counts.to_vec());
            Ok(())
        }
    }

    #[test]
    fn counts_move_to_32_bits_past_65535_events_and_back_for_the_next_frame() {
        let place = Place {
            id: 0,
            t_start: 0,
            t_end: 1,
            n_events: 0,
        };
        let mut acc = Accumulator::new(3);
        let mut seen = Seen::default();
        acc.add_cells(&vec![1; 65_535]);
        assert_eq!(acc.get(1), 65_535);
        acc.give(place, 0, &mut seen).unwrap();
        acc.clear();
        acc.add_cells(&vec![2; 65_535]);
        acc.add_one(2);
        acc.add_one(0);
        assert_eq!(acc.take(0), 1);
        acc.give(place, 1, &mut seen).unwrap();
        acc.clear();
        acc.add_cells(&[0, 0, 1]);
        acc.give(place, 2, &mut seen).unwrap();
        assert_eq!(seen.narrow, vec![vec![0, 65_535, 0], vec![2, 1, 0]]);
        assert_eq!(seen.wide, vec![vec![0, 0, 65_536]]);
    }
}

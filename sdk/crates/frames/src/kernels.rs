//! The per-event loop of frame counting that must be vectorised: the cell index of every
//! event, compiled twice (baseline x86-64 and AVX2, chosen at run time).
//!
//! Why: release builds target baseline x86-64 (SSE2), which has no 32-bit lane multiply,
//! so the compiler emulates it; on the benchmark machine (AMD EPYC) this loop took 0.026 s
//! per 50 million events as SSE2 code and 0.006 s as AVX2 code. The loop's source is
//! written once (an `#[inline(always)]` body); the AVX2 entry point recompiles the same
//! body with the feature enabled, so both versions compute the same values by
//! construction. The whole-column checks (maxima, time order) live in
//! [`eventlab_events::checks`], shared with the event reader.

use eventlab_events::checks::has_avx2;

/// Cell index of every event: `(p * height + y) * width + x` when `split`, else
/// `y * width + x`; and whether every event lies inside the sensor with polarity 0 or 1
/// (when it returns `false`, `out` holds garbage for the bad events and must not be used).
/// The test is three compares per event in the same vector loop, so checking costs almost
/// nothing beyond reading the columns once. `2 * width * height` fits in `u32`, so no
/// product for a good event overflows.
#[inline(always)]
fn cells_body(
    x: &[u16],
    y: &[u16],
    p: &[u8],
    width: u32,
    height: u32,
    split: bool,
    out: &mut [u32],
) -> bool {
    let mut bad = 0u32;
    let channel_of = u32::from(split);
    for (((c, &x), &y), &p) in out.iter_mut().zip(x).zip(y).zip(p) {
        let (x, y, p) = (u32::from(x), u32::from(y), u32::from(p));
        bad |= u32::from(x >= width) | u32::from(y >= height) | u32::from(p > 1);
        // Wrapping: for a bad event the value is garbage that is never used, and must not
        // panic in debug builds (a 65535-row sensor and y = 65535 overflow u32).
        *c = ((p & channel_of).wrapping_mul(height).wrapping_add(y))
            .wrapping_mul(width)
            .wrapping_add(x);
    }
    bad == 0
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn cells_avx2(
    x: &[u16],
    y: &[u16],
    p: &[u8],
    width: u32,
    height: u32,
    split: bool,
    out: &mut [u32],
) -> bool {
    cells_body(x, y, p, width, height, split, out)
}

/// Writes the cell index of each event into `out[..x.len()]` (see [`cells_body`]; `y`, `p`
/// and `out` are at least as long as `x`); `false` when some event lies outside the
/// `width` x `height` sensor or has a polarity other than 0 and 1 (then `out` must not be
/// used).
pub(crate) fn cell_indices(
    x: &[u16],
    y: &[u16],
    p: &[u8],
    width: u32,
    height: u32,
    split: bool,
    out: &mut [u32],
) -> bool {
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the CPU supports AVX2 (checked at run time just above).
        return unsafe { cells_avx2(x, y, p, width, height, split, out) };
    }
    cells_body(x, y, p, width, height, split, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dispatched_and_baseline_versions_agree_with_the_formula() {
        let x: Vec<u16> = (0..1000).map(|i| (i * 7 % 346) as u16).collect();
        let y: Vec<u16> = (0..1000).map(|i| (i * 13 % 260) as u16).collect();
        let p: Vec<u8> = (0..1000).map(|i| (i % 3 == 0) as u8).collect();
        for split in [false, true] {
            let want: Vec<u32> = (0..1000)
                .map(|i| {
                    let c = if split { u32::from(p[i]) } else { 0 };
                    (c * 260 + u32::from(y[i])) * 346 + u32::from(x[i])
                })
                .collect();
            let mut got = vec![0u32; 1000];
            assert!(cells_body(&x, &y, &p, 346, 260, split, &mut got));
            assert_eq!(got, want);
            let mut got = vec![0u32; 1000];
            assert!(cell_indices(&x, &y, &p, 346, 260, split, &mut got));
            assert_eq!(got, want);
        }
    }

    #[test]
    fn both_versions_reject_every_kind_of_bad_event_anywhere_in_a_block() {
        let n = 1000;
        let mut out = vec![0u32; n];
        for at in [0, 1, 31, 32, 500, n - 1] {
            for bad in 0..3 {
                let mut x = vec![345u16; n];
                let mut y = vec![259u16; n];
                let mut p = vec![1u8; n];
                match bad {
                    0 => x[at] = 346,
                    1 => y[at] = 260,
                    _ => p[at] = 2,
                }
                for split in [false, true] {
                    assert!(!cells_body(&x, &y, &p, 346, 260, split, &mut out));
                    assert!(!cell_indices(&x, &y, &p, 346, 260, split, &mut out));
                }
            }
        }
        let (x, y, p) = (vec![345u16; n], vec![259u16; n], vec![1u8; n]);
        assert!(cell_indices(&x, &y, &p, 346, 260, true, &mut out));
        assert!(out.iter().all(|&c| c == 2 * 346 * 260 - 1));
    }
}

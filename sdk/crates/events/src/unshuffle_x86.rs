//! HDF5's shuffle filter undone with SSE2 byte interleaves, 16 values at a time.
//!
//! Why: undoing shuffle was a fifth of all the CPU time of reading a shuffle + deflate
//! recording (the benchmark's gzip file) with the tiled scalar loop of `codec`, second
//! only to inflating. Interleaving byte planes is what the SSE2 unpack instructions do: one
//! `unpacklo/hi_epi8` pair interleaves two planes, a second round (`epi16`) four, a third
//! (`epi32`) eight, so 16 values of 8 bytes take 8 loads, 24 unpacks and 8 stores. SSE2 is
//! part of every x86-64 CPU, so no runtime detection is needed.
//!
//! Only whole groups of 16 values are done here; the caller finishes the rest (and any
//! trailing bytes) with the scalar code, and the tests compare both against the definition.

use std::arch::x86_64::{
    __m128i, _mm_loadu_si128, _mm_storeu_si128, _mm_unpackhi_epi16, _mm_unpackhi_epi32,
    _mm_unpackhi_epi8, _mm_unpacklo_epi16, _mm_unpacklo_epi32, _mm_unpacklo_epi8,
};

/// Values per step.
pub(crate) const LANES: usize = 16;

/// Interleaves the first `groups * 16` values of the `N` byte planes of `src` (each plane
/// `n` bytes long, `n = src.len() / N`) into `dst`; returns how many values it wrote.
/// `N` is 2, 4 or 8 (other sizes write nothing).
pub(crate) fn unshuffle_lanes<const N: usize>(src: &[u8], dst: &mut [u8]) -> usize {
    let n = src.len() / N;
    let groups = n / LANES;
    if !matches!(N, 2 | 4 | 8) || dst.len() < groups * LANES * N {
        return 0;
    }
    for g in 0..groups {
        let at = g * LANES;
        // Plane b's 16 bytes for values at..at + 16.
        let load = |b: usize| -> __m128i {
            let plane = &src[b * n + at..b * n + at + LANES];
            // SAFETY: `plane` is exactly 16 readable bytes; loadu has no alignment needs.
            unsafe { _mm_loadu_si128(plane.as_ptr().cast()) }
        };
        let out = &mut dst[at * N..(at + LANES) * N];
        let mut store = |k: usize, v: __m128i| {
            let slot = &mut out[k * 16..k * 16 + 16];
            // SAFETY: `slot` is exactly 16 writable bytes; storeu has no alignment needs.
            unsafe { _mm_storeu_si128(slot.as_mut_ptr().cast(), v) }
        };
        // SAFETY (all unpacks below): SSE2 is always available on x86-64.
        unsafe {
            match N {
                2 => {
                    let (a0, a1) = (load(0), load(1));
                    store(0, _mm_unpacklo_epi8(a0, a1));
                    store(1, _mm_unpackhi_epi8(a0, a1));
                }
                4 => {
                    let (a0, a1, a2, a3) = (load(0), load(1), load(2), load(3));
                    let (b01l, b01h) = (_mm_unpacklo_epi8(a0, a1), _mm_unpackhi_epi8(a0, a1));
                    let (b23l, b23h) = (_mm_unpacklo_epi8(a2, a3), _mm_unpackhi_epi8(a2, a3));
                    store(0, _mm_unpacklo_epi16(b01l, b23l));
                    store(1, _mm_unpackhi_epi16(b01l, b23l));
                    store(2, _mm_unpacklo_epi16(b01h, b23h));
                    store(3, _mm_unpackhi_epi16(b01h, b23h));
                }
                _ => {
                    let a: [__m128i; 8] = std::array::from_fn(load);
                    // Pairs of planes, byte-interleaved: values 0-7 (l) and 8-15 (h).
                    let b: [(__m128i, __m128i); 4] = std::array::from_fn(|p| {
                        let (x, y) = (a[2 * p], a[2 * p + 1]);
                        (_mm_unpacklo_epi8(x, y), _mm_unpackhi_epi8(x, y))
                    });
                    // Quads of planes (bytes 0-3 and 4-7 of each value), 4 values each.
                    let quads = |lo: (__m128i, __m128i), hi: (__m128i, __m128i)| {
                        [
                            _mm_unpacklo_epi16(lo.0, hi.0),
                            _mm_unpackhi_epi16(lo.0, hi.0),
                            _mm_unpacklo_epi16(lo.1, hi.1),
                            _mm_unpackhi_epi16(lo.1, hi.1),
                        ]
                    };
                    let (c0, c1) = (quads(b[0], b[1]), quads(b[2], b[3]));
                    for q in 0..4 {
                        // Whole 8-byte values, two per store.
                        store(2 * q, _mm_unpacklo_epi32(c0[q], c1[q]));
                        store(2 * q + 1, _mm_unpackhi_epi32(c0[q], c1[q]));
                    }
                }
            }
        }
    }
    groups * LANES
}

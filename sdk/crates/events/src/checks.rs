//! Whole-column checks that run on every streamed chunk (time order, coordinate and
//! polarity maxima), compiled twice: for the baseline x86-64 CPU and for CPUs with AVX2,
//! chosen at run time. Shared by [`crate::EventReader`] and eventlab-frames' builder.
//!
//! Why: release builds target baseline x86-64 (SSE2), which has no 64-bit lane compare, so
//! the order check is emulated; on the benchmark machine (AMD EPYC) it took 0.029 s per 50
//! million timestamps as SSE2 code and 0.016 s with AVX2. Each loop's source is written
//! once (`#[inline(always)]` bodies); the AVX2 entry points recompile the same body with
//! the feature enabled, so both versions compute the same answer by construction.
//!
//! The checks only answer yes or no (or give a maximum); callers search for the offending
//! event, slowly, only when a check fails.

/// Whether the AVX2 versions may run on this CPU (the standard library caches the check).
#[inline]
pub fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

#[inline(always)]
fn sorted_body(t: &[i64]) -> bool {
    // Branch-free over pairs so that it vectorises (measured faster than a zip of two
    // shifted slices and than an early-exit search).
    t.windows(2).fold(true, |ok, w| ok & (w[0] <= w[1]))
}

#[inline(always)]
fn max_u16_body(v: &[u16]) -> u16 {
    v.iter().copied().max().unwrap_or(0)
}

#[inline(always)]
fn max_u8_body(v: &[u8]) -> u8 {
    v.iter().copied().max().unwrap_or(0)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn sorted_avx2(t: &[i64]) -> bool {
    sorted_body(t)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn max_u16_avx2(v: &[u16]) -> u16 {
    max_u16_body(v)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn max_u8_avx2(v: &[u8]) -> u8 {
    max_u8_body(v)
}

/// Whether `t` never decreases (true for 0 or 1 values).
pub fn is_sorted(t: &[i64]) -> bool {
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the CPU supports AVX2 (checked at run time just above).
        return unsafe { sorted_avx2(t) };
    }
    sorted_body(t)
}

/// The largest value of `v` (0 when empty).
pub fn max_u16(v: &[u16]) -> u16 {
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the CPU supports AVX2 (checked at run time just above).
        return unsafe { max_u16_avx2(v) };
    }
    max_u16_body(v)
}

/// The largest value of `v` (0 when empty).
pub fn max_u8(v: &[u8]) -> u8 {
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the CPU supports AVX2 (checked at run time just above).
        return unsafe { max_u8_avx2(v) };
    }
    max_u8_body(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dispatched_and_baseline_versions_agree_on_edge_cases() {
        let mut t: Vec<i64> = (0..1000).map(|i| i / 3 - 100).collect();
        assert!(is_sorted(&t) && sorted_body(&t));
        for bad in [1usize, 517, 999] {
            let mut u = t.clone();
            u[bad] = u[bad - 1] - 1;
            assert!(!is_sorted(&u) && !sorted_body(&u), "break at {bad}");
        }
        t.clear();
        assert!(is_sorted(&t) && is_sorted(&[i64::MIN]));
        assert!(is_sorted(&[i64::MIN, i64::MAX]) && !is_sorted(&[i64::MAX, i64::MIN]));
        let x: Vec<u16> = (0..1001).map(|i| (i * 7919 % 65_536) as u16).collect();
        let want = *x.iter().max().unwrap();
        assert_eq!((max_u16(&x), max_u16_body(&x)), (want, want));
        assert_eq!(max_u16(&[u16::MAX, 0]), u16::MAX);
        assert_eq!((max_u16(&[]), max_u8(&[])), (0, 0));
        let p: Vec<u8> = (0..333).map(|i| (i % 2) as u8).collect();
        assert_eq!((max_u8(&p), max_u8_body(&p)), (1, 1));
        assert_eq!(max_u8(&[0, 0, 255, 3]), 255);
    }
}

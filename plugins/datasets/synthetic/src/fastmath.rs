//! Cheap replacements for `floor` and `ln` in the per-pixel loop.
//!
//! Why: on the baseline x86-64 target `f32::floor` and `f32::ln` are library calls, and a
//! traverse evaluates them a few hundred million times; these inline versions made the
//! simulator several times faster. The logarithm is accurate to ~1e-5 (contrast
//! thresholds are ~0.4), and both are exact functions of their input, so determinism holds.

/// `x.floor()` as an integer, for |x| < 2^62.
#[inline(always)]
pub fn floor_i(x: f32) -> i64 {
    let t = x as i64;
    if (t as f32) > x {
        t - 1
    } else {
        t
    }
}

/// `x.floor()` as a float, for |x| < 2^62.
#[inline(always)]
pub fn floor_f(x: f32) -> f32 {
    floor_i(x) as f32
}

/// Natural logarithm of a positive normal `x`, absolute error below 2e-5.
#[inline(always)]
pub fn ln_fast(x: f32) -> f32 {
    let bits = x.to_bits();
    let exponent = ((bits >> 23) & 0xff) as i32 - 127;
    // Mantissa in [1, 2).
    let m = f32::from_bits((bits & 0x007f_ffff) | 0x3f80_0000);
    // ln m = 2 artanh((m - 1) / (m + 1)), series to y^7 (y <= 1/3).
    let y = (m - 1.0) / (m + 1.0);
    let y2 = y * y;
    let series = y * (2.0 + y2 * (2.0 / 3.0 + y2 * (2.0 / 5.0 + y2 * (2.0 / 7.0))));
    exponent as f32 * std::f32::consts::LN_2 + series
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_functions_match_the_library_ones() {
        for i in -20_000..20_000 {
            let x = i as f32 * 0.0137;
            assert_eq!(floor_f(x), x.floor(), "floor({x})");
        }
        assert_eq!(floor_i(-0.0), 0);
        assert_eq!(floor_i(-1.0), -1);
        let mut worst = 0.0f32;
        for i in 1..100_000 {
            let x = i as f32 * 1e-4 + 1e-5;
            worst = worst.max((ln_fast(x) - x.ln()).abs());
        }
        assert!(worst < 2e-5, "worst error {worst}");
    }
}

//! Exact conversion of decimal time strings and place times between units.
//!
//! Why not parse as f64 and multiply: "1587452593.35" seconds as f64 times 1e6 is
//! 1587452593349999.8, which truncates to the wrong microsecond; track files routinely carry
//! epoch seconds with 6 to 9 decimals. Digits are scaled as integers instead, rounding half
//! away from zero at the target unit.

use eventlab_core::TimeUnit;

/// Parses a decimal number of `from` units (`-12`, `3.25`, `1587452593.350001`; an exponent
/// falls back to float arithmetic) into ticks of `to`. `None` if it is not a number or
/// does not fit in i64.
pub fn parse_ticks(text: &str, from: TimeUnit, to: TimeUnit) -> Option<i64> {
    let s = text.trim();
    if s.is_empty() {
        return None;
    }
    if s.contains(['e', 'E']) {
        let v: f64 = s.parse().ok()?;
        let ticks = v * to.ticks_per_second() as f64 / from.ticks_per_second() as f64;
        return (ticks.is_finite() && ticks.abs() < 9.0e18).then(|| ticks.round() as i64);
    }
    let (neg, digits) = match s.as_bytes()[0] {
        b'-' => (true, &s[1..]),
        b'+' => (false, &s[1..]),
        _ => (false, s),
    };
    let (int_part, frac_part) = digits.split_once('.').unwrap_or((digits, ""));
    if (int_part.is_empty() && frac_part.is_empty())
        || !int_part.bytes().all(|b| b.is_ascii_digit())
        || !frac_part.bytes().all(|b| b.is_ascii_digit())
    {
        return None;
    }
    // value = (int + frac / 10^len) * from_tps^-1 * to_tps, as a rational in i128.
    let int_v: i128 = if int_part.is_empty() {
        0
    } else {
        int_part.parse().ok()?
    };
    let frac_digits = &frac_part[..frac_part.len().min(30)];
    let frac_v: i128 = if frac_digits.is_empty() {
        0
    } else {
        frac_digits.parse().ok()?
    };
    let scale = 10i128.checked_pow(frac_digits.len() as u32)?;
    let num = (int_v.checked_mul(scale)?.checked_add(frac_v)?)
        .checked_mul(to.ticks_per_second() as i128)?;
    let den = scale.checked_mul(from.ticks_per_second() as i128)?;
    let q = (num + den / 2) / den;
    let q = if neg { -q } else { q };
    i64::try_from(q).ok()
}

/// `t` ticks of `from` expressed in ticks of `to`, relative to `origin` ticks of `to`, as
/// f64 (exact integer arithmetic first, so large epoch times lose no precision before the
/// origin is subtracted).
pub fn relative_ticks(t: i64, from: TimeUnit, origin: i64, to: TimeUnit) -> f64 {
    let (fa, ta) = (
        from.ticks_per_second() as i128,
        to.ticks_per_second() as i128,
    );
    // (t / fa) * ta - origin = (t * ta - origin * fa) / fa
    let num = t as i128 * ta - origin as i128 * fa;
    num as f64 / fa as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use TimeUnit::*;

    #[test]
    fn decimal_strings_scale_exactly() {
        assert_eq!(
            parse_ticks("1587452593.35", S, Us),
            Some(1_587_452_593_350_000)
        );
        assert_eq!(parse_ticks("0.022291582", S, Ns), Some(22_291_582));
        assert_eq!(parse_ticks("-1.5", S, Ms), Some(-1500));
        assert_eq!(parse_ticks("12", Ms, Us), Some(12_000));
        assert_eq!(parse_ticks("1500", Us, Ms), Some(2)); // 1.5 ms rounds half away from zero
        assert_eq!(parse_ticks(".5", S, Ms), Some(500));
        assert_eq!(parse_ticks("1.5e3", Ms, Ms), Some(1500));
        for bad in [
            "",
            "abc",
            "1.2.3",
            "-",
            ".",
            "1,5",
            "99999999999999999999999",
        ] {
            assert_eq!(parse_ticks(bad, S, Ns), None, "{bad}");
        }
    }

    #[test]
    fn relative_ticks_keep_precision_for_epoch_times() {
        let t = 1_587_540_271_650_000_123i64; // ns
        assert_eq!(relative_ticks(t, Ns, 1_587_540_271_650_000, Us), 0.123);
        assert_eq!(relative_ticks(3, S, 1000, Ms), 2000.0);
    }
}

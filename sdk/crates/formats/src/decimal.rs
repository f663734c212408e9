//! Exact decimal seconds → integer nanoseconds.
//!
//! Why not `str::parse::<f64>() * 1e9`: a binary float cannot hold most decimal fractions,
//! and at absolute ROS times (t ≈ 1.4e9 s) an f64 resolves only ~0.2 µs:
//! `1403636579.763555527` becomes …555584 ns. Parsing the digits as an
//! integer and shifting the decimal point is exact for every input with at most nine
//! decimals, and rounds half away from zero beyond that.

/// Parses `[+-]digits[.digits][(e|E)[+-]digits]` seconds into nanoseconds.
/// Returns `None` for anything else, or when the value does not fit an `i64` of ns.
pub fn seconds_to_ns(text: &[u8]) -> Option<i64> {
    let (negative, rest) = match text.first()? {
        b'-' => (true, &text[1..]),
        b'+' => (false, &text[1..]),
        _ => (false, text),
    };
    let mut mantissa: u128 = 0;
    let mut digits = 0usize;
    let mut frac_digits: i64 = 0;
    let mut seen_point = false;
    let mut i = 0;
    // Digits beyond 36 significant ones are dropped (and counted in the exponent), which
    // keeps the u128 from overflowing; no real timestamp has that many.
    let mut dropped_int_digits: i64 = 0;
    while i < rest.len() {
        let c = rest[i];
        match c {
            b'0'..=b'9' => {
                digits += 1;
                if mantissa < 10u128.pow(36) {
                    mantissa = mantissa * 10 + u128::from(c - b'0');
                    if seen_point {
                        frac_digits += 1;
                    }
                } else if !seen_point {
                    dropped_int_digits += 1;
                }
            }
            b'.' if !seen_point => seen_point = true,
            b'e' | b'E' => break,
            _ => return None,
        }
        i += 1;
    }
    if digits == 0 {
        return None;
    }
    let mut exponent: i64 = 0;
    if i < rest.len() {
        let exp_text = &rest[i + 1..];
        let (exp_negative, exp_digits) = match exp_text.first()? {
            b'-' => (true, &exp_text[1..]),
            b'+' => (false, &exp_text[1..]),
            _ => (false, exp_text),
        };
        if exp_digits.is_empty() || exp_digits.len() > 4 {
            return None;
        }
        for &c in exp_digits {
            if !c.is_ascii_digit() {
                return None;
            }
            exponent = exponent * 10 + i64::from(c - b'0');
        }
        if exp_negative {
            exponent = -exponent;
        }
    }
    let shift = 9 - frac_digits + exponent + dropped_int_digits;
    let magnitude: u128 = if shift >= 0 {
        let factor = 10u128.checked_pow(u32::try_from(shift).ok()?)?;
        mantissa.checked_mul(factor)?
    } else {
        let divisor = match 10u128.checked_pow(u32::try_from(-shift).ok()?) {
            Some(d) => d,
            None => return Some(0),
        };
        let (q, r) = (mantissa / divisor, mantissa % divisor);
        if r * 2 >= divisor {
            q + 1
        } else {
            q
        }
    };
    let value = i64::try_from(magnitude).ok()?;
    Some(if negative { -value } else { value })
}

#[cfg(test)]
mod tests {
    use super::seconds_to_ns;

    #[test]
    fn exact_for_nine_decimals() {
        assert_eq!(seconds_to_ns(b"0.003811000"), Some(3_811_000));
        assert_eq!(seconds_to_ns(b"0.003820001"), Some(3_820_001));
        assert_eq!(
            seconds_to_ns(b"1403636579.763555527"),
            Some(1_403_636_579_763_555_527)
        );
        assert_eq!(seconds_to_ns(b"12"), Some(12_000_000_000));
        assert_eq!(seconds_to_ns(b"12."), Some(12_000_000_000));
        assert_eq!(seconds_to_ns(b".5"), Some(500_000_000));
        assert_eq!(seconds_to_ns(b"-0.25"), Some(-250_000_000));
    }

    #[test]
    fn float_would_be_wrong_here() {
        // An absolute ROS time: the float has ~0.2 µs resolution there.
        let naive = ("1403636579.763555527".parse::<f64>().unwrap() * 1e9) as i64;
        assert_ne!(naive, 1_403_636_579_763_555_527);
        assert_eq!(
            seconds_to_ns(b"1403636579.763555527"),
            Some(1_403_636_579_763_555_527)
        );
    }

    #[test]
    fn rounds_beyond_nanoseconds_and_handles_exponents() {
        assert_eq!(seconds_to_ns(b"0.0000000014"), Some(1));
        assert_eq!(seconds_to_ns(b"0.0000000015"), Some(2));
        assert_eq!(seconds_to_ns(b"1.5e-3"), Some(1_500_000));
        assert_eq!(seconds_to_ns(b"2E2"), Some(200_000_000_000));
        assert_eq!(seconds_to_ns(b"1e-30"), Some(0));
    }

    #[test]
    fn rejects_garbage_and_overflow() {
        for bad in [
            &b""[..],
            b"-",
            b".",
            b"1.2.3",
            b"abc",
            b"1e",
            b"1e+",
            b"0x10",
            b"1 ",
            b"nan",
        ] {
            assert_eq!(
                seconds_to_ns(bad),
                None,
                "{:?}",
                String::from_utf8_lossy(bad)
            );
        }
        assert_eq!(seconds_to_ns(b"1e30"), None);
        assert_eq!(seconds_to_ns(b"9300000000"), None);
    }
}

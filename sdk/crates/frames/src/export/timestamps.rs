//! Exact decimal seconds from integer ticks, and the `timestamps.txt` sidecar.

use eventlab_core::{Place, TimeUnit};
use std::io::Write;

/// Appends `ticks` of `unit` as seconds with nine decimals (exact: every unit divides 1 ns).
pub fn format_seconds(out: &mut Vec<u8>, ticks: i64, unit: TimeUnit) {
    let tps = unit.ticks_per_second();
    if ticks < 0 {
        out.push(b'-');
    }
    let abs = ticks.unsigned_abs();
    let whole = abs / tps as u64;
    let frac = (abs % tps as u64) * (1_000_000_000 / tps as u64);
    push_u64(out, whole);
    out.push(b'.');
    let mut digits = [b'0'; 9];
    let mut f = frac;
    for d in digits.iter_mut().rev() {
        *d = b'0' + (f % 10) as u8;
        f /= 10;
    }
    out.extend_from_slice(&digits);
}

/// Appends the decimal digits of `v`.
pub(crate) fn push_u64(out: &mut Vec<u8>, mut v: u64) {
    let mut buf = [0u8; 20];
    let mut i = buf.len();
    loop {
        i -= 1;
        buf[i] = b'0' + (v % 10) as u8;
        v /= 10;
        if v == 0 {
            break;
        }
    }
    out.extend_from_slice(&buf[i..]);
}

/// Writes the sidecar: a `#` header line, then one line per frame:
/// `file t_start_s t_end_s n_events` (absolute seconds on the recording's clock).
pub fn write_timestamps(
    w: &mut dyn Write,
    places: &[Place],
    unit: TimeUnit,
    file_names: &dyn Fn(usize) -> String,
) -> std::io::Result<()> {
    writeln!(
        w,
        "# file t_start_s t_end_s n_events (seconds on the recording clock, [t_start, t_end))"
    )?;
    let mut line = Vec::with_capacity(96);
    for (i, p) in places.iter().enumerate() {
        line.clear();
        line.extend_from_slice(file_names(i).as_bytes());
        line.push(b' ');
        format_seconds(&mut line, p.t_start, unit);
        line.push(b' ');
        format_seconds(&mut line, p.t_end, unit);
        line.push(b' ');
        push_u64(&mut line, p.n_events);
        line.push(b'\n');
        w.write_all(&line)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seconds_are_exact() {
        let f = |t, u| {
            let mut v = Vec::new();
            format_seconds(&mut v, t, u);
            String::from_utf8(v).unwrap()
        };
        assert_eq!(
            f(1_587_452_582_350_000_123, TimeUnit::Ns),
            "1587452582.350000123"
        );
        assert_eq!(f(1_500_001, TimeUnit::Us), "1.500001000");
        assert_eq!(f(-1, TimeUnit::Ms), "-0.001000000");
        assert_eq!(f(0, TimeUnit::S), "0.000000000");
    }
}

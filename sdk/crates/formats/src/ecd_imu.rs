//! Event Camera Dataset `imu.txt`: `t ax ay az gx gy gz` per line (t in s, m/s², rad/s),
//! read into [`ImuSample`]s for writing `sensor_msgs/Imu` into SLAM bags.
//!
//! Times use the same exact decimal parse as the event text; the file is small (1 kHz),
//! so it is read whole.

use crate::decimal::seconds_to_ns;
use crate::error::Ctx;
use crate::{Format, FormatError, ImuSample};
use std::io::{BufRead, BufReader};
use std::path::Path;

/// Reads an ECD `imu.txt` (blank and `#` lines skipped). Timestamps must not go backwards.
pub fn read_ecd_imu(path: &Path) -> Result<Vec<ImuSample>, FormatError> {
    let ctx = Ctx::new(path, Format::EcdText);
    let file = std::fs::File::open(path).map_err(|e| ctx.io(e))?;
    let mut input = BufReader::new(file);
    let mut out = Vec::new();
    let mut line = Vec::new();
    let mut offset = 0u64;
    loop {
        line.clear();
        let n = input.read_until(b'\n', &mut line).map_err(|e| ctx.io(e))?;
        if n == 0 {
            return Ok(out);
        }
        let start = offset;
        offset += n as u64;
        let fields: Vec<&[u8]> = line
            .split(|c| c.is_ascii_whitespace())
            .filter(|f| !f.is_empty())
            .collect();
        if fields.is_empty() || fields[0].starts_with(b"#") {
            continue;
        }
        let shown = || {
            String::from_utf8_lossy(&line)
                .trim_end()
                .chars()
                .take(80)
                .collect::<String>()
        };
        if fields.len() != 7 {
            return Err(ctx.corrupt(
                start,
                format!(
                    "line {:?}: expected 7 fields `t ax ay az gx gy gz`",
                    shown()
                ),
            ));
        }
        let Some(t) = seconds_to_ns(fields[0]) else {
            return Err(ctx.corrupt(
                start,
                format!("line {:?}: t is not a decimal number of seconds", shown()),
            ));
        };
        let mut v = [0f64; 6];
        for (slot, f) in v.iter_mut().zip(&fields[1..]) {
            *slot = std::str::from_utf8(f)
                .ok()
                .and_then(|s| s.parse::<f64>().ok())
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    ctx.corrupt(start, format!("line {:?}: not a finite number", shown()))
                })?;
        }
        if let Some(prev) = out.last().map(|s: &ImuSample| s.stamp_ns) {
            if t < prev {
                return Err(ctx.corrupt(
                    start,
                    format!("IMU time goes backwards: {t} ns after {prev} ns"),
                ));
            }
        }
        out.push(ImuSample {
            stamp_ns: t,
            orientation: None,
            linear_acceleration: [v[0], v[1], v[2]],
            angular_velocity: [v[3], v[4], v[5]],
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_samples_and_rejects_bad_lines() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("imu.txt");
        std::fs::write(
            &p,
            "0.003811000 0.1 -9.8 0.2 0.01 0.02 -0.03\n\n0.004811000 1 2 3 4 5 6\n",
        )
        .unwrap();
        let s = read_ecd_imu(&p).unwrap();
        assert_eq!(s.len(), 2);
        assert_eq!(s[0].stamp_ns, 3_811_000);
        assert_eq!(s[0].linear_acceleration, [0.1, -9.8, 0.2]);
        assert_eq!(s[0].angular_velocity, [0.01, 0.02, -0.03]);
        std::fs::write(&p, "0.1 1 2 3 4 5 6\n0.2 1 2 3 4 5\n").unwrap();
        let e = read_ecd_imu(&p).unwrap_err().to_string();
        assert!(
            e.contains("byte offset 16") && e.contains("7 fields") && e.contains("imu.txt"),
            "{e}"
        );
        std::fs::write(&p, "0.2 1 2 3 4 5 6\n0.1 1 2 3 4 5 6\n").unwrap();
        assert!(read_ecd_imu(&p)
            .unwrap_err()
            .to_string()
            .contains("backwards"));
        std::fs::write(&p, "0.2 1 2 nan 4 5 6\n").unwrap();
        assert!(read_ecd_imu(&p).unwrap_err().to_string().contains("finite"));
    }
}

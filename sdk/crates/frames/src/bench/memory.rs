//! Peak resident memory and CPU time of this process, per measured step.
//!
//! Linux keeps the high-water mark in `/proc/self/status` (`VmHWM`); writing `5` to
//! `/proc/self/clear_refs` resets it to the current RSS, so each step of a benchmark gets
//! its own peak inside one process. Elsewhere both return `None`.

/// Resets the peak-RSS counter; false when the platform does not allow it.
pub fn reset_peak_rss() -> bool {
    std::fs::write("/proc/self/clear_refs", b"5").is_ok()
}

/// Peak resident set size since the last reset, in MiB.
pub fn peak_rss_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}

/// CPU time (user + system, all threads) this process has used, in seconds, from
/// `/proc/self/stat` (USER_HZ = 100 ticks per second on Linux). `None` elsewhere.
pub fn process_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    let after_name = &stat[stat.rfind(')')? + 1..];
    let fields: Vec<&str> = after_name.split_whitespace().collect();
    let utime: f64 = fields.get(11)?.parse().ok()?;
    let stime: f64 = fields.get(12)?.parse().ok()?;
    Some((utime + stime) / 100.0)
}

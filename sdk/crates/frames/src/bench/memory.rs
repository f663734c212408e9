//! Peak resident memory of this process, per measured step.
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

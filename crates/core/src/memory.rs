//! Memory estimates checked before a large allocation against the smallest
//! bound on what this process may still take (the machine's available
//! memory, the process's rlimits, its cgroup, its Slurm allocation:
//! [`crate::memlimits`]), so that a size taken from user input or from a
//! file is refused with the estimate and the bound in the message instead
//! of aborting the process.

use crate::ConfigError;

/// Fraction of the available memory one allocation may claim (the rest is
/// left to the rest of the process and to the other users of the machine).
pub const USABLE_FRACTION: f64 = 0.8;

/// Memory assumed available where the system does not say (non-Linux):
/// 4 GiB, a small workstation.
pub const FALLBACK_AVAILABLE_BYTES: u64 = 4 << 30;

/// The smallest bound on the memory this process may still take
/// ([`crate::memlimits::bounds`]: the machine's `MemAvailable`, the
/// process's `RLIMIT_AS` and `RLIMIT_DATA`, its cgroup's limit, the Slurm
/// allocation), and what it is; [`FALLBACK_AVAILABLE_BYTES`] where nothing
/// says.
pub fn available() -> (u64, String) {
    crate::memlimits::bounds()
        .into_iter()
        .min_by_key(|b| b.bytes)
        .map(|b| (b.bytes, b.source))
        .unwrap_or((
            FALLBACK_AVAILABLE_BYTES,
            "the memory assumed where the system does not say".to_string(),
        ))
}

/// The bytes of [`available`].
pub fn available_bytes() -> u64 {
    available().0
}

/// `bytes` in human units (`1.5 GB`).
pub fn human(bytes: f64) -> String {
    const UNITS: [&str; 6] = ["B", "kB", "MB", "GB", "TB", "PB"];
    let mut v = bytes;
    let mut u = 0;
    while v >= 1000.0 && u + 1 < UNITS.len() {
        v /= 1000.0;
        u += 1;
    }
    format!("{v:.3} {}", UNITS[u])
}

/// Refuse `bytes` (an estimate, as `f64` so that products of user sizes cannot
/// overflow) above [`USABLE_FRACTION`] of `available`: the error names
/// `field`, the estimate (`what`) and the limit.
pub fn check_against(
    field: &str,
    what: &str,
    bytes: f64,
    available: u64,
) -> Result<(), ConfigError> {
    check_under(field, what, bytes, available, "available on this machine")
}

/// [`check_against`] with the bound's source in the message (`available
/// under ...`).
fn check_under(
    field: &str,
    what: &str,
    bytes: f64,
    available: u64,
    under: &str,
) -> Result<(), ConfigError> {
    let limit = USABLE_FRACTION * available as f64;
    if bytes.is_finite() && bytes <= limit {
        Ok(())
    } else {
        Err(ConfigError::new(
            field,
            format!("{what}, about {} of memory", human(bytes)),
            format!(
                "at most {} ({:.0} % of the {} {under})",
                human(limit),
                100.0 * USABLE_FRACTION,
                human(available as f64)
            ),
        ))
    }
}

/// [`check_against`] the smallest bound on this process's memory
/// ([`available`]), named in the message. Call it before each large
/// allocation.
pub fn check(field: &str, what: &str, bytes: f64) -> Result<(), ConfigError> {
    let (bytes_available, source) = available();
    let under = if source.starts_with("MemAvailable") {
        "available on this machine".to_string()
    } else {
        format!("available to this process under {source}")
    };
    check_under(field, what, bytes, bytes_available, &under)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::memlimits::parse_meminfo;

    #[test]
    fn meminfo_is_parsed_in_kibibytes() {
        let s = "MemTotal:       24000000 kB\nMemFree: 1 kB\nMemAvailable:   2000 kB\n";
        assert_eq!(parse_meminfo(s), Some(2000 * 1024));
        assert_eq!(parse_meminfo("MemTotal: 5 kB\n"), None);
    }

    #[test]
    fn estimates_above_the_machine_are_refused_with_the_estimate() {
        let e = check_against("dem.bed", "1e9 grains", 1.6e11, 20 << 30)
            .unwrap_err()
            .to_string();
        assert!(e.contains("dem.bed") && e.contains("160.000 GB"), "{e}");
        assert!(check_against("x", "y", 1e9, 20 << 30).is_ok());
        assert!(check_against("x", "y", f64::NAN, 20 << 30).is_err());
        assert!(check_against("x", "y", f64::INFINITY, 20 << 30).is_err());
    }
}

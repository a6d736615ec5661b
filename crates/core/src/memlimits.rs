//! What bounds the memory this process may still take (issue 23, finding
//! 10): the machine's `MemAvailable`, the process's own limits (`RLIMIT_AS`,
//! `ulimit -v`, and `RLIMIT_DATA`, less what it uses), its cgroup's
//! (v2 `memory.max`, v1 `memory.limit_in_bytes`, less the usage), and the
//! Slurm allocation (`SLURM_MEM_PER_NODE`, or `SLURM_MEM_PER_CPU` times the
//! task's CPUs, less the resident size). All read from `/proc`, `/sys` and
//! the environment (Linux); a source that does not say is left out.

use std::path::{Path, PathBuf};

/// One bound: the bytes still available under it and what it is.
#[derive(Debug, Clone, PartialEq)]
pub struct Bound {
    pub bytes: u64,
    pub source: String,
}

fn read(path: impl AsRef<Path>) -> Option<String> {
    std::fs::read_to_string(path).ok()
}

/// The number after `key` in a `/proc` status-like text (`VmSize:  3892
/// kB`), in bytes.
fn kib_field(text: &str, key: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with(key))?;
    let kb: u64 = line[key.len()..].split_whitespace().next()?.parse().ok()?;
    Some(kb.saturating_mul(1024))
}

/// `MemAvailable` of `/proc/meminfo`.
pub(crate) fn parse_meminfo(s: &str) -> Option<u64> {
    kib_field(s, "MemAvailable:")
}

/// The soft limit of `/proc/self/limits` line `name` (`None`: unlimited).
fn soft_limit(limits: &str, name: &str) -> Option<u64> {
    let line = limits.lines().find(|l| l.starts_with(name))?;
    line[name.len()..].split_whitespace().next()?.parse().ok()
}

/// Every bound that applies, from the texts and environment given (so that
/// tests can hand in their own).
pub(crate) fn bounds_from(
    meminfo: Option<String>,
    limits: Option<String>,
    status: Option<String>,
    cgroup: Option<(u64, u64, String)>,
    env: &dyn Fn(&str) -> Option<String>,
) -> Vec<Bound> {
    let mut out = vec![];
    let mut push = |bytes: u64, source: &str| {
        out.push(Bound {
            bytes,
            source: source.to_string(),
        })
    };
    if let Some(b) = meminfo.as_deref().and_then(parse_meminfo) {
        push(b, "MemAvailable of this machine");
    }
    let status = status.unwrap_or_default();
    let used = |key| kib_field(&status, key).unwrap_or(0);
    if let Some(l) = &limits {
        if let Some(b) = soft_limit(l, "Max address space") {
            push(
                b.saturating_sub(used("VmSize:")),
                "the address-space limit of this process (RLIMIT_AS, ulimit -v)",
            );
        }
        if let Some(b) = soft_limit(l, "Max data size") {
            push(
                b.saturating_sub(used("VmData:")),
                "the data-size limit of this process (RLIMIT_DATA, ulimit -d)",
            );
        }
    }
    if let Some((limit, usage, name)) = cgroup {
        push(limit.saturating_sub(usage), &format!("the cgroup's {name}"));
    }
    let mib = |k: &str| env(k).and_then(|v| v.trim().parse::<u64>().ok());
    let rss = used("VmRSS:");
    if let Some(m) = mib("SLURM_MEM_PER_NODE") {
        push(
            (m << 20).saturating_sub(rss),
            "the Slurm allocation (SLURM_MEM_PER_NODE)",
        );
    } else if let Some(m) = mib("SLURM_MEM_PER_CPU") {
        let cpus = mib("SLURM_CPUS_PER_TASK")
            .or_else(|| mib("SLURM_CPUS_ON_NODE"))
            .unwrap_or(1);
        push(
            (m.saturating_mul(cpus) << 20).saturating_sub(rss),
            "the Slurm allocation (SLURM_MEM_PER_CPU x CPUs)",
        );
    }
    out
}

/// The cgroup's memory limit and usage, with the file it came from: v2
/// (`memory.max`, `memory.current`) or v1 (`memory.limit_in_bytes`,
/// `memory.usage_in_bytes`), of the process's own cgroup or the root.
fn cgroup() -> Option<(u64, u64, String)> {
    let own = read("/proc/self/cgroup").unwrap_or_default();
    let path_of = |pred: &dyn Fn(&str) -> bool| -> PathBuf {
        own.lines()
            .find_map(|l| {
                let mut parts = l.splitn(3, ':');
                let (_, ctrl, path) = (parts.next()?, parts.next()?, parts.next()?);
                pred(ctrl).then(|| PathBuf::from(path.trim_start_matches('/')))
            })
            .unwrap_or_default()
    };
    let v2 = Path::new("/sys/fs/cgroup").join(path_of(&|c| c.is_empty()));
    let v1 =
        Path::new("/sys/fs/cgroup/memory").join(path_of(&|c| c.split(',').any(|x| x == "memory")));
    let num = |p: PathBuf| read(p).and_then(|s| s.trim().parse::<u64>().ok());
    for (dir, limit, usage) in [
        (v2, "memory.max", "memory.current"),
        (v1, "memory.limit_in_bytes", "memory.usage_in_bytes"),
    ] {
        // "max" (v2) or a huge number (v1) means no limit
        if let Some(l) = num(dir.join(limit)).filter(|&l| l < 1 << 60) {
            return Some((l, num(dir.join(usage)).unwrap_or(0), limit.to_string()));
        }
    }
    None
}

/// Every bound on this process's memory that applies now.
pub fn bounds() -> Vec<Bound> {
    bounds_from(
        read("/proc/meminfo"),
        read("/proc/self/limits"),
        read("/proc/self/status"),
        cgroup(),
        &|k| std::env::var(k).ok(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIMITS: &str = "Limit                     Soft Limit           Hard Limit           Units\n\
        Max data size             unlimited            unlimited            bytes\n\
        Max address space         8192000000           unlimited            bytes\n";
    const STATUS: &str = "VmSize:\t  192000 kB\nVmData:\t 1000 kB\nVmRSS:\t 1024 kB\n";

    #[test]
    fn every_source_is_read_and_named() {
        let env = |k: &str| match k {
            "SLURM_MEM_PER_CPU" => Some("1000".to_string()),
            "SLURM_CPUS_PER_TASK" => Some("2".to_string()),
            _ => None,
        };
        let b = bounds_from(
            Some("MemAvailable:   2000 kB\n".into()),
            Some(LIMITS.into()),
            Some(STATUS.into()),
            Some((5 << 30, 1 << 30, "memory.max".into())),
            &env,
        );
        let by = |s: &str| b.iter().find(|x| x.source.contains(s)).map(|x| x.bytes);
        assert_eq!(by("MemAvailable"), Some(2000 * 1024));
        assert_eq!(by("RLIMIT_AS"), Some(8_192_000_000 - 192_000 * 1024));
        assert_eq!(by("RLIMIT_DATA"), None, "unlimited is no bound");
        assert_eq!(by("memory.max"), Some(4 << 30));
        assert_eq!(by("SLURM_MEM_PER_CPU"), Some((2000 << 20) - (1 << 20)));
        let none = bounds_from(None, None, None, None, &|_| None);
        assert!(none.is_empty());
    }
}

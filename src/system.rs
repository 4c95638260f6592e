//! What the machine allows this process: how much memory it can still take. The image-size
//! check uses it, so that a size the machine cannot hold is refused before rendering instead
//! of aborting half-way.

/// A bound on the memory this process can still allocate, and which limit sets it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MemoryLimit {
    /// Bytes.
    pub bytes: u64,
    /// The limit that sets it, for messages.
    pub what: &'static str,
}

/// The tightest of the limits this process is under that can be read: physical memory
/// available (`MemAvailable`), the address-space limit (`ulimit -v`) less what is mapped, and
/// the cgroup's memory limit less its usage. `None` where none can be read (not Linux).
pub fn available_memory() -> Option<MemoryLimit> {
    let mut best: Option<MemoryLimit> = None;
    let mut offer = |bytes: Option<u64>, what: &'static str| {
        if let Some(bytes) = bytes {
            if best.is_none_or(|b| bytes < b.bytes) {
                best = Some(MemoryLimit { bytes, what });
            }
        }
    };
    offer(meminfo_available(), "physical memory available");
    offer(address_space_left(), "address-space limit (ulimit -v)");
    offer(cgroup_left(), "memory limit of this process's cgroup");
    best
}

fn read(path: &str) -> Option<String> {
    std::fs::read_to_string(path).ok()
}

/// The value in kB of a `Name:   123 kB` line, in bytes.
fn kb_field(text: &str, name: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with(name))?;
    let kb: u64 = line[name.len()..].split_whitespace().next()?.parse().ok()?;
    kb.checked_mul(1024)
}

fn meminfo_available() -> Option<u64> {
    kb_field(&read("/proc/meminfo")?, "MemAvailable:")
}

fn address_space_left() -> Option<u64> {
    let limits = read("/proc/self/limits")?;
    let line = limits
        .lines()
        .find(|l| l.starts_with("Max address space"))?;
    let soft = line["Max address space".len()..]
        .split_whitespace()
        .next()?;
    let limit: u64 = soft.parse().ok()?; // "unlimited" does not parse: no limit
    let mapped = kb_field(&read("/proc/self/status")?, "VmSize:").unwrap_or(0);
    Some(limit.saturating_sub(mapped))
}

fn cgroup_left() -> Option<u64> {
    // cgroup v2: the process's own group, from /proc/self/cgroup ("0::/path").
    let group = read("/proc/self/cgroup")?;
    let path = group.lines().find_map(|l| l.strip_prefix("0::"))?.trim();
    let dir = format!("/sys/fs/cgroup{}", if path == "/" { "" } else { path });
    let max: u64 = read(&format!("{dir}/memory.max"))?.trim().parse().ok()?; // "max": none
    let used: u64 = read(&format!("{dir}/memory.current"))
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or(0);
    Some(max.saturating_sub(used))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kb_fields_parse() {
        let text = "MemTotal:       24000000 kB\nMemAvailable:   12345 kB\n";
        assert_eq!(kb_field(text, "MemAvailable:"), Some(12345 * 1024));
        assert_eq!(kb_field(text, "Missing:"), None);
    }

    #[test]
    fn this_machine_reports_some_memory() {
        if cfg!(target_os = "linux") {
            let m = available_memory().expect("Linux has /proc/meminfo");
            assert!(m.bytes > 0, "{m:?}");
        }
    }
}

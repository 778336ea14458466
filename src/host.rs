//! What the host machine has to give: memory, read from the kernel.

/// The memory the kernel says new allocations can have without swapping (`MemAvailable` in
/// `/proc/meminfo`), in bytes; `None` where that cannot be read (not Linux).
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// The largest resident set this process has had (`VmHWM` in `/proc/self/status`), in bytes;
/// since the last [`reset_peak_memory`].
pub fn peak_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = text.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// Starts [`peak_memory`] again from the current resident set (Linux: `5` into
/// `/proc/self/clear_refs`); false where that is not possible.
pub fn reset_peak_memory() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

/// `bytes` in MiB, rounded up, for messages.
pub fn mib(bytes: u64) -> u64 {
    bytes.div_ceil(1 << 20)
}

#[cfg(test)]
mod tests {
    #[test]
    fn this_linux_machine_has_some_memory_available() {
        let bytes = super::available_memory().expect("/proc/meminfo");
        assert!(bytes > 1 << 20, "{bytes}");
        assert_eq!(super::mib(1), 1);
        assert_eq!(super::mib(3 << 20), 3);
    }
}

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

/// The bytes an unprivileged process may still write on the file system that holds `dir`
/// (`statvfs`: available blocks × fragment size); `None` where that cannot be read.
pub fn free_space(dir: &std::path::Path) -> Option<u64> {
    #[cfg(unix)]
    {
        let stats = rustix::fs::statvfs(dir).ok()?;
        Some(stats.f_bavail.saturating_mul(stats.f_frsize))
    }
    #[cfg(not(unix))]
    {
        let _ = dir;
        None
    }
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

    #[test]
    fn the_free_space_of_a_folder_is_what_df_says() {
        let dir = std::env::temp_dir();
        let free = super::free_space(&dir).expect("statvfs");
        let df = std::process::Command::new("df")
            .args(["-B1", "--output=avail"])
            .arg(&dir)
            .output()
            .expect("df");
        let text = String::from_utf8_lossy(&df.stdout);
        let said: u64 = text.lines().nth(1).unwrap().trim().parse().unwrap();
        // Other processes write meanwhile: within 1 GiB.
        assert!(free.abs_diff(said) < 1 << 30, "statvfs {free}, df {said}");
        assert_eq!(
            super::free_space(std::path::Path::new("/no/such/dir")),
            None
        );
    }
}

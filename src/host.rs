//! What the host machine has to give: memory, read from the kernel (and from the memory limit of
//! the control group the process runs in: a container, a CI runner, a Kubernetes pod).

use std::path::Path;

/// The memory new allocations can have without swapping or being killed, in bytes: the smaller of
/// what the kernel says the machine has available (`MemAvailable` in `/proc/meminfo`) and the
/// room left under the memory limits of this process's control group and its ancestors (cgroup
/// v2 `memory.max`, v1 `memory.limit_in_bytes`, less the group's working set: its usage less
/// its inactive file cache, as container runtimes count it); `None` where neither can be read
/// (not Linux).
pub fn available_memory() -> Option<u64> {
    let machine = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|text| {
            let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
            let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
            Some(kib * 1024)
        });
    let group = std::fs::read_to_string("/proc/self/cgroup")
        .ok()
        .and_then(|text| cgroup_room(&text, Path::new("/sys/fs/cgroup")));
    match (machine, group) {
        (Some(m), Some(g)) => Some(m.min(g)),
        (m, g) => m.or(g),
    }
}

/// A number in a cgroup file; `None` for "max" (no limit), a missing file or a limit so large
/// it is none (v1 writes 2⁶³ rounded down to a page).
fn cgroup_number(path: &Path) -> Option<u64> {
    let text = std::fs::read_to_string(path).ok()?;
    let value: u64 = text.trim().parse().ok()?;
    (value < 1 << 62).then_some(value)
}

/// The `key` line's value in a `memory.stat` file.
fn stat_value(path: &Path, key: &str) -> Option<u64> {
    let text = std::fs::read_to_string(path).ok()?;
    text.lines().find_map(|line| {
        let (k, v) = line.split_once(' ')?;
        (k == key).then(|| v.trim().parse().ok()).flatten()
    })
}

/// The least room under a memory limit of the control group named in `proc_self_cgroup` (the
/// text of `/proc/self/cgroup`) and its ancestors, with the cgroup file systems mounted at
/// `root` (v2 at `root` or `root/unified`, v1's memory controller at `root/memory`); `None`
/// when no level has a limit. A group's path as this file names it may not exist in a
/// container, whose own group is mounted as the root: every ancestor is tried.
pub fn cgroup_room(proc_self_cgroup: &str, root: &Path) -> Option<u64> {
    let mut least: Option<u64> = None;
    for line in proc_self_cgroup.lines() {
        let mut fields = line.splitn(3, ':');
        let (Some(id), Some(controllers), Some(path)) =
            (fields.next(), fields.next(), fields.next())
        else {
            continue;
        };
        // (mount points, limit file, usage file, inactive file cache key in memory.stat)
        let (bases, limit, usage, inactive) = if id == "0" && controllers.is_empty() {
            (
                vec![root.to_path_buf(), root.join("unified")],
                "memory.max",
                "memory.current",
                "inactive_file",
            )
        } else if controllers.split(',').any(|c| c == "memory") {
            (
                vec![root.join("memory")],
                "memory.limit_in_bytes",
                "memory.usage_in_bytes",
                "total_inactive_file",
            )
        } else {
            continue;
        };
        let mut group = Path::new(path.trim());
        loop {
            let relative = group.strip_prefix("/").unwrap_or(group);
            for base in &bases {
                let dir = base.join(relative);
                let Some(max) = cgroup_number(&dir.join(limit)) else {
                    continue;
                };
                let used = cgroup_number(&dir.join(usage)).unwrap_or(0);
                let cache = stat_value(&dir.join("memory.stat"), inactive).unwrap_or(0);
                let room = max.saturating_sub(used.saturating_sub(cache));
                least = Some(least.map_or(room, |l| l.min(room)));
            }
            match group.parent() {
                Some(parent) => group = parent,
                None => break,
            }
        }
    }
    least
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

    fn write(path: &std::path::Path, text: &str) {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, text).unwrap();
    }

    #[test]
    fn a_cgroup_v2_limit_bounds_the_memory_and_the_least_level_wins() {
        let root = tempfile::tempdir().unwrap();
        let group = root.path().join("ci/job");
        write(&group.join("memory.max"), "1073741824\n");
        write(&group.join("memory.current"), "536870912\n");
        write(
            &group.join("memory.stat"),
            "anon 1\ninactive_file 268435456\n",
        );
        // The parent's limit is looser; the root has none ("max").
        write(&root.path().join("ci/memory.max"), "4294967296\n");
        write(&root.path().join("memory.max"), "max\n");
        let room = super::cgroup_room("0::/ci/job\n", root.path());
        // 1 GiB less a working set of 512 MiB − 256 MiB of inactive cache.
        assert_eq!(room, Some(768 << 20));
        // No limit anywhere: nothing to say.
        assert_eq!(super::cgroup_room("0::/other\n", root.path()), None);
    }

    #[test]
    fn a_cgroup_v1_memory_limit_is_read_and_unlimited_is_none() {
        let root = tempfile::tempdir().unwrap();
        let group = root.path().join("memory/docker/abc");
        write(&group.join("memory.limit_in_bytes"), "2147483648\n");
        write(&group.join("memory.usage_in_bytes"), "1073741824\n");
        write(
            &group.join("memory.stat"),
            "cache 5\ntotal_inactive_file 0\n",
        );
        let text = "4:memory:/docker/abc\n3:cpu:/docker/abc\n";
        assert_eq!(super::cgroup_room(text, root.path()), Some(1 << 30));
        // A container sees its own group as the root of the mount.
        let root = tempfile::tempdir().unwrap();
        write(
            &root.path().join("memory/memory.limit_in_bytes"),
            "536870912\n",
        );
        assert_eq!(super::cgroup_room(text, root.path()), Some(512 << 20));
        write(
            &root.path().join("memory/memory.limit_in_bytes"),
            "9223372036854771712\n",
        );
        assert_eq!(super::cgroup_room(text, root.path()), None);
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

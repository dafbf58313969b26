//! Sizes refused before anything is allocated: an output that cannot fit in this machine's
//! memory, or whose ids would not fit in 32 bits, is a [`MeshError::TooLarge`] that says what
//! it would need, never an allocation failure (which aborts the process).

use super::{MeshError, MeshResult};

/// The memory this process may use, in bytes: the machine's physical memory plus swap (Linux
/// `/proc/meminfo`), or less where the process is held to less: what is left of its
/// address-space limit (`ulimit -v`, from `/proc/self/limits` less `VmSize`) or of its control
/// group's `memory.max` (a container's limit, less `memory.current`). `None` elsewhere or when unreadable, and then only the 32-bit limits apply.
fn memory_bytes() -> Option<(u128, String)> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let field = |name: &str| -> Option<u128> {
        let line = info.lines().find(|l| l.starts_with(name))?;
        line.split_whitespace().nth(1)?.parse::<u128>().ok().map(|kib| kib * 1024)
    };
    let machine = field("MemTotal:")? + field("SwapTotal:").unwrap_or(0);
    // What is left under a limit: the limit less what the process (or its group) uses now.
    let read_number = |path: &str| std::fs::read_to_string(path).ok().and_then(|text| text.trim().parse::<u128>().ok());
    let address_space = std::fs::read_to_string("/proc/self/limits").ok().and_then(|limits| {
        let line = limits.lines().find(|l| l.starts_with("Max address space"))?;
        let limit = line.split_whitespace().nth(3)?.parse::<u128>().ok()?; // "unlimited" does not parse
        let status = std::fs::read_to_string("/proc/self/status").ok()?;
        let used = status.lines().find(|l| l.starts_with("VmSize:"))?.split_whitespace().nth(1)?.parse::<u128>().ok()? * 1024;
        Some(limit.saturating_sub(used))
    });
    let control_group = read_number("/sys/fs/cgroup/memory.max")
        .map(|limit| limit.saturating_sub(read_number("/sys/fs/cgroup/memory.current").unwrap_or(0)));
    let gib = |bytes: u128| bytes as f64 / 2f64.powi(30);
    let limits = [
        Some((machine, format!("this machine has {:.1} GiB of memory and swap", gib(machine)))),
        address_space.map(|left| (left, format!("this process may take {:.1} GiB more under its address-space limit (ulimit -v)", gib(left)))),
        control_group.map(|left| (left, format!("this process's control group may take {:.1} GiB more (memory.max)", gib(left)))),
    ];
    limits.into_iter().flatten().min_by_key(|limit| limit.0)
}

/// Below this many bytes a request is not checked against the limits: reading them takes tens
/// of microseconds (three or four files of `/proc`), which a small call must not pay, and
/// filling this much takes milliseconds anyway.
const CHECKED_FROM_BYTES: u128 = 16 << 20;

/// Refuses `what` when its `bytes` exceed the machine's memory (requests under 16 MiB always
/// pass).
pub fn ensure_memory(bytes: u128, what: impl FnOnce() -> String) -> MeshResult<()> {
    if bytes < CHECKED_FROM_BYTES {
        return Ok(());
    }
    match memory_bytes() {
        Some((available, limit)) if bytes > available => {
            Err(MeshError::TooLarge { what: what(), needed: format!("{:.1} GiB", bytes as f64 / 2f64.powi(30)), limit })
        }
        _ => Ok(()),
    }
}

/// Refuses `what` when `count` ids would not fit in 32 bits.
pub fn ensure_u32_ids(count: u128, what: impl FnOnce() -> String) -> MeshResult<()> {
    if count > u32::MAX as u128 {
        let needed = if count == u128::MAX { "more than 10^38 ids".to_string() } else { format!("{count} ids") };
        return Err(MeshError::TooLarge { what: what(), needed, limit: "ids are 32-bit".into() });
    }
    Ok(())
}

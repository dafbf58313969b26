//! Sizes refused before anything is allocated: an output that cannot fit in this machine's
//! memory, or whose ids would not fit in 32 bits, is a [`MeshError::TooLarge`] that says what
//! it would need, never an allocation failure (which aborts the process).

use super::{MeshError, MeshResult};

/// The machine's physical memory plus swap in bytes (Linux `/proc/meminfo`; `None` elsewhere
/// or when unreadable, and then only the 32-bit limits apply).
fn memory_bytes() -> Option<u128> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let field = |name: &str| -> Option<u128> {
        let line = info.lines().find(|l| l.starts_with(name))?;
        line.split_whitespace().nth(1)?.parse::<u128>().ok().map(|kib| kib * 1024)
    };
    Some(field("MemTotal:")? + field("SwapTotal:").unwrap_or(0))
}

/// Refuses `what` when its `bytes` exceed the machine's memory.
pub fn ensure_memory(bytes: u128, what: impl FnOnce() -> String) -> MeshResult<()> {
    match memory_bytes() {
        Some(available) if bytes > available => Err(MeshError::TooLarge {
            what: what(),
            needed: format!("{:.1} GiB", bytes as f64 / 2f64.powi(30)),
            limit: format!("this machine has {:.1} GiB of memory and swap", available as f64 / 2f64.powi(30)),
        }),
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

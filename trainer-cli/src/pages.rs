//! The process's memory pages: small ones for the short commands.
//!
//! mimalloc (the global allocator, kept for training: see `lib.rs`) reserves its arena with
//! `MADV_HUGEPAGE`, so where the kernel's transparent huge pages are in `madvise` mode (as on
//! this project's machines) the first touch of each 2 MiB of the arena faults in and zeroes a
//! whole huge page. A command that evaluates 1 600 missions needs 26 MB; zeroing huge pages
//! cost it 37-46 ms of kernel time in a run of about a second, against 4-12 ms with small
//! pages (PERFORMANCE.md, round 15). Asking for small pages changes no result, only how the
//! kernel backs memory.

/// From here on, the kernel backs this process's memory with small pages only (Linux's
/// `PR_SET_THP_DISABLE`, which also covers the arena mimalloc reserved before `main`).
/// Returns whether the kernel took the request; elsewhere than Linux, does nothing (false).
pub fn use_small_pages() -> bool {
    #[cfg(target_os = "linux")]
    {
        // SAFETY: `prctl(PR_SET_THP_DISABLE, 1, 0, 0, 0)` only sets a flag on this process's
        // memory map; it reads and writes no memory of ours.
        #[allow(unsafe_code)]
        let status = unsafe { libc::prctl(libc::PR_SET_THP_DISABLE, 1, 0, 0, 0) };
        status == 0
    }
    #[cfg(not(target_os = "linux"))]
    {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whether the kernel backs this process's memory with small pages only
    /// (`PR_GET_THP_DISABLE`).
    #[cfg(target_os = "linux")]
    fn small_pages_only() -> bool {
        // SAFETY: `prctl(PR_GET_THP_DISABLE, 0, 0, 0, 0)` only reads a flag of this process.
        #[allow(unsafe_code)]
        let status = unsafe { libc::prctl(libc::PR_GET_THP_DISABLE, 0, 0, 0, 0) };
        status == 1
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn the_request_for_small_pages_is_taken_and_seen() {
        // A test thread shares the process: asking twice is harmless.
        assert!(use_small_pages());
        assert!(small_pages_only());
    }
}

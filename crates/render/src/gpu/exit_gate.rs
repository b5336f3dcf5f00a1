//! Exiting safely while devices are in use.
//!
//! Mesa's GL stack (EGL + llvmpipe) tears itself down when the process exits (its `atexit`
//! handlers and library destructors destroy the display, the screen and its threads). A thread
//! still inside a GL call at that moment uses freed memory: `process::exit` while another thread
//! renders on GL crashed (SIGSEGV / SIGABRT) in 3 of 20 runs of a minimal wgpu program on this
//! machine kind, and in 1 of 10 when EGL was merely initialised next to the Vulkan device that
//! rendered; a process whose devices were idle, leaked or dropped never did. That is the crash that
//! once kept `Auto` off GL ("EGL next to lavapipe crashed at exit").
//!
//! The gate: every use of a device (opening it, uploads, renders and read-backs, dropping its
//! resources) holds a shared lock, and an `atexit` handler registered after the first device opened
//! — so it runs before Mesa's, `atexit` handlers run in reverse order — takes the lock exclusively
//! and never gives it back: exit waits for the renders in flight, and no new one starts while
//! Mesa tears down (a thread that tries blocks until the process is gone). Tested by
//! `tests/exit_gate.rs`: processes that exit while worker threads render.

use std::sync::{Once, RwLock, RwLockReadGuard};

static GATE: RwLock<()> = RwLock::new(());
static ARMED: Once = Once::new();

/// Holds the gate open for one use of a device. Not re-entrant: take it once per public call.
pub(super) fn enter() -> RwLockReadGuard<'static, ()> {
    GATE.read().unwrap_or_else(|p| p.into_inner())
}

/// Registers the exit handler (once per process; call after a device opened).
pub(super) fn arm() {
    ARMED.call_once(|| {
        // SAFETY: `close` is an `extern "C" fn()` with no arguments that never unwinds.
        unsafe {
            libc::atexit(close);
        }
    });
}

extern "C" fn close() {
    // Poisoning does not matter here: the lock guards no data.
    let g = GATE.write().unwrap_or_else(|p| p.into_inner());
    std::mem::forget(g);
}

/// `T` dropped while holding the gate (its drop releases device resources).
pub(super) struct Gated<T>(std::mem::ManuallyDrop<T>);

impl<T> Gated<T> {
    /// Wraps `v`.
    pub fn new(v: T) -> Self {
        Self(std::mem::ManuallyDrop::new(v))
    }
}

impl<T> std::ops::Deref for Gated<T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.0
    }
}

impl<T> std::ops::DerefMut for Gated<T> {
    fn deref_mut(&mut self) -> &mut T {
        &mut self.0
    }
}

impl<T> Drop for Gated<T> {
    fn drop(&mut self) {
        let _g = enter();
        // SAFETY: dropped exactly once, here; never used again.
        unsafe { std::mem::ManuallyDrop::drop(&mut self.0) }
    }
}

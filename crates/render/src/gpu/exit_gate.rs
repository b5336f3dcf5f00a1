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

use std::sync::{Mutex, MutexGuard, Once, RwLock, RwLockReadGuard};

static GATE: RwLock<()> = RwLock::new(());
static ARMED: Once = Once::new();
/// Held by every use of a GL device (and every device opening): one GL call sequence at a time.
static GL: Mutex<()> = Mutex::new(());

/// One use of a device: the gate held open, and for GL devices the GL lock. Not re-entrant: take
/// it once per public call.
pub(super) struct Entered {
    // Fields drop in order: the GL lock before the gate.
    gl: Option<MutexGuard<'static, ()>>,
    _gate: RwLockReadGuard<'static, ()>,
}

impl Entered {
    /// Runs `f` with the GL lock let go (the gate stays held): CPU work between GL calls, such as
    /// decoding a mapped read-back, while another thread draws.
    pub(super) fn without_gl<R>(&mut self, f: impl FnOnce() -> R) -> R {
        let held = self.gl.take().is_some();
        let r = f();
        if held {
            self.gl = Some(GL.lock().unwrap_or_else(|p| p.into_inner()));
        }
        r
    }
}

/// Holds the gate open for one use of a device, and the GL lock when `gl` (a GL device, or a
/// device being opened).
///
/// Why GL uses are serialised: two threads rendering at once on their own llvmpipe GL contexts
/// crashed inside Mesa's draw (SIGSEGV in `swrast_dri.so` under `glDrawElements…`, one thread's
/// draw while the other's was in flight) in 8 of 140 runs of two threads × five frames with
/// glibc's `MALLOC_PERTURB_` set (freed and fresh memory filled with garbage), 0 of 140 with the
/// draws serialised and 0 of 40 with one thread; lavapipe (Vulkan) 0 of 40 with two threads. Memory
/// another thread frees under a draw is read: a race that usually reads stale but valid data, which
/// is not a thing to rely on. llvmpipe spreads each draw over every core already, so serialising
/// costs little (docs/benchmarks.md).
pub(super) fn enter(gl: bool) -> Entered {
    let gate = GATE.read().unwrap_or_else(|p| p.into_inner());
    let gl = gl.then(|| GL.lock().unwrap_or_else(|p| p.into_inner()));
    Entered { gl, _gate: gate }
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

/// Closes the gate for good: waits for the renders in flight; any later device use blocks until
/// the process is gone. Run by the `atexit` handler and, earlier, by `close_for_exit`.
///
/// Why not only the handler: `exit` runs handlers in reverse order of registration, and some are
/// registered after the first device opened (which one was not identified: destructors of C++
/// function-local statics, such as LLVM's in llvmpipe's shader compiler, are registered at first
/// use, at a later draw). One ran before the handler while a thread was in a draw: 2 of 40
/// children of `exit_while_threads_render_is_clean` crashed in `glReadPixels` with the main thread
/// still waiting in the handler for the gate.
pub(super) extern "C" fn close() {
    // Once: `close_for_exit` may have closed it already.
    if CLOSED.swap(true, std::sync::atomic::Ordering::SeqCst) {
        return;
    }
    // Poisoning does not matter here: the lock guards no data.
    let g = GATE.write().unwrap_or_else(|p| p.into_inner());
    std::mem::forget(g);
}

static CLOSED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// `T` dropped while holding the gate, and the GL lock for a GL device's `T` (its drop releases
/// device resources).
pub(super) struct Gated<T>(std::mem::ManuallyDrop<T>, bool);

impl<T> Gated<T> {
    /// Wraps `v`, made on a GL device when `gl`.
    pub fn new(v: T, gl: bool) -> Self {
        Self(std::mem::ManuallyDrop::new(v), gl)
    }

    /// Whether `T` lives on a GL device.
    pub fn gl(&self) -> bool {
        self.1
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
        let _g = enter(self.1);
        // SAFETY: dropped exactly once, here; never used again.
        unsafe { std::mem::ManuallyDrop::drop(&mut self.0) }
    }
}

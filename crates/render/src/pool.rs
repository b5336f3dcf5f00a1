//! Worker threads that end before the process does.
//!
//! A thread that used a device on GL owns per-thread state of the EGL loader (libglvnd's
//! `libEGL.so.1`), freed by a thread-specific-data destructor when the thread ends. A thread that
//! ends while the process exits runs that destructor at the same time as the loader's library
//! destructor (`_dl_fini`) frees the same state: a use-after-free, seen as glibc's "corrupted size
//! vs. prev_size in fastbins" abort or a SIGSEGV after complete results (a core dump showed the
//! ending thread in `__nptl_deallocate_tsd` → `libEGL.so.1` while the main thread was in
//! `_dl_fini` → `libEGL.so.1`). A dropped rayon pool does exactly that: its threads end on their
//! own, after `drop` returned, while the main thread goes on to exit. The exit gate
//! (`gpu::exit_gate`) cannot help: the race is in the thread's end, not in a device call.
//!
//! [`WorkerPool`] is a rayon pool whose drop waits for its threads to have ended (`join`, which
//! returns only after the thread's destructors ran). Threads that stay alive until the process
//! ends (rayon's global pool) are safe: a thread alive at exit runs no destructors.

use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

/// A rayon thread pool whose threads have ended when it is dropped (see the module docs).
pub struct WorkerPool {
    pool: Option<rayon::ThreadPool>,
    threads: Arc<Mutex<Vec<JoinHandle<()>>>>,
}

impl WorkerPool {
    /// `n` threads (at least 1) named `{name}-{i}`.
    pub fn new(n: usize, name: &str) -> Result<Self, rayon::ThreadPoolBuildError> {
        let threads: Arc<Mutex<Vec<JoinHandle<()>>>> = Arc::default();
        let (held, name) = (threads.clone(), name.to_string());
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .spawn_handler(move |t| {
                let mut b = std::thread::Builder::new().name(format!("{name}-{}", t.index()));
                if let Some(size) = t.stack_size() {
                    b = b.stack_size(size);
                }
                let h = b.spawn(move || t.run())?;
                held.lock().unwrap_or_else(|p| p.into_inner()).push(h);
                Ok(())
            })
            .build()?;
        Ok(Self { pool: Some(pool), threads })
    }

    /// Runs `f` in the pool (rayon's `ThreadPool::install`).
    pub fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        self.pool.as_ref().expect("the pool lives until drop").install(f)
    }

    /// The number of threads.
    pub fn threads(&self) -> usize {
        self.pool.as_ref().map_or(0, |p| p.current_num_threads())
    }
}

impl Drop for WorkerPool {
    fn drop(&mut self) {
        // Dropping the pool tells its threads to end; joining waits until they have.
        drop(self.pool.take());
        let threads = std::mem::take(&mut *self.threads.lock().unwrap_or_else(|p| p.into_inner()));
        for t in threads {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// Thread-local state whose destructor counts itself: what the EGL loader's per-thread state
    /// is to a GL thread (a thread-specific-data destructor that runs as the thread ends).
    struct Counted(&'static AtomicUsize);
    impl Drop for Counted {
        fn drop(&mut self) {
            self.0.fetch_add(1, Ordering::SeqCst);
        }
    }
    thread_local! {
        static STATE: std::cell::RefCell<Option<Counted>> = const { std::cell::RefCell::new(None) };
    }

    #[test]
    fn the_threads_destructors_have_run_when_the_pool_drops() {
        // (The kernel's /proc/self/task can still list a thread for a moment after `join`
        // returned: the tid futex join waits on is cleared before the task is unhashed. What the
        // pool promises, and what the exit race needs, is that the destructors have run.)
        for round in 0..20 {
            let ended: &'static AtomicUsize = Box::leak(Box::new(AtomicUsize::new(0)));
            let pool = WorkerPool::new(3, "pool-test").unwrap();
            assert_eq!(pool.threads(), 3);
            // Each thread's kernel id, from the thread itself, and a counted thread-local there.
            let mut tids: Vec<i64> = pool.install(|| {
                rayon::broadcast(|_| {
                    STATE.with(|s| *s.borrow_mut() = Some(Counted(ended)));
                    // SAFETY: gettid has no preconditions.
                    unsafe { libc::gettid() as i64 }
                })
            });
            tids.sort_unstable();
            tids.dedup();
            assert_eq!(tids.len(), 3, "round {round}: three distinct threads");
            assert_eq!(ended.load(Ordering::SeqCst), 0, "round {round}: threads alive before the drop");
            drop(pool);
            // A plain rayon pool's threads usually have not ended yet at this point (they end on
            // their own after its drop returns): this count would be below 3.
            assert_eq!(ended.load(Ordering::SeqCst), 3, "round {round}: destructors run by the time drop returned");
        }
    }
}

//! An agent's processes as one unit: each agent command runs in a process group of its own, and
//! ending the agent ends the whole group — a polite `SIGTERM`, a short grace period, then
//! `SIGKILL` — so that what the command started (`sh -c "python agent.py"`, `cmd & wait`) does not
//! outlive it. While groups are alive, `SIGINT` and `SIGTERM` to modnav end them too before modnav
//! dies of the signal (the handler is installed when the first group starts, and only where the
//! signal's disposition is still the default, so a host with its own handler — Python — keeps it).

use std::process::{Child, Command};
use std::sync::atomic::{AtomicI32, Ordering};
use std::sync::Once;
use std::time::{Duration, Instant};

/// How long a group has between `SIGTERM` and `SIGKILL`.
pub const GRACE: Duration = Duration::from_millis(500);

/// Process groups of live agents (0 = a free slot), read by the signal handler: atomics only, no
/// allocation or lock there.
static GROUPS: [AtomicI32; 256] = [const { AtomicI32::new(0) }; 256];
static HANDLER: Once = Once::new();

/// An agent command started in its own process group.
pub struct AgentProcess {
    /// The group leader: the `sh -c` that runs the command (its pid is the group id).
    pub child: Child,
    pgid: i32,
    slot: Option<usize>,
}

impl AgentProcess {
    /// Starts `cmd` (stdio as set on it) as the leader of a new process group.
    pub fn spawn(mut cmd: Command) -> std::io::Result<Self> {
        use std::os::unix::process::CommandExt;
        HANDLER.call_once(install_handler);
        let child = cmd.process_group(0).spawn()?;
        let pgid = child.id() as i32;
        let slot = GROUPS.iter().position(|g| g.compare_exchange(0, pgid, Ordering::SeqCst, Ordering::SeqCst).is_ok());
        Ok(Self { child, pgid, slot })
    }

    /// The process group id (the leader's pid).
    pub fn pgid(&self) -> i32 {
        self.pgid
    }

    /// The leader's exit status once it exits, waiting at most `limit`.
    pub fn exit_within(&mut self, limit: Duration) -> Option<std::process::ExitStatus> {
        let t0 = Instant::now();
        loop {
            if let Ok(Some(s)) = self.child.try_wait() {
                return Some(s);
            }
            if t0.elapsed() >= limit {
                return None;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }

    /// Ends every process of the group: `SIGTERM`, up to [`GRACE`] for them to exit, then
    /// `SIGKILL`; returns once the leader is reaped and no process of the group is left (or,
    /// for a process that cannot die — stuck in the kernel — after one more second).
    pub fn terminate(mut self) {
        self.end();
    }

    fn end(&mut self) {
        if self.pgid <= 0 {
            return;
        }
        signal_group(self.pgid, libc::SIGTERM);
        let t0 = Instant::now();
        while t0.elapsed() < GRACE {
            let _ = self.child.try_wait();
            if !group_alive(self.pgid) {
                break;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        signal_group(self.pgid, libc::SIGKILL);
        let _ = self.child.wait();
        let t1 = Instant::now();
        while group_alive(self.pgid) && t1.elapsed() < Duration::from_secs(1) {
            std::thread::sleep(Duration::from_millis(5));
        }
        if let Some(s) = self.slot.take() {
            GROUPS[s].store(0, Ordering::SeqCst);
        }
        self.pgid = 0;
    }
}

impl Drop for AgentProcess {
    fn drop(&mut self) {
        self.end();
    }
}

fn signal_group(pgid: i32, sig: i32) {
    // SAFETY: kill has no memory preconditions; a negative pid names the process group, and
    // pgid > 0 is a group this process created (its leader is our child).
    unsafe {
        libc::kill(-pgid, sig);
    }
}

/// True while some process of the group exists (a zombie leader counts until it is reaped).
fn group_alive(pgid: i32) -> bool {
    // SAFETY: signal 0 only checks for existence.
    unsafe { libc::kill(-pgid, 0) == 0 }
}

extern "C" fn on_signal(sig: libc::c_int) {
    // Only async-signal-safe calls: kill, nanosleep, signal, raise.
    for g in &GROUPS {
        let p = g.load(Ordering::SeqCst);
        if p > 0 {
            // SAFETY: as in signal_group.
            unsafe { libc::kill(-p, libc::SIGTERM) };
        }
    }
    let grace = libc::timespec { tv_sec: 0, tv_nsec: GRACE.as_nanos() as libc::c_long };
    // SAFETY: nanosleep reads the timespec only; a null remainder is allowed.
    unsafe { libc::nanosleep(&grace, std::ptr::null_mut()) };
    for g in &GROUPS {
        let p = g.load(Ordering::SeqCst);
        if p > 0 {
            // SAFETY: as in signal_group.
            unsafe { libc::kill(-p, libc::SIGKILL) };
        }
    }
    // SAFETY: back to the default disposition, then the signal again: modnav ends as it would
    // have without the handler (killed by the signal, exit status 128 + sig).
    unsafe {
        libc::signal(sig, libc::SIG_DFL);
        libc::raise(sig);
    }
}

fn install_handler() {
    for sig in [libc::SIGINT, libc::SIGTERM] {
        // SAFETY: sigaction with a null new action only reads the current one; the new action is
        // a plain handler whose body is async-signal-safe (on_signal).
        unsafe {
            let mut old: libc::sigaction = std::mem::zeroed();
            if libc::sigaction(sig, std::ptr::null(), &mut old) != 0 || old.sa_sigaction != libc::SIG_DFL {
                continue;
            }
            let mut new: libc::sigaction = std::mem::zeroed();
            new.sa_sigaction = on_signal as *const () as libc::sighandler_t;
            libc::sigemptyset(&mut new.sa_mask);
            libc::sigaction(sig, &new, std::ptr::null_mut());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::process::Stdio;

    fn pids_in_group(pgid: i32) -> Vec<i32> {
        let mut out = vec![];
        for e in std::fs::read_dir("/proc").unwrap().flatten() {
            let Ok(pid) = e.file_name().to_string_lossy().parse::<i32>() else { continue };
            let Ok(stat) = std::fs::read_to_string(e.path().join("stat")) else { continue };
            // Fields after the command's closing parenthesis: state, ppid, pgrp, …
            let rest = &stat[stat.rfind(')').unwrap() + 2..];
            let f: Vec<&str> = rest.split_whitespace().collect();
            if f[2].parse::<i32>() == Ok(pgid) && f[0] != "Z" {
                out.push(pid);
            }
        }
        out
    }

    #[test]
    fn terminate_ends_the_children_the_command_started() {
        for cmd in ["sleep 3601 & sleep 3602 & wait", "trap '' TERM; sleep 3603 & wait", "exec sleep 3604"] {
            let mut c = Command::new("sh");
            c.arg("-c").arg(cmd).stdin(Stdio::null());
            let p = AgentProcess::spawn(c).unwrap();
            let g = p.pgid();
            let t0 = Instant::now();
            while pids_in_group(g).len() < if cmd.contains('&') { 2 } else { 1 } {
                assert!(t0.elapsed() < Duration::from_secs(5), "{cmd}: never started");
                std::thread::sleep(Duration::from_millis(10));
            }
            p.terminate();
            assert_eq!(pids_in_group(g), Vec::<i32>::new(), "{cmd}: processes of group {g} outlived terminate");
        }
    }
}

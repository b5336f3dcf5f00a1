//! Process exit while worker threads render: Mesa's GL teardown at exit used to crash them
//! (SIGSEGV / SIGABRT in about one exit in seven on llvmpipe); and two threads rendering at once,
//! then ending as the process exits. The tests run themselves as child processes, many times, on
//! each backend; every child must exit with status 0.

use modnav_core::{Intrinsics, Pose};
use modnav_render::{Backend, Renderer, Sensors, WorkerPool};
use std::process::Command;
use std::time::Duration;

const CHILD: &str = "MODNAV_EXIT_GATE_CHILD";
const POOL_CHILD: &str = "MODNAV_EXIT_GATE_POOL_CHILD";

/// The backends that open an adapter here (a missing one is reported, and skipped where allowed).
fn backends_here() -> Vec<&'static str> {
    ["gl", "vulkan"]
        .into_iter()
        .filter(|b| {
            modnav_testkit::available(&format!("a {b} adapter"), Renderer::new(Backend::parse(b).unwrap())).is_some()
        })
        .collect()
}

/// Runs this test binary's `test` as a child process with the environment `vars`.
fn run_child(test: &str, vars: &[(&str, String)]) -> std::process::Output {
    let mut c = Command::new(std::env::current_exe().unwrap());
    c.args(["--exact", test, "--nocapture"]);
    for (k, v) in vars {
        c.env(k, v);
    }
    c.output().unwrap()
}

/// A stage of a few generated rooms, loaded once per child.
fn scene() -> modnav_scene::Scene {
    let dir = tempfile::tempdir().unwrap();
    let g = modnav_scene::synth::generate(
        &modnav_scene::synth::GenOptions { seed: 5, rooms: 2, floors: 1, detail: 1 },
        dir.path(),
    )
    .unwrap();
    modnav_scene::load_scene(&g.scene_instance, None).unwrap()
}

/// The child: two threads render RGB + depth + semantic in a loop; the main thread exits after
/// `MODNAV_EXIT_GATE_CHILD` milliseconds, mid-render.
fn child(backend: Backend, after_ms: u64) -> ! {
    let scene = std::sync::Arc::new(scene());
    for t in 0..2 {
        let scene = scene.clone();
        std::thread::spawn(move || {
            let mut r = Renderer::new(backend).expect("the parent checked the adapter");
            let g = r.upload(&scene);
            let k = Intrinsics::from_hfov_deg(160, 120, 79.0).unwrap();
            let mut yaw = t as f32;
            loop {
                yaw += 0.1;
                let pose = Pose::from_yaw(glam::Vec3::new(1.0, 1.25, 1.0), yaw);
                let _ = r.render_sensors(&g, &pose, &k, Sensors::ALL);
            }
        });
    }
    std::thread::sleep(Duration::from_millis(after_ms));
    // As `modnav` does when a command is done (the `atexit` handler alone ran after handlers
    // registered by a later draw: 2 of 40 children crashed).
    modnav_render::close_for_exit();
    std::process::exit(0)
}

#[test]
fn exit_while_threads_render_is_clean() {
    if let Ok(v) = std::env::var(CHILD) {
        let (b, ms) = v.split_once(':').unwrap();
        child(Backend::parse(b).unwrap(), ms.parse().unwrap());
    }
    let mut ran = 0;
    for backend in backends_here() {
        for i in 0..12u64 {
            // Exit at different points of the threads' start-up and rendering.
            let ms = 150 + 70 * i;
            let out = run_child("exit_while_threads_render_is_clean", &[(CHILD, format!("{backend}:{ms}"))]);
            assert!(
                out.status.success(),
                "{backend}: the child exiting after {ms} ms ended with {:?}: {}",
                out.status,
                String::from_utf8_lossy(&out.stderr)
            );
            ran += 1;
        }
    }
    assert!(ran > 0 || !modnav_testkit::required(), "no backend ran");
}

/// The child of [`threads_rendering_at_once_then_ending_as_the_process_exits`]: a two-thread
/// [`WorkerPool`] whose threads each open a device and render `frames` frames at the same time;
/// the pool is dropped and the process exits at once.
fn pool_child(backend: Backend, frames: usize) -> ! {
    let scene = scene();
    let pool = WorkerPool::new(2, "exit-gate").unwrap();
    pool.install(|| {
        rayon::broadcast(|ctx| {
            let mut r = Renderer::new(backend).expect("the parent checked the adapter");
            let g = r.upload(&scene);
            let k = Intrinsics::from_hfov_deg(64, 48, 79.0).unwrap();
            for i in 0..frames {
                let pose = Pose::from_yaw(glam::Vec3::new(1.0, 1.25, 1.0), (ctx.index() * frames + i) as f32 * 0.1);
                r.render_sensors(&g, &pose, &k, Sensors::ALL).unwrap();
            }
        })
    });
    drop(pool);
    std::process::exit(0)
}

/// Two threads render at once on their own devices, then end as the process exits (as `modnav
/// eval`'s workers do). Children run with glibc's `MALLOC_PERTURB_` (freed and fresh memory
/// filled with garbage), which turns a read of memory another thread freed into a crash: on GL,
/// with the GL lock of `exit_gate::enter` taken out, 7 of 40 such children crashed inside Mesa's
/// draw (so 24 children miss it with probability < 1 %); with it, 0 of 60. (The exit-time race
/// that [`WorkerPool`] closes was not caught by this harness in 60 children without the join: its
/// own test, in `pool.rs`, checks that the threads have ended when the pool drops.)
#[test]
fn threads_rendering_at_once_then_ending_as_the_process_exits() {
    if let Ok(v) = std::env::var(POOL_CHILD) {
        let (b, frames) = v.split_once(':').unwrap();
        pool_child(Backend::parse(b).unwrap(), frames.parse().unwrap());
    }
    let children: usize = std::env::var("MODNAV_EXIT_GATE_CHILDREN").map_or(24, |v| v.parse().unwrap());
    let mut ran = 0;
    for backend in backends_here() {
        let mut failed = Vec::new();
        for _ in 0..children {
            let out = run_child(
                "threads_rendering_at_once_then_ending_as_the_process_exits",
                &[(POOL_CHILD, format!("{backend}:12")), ("MALLOC_PERTURB_", "165".into())],
            );
            if !out.status.success() {
                let err = String::from_utf8_lossy(&out.stderr);
                failed.push(format!(
                    "{:?} {}",
                    out.status,
                    err.lines().rfind(|l| !l.contains("wgpu_hal")).unwrap_or("")
                ));
            }
            ran += 1;
        }
        assert!(failed.is_empty(), "{backend}: {} of {children} children failed: {failed:?}", failed.len());
    }
    assert!(ran > 0 || !modnav_testkit::required(), "no backend ran");
}

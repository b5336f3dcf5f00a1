//! Process exit while worker threads render: Mesa's GL teardown at exit used to crash them
//! (SIGSEGV / SIGABRT in about one exit in seven on llvmpipe). The test runs itself as a child
//! process that starts two rendering threads on each backend and exits mid-render, many times; every
//! child must exit with status 0.

use modnav_core::{Intrinsics, Pose};
use modnav_render::{Backend, Renderer, Sensors};
use std::process::Command;
use std::time::Duration;

const CHILD: &str = "MODNAV_EXIT_GATE_CHILD";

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
    std::process::exit(0)
}

#[test]
fn exit_while_threads_render_is_clean() {
    let me = std::env::current_exe().unwrap();
    if let Ok(v) = std::env::var(CHILD) {
        let (b, ms) = v.split_once(':').unwrap();
        child(Backend::parse(b).unwrap(), ms.parse().unwrap());
    }
    let mut ran = 0;
    for backend in ["gl", "vulkan"] {
        if modnav_testkit::available(&format!("a {backend} adapter"), Renderer::new(Backend::parse(backend).unwrap()))
            .is_none()
        {
            continue;
        }
        for i in 0..12u64 {
            // Exit at different points of the threads' start-up and rendering.
            let ms = 150 + 70 * i;
            let out = Command::new(&me)
                .args(["--exact", "exit_while_threads_render_is_clean", "--nocapture"])
                .env(CHILD, format!("{backend}:{ms}"))
                .output()
                .unwrap();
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

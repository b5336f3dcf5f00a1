//! The shared sensor service: frames rendered through it from several client threads are
//! bit-identical to a renderer's own single renders, and concurrent clients share submissions.

use modnav_core::{Intrinsics, Pose};
use modnav_render::{Backend, Renderer, SensorService, Sensors};
use std::sync::Arc;
use std::time::Duration;

fn scene() -> modnav_scene::Scene {
    let dir = tempfile::tempdir().unwrap();
    let g = modnav_scene::synth::generate(
        &modnav_scene::synth::GenOptions { seed: 9, rooms: 2, floors: 1, detail: 1 },
        dir.path(),
    )
    .unwrap();
    modnav_scene::load_scene(&g.scene_instance, None).unwrap()
}

fn pose(client: usize, i: usize) -> Pose {
    Pose::from_yaw(glam::Vec3::new(1.0 + 0.2 * client as f32, 1.25, 1.0 + 0.1 * i as f32), 0.4 * i as f32)
}

#[test]
fn clients_get_their_own_frames_in_shared_batches() {
    let Some(own) = modnav_testkit::available("a wgpu adapter", Renderer::new(Backend::from_env().unwrap())) else {
        return;
    };
    let scene = Arc::new(scene());
    let k = Intrinsics::from_hfov_deg(96, 72, 79.0).unwrap();
    let rgbd = Sensors { rgb: true, depth: true, semantic: false };
    let service = SensorService::new(Renderer::new(Backend::from_env().unwrap()).unwrap(), Duration::from_millis(50));
    let (clients, frames) = (3usize, 8usize);
    let got: Vec<Vec<modnav_render::Frame>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..clients)
            .map(|c| {
                let (client, scene) = (service.client(), scene.clone());
                s.spawn(move || (0..frames).map(|i| client.render(&scene, &pose(c, i), &k, rgbd).unwrap()).collect())
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let mut own = own;
    let g = own.upload(&scene);
    for (c, fs) in got.iter().enumerate() {
        for (i, f) in fs.iter().enumerate() {
            let want = own.render_sensors(&g, &pose(c, i), &k, rgbd).unwrap();
            assert_eq!(f.rgb.data, want.rgb.data, "client {c} frame {i}: rgb");
            assert_eq!(f.depth.data, want.depth.data, "client {c} frame {i}: depth");
            assert!(f.semantic.data.is_empty(), "semantic was not asked for");
        }
    }
    let st = service.stats();
    assert_eq!(st.frames, clients * frames);
    // Three clients that each wait for their frame before the next: rounds gather all three.
    assert!(st.mean_batch() > 1.5, "{st:?}");
}

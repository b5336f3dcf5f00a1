#![no_main]
//! Fuzzes the scene-instance parser and validator.
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = modnav_scene::habitat::scene_instance::SceneInstance::parse(data, std::path::Path::new("fuzz.scene_instance.json"));
});

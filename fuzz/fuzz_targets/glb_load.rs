#![no_main]
//! Fuzzes the glTF/GLB loader (container, JSON, meshopt, quantized accessors, textures).
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = modnav_scene::gltf::load_gltf_bytes(data, std::path::Path::new("fuzz.glb"));
});

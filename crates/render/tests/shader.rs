//! `shaders/sensors.wgsl` parses and validates with naga (wgpu's own shader compiler front end),
//! without any graphics adapter, and has the entry points and override constants the pipelines use.

use naga::valid::{Capabilities, ValidationFlags, Validator};

#[test]
fn the_sensor_shader_validates_without_an_adapter() {
    let src = modnav_render::gpu::pipelines::SHADER;
    let module = naga::front::wgsl::parse_str(src).unwrap_or_else(|e| panic!("{}", e.emit_to_string(src)));
    Validator::new(ValidationFlags::all(), Capabilities::all())
        .validate(&module)
        .unwrap_or_else(|e| panic!("shaders/sensors.wgsl: {}", e.emit_to_string(src)));
    let entries: Vec<(&str, naga::ShaderStage)> =
        module.entry_points.iter().map(|e| (e.name.as_str(), e.stage)).collect();
    for (name, stage) in [
        ("vs_main", naga::ShaderStage::Vertex),
        ("fs_main", naga::ShaderStage::Fragment),
        ("fs_main_bits", naga::ShaderStage::Fragment),
    ] {
        assert!(entries.contains(&(name, stage)), "entry point {name} ({stage:?}) missing from {entries:?}");
    }
    // The override constants the pipelines set (`SHADE_RGB`, `TEXTURED`).
    let overrides: Vec<&str> = module.overrides.iter().filter_map(|(_, o)| o.name.as_deref()).collect();
    for name in ["SHADE_RGB", "TEXTURED"] {
        assert!(overrides.contains(&name), "override {name} missing from {overrides:?}");
    }
}

#[test]
fn a_broken_shader_is_rejected() {
    // The check can fail: a type error in an otherwise valid entry point.
    let bad = "@fragment fn f() -> @location(0) vec4<f32> { return 1.0; }";
    let ok = naga::front::wgsl::parse_str(bad)
        .ok()
        .map(|m| Validator::new(ValidationFlags::all(), Capabilities::all()).validate(&m).is_ok());
    assert_ne!(ok, Some(true));
}

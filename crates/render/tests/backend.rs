//! `Backend::Auto`'s choice on this machine, checked against what each backend offers on its own:
//! Vulkan when it opens an adapter (a GPU, else lavapipe), else GL.

use modnav_render::{Backend, Renderer};

#[test]
fn auto_prefers_vulkan_then_gl() {
    let Some(auto) = modnav_testkit::available("a wgpu adapter", Renderer::new(Backend::Auto)) else {
        return;
    };
    let vulkan = Renderer::new(Backend::Vulkan).ok().map(|r| r.adapter.clone());
    let gl = Renderer::new(Backend::Gl).ok().map(|r| r.adapter.clone());
    let expected = vulkan.clone().or(gl.clone());
    assert_eq!(Some(auto.adapter.clone()), expected, "vulkan: {vulkan:?}, gl: {gl:?}");
}

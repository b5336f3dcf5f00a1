//! `Backend::Auto`'s choice on this machine, checked against what each backend offers on its own:
//! a GPU through Vulkan when Vulkan has one, else GL when it opens, else Vulkan (lavapipe).

use modnav_render::{Backend, Renderer};

#[test]
fn auto_prefers_a_vulkan_gpu_then_gl_then_lavapipe() {
    let Some(auto) = modnav_testkit::available("a wgpu adapter", Renderer::new(Backend::Auto)) else {
        return;
    };
    let vulkan = Renderer::new(Backend::Vulkan).ok().map(|r| r.adapter.clone());
    let gl = Renderer::new(Backend::Gl).ok().map(|r| r.adapter.clone());
    // Adapter names are "<backend> <device type> '<name>'", e.g. "Vulkan Cpu 'llvmpipe …'".
    let vulkan_gpu = vulkan.as_ref().filter(|a| a.split(" ").nth(1).is_none_or(|t| t != "Cpu"));
    let expected = vulkan_gpu.cloned().or(gl.clone()).or(vulkan.clone());
    assert_eq!(Some(auto.adapter.clone()), expected, "vulkan: {vulkan:?}, gl: {gl:?}");
}

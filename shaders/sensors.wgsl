// modnav's sensor pass: one draw writes RGB (sRGB target), linear z-depth in metres (R32Float)
// and the instance id (R32Uint) for every pixel.

struct Camera {
    view_proj: mat4x4<f32>,
    // x: 1 = unlit (texture × factor only), y/z/w: unused
    flags: vec4<f32>,
};

struct Material {
    // Linear RGBA; whether a texture is sampled is the pipeline constant TEXTURED.
    base_color: vec4<f32>,
};

// 0 when the pipeline has no RGB target: texture sampling and lighting are compiled out.
override SHADE_RGB: f32 = 1.0;
// 1 for materials with a base-colour texture. A pipeline constant, not a uniform: software
// rasterisers run both sides of a branch under a mask, so a uniform flag would still sample.
override TEXTURED: f32 = 1.0;

@group(0) @binding(0) var<uniform> camera: Camera;
@group(1) @binding(0) var<uniform> material: Material;
@group(1) @binding(1) var base_tex: texture_2d<f32>;
@group(1) @binding(2) var base_sampler: sampler;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) instance: u32,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) view_z: f32,
    // Lambert + ambient factor, computed per vertex (Gouraud): one varying instead of a normal.
    @location(1) shade: f32,
    @location(2) uv: vec2<f32>,
    @location(3) @interpolate(flat) instance: u32,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    let world = vec4<f32>(v.position, 1.0);
    out.clip = camera.view_proj * world;
    // For a perspective projection clip.w is the distance along the optical axis (−z_view).
    out.view_z = out.clip.w;
    out.shade = 1.0;
    if (SHADE_RGB > 0.5 && camera.flags.x < 0.5) {
        let light = normalize(vec3<f32>(0.3, 1.0, 0.2));
        let n = v.normal * inverseSqrt(max(dot(v.normal, v.normal), 1e-20));
        out.shade = 0.35 + 0.65 * abs(dot(n, light));
    }
    out.uv = v.uv;
    out.instance = v.instance;
    return out;
}

struct FragOut {
    @location(0) color: vec4<f32>,
    @location(1) depth: f32,
    @location(2) semantic: u32,
};

fn shade(in: VertexOut) -> FragOut {
    var out: FragOut;
    // A branch on pipeline constants (uniform), so the implicit-derivative sample stays legal.
    var albedo = material.base_color;
    if (SHADE_RGB > 0.5 && TEXTURED > 0.5) {
        albedo = textureSample(base_tex, base_sampler, in.uv) * material.base_color;
    }
    out.color = vec4<f32>(albedo.rgb * in.shade, 1.0);
    out.depth = in.view_z;
    out.semantic = in.instance;
    return out;
}

@fragment
fn fs_main(in: VertexOut) -> FragOut {
    return shade(in);
}

// Where R32Float is not renderable (wgpu's GL backend), depth goes to an R32Uint target as the
// f32's bits: the same bytes read back, no precision lost.
struct FragOutBits {
    @location(0) color: vec4<f32>,
    @location(1) depth: u32,
    @location(2) semantic: u32,
};

@fragment
fn fs_main_bits(in: VertexOut) -> FragOutBits {
    let o = shade(in);
    var out: FragOutBits;
    out.color = o.color;
    out.depth = bitcast<u32>(o.depth);
    out.semantic = o.semantic;
    return out;
}

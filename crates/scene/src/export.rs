//! Writing triangle soups (e.g. a navmesh's surface) for viewers: OBJ text is
//! [`TriangleSoup::to_obj`]; GLB here, through the generator's validated GLB writer.

use crate::synth::geometry::MeshBuilder;
use crate::synth::glb_writer::{write_glb, GlbMaterial};
use glam::{Vec2, Vec3};
use modnav_core::TriangleSoup;

/// GLB bytes of `soup` as one mesh named `name` with one untextured material of linear RGBA
/// `base_color`; vertex normals are the area-weighted normals of the triangles around each vertex.
pub fn soup_glb(name: &str, soup: &TriangleSoup, base_color: [f32; 4]) -> Vec<u8> {
    let mut normals = vec![Vec3::ZERO; soup.positions.len()];
    for t in &soup.triangles {
        let [a, b, c] = t.map(|i| soup.positions[i as usize]);
        let n = (b - a).cross(c - a);
        for i in t {
            normals[*i as usize] += n;
        }
    }
    let mesh = MeshBuilder {
        positions: soup.positions.clone(),
        normals: normals.into_iter().map(|n| if n == Vec3::ZERO { Vec3::Y } else { n.normalize() }).collect(),
        uvs: vec![Vec2::ZERO; soup.positions.len()],
        indices: soup.triangles.iter().flatten().copied().collect(),
    };
    let mat = GlbMaterial { name: name.into(), base_color, texture_png: None };
    write_glb(name, &[(mesh, 0)], &[mat])
}

//! Which meshes a view draws, and in which order: frustum culling by bounding box, nearest first.

/// Whether the box `[min, max]` lies entirely outside one of the frustum planes of `m` (view-projection).
pub(crate) fn outside_frustum(m: &glam::Mat4, min: glam::Vec3, max: glam::Vec3) -> bool {
    let r = [m.row(0), m.row(1), m.row(2), m.row(3)];
    // Left, right, bottom, top, near (z ≥ 0 in wgpu's NDC), far.
    let planes = [r[3] + r[0], r[3] - r[0], r[3] + r[1], r[3] - r[1], r[2], r[3] - r[2]];
    planes.iter().any(|p| {
        // The box corner farthest along the plane normal.
        let c = glam::Vec3::new(
            if p.x >= 0.0 { max.x } else { min.x },
            if p.y >= 0.0 { max.y } else { min.y },
            if p.z >= 0.0 { max.z } else { min.z },
        );
        p.truncate().dot(c) + p.w < 0.0
    })
}

/// The boxes (index, min, max) visible from view-projection `vp` with the eye at `eye`, into
/// `order` as (distance key, index), nearest first: the depth test then rejects hidden fragments
/// before they are shaded (software rasterisers gain most at high resolutions). A box around the
/// eye (the stage's rooms) goes last: it lies behind the rest.
pub(super) fn visible_nearest_first(
    boxes: impl Iterator<Item = (usize, glam::Vec3, glam::Vec3)>,
    vp: &glam::Mat4,
    eye: glam::Vec3,
    order: &mut Vec<(u32, u32)>,
) {
    order.clear();
    order.extend(boxes.filter(|(_, min, max)| !outside_frustum(vp, *min, *max)).map(|(j, min, max)| {
        let near = eye.clamp(min, max);
        let dist = if near == eye { f32::INFINITY } else { (near - eye).length_squared() };
        (dist.to_bits(), j as u32)
    }));
    order.sort_unstable();
}

//! Sensors against values computed by hand and against the ray-cast reference.

use glam::{Quat, Vec2, Vec3};
use modnav_core::{DepthF32, Intrinsics, Pose, SemanticU32};
use modnav_render::{CpuRasterizer, RaycastSensor, Renderer};
use modnav_scene::synth::geometry::MeshBuilder;
use modnav_scene::{Aabb, Material, Mesh, MotionType, ObjectInstance, Owner, Scene, Texture};

fn renderer() -> Option<Renderer> {
    modnav_testkit::available("a wgpu adapter", Renderer::from_env())
}

fn mesh_of(b: &MeshBuilder, material: usize) -> Mesh {
    Mesh {
        name: String::new(),
        positions: b.positions.clone(),
        normals: b.normals.clone(),
        uvs: b.uvs.clone(),
        triangles: b.indices.chunks(3).map(|t| [t[0], t[1], t[2]]).collect(),
        material,
    }
}

/// A scene of `parts` (mesh, material, object index or stage).
fn scene(parts: Vec<(MeshBuilder, usize, Option<u32>)>, materials: Vec<Material>, textures: Vec<Texture>) -> Scene {
    let mut s = Scene { materials, textures, ..Default::default() };
    for (b, mat, obj) in parts {
        let owner = match obj {
            None => Owner::Stage,
            Some(id) => {
                s.objects.push(ObjectInstance {
                    id,
                    template: format!("t{id}"),
                    category: "box".into(),
                    name: "box".into(),
                    semantic_id: 0,
                    transform: glam::Mat4::IDENTITY,
                    aabb: Aabb::from_points(b.positions.iter().copied()),
                    motion_type: MotionType::Static,
                });
                Owner::Object(s.objects.len() - 1)
            }
        };
        s.meshes.push(mesh_of(&b, mat));
        s.owners.push(owner);
    }
    s
}

/// A generated single-floor apartment (written to a temporary folder and loaded back).
fn generated(seed: u64, rooms: u32) -> Scene {
    let dir = tempfile::tempdir().unwrap();
    let g = modnav_scene::synth::generate(
        &modnav_scene::synth::GenOptions { seed, rooms, floors: 1, detail: 1 },
        dir.path(),
    )
    .unwrap();
    modnav_scene::load_scene(&g.scene_instance, None).unwrap()
}

/// A 2×2 m quad at depth `z` facing the camera, UV (0,0) at its top-left corner (x = −1, y = +1),
/// rendered from the origin at 256²/90°.
fn render_textured_quad(r: &mut Renderer, z: f32, mat: Material, tex: Texture) -> modnav_render::Frame {
    let q = MeshBuilder {
        positions: vec![
            Vec3::new(-1.0, 1.0, z),
            Vec3::new(1.0, 1.0, z),
            Vec3::new(1.0, -1.0, z),
            Vec3::new(-1.0, -1.0, z),
        ],
        normals: vec![Vec3::Z; 4],
        uvs: vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(1.0, 1.0), Vec2::new(0.0, 1.0)],
        indices: vec![0, 3, 2, 0, 2, 1],
    };
    let s = scene(vec![(q, 0, None)], vec![mat], vec![tex]);
    let gpu = r.upload(&s);
    let k = Intrinsics::from_hfov_deg(256, 256, 90.0).unwrap();
    r.render(&gpu, &Pose::IDENTITY, &k).unwrap()
}

fn grey() -> Vec<Material> {
    vec![Material::default()]
}

#[test]
fn wall_at_known_distance_gives_that_z_depth_everywhere() {
    let Some(mut r) = renderer() else { return };
    let mut wall = MeshBuilder::default();
    wall.aabox(Vec3::new(-20.0, -20.0, -3.5), Vec3::new(20.0, 20.0, -3.0), 1);
    let s = scene(vec![(wall, 0, None)], grey(), vec![]);
    let gpu = r.upload(&s);
    for (w, h, hfov) in [(640, 480, 79.0), (256, 256, 90.0)] {
        let k = Intrinsics::from_hfov_deg(w, h, hfov).unwrap();
        let f = r.render(&gpu, &Pose::IDENTITY, &k).unwrap();
        let worst = f.depth.data.iter().map(|d| (d - 3.0).abs()).fold(0f32, f32::max);
        assert!(worst < 1e-3, "{w}x{h}: z-depth off by {worst} m ({})", r.adapter);
        let (rd, _) = RaycastSensor::new(&s).unwrap().render(&Pose::IDENTITY, &k);
        assert!(rd.data.iter().all(|d| (d - 3.0).abs() < 1e-4));
    }
}

/// A 4 cm cube (id 7) at a known camera-frame point, seen from a turned and moved camera at
/// 640×480/79° and 256²/90°: `render` must put it on the pinhole pixel, its centroid within a pixel.
fn check_pinhole_projection(mut render: impl FnMut(&Scene, &Pose, &Intrinsics) -> SemanticU32) {
    for (w, h, hfov) in [(640u32, 480u32, 79.0f32), (256, 256, 90.0)] {
        let k = Intrinsics::from_hfov_deg(w, h, hfov).unwrap();
        // Up and to the right, 4 m ahead; the cube sits at the world point pose · p.
        let p = Vec3::new(0.9, 0.6, -4.0);
        let pose = Pose::new(Vec3::new(1.0, 1.5, -2.0), Quat::from_rotation_y(0.7));
        let mut b = MeshBuilder::default();
        let c = pose.transform_point(p);
        b.aabox(c - Vec3::splat(0.02), c + Vec3::splat(0.02), 1);
        let ids = render(&scene(vec![(b, 0, Some(7))], grey(), vec![]), &pose, &k);
        // Pinhole by hand: u = W/2 + f·x/(−z), v = H/2 − f·y/(−z).
        let fl = (w as f32 / 2.0) / (hfov.to_radians() / 2.0).tan();
        let uv = Vec2::new(w as f32 / 2.0 + fl * p.x / 4.0, h as f32 / 2.0 - fl * p.y / 4.0);
        let (u, v) = (uv.x.floor() as u32, uv.y.floor() as u32);
        assert_eq!(ids.get(u, v), Some(&7), "{w}x{h}: expected the cube at pixel ({u}, {v})");
        let px: Vec<(f32, f32)> = (0..w * h)
            .filter(|i| ids.data[*i as usize] == 7)
            .map(|i| ((i % w) as f32 + 0.5, (i / w) as f32 + 0.5))
            .collect();
        let n = px.len() as f32;
        let (cx, cy) = (px.iter().map(|p| p.0).sum::<f32>() / n, px.iter().map(|p| p.1).sum::<f32>() / n);
        assert!(n > 0.0 && (cx - uv.x).abs() < 1.0 && (cy - uv.y).abs() < 1.0, "centroid ({cx}, {cy}) vs {uv:?}");
    }
}

#[test]
fn a_point_projects_to_the_pinhole_pixel() {
    let Some(mut r) = renderer() else { return };
    check_pinhole_projection(|s, pose, k| {
        let gpu = r.upload(s);
        r.render(&gpu, pose, k).unwrap().semantic
    });
}

#[test]
fn srgb_mid_grey_and_checker_orientation() {
    let Some(mut r) = renderer() else { return };
    r.set_unlit(true);
    // An 8×8 texture in 4×4 quadrants: top-left red, top-right green, bottom-left blue,
    // bottom-right sRGB mid-grey (128). Quadrant centres sample four equal texels, so filtering
    // cannot blend colours there.
    let quadrant = |x: u32, y: u32| match (x < 4, y < 4) {
        (true, true) => [255u8, 0, 0, 255],
        (false, true) => [0, 255, 0, 255],
        (true, false) => [0, 0, 255, 255],
        (false, false) => [128, 128, 128, 255],
    };
    let tex = Texture {
        name: "checker".into(),
        width: 8,
        height: 8,
        rgba8: (0..64).flat_map(|i| quadrant(i % 8, i / 8)).collect(),
    };
    let mat = Material { name: "c".into(), base_color: [1.0; 4], base_color_texture: Some(0), double_sided: true };
    // The quad at z = −2.
    let f = render_textured_quad(&mut r, -2.0, mat, tex);
    // The quad spans pixels 64..192; the quadrant centres sit at pixels 96 and 160.
    let at = |x, y| *f.rgb.get(x, y).unwrap();
    let close = |a: [u8; 3], b: [u8; 3]| a.iter().zip(b).all(|(x, y)| (*x as i32 - y as i32).abs() <= 2);
    assert!(close(at(96, 96), [255, 0, 0]), "top-left {:?}", at(96, 96));
    assert!(close(at(159, 96), [0, 255, 0]), "top-right {:?}", at(159, 96));
    assert!(close(at(96, 159), [0, 0, 255]), "bottom-left {:?}", at(96, 159));
    assert!(close(at(159, 159), [128, 128, 128]), "sRGB mid-grey reads back as {:?}", at(159, 159));
}

/// The standard sRGB transfer functions (IEC 61966-2-1), written out here independently of the renderer.
fn encode_srgb(v: f32) -> f32 {
    if v <= 0.0031308 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

fn decode_srgb(v: f32) -> f32 {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

#[test]
fn lambert_and_ambient_lighting_of_untextured_and_textured_quads() {
    let Some(mut r) = renderer() else { return };
    // The quad faces +Z; the light comes from normalize(0.3, 1, 0.2); shade = 0.35 + 0.65·|n·l|.
    let shade = 0.35 + 0.65 * 0.2 / (0.3f32 * 0.3 + 1.0 + 0.2 * 0.2).sqrt();
    let solid = |v: u8| Texture { name: "solid".into(), width: 2, height: 2, rgba8: [v, v, v, 255].repeat(4) };
    let centre = |f: &modnav_render::Frame| f.rgb.get(128, 128).copied().unwrap();
    // Untextured: linear base colour 0.5 (the white texture bound beside it is not sampled).
    let mat =
        Material { name: "m".into(), base_color: [0.5, 0.5, 0.5, 1.0], base_color_texture: None, double_sided: true };
    let want = (encode_srgb(0.5 * shade) * 255.0).round();
    let got = centre(&render_textured_quad(&mut r, -2.0, mat, solid(0)));
    assert!(got.iter().all(|&c| (c as f32 - want).abs() <= 2.0), "untextured: {got:?}, expected {want}");
    // Textured: sRGB 200 decoded to linear, times the base colour 0.8, times the shade.
    let mat = Material {
        name: "t".into(),
        base_color: [0.8, 0.8, 0.8, 1.0],
        base_color_texture: Some(0),
        double_sided: true,
    };
    let want = (encode_srgb(decode_srgb(200.0 / 255.0) * 0.8 * shade) * 255.0).round();
    let got = centre(&render_textured_quad(&mut r, -2.0, mat, solid(200)));
    assert!(got.iter().all(|&c| (c as f32 - want).abs() <= 2.0), "textured: {got:?}, expected {want}");
}

/// Depth and semantic of `render` against the ray-cast reference from six poses in a generated
/// apartment, one-pixel silhouette edges excluded: (median |Δdepth|, share within 2 cm, share of equal ids).
fn agreement_with_reference(
    mut render: impl FnMut(&Scene, &Pose, &Intrinsics) -> (DepthF32, SemanticU32),
) -> (f32, f32, f32, usize) {
    let s = generated(4, 4);
    let reference = RaycastSensor::new(&s).unwrap();
    let k = Intrinsics::from_hfov_deg(160, 120, 79.0).unwrap();
    let b = s.bounds();
    let (mut errs, mut sem_ok, mut sem_n) = (Vec::new(), 0usize, 0usize);
    for i in 0..6 {
        let t = i as f32 / 6.0;
        let pos = Vec3::new(
            b.min.x + (b.max.x - b.min.x) * (0.25 + 0.5 * t),
            1.2,
            b.min.z + (b.max.z - b.min.z) * (0.3 + 0.4 * (1.0 - t)),
        );
        let pose = Pose::new(pos, Quat::from_rotation_y(i as f32 * 1.1) * Quat::from_rotation_x(-0.2));
        let (depth, semantic) = render(&s, &pose, &k);
        let (rd, rs) = reference.render(&pose, &k);
        for y in 1..k.height - 1 {
            for x in 1..k.width - 1 {
                // Skip one-pixel silhouette edges: a depth jump or an id change next to the pixel.
                let c = rd.get(x, y).copied().unwrap();
                let edge = [(1i32, 0i32), (-1, 0), (0, 1), (0, -1)].iter().any(|(dx, dy)| {
                    let (nx, ny) = ((x as i32 + dx) as u32, (y as i32 + dy) as u32);
                    (rd.get(nx, ny).unwrap() - c).abs() > 0.05 * c.max(1.0) || rs.get(nx, ny) != rs.get(x, y)
                });
                if edge || c == 0.0 {
                    continue;
                }
                errs.push((depth.get(x, y).unwrap() - c).abs());
                sem_n += 1;
                sem_ok += (semantic.get(x, y) == rs.get(x, y)) as usize;
            }
        }
    }
    errs.sort_by(f32::total_cmp);
    let median = errs[errs.len() / 2];
    let within = errs.iter().filter(|e| **e < 0.02).count() as f32 / errs.len() as f32;
    (median, within, sem_ok as f32 / sem_n as f32, errs.len())
}

#[test]
fn depth_and_semantic_agree_with_the_ray_cast_reference_on_a_generated_scene() {
    let Some(mut r) = renderer() else { return };
    let mut uploaded = None;
    let (median, within, sem, n) = agreement_with_reference(|s, pose, k| {
        let gpu = uploaded.get_or_insert_with(|| r.upload(s));
        let f = r.render(gpu, pose, k).unwrap();
        (f.depth, f.semantic)
    });
    eprintln!(
        "{}: median {median} m, {:.3} % within 2 cm, semantic {:.3} % over {n} pixels",
        r.adapter,
        within * 100.0,
        sem * 100.0
    );
    assert!(median < 0.01 && within >= 0.99, "median {median} m, {:.2} % within 2 cm ({})", within * 100.0, r.adapter);
    assert!(sem >= 0.99, "semantic agreement {:.2} %", sem * 100.0);
}

#[test]
fn a_batch_renders_exactly_what_single_renders_do() {
    let Some(mut r) = renderer() else { return };
    let s = generated(5, 3);
    let gpu = r.upload(&s);
    let k = Intrinsics::from_hfov_deg(96, 72, 79.0).unwrap();
    let c = s.bounds().center();
    // More poses than one submission holds, so the batch is split.
    let poses: Vec<Pose> = (0..modnav_render::MAX_BATCH + 4)
        .map(|i| Pose::new(Vec3::new(c.x, 0.9, c.z), Quat::from_rotation_y(i as f32 * 0.37)))
        .collect();
    let batch = r.render_batch(&gpu, &poses, &k, modnav_render::Sensors::ALL).unwrap();
    assert_eq!(batch.len(), poses.len());
    for (p, b) in poses.iter().zip(&batch) {
        let one = r.render(&gpu, p, &k).unwrap();
        assert_eq!(b.rgb, one.rgb);
        assert_eq!(b.depth, one.depth);
        assert_eq!(b.semantic, one.semantic);
    }
    // Frames reused across calls come back the same as fresh ones.
    let mut reused = Vec::new();
    for _ in 0..2 {
        r.render_batch_into(&gpu, &poses, &k, modnav_render::Sensors::ALL, &mut reused).unwrap();
        assert_eq!(reused.len(), poses.len());
        assert!(reused
            .iter()
            .zip(&batch)
            .all(|(a, b)| a.rgb == b.rgb && a.depth == b.depth && a.semantic == b.semantic));
    }
    // Only what is asked for is drawn and read back, with the same values as when all three are.
    let d = r.render_batch(&gpu, &poses[..2], &k, modnav_render::Sensors { rgb: false, depth: true, semantic: false });
    let d = d.unwrap();
    assert_eq!((d[1].rgb.width, d[1].depth.width, d[1].semantic.width), (0, 96, 0));
    assert_eq!(d[1].depth, batch[1].depth);
    for mask in 1..7u8 {
        let want = modnav_render::Sensors { rgb: mask & 1 != 0, depth: mask & 2 != 0, semantic: mask & 4 != 0 };
        let f = r.render_batch(&gpu, &poses[3..4], &k, want).unwrap().remove(0);
        let full = &batch[3];
        assert_eq!(want.rgb, f.rgb == full.rgb && f.rgb.width > 0, "rgb of {want:?}");
        assert_eq!(want.depth, f.depth == full.depth && f.depth.width > 0, "depth of {want:?}");
        assert_eq!(want.semantic, f.semantic == full.semantic && f.semantic.width > 0, "semantic of {want:?}");
    }
}

#[test]
fn mipmaps_average_a_minified_checker_to_linear_mid_grey() {
    let Some(mut r) = renderer() else { return };
    r.set_unlit(true);
    // A 256×256 one-texel black/white checker on a 2×2 m quad 15.3 m away: it covers ~16.7×16.7
    // pixels at 256²/90°, ~15 texels per pixel at a non-integer ratio. Mipmapped sampling averages
    // in linear light, so every pixel reads ≈ sRGB 188 (linear 0.5); without mipmaps the pixel
    // centres fall anywhere between texels and read black, white or grey (measured: sd 26).
    let tex = Texture {
        name: "fine".into(),
        width: 256,
        height: 256,
        rgba8: (0..256 * 256)
            .flat_map(|i| if (i % 256 + i / 256) % 2 == 0 { [0u8, 0, 0, 255] } else { [255; 4] })
            .collect(),
    };
    let mat = Material { name: "c".into(), base_color: [1.0; 4], base_color_texture: Some(0), double_sided: true };
    let z = -15.3;
    let f = render_textured_quad(&mut r, z, mat, tex);
    // Inner pixels of the quad (it spans 128 ± 8.4: f = 128 px, half-size 1 m at 15.3 m).
    let v: Vec<f32> = (122..134)
        .flat_map(|y| (122..134).map(move |x| (x, y)))
        .map(|(x, y)| f.rgb.get(x, y).unwrap()[0] as f32)
        .collect();
    let mean = v.iter().sum::<f32>() / v.len() as f32;
    let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f32>() / v.len() as f32).sqrt();
    assert!((mean - 188.0).abs() < 6.0 && sd < 6.0, "mean {mean}, sd {sd}");
}

// The CPU rasteriser: the same checks, without a graphics driver.

#[test]
fn cpu_rasteriser_agrees_with_the_ray_cast_reference_on_a_generated_scene() {
    let mut raster = None;
    let (median, within, sem, n) =
        agreement_with_reference(|s, pose, k| raster.get_or_insert_with(|| CpuRasterizer::new(s)).render(pose, k));
    eprintln!(
        "CPU rasteriser: median {median} m, {:.3} % within 2 cm, semantic {:.3} % over {n} pixels",
        within * 100.0,
        sem * 100.0
    );
    assert!(median < 0.01 && within >= 0.99, "median {median} m, {:.2} % within 2 cm", within * 100.0);
    assert!(sem >= 0.99, "semantic agreement {:.2} %", sem * 100.0);
}

#[test]
fn cpu_rasteriser_wall_and_a_floor_clipped_at_the_near_plane_give_the_analytic_z_depth() {
    // A wall 3 m ahead and a floor 1.25 m below the camera that runs 5 m behind it (its triangles
    // cross the near plane and must be clipped there).
    let mut wall = MeshBuilder::default();
    wall.aabox(Vec3::new(-20.0, -1.25, -3.5), Vec3::new(20.0, 20.0, -3.0), 1);
    let mut floor = MeshBuilder::default();
    floor.aabox(Vec3::new(-20.0, -1.5, -20.0), Vec3::new(20.0, -1.25, 5.0), 1);
    let s = scene(vec![(wall, 0, None), (floor, 0, Some(3))], grey(), vec![]);
    let raster = CpuRasterizer::new(&s);
    for (w, h, hfov) in [(640u32, 480u32, 79.0f32), (256, 256, 90.0)] {
        let k = Intrinsics::from_hfov_deg(w, h, hfov).unwrap();
        let (d, ids) = raster.render(&Pose::IDENTITY, &k);
        let f = (w as f32 / 2.0) / (hfov.to_radians() / 2.0).tan();
        let mut checked = 0;
        for v in 0..h {
            // Below the horizon the pixel ray (unit z) meets the floor at z = 1.25·f / (v + ½ − H/2).
            let below = v as f32 + 0.5 - h as f32 / 2.0;
            let floor_z = if below > 0.0 { 1.25 * f / below } else { f32::INFINITY };
            if (floor_z - 3.0).abs() < 0.1 {
                continue; // the row where the floor meets the wall
            }
            let (want, id) = if floor_z < 3.0 { (floor_z, 3) } else { (3.0, 0) };
            for u in 0..w {
                let got = *d.get(u, v).unwrap();
                assert!((got - want).abs() <= 1e-4 * want, "{w}x{h} pixel ({u}, {v}): {got} m, expected {want} m");
                assert_eq!(ids.get(u, v), Some(&id), "{w}x{h} pixel ({u}, {v})");
                checked += 1;
            }
        }
        assert!(checked as u32 > w * h * 9 / 10);
    }
}

#[test]
fn cpu_rasteriser_projects_a_point_to_the_pinhole_pixel() {
    check_pinhole_projection(|s, pose, k| CpuRasterizer::new(s).render(pose, k).1);
}

/// A wall at z = −2 from −3 to 3 m in x and y as an n×n grid of quads split along a diagonal;
/// `flip` reverses the winding (the wall then faces away from a camera at the origin).
fn grid_wall(n: usize, flip: bool) -> MeshBuilder {
    let mut b = MeshBuilder::default();
    let step = 6.0 / n as f32;
    for j in 0..=n {
        for i in 0..=n {
            b.positions.push(Vec3::new(-3.0 + step * i as f32, 3.0 - step * j as f32, -2.0));
            b.normals.push(Vec3::Z);
            b.uvs.push(Vec2::ZERO);
        }
    }
    let at = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    for j in 0..n {
        for i in 0..n {
            // Counter-clockwise seen from +z: top-left, bottom-left, bottom-right, top-right.
            let (a, b0, c, d) = (at(i, j), at(i, j + 1), at(i + 1, j + 1), at(i + 1, j));
            let tris = [[a, b0, c], [a, c, d]];
            for t in tris {
                b.indices.extend(if flip { [t[0], t[2], t[1]] } else { t });
            }
        }
    }
    b
}

#[test]
fn cpu_rasteriser_is_watertight_where_edges_pass_through_pixel_centres() {
    // At 256²/90° the wall's vertices land on whole pixels (8 px apart) and every quad's diagonal
    // runs through pixel centres: each must be drawn once or twice, never dropped.
    let k = Intrinsics::from_hfov_deg(256, 256, 90.0).unwrap();
    let front = CpuRasterizer::new(&scene(vec![(grid_wall(48, false), 0, None)], grey(), vec![]));
    let (d, _) = front.render(&Pose::IDENTITY, &k);
    let holes = d.data.iter().filter(|z| (**z - 2.0).abs() > 1e-5).count();
    assert_eq!(holes, 0, "{holes} pixels not at the wall's 2 m");
    // The same wall facing away: culled when single-sided, drawn when double-sided.
    let back = scene(vec![(grid_wall(48, true), 0, None)], grey(), vec![]);
    let (d, _) = CpuRasterizer::new(&back).render(&Pose::IDENTITY, &k);
    assert!(d.data.iter().all(|z| *z == 0.0), "back faces of a single-sided material are culled");
    let two = Material { double_sided: true, ..Material::default() };
    let back = scene(vec![(grid_wall(48, true), 0, None)], vec![two], vec![]);
    let (d, _) = CpuRasterizer::new(&back).render(&Pose::IDENTITY, &k);
    assert!(d.data.iter().all(|z| (z - 2.0).abs() < 1e-5), "double-sided back faces are drawn");
}

#[test]
fn cpu_rasteriser_does_not_depend_on_the_thread_count() {
    let s = generated(5, 3);
    let raster = CpuRasterizer::new(&s);
    let k = Intrinsics::from_hfov_deg(128, 96, 79.0).unwrap();
    let b = s.bounds();
    let pose = Pose::new(Vec3::new(b.center().x, 1.2, b.center().z), Quat::from_rotation_y(0.4));
    let with =
        |n: usize| rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap().install(|| raster.render(&pose, &k));
    let (d1, s1) = with(1);
    for n in [2, 3, 5] {
        let (d, s) = with(n);
        assert!(d.data == d1.data && s.data == s1.data, "{n} threads differ from one");
    }
    assert!(d1.data.iter().filter(|z| **z > 0.0).count() > d1.data.len() / 2);
}

/// CPU rasteriser against the ray-cast reference at 256²/90° from the origin, silhouette edges
/// excluded: every id and depth equal; returns (pixels compared, object ids seen).
fn cpu_equals_reference(s: &Scene) -> (usize, std::collections::HashSet<u32>) {
    let k = Intrinsics::from_hfov_deg(256, 256, 90.0).unwrap();
    let (d, ids) = CpuRasterizer::new(s).render(&Pose::IDENTITY, &k);
    let (rd, rs) = RaycastSensor::new(s).unwrap().render(&Pose::IDENTITY, &k);
    let (mut compared, mut seen) = (0, std::collections::HashSet::new());
    for y in 1..255 {
        for x in 1..255 {
            let id = rs.get(x, y).copied().unwrap();
            let edge = [(1i32, 0i32), (-1, 0), (0, 1), (0, -1)]
                .iter()
                .any(|(dx, dy)| rs.get((x as i32 + dx) as u32, (y as i32 + dy) as u32) != Some(&id));
            if edge {
                continue;
            }
            compared += 1;
            assert_eq!(ids.get(x, y), Some(&id), "id at ({x}, {y})");
            let (a, b) = (d.get(x, y).copied().unwrap(), rd.get(x, y).copied().unwrap());
            assert!((a - b).abs() < 1e-3 * b.max(1.0), "depth at ({x}, {y}): {a} vs {b}");
            if id > 0 {
                seen.insert(id);
            }
        }
    }
    (compared, seen)
}

/// A 10×10 lattice of 0.6 m cubes (ids 1..=100) centred at height `y`, column `i` at z = −5 − 0.7·i m
/// (columns farther right lie deeper).
fn cube_lattice(y: f32) -> Vec<(MeshBuilder, usize, Option<u32>)> {
    let mut parts = Vec::new();
    for j in 0..10 {
        for i in 0..10 {
            let mut cube = MeshBuilder::default();
            let c = Vec3::new(-4.5 + i as f32, y - 4.5 + j as f32, -5.0 - 0.7 * i as f32);
            cube.aabox(c - Vec3::splat(0.3), c + Vec3::splat(0.3), 1);
            parts.push((cube, 0, Some(1 + j * 10 + i)));
        }
    }
    parts
}

#[test]
fn cpu_rasteriser_occlusion_culling_is_exact() {
    // Chunks are drawn nearest first and skipped where their screen box is already covered by
    // nearer depths. (1) A wall 2 m ahead with a 1 m window hides most of a lattice of cubes
    // behind it (skipped) and shows a few, whole or cut by the window's edges.
    let mut wall = MeshBuilder::default();
    wall.aabox(Vec3::new(-20.0, -20.0, -2.1), Vec3::new(20.0, -0.5, -2.0), 1);
    wall.aabox(Vec3::new(-20.0, 0.5, -2.1), Vec3::new(20.0, 20.0, -2.0), 1);
    wall.aabox(Vec3::new(-20.0, -0.5, -2.1), Vec3::new(-0.37, 0.5, -2.0), 1);
    wall.aabox(Vec3::new(0.63, -0.5, -2.1), Vec3::new(20.0, 0.5, -2.0), 1);
    let mut parts = vec![(wall, 0, None)];
    parts.extend(cube_lattice(0.0));
    let (compared, seen) = cpu_equals_reference(&scene(parts, grey(), vec![]));
    assert!(compared > 60_000 && (2..20).contains(&seen.len()), "{compared} pixels, cubes {seen:?}");
    // (2) A floor 1 m below, starting just ahead of the camera, is drawn first (its nearest point
    // is 1.1 m away) and fills the lower half with depths far beyond the cubes standing on it
    // (the lattice's bottom row): they must still be drawn over it (the test fails when the skip
    // ignores depth).
    let mut floor = MeshBuilder::default();
    floor.aabox(Vec3::new(-60.0, -1.1, -60.0), Vec3::new(60.0, -1.0, -0.5), 1);
    let mut parts = vec![(floor, 0, None)];
    parts.extend(cube_lattice(3.8));
    let (compared, seen) = cpu_equals_reference(&scene(parts, grey(), vec![]));
    assert!(compared > 50_000 && seen.len() > 20, "{compared} pixels, cubes {seen:?}");
}

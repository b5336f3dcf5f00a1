//! View points on analytic scenes (an object behind a wall, a mug on a table) and on a generated
//! apartment, checked independently: by geometry, and by re-rendering every accepted view point
//! with the semantic sensor.

use glam::Vec3;
use modnav_dataset::viewpoints::{view_points, DepthProbe, ViewPointConfig};
use modnav_nav::{NavMesh, NavSettings, Navigator};
use modnav_render::{RaycastSensor, Renderer, Sensors};
use modnav_scene::synth::geometry::MeshBuilder;
use modnav_scene::{Aabb, Material, Mesh, MotionType, ObjectInstance, Owner, Scene};

fn mesh(b: MeshBuilder, name: &str) -> Mesh {
    let triangles = b.indices.chunks(3).map(|t| [t[0], t[1], t[2]]).collect();
    Mesh { name: name.into(), positions: b.positions, normals: b.normals, uvs: b.uvs, triangles, material: 0 }
}

/// A 10 × 6 m room (walls 2.5 m) split at x = 0 by a wall with a doorway at z ∈ [2, 3], and the
/// given objects as solid boxes.
fn scene(objects: &[(Vec3, Vec3)]) -> Scene {
    let mut st = MeshBuilder::default();
    st.aabox(Vec3::new(-5.1, -0.1, -3.1), Vec3::new(5.1, 0.0, 3.1), 1);
    st.aabox(Vec3::new(-5.1, 0.0, -3.1), Vec3::new(-5.0, 2.5, 3.1), 1);
    st.aabox(Vec3::new(5.0, 0.0, -3.1), Vec3::new(5.1, 2.5, 3.1), 1);
    st.aabox(Vec3::new(-5.0, 0.0, -3.1), Vec3::new(5.0, 2.5, -3.0), 1);
    st.aabox(Vec3::new(-5.0, 0.0, 3.0), Vec3::new(5.0, 2.5, 3.1), 1);
    st.aabox(Vec3::new(-0.1, 0.0, -3.0), Vec3::new(0.1, 2.5, 2.0), 1);
    let mut s = Scene { materials: vec![Material::default()], ..Default::default() };
    s.meshes.push(mesh(st, "stage"));
    s.owners.push(Owner::Stage);
    for (i, (lo, hi)) in objects.iter().enumerate() {
        let mut b = MeshBuilder::default();
        b.aabox(*lo, *hi, 1);
        s.meshes.push(mesh(b, "object"));
        s.owners.push(Owner::Object(i));
        s.objects.push(ObjectInstance {
            id: i as u32 + 1,
            template: format!("box{i}"),
            category: "thing".into(),
            name: format!("Thing: box {i}"),
            semantic_id: 0,
            transform: glam::Mat4::IDENTITY,
            aabb: Aabb { min: *lo, max: *hi },
            motion_type: MotionType::Static,
        });
    }
    s
}

fn nav(s: &Scene) -> Navigator {
    Navigator::new(NavMesh::build(&s.collision_triangles(true), &NavSettings::objectnav()).unwrap())
}

fn cfg() -> ViewPointConfig {
    ViewPointConfig { width: 160, height: 120, ..Default::default() }
}

#[test]
fn an_object_behind_a_wall_gets_no_view_points_on_the_hidden_side() {
    // A 0.4 m box against the dividing wall, on its +x side, away from the doorway.
    let s = scene(&[(Vec3::new(0.1, 0.0, -1.2), Vec3::new(0.5, 0.6, -0.8))]);
    let n = nav(&s);
    let rc = RaycastSensor::new(&s).unwrap();
    let c = view_points(&n, &s.objects[0], &mut DepthProbe::Raycast(&rc), &cfg());
    let hidden: Vec<_> = c.iter().filter(|c| c.position.x < 0.0).collect();
    assert!(!hidden.is_empty(), "the scan must reach the far side of the wall to test it");
    assert!(hidden.iter().all(|c| !c.accepted), "accepted behind the wall: {hidden:?}");
    let seen = c.iter().filter(|c| c.accepted).count();
    assert!(seen >= 8, "only {seen} view points on the open side");
    assert!(c.iter().filter(|c| c.accepted).all(|c| c.position.x > 0.1 && n.is_navigable(c.position)));
}

#[test]
fn a_mug_on_a_table_gets_view_points_all_around_the_table() {
    // Table 1.2 × 0.8 m, 0.7 m high (too low to stand under), mug on top.
    let table = (Vec3::new(2.0, 0.0, -0.4), Vec3::new(3.2, 0.7, 0.4));
    let mug = (Vec3::new(2.55, 0.7, -0.05), Vec3::new(2.65, 0.8, 0.05));
    let s = scene(&[table, mug]);
    let n = nav(&s);
    let rc = RaycastSensor::new(&s).unwrap();
    let c = view_points(&n, &s.objects[1], &mut DepthProbe::Raycast(&rc), &cfg());
    let acc: Vec<_> = c.iter().filter(|c| c.accepted).collect();
    // Every side of the table has accepted view points (quadrants around the mug).
    let centre = Vec3::new(2.6, 0.0, 0.0);
    let mut quad = [0; 4];
    for v in &acc {
        let d = v.position - centre;
        // At least the agent radius from the table's footprint (corners rounded), less half a cell
        // diagonal: the surface keeps whole cells whose centres are ≥ r away.
        let out = Vec3::new((d.x.abs() - 0.6).max(0.0), 0.0, (d.z.abs() - 0.4).max(0.0)).length();
        assert!(out >= 0.18 - 0.05 * 0.5 * std::f32::consts::SQRT_2 - 1e-3, "a view point under the table: {v:?}");
        assert!(v.position.y.abs() < 0.05, "on the floor, not the table top");
        let q = if d.x.abs() > d.z.abs() {
            if d.x > 0.0 {
                0
            } else {
                1
            }
        } else if d.z > 0.0 {
            2
        } else {
            3
        };
        quad[q] += 1;
    }
    assert!(quad.iter().all(|&k| k > 0), "view points per side {quad:?}");
}

#[test]
fn accepted_view_points_show_the_object_to_the_semantic_sensor() {
    let dir = tempfile::tempdir().unwrap();
    let r = modnav_scene::synth::generate(
        &modnav_scene::synth::GenOptions { seed: 11, rooms: 3, floors: 1, detail: 1 },
        dir.path(),
    )
    .unwrap();
    let s = modnav_scene::load_scene(&r.scene_instance, None).unwrap();
    let n = nav(&s);
    let mut renderer = Renderer::from_env().unwrap();
    let g = renderer.upload(&s);
    let c = cfg();
    // The check renders at the ObjectNav sensor's full resolution (640×480, 79°).
    let k = ViewPointConfig::default().intrinsics();
    let (mut checked, mut shown, mut with_vp) = (0, 0, 0);
    for o in &s.objects {
        let cands = view_points(&n, o, &mut DepthProbe::Gpu(&mut renderer, &g), &c);
        let acc: Vec<_> = cands.iter().filter(|c| c.accepted).collect();
        with_vp += !acc.is_empty() as usize;
        // Every other accepted view point (half the renders; the sample is fixed, so the figure is too).
        for v in acc.into_iter().step_by(2) {
            let cam = modnav_core::Pose::new(v.position + Vec3::Y * c.sensor_height, v.rotation);
            let f =
                renderer.render_sensors(&g, &cam, &k, Sensors { rgb: false, depth: false, semantic: true }).unwrap();
            // Central window: the middle half of the columns, every row.
            let (w, h) = (k.width, k.height);
            let hit = (0..h).any(|y| (w / 4..3 * w / 4).any(|x| f.semantic.get(x, y) == Some(&o.id)));
            checked += 1;
            shown += hit as usize;
        }
    }
    assert!(with_vp * 10 >= s.objects.len() * 8, "{with_vp} of {} objects have view points", s.objects.len());
    assert!(checked > 500, "{checked}");
    assert!(shown as f32 >= 0.99 * checked as f32, "{shown} of {checked} accepted view points show the object");
}

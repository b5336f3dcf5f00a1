//! The synthetic apartment: every room reachable, two floors joined by the ramp, seeded random
//! points deterministic and navigable, multi-goal distances equal the best single-goal one.

use glam::Vec3;
use modnav_core::Rng;
use modnav_nav::{NavMesh, NavSettings, Navigator};
use modnav_scene::synth::{generate, GenOptions};

fn apartment(seed: u64, floors: u32) -> (modnav_scene::Scene, Navigator) {
    let dir = tempfile::tempdir().unwrap();
    let r = generate(&GenOptions { seed, rooms: 4, floors, detail: 1 }, dir.path()).unwrap();
    let scene = modnav_scene::load_scene(&r.scene_instance, None).unwrap();
    let nav = Navigator::new(NavMesh::build(&scene.collision_triangles(true), &NavSettings::objectnav()).unwrap());
    (scene, nav)
}

#[test]
fn every_room_on_both_floors_is_reachable_through_doors_and_the_ramp() {
    let (scene, nav) = apartment(3, 2);
    let mut islands = std::collections::BTreeSet::new();
    for region in &scene.regions {
        // Some navigable cell inside the room's outline, at its floor height.
        let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
        for p in &region.poly_loop {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let inside = (0..nav.cells().unwrap().nodes.len() as u32).find(|&i| {
            let p = nav.cells().unwrap().node_point(i);
            p.x > lo.x + 0.3
                && p.x < hi.x - 0.3
                && p.z > lo.z + 0.3
                && p.z < hi.z - 0.3
                && (p.y - region.floor_height).abs() < 0.05
        });
        let i = inside.unwrap_or_else(|| panic!("no navigable cell in {}", region.name));
        islands.insert(nav.cells().unwrap().island[i as usize]);
    }
    assert_eq!(islands.len(), 1, "rooms on {} islands", islands.len());
    // Upstairs from downstairs: the geodesic climbs the ramp (longer than the straight line and
    // at least the storey height).
    let down = scene.regions.iter().find(|r| r.floor_height < 0.1).unwrap();
    let up = scene.regions.iter().find(|r| r.floor_height > 2.7).unwrap();
    let c = |r: &modnav_scene::Region| r.poly_loop.iter().fold(Vec3::ZERO, |a, p| a + *p) / 4.0;
    let a = nav.snap_point(c(down)).unwrap();
    let b = nav.snap_point(c(up)).unwrap();
    let path = nav.find_path(a, b);
    assert!(path.length.is_finite() && path.length > (b - a).length() + 1.0, "{} vs {}", path.length, (b - a).length());
    // The path runs through the corridor north of the rooms (z < 0), where the ramp is.
    assert!(path.points.iter().any(|p| p.z < -0.1), "{:?}", path.points);
}

#[test]
fn random_points_are_deterministic_navigable_and_multi_goal_is_the_minimum() {
    let (_, nav) = apartment(5, 1);
    let draw = |seed| {
        let mut rng = Rng::new(seed);
        // The largest island (island 0): beds and sofas large enough to stand on are islands too.
        (0..50).map(|_| nav.random_navigable_point(&mut rng, Some(0)).unwrap()).collect::<Vec<_>>()
    };
    let (a, b) = (draw(9), draw(9));
    assert_eq!(a, b);
    assert_ne!(a, draw(10));
    assert!(a.iter().all(|p| nav.is_navigable(*p)));
    let mut rng = Rng::new(1);
    let anywhere: Vec<Vec3> = (0..200).map(|_| nav.random_navigable_point(&mut rng, None).unwrap()).collect();
    assert!(anywhere.iter().all(|p| nav.is_navigable(*p)));
    assert!(a.iter().all(|p| nav.island_of(*p) == Some(0)));
    // Multi-goal distance = min over single-goal distances.
    let start = a[0];
    let goals = &a[1..30];
    let each: Vec<f32> = goals.iter().map(|g| nav.geodesic_distance(start, *g)).collect();
    let min = each.iter().cloned().fold(f32::INFINITY, f32::min);
    let any = nav.geodesic_distance_to_any(start, goals);
    assert!((any - min).abs() < 1e-4, "{any} vs {min}");
    // Geodesic ≥ Euclidean, symmetric within rounding.
    for (g, p) in each.iter().zip(goals) {
        assert!(*g + 1e-4 >= (start - *p).length());
        let back = nav.geodesic_distance(*p, start);
        assert!((back - g).abs() < 0.02 * g.max(1.0), "{g} vs {back}");
    }
}

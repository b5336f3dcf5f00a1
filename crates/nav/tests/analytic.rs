//! Navmesh and geodesics on analytic scenes, against values computed by hand or by an independent
//! visibility-graph oracle over the obstacles inflated by the agent radius.

use glam::{Mat4, Vec3};
use modnav_nav::{NavMesh, NavSettings, Navigator};
use modnav_scene::synth::geometry::MeshBuilder;

struct World(MeshBuilder);

impl World {
    fn new() -> Self {
        World(MeshBuilder::default())
    }
    fn aabox(mut self, min: [f32; 3], max: [f32; 3]) -> Self {
        self.0.aabox(Vec3::from(min), Vec3::from(max), 1);
        self
    }
    fn ramp(mut self, x0: f32, run: f32, rise: f32, z0: f32, z1: f32) -> Self {
        let angle = (rise / run).atan();
        let len = (run * run + rise * rise).sqrt();
        let m = Mat4::from_translation(Vec3::new(x0, 0.0, 0.0)) * Mat4::from_rotation_z(angle);
        self.0.oriented_box(m, Vec3::new(0.0, -0.1, z0), Vec3::new(len, 0.0, z1), 1);
        self
    }
    fn nav(&self, s: &NavSettings) -> Navigator {
        let tris: Vec<[u32; 3]> = self.0.indices.chunks(3).map(|t| [t[0], t[1], t[2]]).collect();
        Navigator::new(NavMesh::from_triangles(&self.0.positions, &tris, s).unwrap())
    }
}

fn settings() -> NavSettings {
    NavSettings { agent_radius: 0.18, agent_height: 0.88, ..NavSettings::default() }
}

/// Floor slab [x0,x1]×[z0,z1] at y = 0 with walls 0.1 m thick and 2.5 m tall around it.
fn room(x0: f32, x1: f32, z0: f32, z1: f32) -> World {
    World::new()
        .aabox([x0 - 0.1, -0.1, z0 - 0.1], [x1 + 0.1, 0.0, z1 + 0.1])
        .aabox([x0 - 0.1, 0.0, z0 - 0.1], [x0, 2.5, z1 + 0.1])
        .aabox([x1, 0.0, z0 - 0.1], [x1 + 0.1, 2.5, z1 + 0.1])
        .aabox([x0, 0.0, z0 - 0.1], [x1, 2.5, z0])
        .aabox([x0, 0.0, z1], [x1, 2.5, z1 + 0.1])
}

/// Independent oracle: shortest path from a to b in the plane avoiding axis-aligned rectangles
/// inflated by ρ (Minkowski sum with a disc), by Dijkstra over a, b and densely sampled inflated
/// corners (0.5° arcs), with straight edges that keep at least ρ from every rectangle.
fn oracle(a: (f32, f32), b: (f32, f32), rects: &[[f32; 4]], rho: f32) -> f64 {
    let seg_rect_dist = |p: (f64, f64), q: (f64, f64), r: &[f32; 4]| -> f64 {
        let (x0, z0, x1, z1) = (r[0] as f64, r[1] as f64, r[2] as f64, r[3] as f64);
        let mut best = f64::INFINITY;
        for k in 0..=400 {
            let t = k as f64 / 400.0;
            let (x, z) = (p.0 + (q.0 - p.0) * t, p.1 + (q.1 - p.1) * t);
            let (dx, dz) = ((x0 - x).max(0.0).max(x - x1), (z0 - z).max(0.0).max(z - z1));
            best = best.min(dx.hypot(dz));
        }
        best
    };
    let rho = rho as f64;
    let mut pts = vec![(a.0 as f64, a.1 as f64), (b.0 as f64, b.1 as f64)];
    for r in rects {
        let corners = [
            (r[0], r[1], 180.0f64, 270.0),
            (r[2], r[1], 270.0, 360.0),
            (r[2], r[3], 0.0, 90.0),
            (r[0], r[3], 90.0, 180.0),
        ];
        for (cx, cz, s, e) in corners {
            let mut ang = s;
            while ang <= e + 1e-9 {
                let t = ang.to_radians();
                pts.push((cx as f64 + (rho + 1e-4) * t.cos(), cz as f64 + (rho + 1e-4) * t.sin()));
                ang += 0.5;
            }
        }
    }
    let n = pts.len();
    let mut dist = vec![f64::INFINITY; n];
    let mut done = vec![false; n];
    dist[0] = 0.0;
    for _ in 0..n {
        let u = (0..n).filter(|&i| !done[i]).min_by(|&i, &j| dist[i].total_cmp(&dist[j])).unwrap();
        if !dist[u].is_finite() || u == 1 {
            break;
        }
        done[u] = true;
        for v in 0..n {
            if done[v] {
                continue;
            }
            let l = (pts[u].0 - pts[v].0).hypot(pts[u].1 - pts[v].1);
            if dist[u] + l < dist[v] && rects.iter().all(|r| seg_rect_dist(pts[u], pts[v], r) >= rho - 1e-3) {
                dist[v] = dist[u] + l;
            }
        }
    }
    dist[1]
}

#[test]
fn open_room_geodesic_is_euclidean() {
    let nav = room(-5.0, 5.0, -5.0, 5.0).nav(&settings());
    assert_eq!(nav.num_islands(), 1);
    for (a, b) in [((-3.0, -2.0), (3.5, 2.5)), ((-4.0, 4.0), (4.0, -4.0)), ((0.1, 0.2), (0.3, -3.9))] {
        let (pa, pb) = (Vec3::new(a.0, 0.0, a.1), Vec3::new(b.0, 0.0, b.1));
        let g = nav.geodesic_distance(pa, pb);
        let e = (pa - pb).length();
        assert!((g - e).abs() / e < 0.005, "{g} vs {e}");
    }
}

#[test]
fn l_corridor_and_pillar_match_the_inflated_oracle() {
    let s = settings();
    // L: x ∈ [0, 6] × z ∈ [0, 1.5] joined with x ∈ [4.5, 6] × z ∈ [0, 6]; the inner corner is (4.5, 1.5).
    let l = World::new()
        .aabox([-0.1, -0.1, -0.1], [6.1, 0.0, 6.1])
        .aabox([-0.1, 0.0, -0.1], [6.1, 2.5, 0.0])
        .aabox([6.0, 0.0, 0.0], [6.1, 2.5, 6.1])
        .aabox([-0.1, 0.0, 0.0], [0.0, 2.5, 1.5])
        .aabox([0.0, 0.0, 1.5], [4.5, 2.5, 6.1])
        .nav(&s);
    let (a, b) = ((1.0, 0.75), (5.25, 5.0));
    let g = l.geodesic_distance(Vec3::new(a.0, 0.0, a.1), Vec3::new(b.0, 0.0, b.1)) as f64;
    let o = oracle(a, b, &[[0.0, 1.5, 4.5, 6.1]], s.agent_radius);

    assert!((g - o).abs() / o < 0.01, "L corridor: {g} vs oracle {o}");
    // A 1 m square pillar in a 10 m room, straight line blocked.
    let p = room(-5.0, 5.0, -5.0, 5.0).aabox([-0.5, 0.0, -0.5], [0.5, 2.5, 0.5]).nav(&s);
    let (a, b) = ((-3.0, 0.1), (3.0, -0.2));
    let g = p.geodesic_distance(Vec3::new(a.0, 0.0, a.1), Vec3::new(b.0, 0.0, b.1)) as f64;
    let o = oracle(a, b, &[[-0.5, -0.5, 0.5, 0.5]], s.agent_radius);
    assert!((g - o).abs() / o < 0.01, "pillar: {g} vs oracle {o}");
    assert!(o > 6.0);
}

#[test]
fn rooms_without_a_door_are_two_islands_and_doorways_need_twice_the_radius() {
    let s = settings();
    let two = room(-4.0, 0.0, -2.0, 2.0)
        .aabox([0.1, -0.1, -2.1], [4.1, 0.0, 2.1])
        .aabox([4.0, 0.0, -2.1], [4.1, 2.5, 2.1])
        .aabox([0.1, 0.0, -2.1], [4.0, 2.5, -2.0])
        .aabox([0.1, 0.0, 2.0], [4.0, 2.5, 2.1]);
    let nav = two.nav(&s);
    assert_eq!(nav.num_islands(), 2);
    let (a, b) = (Vec3::new(-2.0, 0.0, 0.0), Vec3::new(2.0, 0.0, 0.0));
    assert!(nav.geodesic_distance(a, b).is_infinite());
    assert_ne!(nav.island_of(a), nav.island_of(b));
    // One wall at x = 0 with a doorway of width w centred at z = 0.
    let with_door = |w: f32| {
        room(-4.0, 4.0, -2.0, 2.0)
            .aabox([-0.05, 0.0, -2.0], [0.05, 2.5, -w / 2.0])
            .aabox([-0.05, 0.0, w / 2.0], [0.05, 2.5, 2.0])
            .nav(&s)
    };
    let narrow = with_door(0.30);
    assert!(narrow.geodesic_distance(a, b).is_infinite(), "a 0.30 m door is narrower than 2 × 0.18 m");
    let wide = with_door(0.80);
    let g = wide.geodesic_distance(a, b);
    assert!(g.is_finite() && (g - 4.0).abs() < 0.04, "{g}");
}

#[test]
fn steps_and_slopes() {
    let s = settings();
    let step = |h: f32| room(-4.0, 4.0, -2.0, 2.0).aabox([0.0, 0.0, -2.0], [4.0, h, 2.0]).nav(&s);
    let (a, b) = (Vec3::new(-2.0, 0.0, 0.0), Vec3::new(2.0, 0.15, 0.0));
    assert!(step(0.15).geodesic_distance(a, b).is_finite(), "0.15 m step with 0.2 m max climb");
    let high = step(0.35);
    assert!(high.geodesic_distance(a, Vec3::new(2.0, 0.35, 0.0)).is_infinite(), "0.35 m step");
    // Slopes: a ramp of the given angle rising 1 m from x = 0, with a landing; walk from its foot to its top.
    let slope = |deg: f32| {
        let run = 1.0 / deg.to_radians().tan();
        World::new()
            .aabox([-3.0, -0.1, -1.0], [0.0, 0.0, 1.0])
            .ramp(0.0, run, 1.0, -1.0, 1.0)
            .aabox([run, 0.9, -1.0], [run + 3.0, 1.0, 1.0])
            .nav(&s)
    };
    let flat30 = slope(30.0);
    assert_eq!(flat30.num_islands(), 1, "a 30° slope is walkable at 45° max slope");
    let run = 1.0 / 30f32.to_radians().tan();
    let g = flat30.geodesic_distance(Vec3::new(-2.0, 0.0, 0.0), Vec3::new(run + 2.0, 1.0, 0.0));
    // 3-D length: 2 m flat, the ramp (2 m along its surface), 2 m flat.
    assert!((g - 6.0).abs() < 0.06, "{g}");
    let steep = slope(50.0);
    let run = 1.0 / 50f32.to_radians().tan();
    assert!(
        steep.geodesic_distance(Vec3::new(-2.0, 0.0, 0.0), Vec3::new(run + 2.0, 1.0, 0.0)).is_infinite(),
        "50° is too steep"
    );
}

#[test]
fn table_top_too_low_to_stand_under_is_not_navigable_and_snap_semantics() {
    let s = settings();
    // A 2×1 m table top 0.75 m high (0.04 m thick) on four thin legs in a room.
    let nav = room(-3.0, 3.0, -3.0, 3.0)
        .aabox([-1.0, 0.71, -0.5], [1.0, 0.75, 0.5])
        .aabox([-1.0, 0.0, -0.5], [-0.95, 0.71, -0.45])
        .aabox([0.95, 0.0, -0.5], [1.0, 0.71, -0.45])
        .aabox([-1.0, 0.0, 0.45], [-0.95, 0.71, 0.5])
        .aabox([0.95, 0.0, 0.45], [1.0, 0.71, 0.5])
        .nav(&s);
    assert!(!nav.is_navigable(Vec3::new(0.0, 0.0, 0.0)), "under the table: 0.71 m < 0.88 m clearance");
    assert!(!nav.is_navigable(Vec3::new(0.0, 0.75, 0.0)), "the table top is too small once eroded");
    assert!(nav.is_navigable(Vec3::new(2.0, 0.0, 2.0)));
    assert!(nav.is_navigable(Vec3::new(2.0, 0.4, 2.0)), "0.4 m above the floor snaps within 0.5 m");
    assert!(!nav.is_navigable(Vec3::new(2.0, 0.6, 2.0)));
    assert!(nav.snap_point(Vec3::new(f32::NAN, 0.0, 0.0)).is_none());
    assert!(nav.snap_point(Vec3::new(100.0, 0.0, 0.0)).is_none());
    assert!(nav.geodesic_distance(Vec3::new(100.0, 0.0, 0.0), Vec3::new(2.0, 0.0, 2.0)).is_infinite());
    // try_step without sliding stops at the boundary; with sliding it moves along the wall.
    let from = Vec3::new(2.5, 0.0, 0.0);
    let to = Vec3::new(3.5, 0.0, 0.5);
    let stop = nav.try_step(from, to, false);
    assert!(stop.x < 2.81 && stop.x > 2.7, "{stop:?}");
    let slide = nav.try_step(from, to, true);
    assert!(slide.z > stop.z, "{slide:?} vs {stop:?}");
}

#[test]
fn degenerate_and_empty_inputs_are_errors_not_panics() {
    let s = settings();
    let e = NavMesh::from_triangles(&[Vec3::ZERO; 3], &[[0, 1, 2]], &s).unwrap_err();
    assert!(e.to_string().contains("no usable triangles"));
    // A vertical wall alone: no floor.
    let wall = World::new().aabox([0.0, 0.0, 0.0], [0.1, 2.0, 3.0]);
    let tris: Vec<[u32; 3]> = wall.0.indices.chunks(3).map(|t| [t[0], t[1], t[2]]).collect();
    let e = NavMesh::from_triangles(&wall.0.positions, &tris, &s).unwrap_err();
    assert!(e.to_string().contains("no navigable point") && e.to_string().contains("0.18"), "{e}");
    let bad = NavSettings { cell_size: -1.0, ..s };
    assert!(NavMesh::from_triangles(&[], &[], &bad).is_err());
}

#[test]
fn distance_to_closest_obstacle_is_the_wall_distance_less_the_radius() {
    let s = settings();
    let nav = room(-5.0, 5.0, -5.0, 5.0).nav(&s);
    // Point 0.4 / 0.7 / 1.0 m from the east wall (x = 5), far from the others.
    for d in [0.4f32, 0.7, 1.0] {
        let p = Vec3::new(5.0 - d, 0.0, 0.3);
        let c = nav.distance_to_closest_obstacle(p, 2.0);
        // The surface ends one agent radius (rounded up to whole cells) from the wall.
        assert!((c - (d - s.agent_radius)).abs() <= s.cell_size + 0.03, "d {d}: {c}");
    }
    // In the middle nothing is within the search radius.
    assert_eq!(nav.distance_to_closest_obstacle(Vec3::new(0.0, 0.0, 0.0), 2.0), 2.0);
    // A corner: both walls 0.5 m away → the surface edges ≈ 0.5 − r away.
    let c = nav.distance_to_closest_obstacle(Vec3::new(4.5, 0.0, 4.5), 2.0);
    assert!((c - (0.5 - s.agent_radius)).abs() <= s.cell_size + 0.03, "{c}");
}

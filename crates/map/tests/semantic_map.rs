//! SemExp semantic map: channel footprints and pose composition, by hand.

mod common;

use common::*;
use modnav_map::semantic::compose_delta;
use modnav_map::{CameraPose, Mapper, Payload, SemanticMap, SemanticMapConfig};
use std::f32::consts::PI;

#[test]
fn class_box_lights_only_its_channel_in_its_footprint() {
    let s = sensor(160, 120, 79.0, 5.0);
    let mut m = SemanticMap::new(SemanticMapConfig::semexp(s));
    // Class 3 box, 0.5 m tall, footprint x ∈ [1.5, 1.8], y ∈ [−0.3, 0.3].
    let b = [Box3 { min: [1.5, -0.3, 0.0], max: [1.8, 0.3, 0.5], class: 3 }];
    let pose = CameraPose::level(0.0, 0.0, 0.88, 0.0);
    let (d, class) = render(&s, &pose, &b, true, 100.0);
    m.update_map(&rgb(&s), &d, &pose, &Payload::ClassMask(&class)).unwrap();
    let spec = m.channel(0).spec;
    let mut lit = 0;
    for k in 0..16 {
        for (i, v) in m.channel(4 + k).data.iter().enumerate() {
            if *v > 0.0 {
                assert_eq!(k, 2, "class 3 lights channel 4 + 2 only");
                let (x, y) = spec.center(spec.cell_at(i));
                assert!((1.45..=1.85).contains(&x) && (-0.35..=0.35).contains(&y), "({x}, {y}) outside the footprint");
                lit += 1;
            }
        }
    }
    assert!(lit > 5);
    // The floor is explored but no obstacle; the box is an obstacle.
    let (fx, fy) = (2.5f32, 1.0f32);
    let floor_cell = spec.cell_of(fx, fy).unwrap();
    assert_eq!(m.channel(1).get(floor_cell), Some(1.0));
    assert_eq!(m.channel(0).get(floor_cell), Some(0.0));
    assert_eq!(m.channel(0).get(spec.cell_of(1.51, 0.0).unwrap()), Some(1.0));
}

#[test]
fn twelve_turns_return_to_the_start_and_deltas_compose_to_the_analytic_pose() {
    let mut p = (0.0, 0.0, 0.0);
    for _ in 0..12 {
        p = compose_delta(p, (0.0, 0.0, PI / 6.0));
    }
    assert!(p.0.abs() < 1e-6 && p.1.abs() < 1e-6 && p.2.abs() < 1e-4, "{p:?}");
    // Forward 1 m, turn left 90°, forward 2 m: (1, 2) facing +y.
    let p = compose_delta(
        compose_delta(compose_delta((0.0, 0.0, 0.0), (1.0, 0.0, 0.0)), (0.0, 0.0, PI / 2.0)),
        (2.0, 0.0, 0.0),
    );
    assert!((p.0 - 1.0).abs() < 1e-5 && (p.1 - 2.0).abs() < 1e-5 && (p.2 - PI / 2.0).abs() < 1e-5, "{p:?}");
}

#[test]
fn relative_updates_match_absolute_poses() {
    let s = sensor(64, 48, 79.0, 5.0);
    // Walls off cell boundaries (3.02 m), so rounding noise cannot move whole walls.
    let scene = room(3.02, None);
    let path =
        [(0.0f32, 0.0f32, 0.0f32), (0.25, 0.0, 0.0), (0.25, 0.0, 0.61), (0.47, 0.125, 0.61), (0.47, 0.125, -1.0)];
    let mut rel = SemanticMap::new(SemanticMapConfig::semexp(s));
    let mut abs = SemanticMap::new(SemanticMapConfig::semexp(s));
    let mut prev = path[0];
    for (i, p) in path.iter().enumerate() {
        // The delta in the previous pose's frame (forward, left, turn).
        let (dx, dy) = (p.0 - prev.0, p.1 - prev.1);
        let (sn, cs) = prev.2.sin_cos();
        let delta = if i == 0 { (0.0, 0.0, 0.0) } else { (dx * cs + dy * sn, -dx * sn + dy * cs, p.2 - prev.2) };
        let pose = CameraPose::level(p.0, p.1, 0.88, p.2);
        let (d, _) = render(&s, &pose, &scene, true, 100.0);
        rel.update_relative(&rgb(&s), &d, 0.88, delta, &Payload::None).unwrap();
        abs.update_map(&rgb(&s), &d, &pose, &Payload::None).unwrap();
        let q = rel.pose();
        assert!((q.0 - p.0).abs() < 1e-5 && (q.1 - p.1).abs() < 1e-5 && (q.2 - p.2).abs() < 1e-5, "{q:?} vs {p:?}");
        prev = *p;
    }
    // The integrated pose differs from the absolute one by float rounding (~1e-7 m), which can move
    // a point lying on a cell boundary: allow that, and nothing more.
    for ch in [0, 1, 3] {
        let (a, b) = (&rel.channel(ch).data, &abs.channel(ch).data);
        let set = b.iter().filter(|v| **v > 0.0).count();
        let diff = a.iter().zip(b).filter(|(x, y)| x != y).count();

        assert!(set > 20 && diff * 200 <= set, "channel {ch}: {diff} of {set} cells differ");
    }
}

//! VLFM obstacle map against hand-computed expectations (mapping-methods.md §8.4).

mod common;

use common::*;
use modnav_map::{Cell, FrontierSource, Mapper, ObstacleMap, ObstacleMapConfig, Payload};
use std::collections::BTreeSet;
use std::f32::consts::PI;

const CAM_H: f32 = 0.88;

fn update(m: &mut ObstacleMap, s: &modnav_map::SensorSpec, pose: modnav_map::CameraPose, boxes: &[Box3]) {
    let (d, _) = render(s, &pose, boxes, true, 100.0);
    m.update_map(&rgb(s), &d, &pose, &Payload::None).unwrap();
}

fn set_cells(g: &modnav_map::BitGrid) -> BTreeSet<(i32, i32)> {
    g.data
        .iter()
        .enumerate()
        .filter(|(_, b)| **b)
        .map(|(i, _)| {
            let c = g.spec.cell_at(i);
            (c.ix, c.iy)
        })
        .collect()
}

#[test]
fn wall_at_2m_gives_exactly_the_predicted_cells() {
    let s = sensor(160, 120, 79.0, 5.0);
    let mut m = ObstacleMap::new(ObstacleMapConfig::vlfm_hm3d(s));
    let wall = [Box3 { min: [2.02, -10.0, 0.0], max: [2.2, 10.0, 3.0], class: 0 }];
    update(&mut m, &s, modnav_map::CameraPose::level(0.0, 0.0, CAM_H, 0.0), &wall);
    // Every column hits the wall plane x = 2.02 at lateral y = −2.02·(u + 0.5 − W/2)/f, and some
    // row of it lies in the 0.61–0.88 m band; the cell is (floor(x/0.05)+500, floor(y/0.05)+500).
    let f = 80.0 / (79f32.to_radians() / 2.0).tan();
    let expected: BTreeSet<(i32, i32)> = (0..160)
        .map(|u| {
            let y = -2.02 * ((u as f32 + 0.5) - 80.0) / f;
            ((2.02f32 / 0.05).floor() as i32 + 500, (y / 0.05).floor() as i32 + 500)
        })
        .collect();
    assert_eq!(set_cells(m.obstacles()), expected);
}

#[test]
fn height_band_floor_and_single_cell_dilation() {
    let s = sensor(160, 120, 79.0, 5.0);
    let low = [Box3 { min: [1.5, -0.5, 0.0], max: [1.8, 0.5, 0.3], class: 0 }];
    let mut m = ObstacleMap::new(ObstacleMapConfig::vlfm_hm3d(s));
    update(&mut m, &s, modnav_map::CameraPose::level(0.0, 0.0, CAM_H, 0.0), &low);
    assert_eq!(m.obstacles().count(), 0, "a 0.3 m box is below VLFM's 0.61 m band");
    let mut m = ObstacleMap::new(ObstacleMapConfig::vlfm_hm3d(s));
    update(&mut m, &s, modnav_map::CameraPose::level(0.0, 0.0, CAM_H, 0.0), &[]);
    assert_eq!(m.obstacles().count(), 0, "floor only");
    // A 2 cm pole inside one cell: one obstacle cell, a 7×7 (0.35 m) non-navigable block.
    let pole = [Box3 { min: [2.01, 0.01, 0.0], max: [2.03, 0.03, 2.0], class: 0 }];
    let mut m = ObstacleMap::new(ObstacleMapConfig::vlfm_hm3d(s));
    assert_eq!(m.config().kernel(), 7);
    update(&mut m, &s, modnav_map::CameraPose::level(0.0, 0.0, CAM_H, 0.0), &pole);
    assert_eq!(set_cells(m.obstacles()), BTreeSet::from([(540, 500)]));
    let blocked: BTreeSet<(i32, i32)> = m
        .navigable()
        .data
        .iter()
        .enumerate()
        .filter(|(_, b)| !**b)
        .map(|(i, _)| {
            let c = m.navigable().spec.cell_at(i);
            (c.ix, c.iy)
        })
        .collect();
    let block: BTreeSet<(i32, i32)> = (537..=543).flat_map(|x| (497..=503).map(move |y| (x, y))).collect();
    assert_eq!(blocked, block);
}

fn look_around(m: &mut ObstacleMap, s: &modnav_map::SensorSpec, boxes: &[Box3]) {
    for k in 0..12 {
        update(m, s, modnav_map::CameraPose::level(0.0, 0.0, CAM_H, k as f32 * PI / 6.0), boxes);
    }
}

#[test]
fn closed_room_after_12_turns_has_no_frontier_and_the_interior_explored() {
    let s = sensor(160, 120, 79.0, 5.0);
    let mut m = ObstacleMap::new(ObstacleMapConfig::vlfm_hm3d(s));
    look_around(&mut m, &s, &room(2.02, None));
    assert!(m.frontiers().is_empty(), "{:?}", m.frontiers().len());
    let spec = m.explored().spec;
    let free = m.explored().data.iter().zip(&m.navigable().data).filter(|(e, n)| **e && **n).count() as f32
        * spec.cell_m
        * spec.cell_m;
    // Interior minus the agent-radius buffer (kernel half-width 3.5 cells = 0.175 m) on each side.
    let expected = (2.0 * 2.02 - 2.0 * 0.175f32).powi(2);
    assert!((free - expected).abs() / expected < 0.05, "explored navigable {free} m² vs {expected} m²");
    // Nothing outside the room is explored.
    for (i, _) in m.explored().data.iter().enumerate().filter(|(_, b)| **b) {
        let (x, y) = spec.center(spec.cell_at(i));
        assert!(x.abs() < 2.15 && y.abs() < 2.15, "explored outside at ({x}, {y})");
    }
}

#[test]
fn room_with_a_doorway_has_one_frontier_beyond_the_door_on_its_axis() {
    let s = sensor(160, 120, 79.0, 3.0);
    let mut m = ObstacleMap::new(ObstacleMapConfig::vlfm_hm3d(s));
    look_around(&mut m, &s, &room(2.02, Some(1.0)));
    let f = m.frontiers();
    assert_eq!(f.len(), 1, "{:?}", f.iter().map(|f| f.xy).collect::<Vec<_>>());
    let (x, y) = f[0].xy;
    // Seen through the door only: beyond the wall (x > 2.12), within max depth, and, the scene
    // and the 12 headings being mirror-symmetric about y = 0, on the door's axis.
    assert!(x > 2.12 && (x * x + y * y).sqrt() <= 3.0 + 0.05, "({x}, {y})");
    assert!(y.abs() <= 0.05, "waypoint off the door axis: ({x}, {y})");
}

#[test]
fn frontiers_on_the_changed_window_equal_the_whole_grid_computation() {
    let s = sensor(160, 120, 79.0, 3.0);
    let mut m = ObstacleMap::new(ObstacleMapConfig::vlfm_hm3d(s));
    look_around(&mut m, &s, &room(2.02, Some(1.0)));
    let (lo, hi) = m.extent().expect("updated");
    assert!(hi.ix - lo.ix < 200, "the window is the room's, not the 1000-cell grid");
    let whole = modnav_map::frontier::frontiers(m.navigable(), m.explored(), m.config().pocket_area_m2);
    assert!(!whole.is_empty());
    assert_eq!(m.frontiers(), whole);
}

#[test]
fn buffer_zone_and_open_space_quirks_behind_fidelity_switches() {
    let s = sensor(160, 120, 79.0, 5.0);
    // Agent 0.1 m from a wall (inside the 0.175 m buffer), looking along it.
    let wall = [Box3 { min: [-5.0, 0.1, 0.0], max: [5.0, 0.2, 2.5], class: 0 }];
    let pose = modnav_map::CameraPose::level(0.0, 0.0, CAM_H, 0.0);
    let run = |fid: modnav_map::obstacle::Fidelity| {
        let mut cfg = ObstacleMapConfig::vlfm_hm3d(s);
        cfg.fidelity = fid;
        let mut m = ObstacleMap::new(cfg);
        // First see the wall from the side, then stand next to it.
        update(&mut m, &s, modnav_map::CameraPose::level(0.0, -1.0, CAM_H, PI / 2.0), &wall);
        let before = m.explored().count();
        update(&mut m, &s, pose, &wall);
        m.explored().count() - before
    };
    assert!(run(Default::default()) > 1000, "the fixed rule reveals the corridor ahead");
    assert_eq!(run(modnav_map::obstacle::Fidelity { buffer_zone_reveals_nothing: true, ..Default::default() }), 0);
    // Open space: VLFM reveals nothing without an obstacle in the cone; the fixed rule reveals the sector.
    let open = |fid: modnav_map::obstacle::Fidelity| {
        let mut cfg = ObstacleMapConfig::vlfm_hm3d(s);
        cfg.fidelity = fid;
        let mut m = ObstacleMap::new(cfg);
        update(&mut m, &s, pose, &[]);
        m.explored().count() as f32 * 0.0025
    };
    let sector = 0.5 * 79f32.to_radians() * 25.0;
    let fixed = open(Default::default());
    assert!((fixed - sector).abs() / sector < 0.05, "{fixed} m² vs sector {sector} m²");
    assert_eq!(open(modnav_map::obstacle::Fidelity { explored_needs_obstacle: true, ..Default::default() }), 0.0);
    let _ = Cell { ix: 0, iy: 0 };
}

#[test]
fn out_of_map_points_are_counted_not_wrapped() {
    let s = sensor(64, 48, 79.0, 50.0);
    let mut cfg = ObstacleMapConfig::vlfm_hm3d(s);
    cfg.grid = modnav_map::GridSpec::centred(0.05, 4.0, modnav_map::Centring::Corner);
    let mut m = ObstacleMap::new(cfg);
    let far = [Box3 { min: [10.0, -20.0, 0.0], max: [10.5, 20.0, 3.0], class: 0 }];
    let (d, _) = render(&s, &modnav_map::CameraPose::level(0.0, 0.0, CAM_H, 0.0), &far, false, 100.0);
    let st = m.update_map(&rgb(&s), &d, &modnav_map::CameraPose::level(0.0, 0.0, CAM_H, 0.0), &Payload::None).unwrap();
    assert!(st.dropped_outside > 0);
    assert_eq!(m.obstacles().count(), 0);
    let png = modnav_core::encode_png(&m.visualize_map());
    assert!(png.starts_with(b"\x89PNG"));
}

/// The pixel stride the exploration policies use at 640×480 (every 3rd pixel and row, by
/// `SensorSpec::pixel_stride`) loses no 5 cm cell that matters: over a walk through a furnished
/// room its obstacles are a subset of the every-pixel map's (its points are a subset), every
/// every-pixel obstacle cell has a strided one within one cell, and the navigable and explored
/// layers (what planning and frontiers use) differ in at most 2 % of the cells either marks.
#[test]
fn strided_back_projection_keeps_the_map() {
    let s = sensor(640, 480, 79.0, 5.0);
    // f = 320 / tan(39.5°) = 388.4 px; 0.05 · 388.4 / 5 = 3.88 → 3. At 160×120: 0.97 → 1.
    assert_eq!(s.pixel_stride(0.05), 3);
    assert_eq!(sensor(160, 120, 79.0, 5.0).pixel_stride(0.05), 1);
    assert_eq!(sensor(640, 480, 79.0, 10.0).pixel_stride(0.05), 1);
    let room = [
        Box3 { min: [4.0, -3.0, 0.0], max: [4.2, 3.0, 2.5], class: 0 },
        Box3 { min: [-2.2, -3.0, 0.0], max: [-2.0, 3.0, 2.5], class: 0 },
        Box3 { min: [-2.0, 2.8, 0.0], max: [4.0, 3.0, 2.5], class: 0 },
        Box3 { min: [-2.0, -3.0, 0.0], max: [4.0, -2.8, 2.5], class: 0 },
        // A shelf, a thin pole and a table top at the band's height.
        Box3 { min: [2.0, 1.2, 0.0], max: [2.4, 2.2, 1.8], class: 0 },
        Box3 { min: [1.5, -0.62, 0.0], max: [1.53, -0.59, 2.0], class: 0 },
        Box3 { min: [0.8, -2.0, 0.7], max: [1.6, -1.2, 0.75], class: 0 },
    ];
    let cfg = ObstacleMapConfig::vlfm_hm3d(s);
    let (mut full, mut strided) = (ObstacleMap::new(cfg), ObstacleMap::new(cfg));
    for (i, yaw) in [0.0f32, 0.7, 1.6, 2.9, -2.2, -0.9, 0.3].into_iter().enumerate() {
        let pose = modnav_map::CameraPose::level(-0.5 + 0.3 * i as f32, 0.2 - 0.1 * i as f32, CAM_H, yaw);
        let (d, _) = render(&s, &pose, &room, true, 100.0);
        let img = rgb(&s);
        let every = modnav_map::geometry::FrameGeometry::new(&d, &s, pose).unwrap();
        let some = modnav_map::geometry::FrameGeometry::strided(&d, &s, pose, 3).unwrap();
        assert!(some.points.len() * 8 < every.points.len(), "{} of {}", some.points.len(), every.points.len());
        assert_eq!(
            (some.column_max_depth.clone(), some.invalid, some.no_return),
            (every.column_max_depth.clone(), every.invalid, every.no_return)
        );
        full.update_geometry(&img, &every, &Payload::None).unwrap();
        strided.update_geometry(&img, &some, &Payload::None).unwrap();
    }
    let (a, b) = (set_cells(full.obstacles()), set_cells(strided.obstacles()));
    assert!(b.is_subset(&a), "strided points are a subset of every pixel's");
    assert!(a.len() > 800, "the walk must see the room: {} obstacle cells", a.len());
    let missed: Vec<_> =
        a.iter().filter(|(x, y)| !(-1..=1).any(|dx| (-1..=1).any(|dy| b.contains(&(x + dx, y + dy))))).collect();
    assert!(
        missed.is_empty(),
        "{} of {} obstacle cells have no strided one beside them: {missed:?}",
        missed.len(),
        a.len()
    );
    for (name, p, q) in [
        (
            "not navigable",
            full.navigable().clone().data.iter().map(|v| !v).collect::<Vec<_>>(),
            strided.navigable().data.iter().map(|v| !v).collect::<Vec<_>>(),
        ),
        ("explored", full.explored().data.clone(), strided.explored().data.clone()),
    ] {
        let marked = p.iter().zip(&q).filter(|(x, y)| **x || **y).count();
        let differ = p.iter().zip(&q).filter(|(x, y)| x != y).count();
        assert!(marked > 2000, "{name}: {marked} cells");
        assert!(differ * 50 <= marked, "{name}: {differ} of {marked} cells differ");
        eprintln!("{name}: {differ} of {marked} cells differ");
    }
    eprintln!("obstacles: {} every pixel, {} strided", a.len(), b.len());
}

//! Every mapper draws a top-down picture: x (forward) up, y (left) to the left, with its layers.

mod common;

use common::*;
use modnav_core::Rgb8;

use modnav_map::*;
use std::f32::consts::PI;

fn has(img: &Rgb8, rgb: [u8; 3]) -> usize {
    img.data.iter().filter(|p| **p == rgb).count()
}

fn save(name: &str, img: &Rgb8) {
    if let Ok(dir) = std::env::var("MODNAV_VIZ_DIR") {
        std::fs::write(format!("{dir}/{name}.png"), modnav_core::encode_png(img)).unwrap();
    }
}

#[test]
fn pictures_show_each_layer_in_the_right_place() {
    let s = sensor(160, 120, 79.0, 3.0);
    let scene = {
        let mut b = room(2.02, Some(1.0));
        b.push(Box3 { min: [-1.2, 0.8, 0.0], max: [-0.7, 1.4, 0.7], class: 2 });
        b
    };
    let mut o = ObstacleMap::new(ObstacleMapConfig::vlfm_hm3d(s));
    let mut v = ValueMap::new(ValueMapConfig::vlfm(s));
    let mut sm = SemanticMap::new(SemanticMapConfig::semexp(s));
    let mut g = EmbeddingGridMap::new(EmbeddingGridConfig::imprint(s));
    for k in 0..12 {
        let yaw = k as f32 * PI / 6.0;
        let pose = CameraPose::level(0.0, 0.0, 0.88, yaw);
        let (d, c) = render(&s, &pose, &scene, true, 100.0);
        let geo = FrameGeometry::new(&d, &s, pose).unwrap();
        let rgb = rgb(&s);
        o.update_geometry(&rgb, &geo, &Payload::None).unwrap();
        // Facing the door (+x) scores high.
        v.update_geometry(&rgb, &geo, &Payload::Score(yaw.cos().max(0.0))).unwrap();
        sm.update_geometry(&rgb, &geo, &Payload::ClassMask(&c)).unwrap();
        let e = [yaw.cos(), yaw.sin(), 0.5];
        g.update_geometry(&rgb, &geo, &Payload::Global(&e)).unwrap();
    }
    g.set_query(Query {
        text: Some(vec![1.0, 0.0, 0.0]),
        images: vec![],
        mode: QueryMode::Text,
        reduction: Reduction::Mean,
    })
    .unwrap();
    let (oi, vi, si, gi) = (o.visualize_map(), v.visualize_map(), sm.visualize_map(), g.visualize_map());
    for (n, i) in [("obstacle", &oi), ("value", &vi), ("semantic", &si), ("imprint", &gi)] {
        save(n, i);
        assert!(i.width >= 64 && i.height >= 64, "{n}: {}x{}", i.width, i.height);
    }
    // Obstacles (black), frontier (red) and waypoint (magenta) are drawn; the frontier lies beyond
    // the door at +x, i.e. in the top part of the picture.
    assert!(has(&oi, [20, 20, 20]) > 100);
    let red_rows: Vec<u32> = (0..oi.height).filter(|y| oi.row(*y).contains(&[220, 40, 40])).collect();
    assert!(!red_rows.is_empty());
    assert!(*red_rows.last().unwrap() < oi.height / 3, "frontier should be near the top (x forward is up)");
    assert!(has(&oi, [200, 0, 200]) > 0);
    // The class-2 box lights palette colour 1 in the semantic picture, left of centre (y > 0 is left).
    let sref = &si;
    let cols: Vec<u32> = (0..si.height)
        .flat_map(|y| (0..sref.width).filter(move |x| sref.get(*x, y) == Some(&modnav_core::draw::palette(1))))
        .collect();
    assert!(!cols.is_empty());
    assert!(cols.iter().all(|x| *x < si.width / 2), "the box at y ≈ +1.1 m is drawn on the left");
    // The value map uses the heat ramp; the IMPRINT picture marks its top-3 cells in white.
    assert!(vi.data.iter().any(|p| *p == modnav_core::draw::heat(1.0)));
    assert!(has(&gi, [255, 255, 255]) > 0);
}

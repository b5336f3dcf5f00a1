//! Property tests: obstacles only grow; frontier cells are navigable and on the explored boundary;
//! order-independent maps give the same result in any update order; the mean-of-cosines and
//! cosine-to-the-mean-query rankings agree for unit vectors.

mod common;

use common::*;
use modnav_core::cosine;
use modnav_map::{
    CameraPose, Cell, FrontierSource, Mapper, ObstacleMap, ObstacleMapConfig, Payload, SemanticMap, SemanticMapConfig,
};
use proptest::prelude::*;

fn scene() -> Vec<Box3> {
    let mut b = room(3.02, Some(1.0));
    b.push(Box3 { min: [1.0, 1.0, 0.0], max: [1.6, 1.5, 1.0], class: 2 });
    b.push(Box3 { min: [-1.5, -2.0, 0.0], max: [-1.2, -1.1, 0.7], class: 5 });
    b
}

fn poses() -> impl Strategy<Value = Vec<(f32, f32, f32)>> {
    prop::collection::vec((-2.5f32..2.5, -2.5f32..2.5, -3.1f32..3.1), 1..5)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    #[test]
    fn obstacles_only_grow_and_frontiers_are_sound(ps in poses()) {
        let s = sensor(48, 36, 79.0, 5.0);
        let mut m = ObstacleMap::new(ObstacleMapConfig::vlfm_hm3d(s));
        let boxes = scene();
        let mut prev = m.obstacles().clone();
        for (x, y, yaw) in ps {
            let pose = CameraPose::level(x, y, 0.88, yaw);
            let (d, _) = render(&s, &pose, &boxes, true, 100.0);
            m.update_map(&rgb(&s), &d, &pose, &Payload::None).unwrap();
            prop_assert!(prev.data.iter().zip(&m.obstacles().data).all(|(a, b)| !*a || *b));
            prev = m.obstacles().clone();
        }
        let (nav, exp) = (m.navigable(), m.explored());
        for f in m.frontiers() {
            for c in &f.cells {
                prop_assert_eq!(nav.get(*c), Some(true));
                prop_assert_eq!(exp.get(*c), Some(true));
                let touches = modnav_map::raster::NEIGHBOURS_8.iter().any(|(dx, dy)| {
                    let n = Cell { ix: c.ix + dx, iy: c.iy + dy };
                    nav.get(n) == Some(true) && exp.get(n) == Some(false)
                });
                prop_assert!(touches);
            }
        }
    }

    #[test]
    fn obstacle_and_semantic_layers_do_not_depend_on_update_order(ps in poses()) {
        let s = sensor(48, 36, 79.0, 5.0);
        let boxes = scene();
        let frames: Vec<_> = ps.iter().map(|(x, y, yaw)| {
            let pose = CameraPose::level(*x, *y, 0.88, *yaw);
            let (d, c) = render(&s, &pose, &boxes, true, 100.0);
            (pose, d, c)
        }).collect();
        let run = |order: &mut dyn Iterator<Item = &(CameraPose, modnav_core::DepthF32, modnav_core::Image<u16>)>| {
            let mut o = ObstacleMap::new(ObstacleMapConfig::vlfm_hm3d(s));
            let mut sm = SemanticMap::new(SemanticMapConfig::semexp(s));
            for (pose, d, c) in order {
                o.update_map(&rgb(&s), d, pose, &Payload::None).unwrap();
                sm.update_map(&rgb(&s), d, pose, &Payload::ClassMask(c)).unwrap();
            }
            let cats: Vec<Vec<f32>> = (0..6).map(|k| sm.channel(4 + k).data.clone()).collect();
            (o.obstacles().data.clone(), o.navigable().data.clone(), sm.channel(0).data.clone(), sm.channel(1).data.clone(), cats)
        };
        let a = run(&mut frames.iter());
        let b = run(&mut frames.iter().rev());
        prop_assert!(a == b);
    }

    #[test]
    fn mean_of_cosines_ranks_like_cosine_to_the_mean_query(
        qs in prop::collection::vec(prop::collection::vec(-1f32..1.0, 6), 1..5),
        es in prop::collection::vec(prop::collection::vec(-1f32..1.0, 6), 2..8),
    ) {
        let unit = |v: &Vec<f32>| { let n = v.iter().map(|x| x * x).sum::<f32>().sqrt().max(1e-3); v.iter().map(|x| x / n).collect::<Vec<f32>>() };
        let qs: Vec<Vec<f32>> = qs.iter().map(unit).collect();
        let mean_q: Vec<f32> = (0..6).map(|i| qs.iter().map(|q| q[i]).sum::<f32>()).collect();
        prop_assume!(mean_q.iter().map(|x| x * x).sum::<f32>() > 1e-2);
        let a: Vec<f32> = es.iter().map(|e| qs.iter().map(|q| cosine(q, e)).sum::<f32>() / qs.len() as f32).collect();
        let b: Vec<f32> = es.iter().map(|e| cosine(&mean_q, e)).collect();
        for i in 0..es.len() {
            for j in 0..es.len() {
                if (a[i] - a[j]).abs() > 1e-4 {
                    prop_assert_eq!(a[i] > a[j], b[i] > b[j]);
                }
            }
        }
    }
}

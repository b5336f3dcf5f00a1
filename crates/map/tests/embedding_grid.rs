//! IMPRINT embedding grid: FOV lattice cells, update rules, reductions, top-k, the switch and
//! place scores, with expectations worked out by hand.

mod common;

use common::*;
use modnav_map::query::harmonic;
use modnav_map::{
    CameraPose, Cell, EmbeddingGridConfig, EmbeddingGridMap, GoalScorer, Mapper, Payload, Query, Queryable, Reduction,
    UpdateRule,
};
use modnav_map::{PlaceScore, QueryMode};
use std::collections::BTreeSet;

fn cell(x: i32, y: i32) -> Cell {
    Cell { ix: x + 25, iy: y + 25 }
}

fn one_hot(i: usize, n: usize) -> Vec<f32> {
    let mut v = vec![0.0; n];
    v[i] = 1.0;
    v
}

#[test]
fn fov_cells_are_the_lattice_points_strictly_inside_the_view() {
    // Empty room: floor plus a wall at x = 4.3 m; agent at the origin facing +x, hfov 79°.
    let s = sensor(160, 120, 79.0, 10.0);
    let m = EmbeddingGridMap::new(EmbeddingGridConfig::imprint(s));
    let pose = CameraPose::level(0.0, 0.0, 0.88, 0.0);
    let wall = [Box3 { min: [4.3, -20.0, 0.0], max: [4.5, 20.0, 3.0], class: 0 }];
    let (d, _) = render(&s, &pose, &wall, true, 100.0);
    let geo = modnav_map::FrameGeometry::new(&d, &s, pose).unwrap();
    let got: BTreeSet<Cell> = m.fov_cells(&geo).into_iter().collect();
    // Integer (x, y) with 0 < x < 4.3 and |y| < x·tan(39.5°) (= 0.82x; every lattice point is at
    // least 0.3 m from the sector's edges); the apex (0, 0) is on the boundary, so excluded.
    let t = (39.5f32).to_radians().tan();
    let expected: BTreeSet<Cell> = (1..=4)
        .flat_map(|x| (-4..=4).filter(move |y| (*y as f32).abs() < x as f32 * t).map(move |y| cell(x, y)))
        .collect();
    assert_eq!(got, expected);
}

#[test]
fn half_ema_running_mean_and_confidence_rules() {
    let s = sensor(64, 48, 79.0, 10.0);
    let pose = CameraPose::level(0.0, 0.0, 0.88, 0.0);
    let (d, _) = render(&s, &pose, &[Box3 { min: [3.3, -20.0, 0.0], max: [3.5, 20.0, 3.0], class: 0 }], true, 100.0);
    let es = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let run = |rule| {
        let mut cfg = EmbeddingGridConfig::imprint(s);
        cfg.rule = rule;
        let mut m = EmbeddingGridMap::new(cfg);
        for e in &es {
            m.update_map(&rgb(&s), &d, &pose, &Payload::Global(e)).unwrap();
        }
        m.embedding(cell(2, 0)).unwrap().to_vec()
    };
    // e1, then (e1+e2)/2, then (e1+e2)/4 + e3/2.
    assert_eq!(run(UpdateRule::HalfEma), vec![0.25, 0.25, 0.5]);
    let mean = run(UpdateRule::RunningMean);
    assert!(mean.iter().all(|v| (v - 1.0 / 3.0).abs() < 1e-6), "{mean:?}");
    // Same pose every time: equal confidences make the weighted rule a plain mean.
    let w = run(UpdateRule::ConfidenceWeighted);
    assert!(w.iter().all(|v| (v - 1.0 / 3.0).abs() < 1e-6), "{w:?}");
}

fn map_with(cells: &[(Cell, Vec<f32>)]) -> EmbeddingGridMap {
    // Cells with known embeddings (the FOV step is tested on its own above).
    let s = sensor(8, 6, 79.0, 10.0);
    let mut m = EmbeddingGridMap::new(EmbeddingGridConfig::imprint(s));
    m.insert_cells(cells);
    m
}

#[test]
fn reductions_on_orthogonal_one_hot_embeddings() {
    let n = 4;
    let h = std::f32::consts::FRAC_1_SQRT_2;
    // Cell embedding (e0 + e1)/√2: cos with e0 and e1 is 1/√2, with e2 it is 0.
    let e = vec![h, h, 0.0, 0.0];
    let mut m = map_with(&[(cell(1, 0), e)]);
    let q = |mode, reduction| Query {
        text: Some(one_hot(0, n)),
        images: vec![one_hot(1, n), one_hot(2, n)],
        mode,
        reduction,
    };
    let score = |m: &mut EmbeddingGridMap, mode, red| {
        m.set_query(q(mode, red)).unwrap();
        m.top_k(1)[0].2
    };
    assert!((score(&mut m, QueryMode::Both, Reduction::Mean) - (2.0 * h) / 3.0).abs() < 1e-6);
    // One similarity grid per query vector: text, image 1, image 2.
    let grids = m.similarity_grids();
    assert_eq!(grids.len(), 3);
    assert!((grids[0][0].1 - h).abs() < 1e-6 && (grids[1][0].1 - h).abs() < 1e-6 && grids[2][0].1.abs() < 1e-6);
    assert!((score(&mut m, QueryMode::Text, Reduction::Mean) - h).abs() < 1e-6);
    assert!((score(&mut m, QueryMode::Image, Reduction::Mean) - h / 2.0).abs() < 1e-6);
    // Harmonic with a zero similarity: the guard floors it at 1e-6, giving 3/(2√2 + 1e6) ≈ 3e-6.
    let hm = score(&mut m, QueryMode::Both, Reduction::Harmonic);
    assert!((hm - 3.0 / (2.0 / h + 1e6)).abs() < 1e-9, "{hm}");
    // Hybrid: harmonic(text = 1/√2, mean(images) = 1/(2√2)) = 2/(√2 + 2√2) = 2/(3√2).
    assert!((score(&mut m, QueryMode::Both, Reduction::Hybrid) - 2.0 / (3.0 * std::f32::consts::SQRT_2)).abs() < 1e-6);
    assert!((harmonic(&[0.5, 0.25]) - 2.0 / 6.0).abs() < 1e-6);
    // Missing parts of a query are refused.
    assert!(m
        .set_query(Query { text: None, images: vec![], mode: QueryMode::Text, reduction: Reduction::Mean })
        .is_err());
    assert!(m
        .set_query(Query {
            text: Some(one_hot(0, n)),
            images: vec![],
            mode: QueryMode::Both,
            reduction: Reduction::Hybrid
        })
        .is_err());
}

#[test]
fn top_k_ties_and_the_inclusive_threshold() {
    // e = [1, 2, 1, 0.5] has |e| = 2.5 exactly, so its cosine with e0 is 0.4 exactly.
    let e40 = vec![1.0, 2.0, 1.0, 0.5];
    let q = Query { text: Some(one_hot(0, 4)), images: vec![], mode: QueryMode::Text, reduction: Reduction::Mean };
    let mut m =
        map_with(&[(cell(3, 1), e40.clone()), (cell(1, 2), e40.clone()), (cell(2, -1), vec![0.0, 1.0, 0.0, 0.0])]);
    // Asking without setting the query ranks the same; a query of the wrong dimension is refused.
    let asked = m.top_k_for(&q, 3).unwrap();
    let wrong = Query { text: Some(one_hot(0, 5)), ..q.clone() };
    assert!(m.top_k_for(&wrong, 3).is_err());
    m.set_query(q.clone()).unwrap();
    let top = m.top_k(3);
    assert_eq!(top, asked);
    assert_eq!(top[0].2, 0.4);
    // Equal scores: lower cell index (ix, then iy) first.
    assert_eq!((top[0].0, top[1].0), (cell(1, 2), cell(3, 1)));
    assert_eq!(top[2].2, 0.0);
    assert!(m.should_navigate(), "0.40 ≥ 0.40 navigates");
    // A cell at 0.3999 explores: cos = 0.3999 from e = [0.3999, √(1 − 0.3999²), 0, 0].
    let e3999 = vec![0.3999, (1.0f64 - 0.3999f64 * 0.3999).sqrt() as f32, 0.0, 0.0];
    let mut m = map_with(&[(cell(3, 1), e3999)]);
    m.set_query(q).unwrap();
    assert!((m.top_k(1)[0].2 - 0.3999).abs() < 1e-6);
    assert!(!m.should_navigate(), "0.3999 < 0.40 explores");
}

#[test]
fn frontier_scores_mean_of_three_nearest_vs_own_cell() {
    let q = Query { text: Some(one_hot(0, 2)), images: vec![], mode: QueryMode::Text, reduction: Reduction::Mean };
    // Scores by construction: cos(e0, [a, b]) = a/|[a,b]|.
    let cells = [
        (cell(0, 0), vec![1.0, 0.0]),
        (cell(1, 0), vec![0.0, 1.0]),
        (cell(0, 1), vec![1.0, 1.0]),
        (cell(5, 5), vec![1.0, 0.0]),
    ];
    let mut m = map_with(&cells);
    m.set_query(q.clone()).unwrap();
    // Place (0.2, 0.1): nearest three are (0,0) d=0.22, (1,0) d=0.81, (0,1) d=0.92 → (1 + 0 + 1/√2)/3.
    let s = m.score_near(0.2, 0.1, 0.0).unwrap();
    assert!((s - (1.0 + std::f32::consts::FRAC_1_SQRT_2) / 3.0).abs() < 1e-6, "{s}");
    let mut cfg = *m.config();
    cfg.place_score = PlaceScore::OwnCell;
    let mut own = EmbeddingGridMap::new(cfg);
    own.insert_cells(&cells);
    own.set_query(q).unwrap();
    assert_eq!(own.score_near(0.2, 0.1, 0.0), Some(1.0));
    assert_eq!(own.score_near(3.0, 3.0, 0.0), None);
}

#[test]
fn patch_embeddings_project_by_their_corners() {
    // Camera 1 m above the floor looking straight down at (3, 2), hfov 60°: the image covers
    // [2.42, 3.58] × [1.42, 2.58]; each of 2×2 patches overlaps cell (3, 2) ([2.5,3.5)×[1.5,2.5))
    // by ≈ 75 % (≥ 50 %) and no other cell by half, so the cell gets the mean of the four patches.
    let s = sensor(64, 64, 60.0, 10.0);
    let pose = CameraPose { x: 3.0, y: 2.0, z: 1.0, yaw: 0.0, pitch: -std::f32::consts::FRAC_PI_2 };
    let (d, _) = render(&s, &pose, &[], true, 100.0);
    let mut m = EmbeddingGridMap::new(EmbeddingGridConfig::imprint(s));
    let data: Vec<f32> = [[1.0, 0.0], [0.0, 1.0], [1.0, 1.0], [2.0, 0.0]].concat();
    let st = m.update_map(&rgb(&s), &d, &pose, &Payload::Patches { grid: 2, dim: 2, data: &data }).unwrap();
    assert_eq!(st.cells_written, 1);
    assert_eq!(m.embedding(cell(3, 2)).unwrap(), &[1.0, 0.5]);
    assert!(m.update_map(&rgb(&s), &d, &pose, &Payload::Patches { grid: 2, dim: 2, data: &data[..7] }).is_err());
}

#[test]
fn memory_is_reported_and_reset_clears() {
    let cells: Vec<(Cell, Vec<f32>)> = (0..10).map(|i| (cell(i, 0), vec![0.5; 768])).collect();
    let mut m = map_with(&cells);
    let bytes = m.get_map().bytes;
    assert!((10 * 768 * 4..10 * 768 * 4 + 10 * 256).contains(&bytes), "{bytes}");
    m.reset();
    assert!(m.is_empty());
    assert_eq!(m.get_map().bytes, 0);
}

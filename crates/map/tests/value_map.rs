//! VLFM value map: cone confidence, visibility and fusion algebra, computed by hand.

mod common;

use common::*;
use modnav_map::geometry::cone_confidence;
use modnav_map::value::{fuse, Fusion};
use modnav_map::{CameraPose, GoalScorer, Mapper, Payload, ValueMap, ValueMapConfig};

#[test]
fn cone_confidence_values() {
    let hfov = 79f32.to_radians();
    assert!((cone_confidence(0.0, hfov, 0.25) - 1.0).abs() < 1e-6);
    assert!((cone_confidence(hfov / 2.0, hfov, 0.25) - 0.25).abs() < 1e-6);
    // φ = hfov/4: 0.25 + 0.75·cos²(π/4) = 0.625.
    assert!((cone_confidence(hfov / 4.0, hfov, 0.25) - 0.625).abs() < 1e-6);
    assert!((cone_confidence(-hfov / 4.0, hfov, 0.25) - 0.625).abs() < 1e-6);
    assert_eq!(cone_confidence(hfov / 2.0 + 0.01, hfov, 0.25), 0.0);
}

#[test]
fn fusion_algebra() {
    // (v1, c1 = 1) then (v2, c2 = 0.5): v = (v1 + 0.5·v2)/1.5, c = 1.25/1.5.
    let (v, c) = fuse(Fusion::WeightedMean, 0.35, (0.2, 1.0), (0.8, 0.5));
    assert!((v - (0.2 + 0.5 * 0.8) / 1.5).abs() < 1e-6 && (c - 1.25 / 1.5).abs() < 1e-6);
    // Equal values stay equal.
    let (v, _) = fuse(Fusion::WeightedMean, 0.35, (0.3, 0.7), (0.3, 0.9));
    assert!((v - 0.3).abs() < 1e-6);
    // Suppression: a new confidence under 0.35 and under the old one is ignored...
    assert_eq!(fuse(Fusion::WeightedMean, 0.35, (0.2, 0.5), (0.9, 0.3)), (0.2, 0.5));
    // ...but not when it beats the old confidence.
    let (v, c) = fuse(Fusion::WeightedMean, 0.35, (0.2, 0.1), (0.9, 0.3));
    assert!((v - (0.1 * 0.2 + 0.3 * 0.9) / 0.4).abs() < 1e-6 && (c - (0.01 + 0.09) / 0.4).abs() < 1e-6);
    assert_eq!(fuse(Fusion::MaxConfidence, 0.35, (0.2, 0.5), (0.9, 0.6)), (0.9, 0.6));
    assert_eq!(fuse(Fusion::MaxConfidence, 0.35, (0.2, 0.5), (0.9, 0.4)), (0.2, 0.5));
    assert_eq!(fuse(Fusion::Replace, 0.35, (0.2, 0.5), (0.9, 0.1)), (0.9, 0.1));
    assert_eq!(fuse(Fusion::EqualWeighting, 0.35, (0.2, 0.5), (0.6, 0.1)), (0.4, 1.0));
}

#[test]
fn wall_at_2m_zeroes_cells_beyond_and_scores_are_medians() {
    let s = sensor(160, 120, 79.0, 5.0);
    let mut m = ValueMap::new(ValueMapConfig::vlfm(s));
    let wall = [Box3 { min: [2.0, -10.0, 0.0], max: [2.2, 10.0, 3.0], class: 0 }];
    let pose = CameraPose::level(0.0, 0.0, 0.88, 0.0);
    let (d, _) = render(&s, &pose, &wall, true, 100.0);
    m.update_map(&rgb(&s), &d, &pose, &Payload::Score(0.7)).unwrap();
    let spec = m.values().spec;
    let mut seen = 0;
    for (i, c) in m.confidences().data.iter().enumerate() {
        let (x, y) = spec.center(spec.cell_at(i));
        if *c > 0.0 {
            seen += 1;
            assert!(x <= 2.0 + 1e-4, "cell at x = {x} beyond the wall has confidence {c}");
            // The confidence is the cone formula at the cell's angle.
            let phi = y.atan2(x);
            assert!((c - cone_confidence(phi, 79f32.to_radians(), 0.25)).abs() < 1e-5);
            assert!((m.values().data[i] - 0.7).abs() < 1e-6);
        }
    }
    assert!(seen > 500);
    // Frontier score: the median of non-zero values within 0.5 m; None (VLFM's −1) where unseen.
    assert!((m.score_near(1.0, 0.0, 0.5).unwrap() - 0.7).abs() < 1e-6);
    assert_eq!(m.score_near(-3.0, 0.0, 0.5), None);
    // A second frame with a lower score, same pose: confidences equal → values average.
    m.update_map(&rgb(&s), &d, &pose, &Payload::Score(0.3)).unwrap();
    assert!((m.score_near(1.0, 0.0, 0.5).unwrap() - 0.5).abs() < 1e-5);
    assert!(m.update_map(&rgb(&s), &d, &pose, &Payload::None).is_err());
}

//! With ground-truth perception (`--encoder ground-truth`: the semantic sensor tells the map
//! where the goal is), the exploration and navigation stack must find the goal: a floor on SR, on
//! collisions and on steps pressed against a wall, which a policy that stops where it stands or
//! keeps walking into a wall does not reach. Each episode also says why it ended
//! (`diagnostics`), and the classes agree with its outcome.

mod common;

use modnav_eval::explore::diagnose::Failure;
use modnav_eval::results::read_results;
use modnav_eval::{run, EncoderChoice, PolicyKind, RunOptions};
use modnav_map::QueryMode;

#[test]
fn with_ground_truth_perception_frontier_and_imprint_find_the_goal() {
    if modnav_testkit::available("a wgpu adapter", modnav_render::Renderer::from_env()).is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    common::apartment_and_dataset(root);
    for (policy, name) in [(PolicyKind::Frontier, "frontier"), (PolicyKind::Imprint, "imprint")] {
        let mut o = RunOptions::new(root.join("ds/val.json.gz"), root.join("scenes"), root.join(name));
        o.policy = policy;
        o.encoder = EncoderChoice::GroundTruth;
        o.cache = root.join("cache");
        (o.agent.width, o.agent.image_height) = (96, 72);
        o.max_steps = 300;
        o.limit = Some(EPISODES);
        o.metrics.success_distance = 1.0;
        // Text queries: no retrieval (every query embeds as the goal under ground truth).
        o.explore.query_mode = QueryMode::Text;
        o.explore.map_size_m = 20.0;
        let s = run(&o, &|_| {}).unwrap();
        assert_eq!(s.overall.errors, 0, "{name}: {:?}", s.errors);
        let rs = read_results(&root.join(name).join("results.jsonl"), false).unwrap();
        assert_eq!(rs.len(), EPISODES);
        let successes = rs.iter().filter(|r| r.success == Some(true)).count();
        let steps: u32 = rs.iter().map(|r| r.steps).sum();
        let collisions: u32 = rs.iter().map(|r| r.collisions).sum();
        let mut why = Vec::new();
        for r in &rs {
            let d = r.diagnostics.as_ref().expect("diagnostics recorded");
            let failure: Failure = serde_json::from_value(d["failure"].clone()).unwrap();
            assert_eq!(failure == Failure::None, r.success == Some(true), "{name} {}: {d}", r.key);
            assert_eq!(d["collisions"].as_u64(), Some(r.collisions as u64));
            let run = d["longest_collision_run"].as_u64().unwrap();
            assert!(run <= 20, "{name} {}: {run} collisions in a row", r.key);
            why.push(format!("{}: {} steps, {}", r.key, r.steps, d["failure"]));
        }
        eprintln!("{name}: {successes} / {EPISODES}, {collisions} of {steps} steps collided: {why:#?}");
        assert!(
            successes as f64 >= MIN_SR * EPISODES as f64,
            "{name}: {successes} / {EPISODES} successes with ground-truth perception: {why:#?}"
        );
        assert!((collisions as f64) <= MAX_COLLISIONS * steps as f64, "{name}: {collisions} of {steps} steps collided");
    }
}

/// Episodes per policy.
const EPISODES: usize = 6;
/// The SR floor at 1 m (measured at 0e088ec: 6 / 6 for both; the demo's 24 episodes with
/// ground-truth perception: docs/results.md).
const MIN_SR: f64 = 0.65;
/// The most collisions as a share of all steps.
const MAX_COLLISIONS: f64 = 0.10;

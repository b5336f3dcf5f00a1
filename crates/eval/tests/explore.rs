//! The exploration policies (frontier, random, imprint) run end to end on generated scenes with
//! rendered observations, the appearance encoder and catalogue retrieval: no errors, finite metrics,
//! and the same seed gives the same results (with a shared sensor service too).

mod common;

use modnav_eval::results::read_results;
use modnav_eval::PolicyKind;
use modnav_eval::{run, RunOptions};

#[test]
fn exploration_policies_run_and_are_reproducible() {
    if modnav_testkit::available("a wgpu adapter", modnav_render::Renderer::from_env()).is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    common::apartment_and_dataset(root);
    let opts = |policy: PolicyKind, out: &str| {
        let mut o = RunOptions::new(root.join("ds/val.json.gz"), root.join("scenes"), root.join(out));
        o.policy = policy;
        o.cache = root.join("cache");
        o.agent.width = 96;
        o.agent.image_height = 96;
        o.max_steps = 30;
        o.limit = Some(2);
        o.metrics.success_distance = 1.0;
        o.explore.images = 3;
        o.explore.map_size_m = 20.0;
        o.episode_images = true;
        o
    };
    for (p, name) in
        [(PolicyKind::Frontier, "frontier"), (PolicyKind::Random, "random"), (PolicyKind::Imprint, "imprint")]
    {
        let s = run(&opts(p, name), &|_| {}).unwrap();
        assert_eq!(s.overall.errors, 0, "{name}: {:?}", s.errors);
        let rs = read_results(&root.join(name).join("results.jsonl"), false).unwrap();
        assert_eq!(rs.len(), 2);
        for r in &rs {
            assert_eq!(r.policy, name);
            assert!(r.spl.unwrap().is_finite() && r.soft_spl.unwrap().is_finite(), "{r:?}");
            assert!(r.steps >= 1 && r.steps <= 30);
            assert!(r.timing.encode_s > 0.0 && r.timing.map_s > 0.0, "time breakdown recorded: {:?}", r.timing);
            assert!(r.stop_called.is_some() && r.map_bytes.is_some_and(|b| b > 0));
        }
        assert_eq!(s.at_distances.len(), 4);
        let png = std::fs::read_dir(root.join(name).join("episodes"))
            .unwrap()
            .filter(|e| e.as_ref().unwrap().path().extension().is_some_and(|x| x == "png"))
            .count();
        assert_eq!(png, 2, "one picture per episode");
    }
    // Static: the scene is mapped once; every episode gets 5 ranked predictions and the table.
    let s = run(&opts(PolicyKind::ImprintStatic, "static"), &|_| {}).unwrap();
    assert_eq!(s.overall.errors, 0, "{:?}", s.errors);
    assert_eq!(s.static_table.iter().map(|r| r.k).collect::<Vec<_>>(), vec![1, 3, 5]);
    for r in read_results(&root.join("static/results.jsonl"), false).unwrap() {
        let st = r.static_eval.expect("static metrics");
        assert_eq!(st.predictions.len(), 5);
        assert!(st.predictions.windows(2).all(|w| w[0][3] >= w[1][3]), "ranked by score");
        // DTG by hand from the recorded predictions: min over the top-k of the nearest goal.
        let ds = modnav_dataset::ObjectNavDataset::load(&root.join("ds/val.json.gz")).unwrap();
        let ep = ds.episodes().into_iter().find(|e| e.key() == r.key).unwrap();
        let spec = modnav_eval::episodes::spec(&ep).unwrap();
        for row in &st.top {
            let d = st.predictions[..row.k]
                .iter()
                .flat_map(|p| spec.goal_positions.iter().map(move |g| (p[0] - g.x).hypot(p[2] - g.z)))
                .fold(f32::INFINITY, f32::min);
            assert!((row.dtg.unwrap() as f32 - d).abs() < 1e-4);
            assert_eq!(row.success[0], (1.0, d <= 1.0));
        }
        assert_eq!(r.steps, 0);
    }
    // Same seed, same results: also with two workers rendering through one shared sensor service
    // (`--shared-sensors`: the same frames, so the same episodes).
    let mut shared = opts(PolicyKind::Imprint, "imprint2");
    (shared.workers, shared.shared_sensors) = (2, true);
    run(&shared, &|_| {}).unwrap();
    let strip = |p: &str| {
        read_results(&root.join(p).join("results.jsonl"), false)
            .unwrap()
            .into_iter()
            .map(|mut r| {
                r.wall_time_s = 0.0;
                r.timing = Default::default();
                r
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(strip("imprint"), strip("imprint2"));
}

#[test]
fn vlfm_prompt_names_the_description() {
    use modnav_eval::explore::{vlfm_prompt, VLFM_PROMPT};
    assert_eq!(
        vlfm_prompt(VLFM_PROMPT, "Couch: burnt orange two-seat fabric sofa"),
        "Seems like there is a burnt orange two-seat fabric sofa ahead."
    );
    assert_eq!(vlfm_prompt(VLFM_PROMPT, "chair"), "Seems like there is a chair ahead.");
    assert_eq!(vlfm_prompt("a photo of a {}", "Bed: oak bed"), "a photo of a oak bed");
}

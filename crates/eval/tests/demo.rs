//! The demo end to end at a small size: scenes, dataset, every run, the three tables, the
//! similarity picture, episode pictures, videos of failures and contact sheets; a second call
//! reuses everything and prints the same tables.

use modnav_eval::demo::{run_demo, DemoOptions};
use modnav_eval::PolicyKind;

#[test]
fn demo_runs_every_policy_and_writes_its_tables() {
    if modnav_testkit::available("a wgpu adapter", modnav_render::Renderer::from_env()).is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let mut o = DemoOptions::new(dir.path().to_path_buf());
    o.episodes = 3;
    o.max_steps = 120;
    o.width = 96;
    o.height = 72;
    let a = run_demo(&o, &|_, _| {}).unwrap();
    let names: Vec<&str> = a.runs.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(names, ["oracle", "frontier", "random", "imprint-image", "imprint-static-image"]);
    for r in &a.runs {
        assert_eq!(r.summary.overall.errors, 0, "{}: {:?}", r.name, r.summary.errors);
        assert!(r.summary.overall.episodes >= 3);
    }
    let oracle = a.runs.iter().find(|r| r.policy == PolicyKind::Oracle).unwrap();
    // habitat-sim's follower (the oracle in the default `habitat` fidelity) answers STOP on its
    // ERROR, so it can miss an episode; on the demo's few episodes it reaches most of them.
    assert!(oracle.summary.overall.success.mean >= 0.6, "oracle SR {:?}", oracle.summary.overall.success);
    for header in ["Table 7.6", "Table 7.2", "Table 7.7", "Paired comparisons", "McNemar"] {
        assert!(a.tables.contains(header), "{header} missing");
    }
    assert_eq!(std::fs::read_to_string(dir.path().join("tables.md")).unwrap(), a.tables);
    assert!(std::fs::read(dir.path().join("similarity.png")).unwrap().starts_with(b"\x89PNG"));
    // By default: a picture per episode, a video per failed episode (static ones take no step),
    // and each run's contact sheet.
    for r in &a.runs {
        let run = dir.path().join("runs").join(&r.name);
        assert!(run.join("episodes.html").is_file(), "{}: contact sheet", r.name);
        for e in modnav_eval::results::read_results(&run.join("results.jsonl"), false).unwrap() {
            let stem = run.join("episodes").join(modnav_eval::media::file_stem(&e.key));
            assert!(stem.with_extension("png").is_file(), "{}: picture of {}", r.name, e.key);
            let video = r.policy != PolicyKind::ImprintStatic && e.success == Some(false);
            assert_eq!(stem.with_extension("gif").is_file(), video, "{}: video of {}", r.name, e.key);
        }
    }
    let b = run_demo(&o, &|_, _| {}).unwrap();
    assert_eq!(a.tables, b.tables, "a second call resumes every run and changes nothing");
}

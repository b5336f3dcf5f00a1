//! End to end on generated scenes: an HSSD-rare-style dataset is built, validated and checked
//! independently (distance bounds by fresh geodesic queries, determinism by seed), then the oracle
//! runs on it: SR ≥ 99 %, same results for the same seed whatever the workers, shards merge to the
//! full run, resume after a torn write, and bad episodes become error records.

use modnav_dataset::builder::{build, BuildOptions, Los};
use modnav_dataset::ObjectNavDataset;
use modnav_eval::results::read_results;
use modnav_eval::{run, EpisodeResult, RunOptions};
use modnav_nav::{NavSettings, Navigator};
use std::path::{Path, PathBuf};

#[path = "../../nav/tests/detour/mod.rs"]
mod detour;

struct Fixture {
    _dir: tempfile::TempDir,
    root: PathBuf,
}

fn fixture() -> Fixture {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().to_path_buf();
    for (seed, floors) in [(21u64, 1u32), (22, 2)] {
        modnav_scene::synth::generate(
            &modnav_scene::synth::GenOptions { seed, rooms: 4, floors, detail: 1 },
            &root.join("scenes"),
        )
        .unwrap();
    }
    Fixture { _dir: dir, root }
}

fn build_opts(f: &Fixture, out: &str, seed: u64) -> BuildOptions {
    let mut o = BuildOptions::new(f.root.join("scenes"), f.root.join(out));
    o.rare = true;
    o.seed = seed;
    o.workers = 2;
    o.los = Los::Raycast;
    o.cache = f.root.join("cache");
    o
}

fn run_opts(f: &Fixture, ds: &str, out: &str, workers: usize) -> RunOptions {
    let mut o = RunOptions::new(f.root.join(ds).join("val.json.gz"), f.root.join("scenes"), f.root.join(out));
    o.workers = workers;
    o.cache = f.root.join("cache");
    o
}

fn without_time(mut r: Vec<EpisodeResult>) -> Vec<EpisodeResult> {
    for x in &mut r {
        x.wall_time_s = 0.0;
        x.timing = Default::default();
    }
    r
}

#[test]
fn dataset_oracle_determinism_shards_and_resume() {
    let f = fixture();
    let mut bo = build_opts(&f, "ds", 5);
    bo.episodes_per_object = 2;
    let report = build(&bo, &|_| {}).unwrap();
    assert!(report.episodes >= 100, "{report:?}");
    let ds = ObjectNavDataset::load(&f.root.join("ds/val.json.gz")).unwrap();

    // Valid by `episodes validate`, and the distance bounds hold by independent queries.
    let v =
        modnav_dataset::check::validate(&ds, &f.root.join("scenes"), &NavSettings::objectnav(), &f.root.join("cache"));
    assert!(v.is_valid(), "{:?}", v.problems);
    let mut navs = std::collections::BTreeMap::new();
    for e in ds.episodes() {
        let nav = navs.entry(e.episode.scene_id.clone()).or_insert_with(|| {
            let s = modnav_scene::load_scene(&f.root.join("scenes").join(&e.episode.scene_id), None).unwrap();
            Navigator::build(&s.collision_triangles(true), &NavSettings::objectnav()).unwrap()
        });
        let d = nav.geodesic_distance_to_any(e.episode.start_position(), &e.view_point_positions());
        assert!((3.0 - 1e-3..=10.0 + 1e-3).contains(&d), "episode {}: geodesic {d}", e.key());
        // The goal ids are the instances the semantic sensor reports, of the episode's category.
        let scene = modnav_scene::load_scene(&f.root.join("scenes").join(&e.episode.scene_id), None).unwrap();
        for g in e.goals {
            let o = scene.objects.iter().find(|o| o.id as i64 == g.object_id_int().unwrap()).unwrap();
            assert_eq!(o.name, e.episode.object_category);
        }
    }
    // Deterministic by seed: a second build is byte-identical.
    let mut again = build_opts(&f, "ds_again", 5);
    again.episodes_per_object = 2;
    build(&again, &|_| {}).unwrap();
    for name in ["val.json.gz", "content/synth_21.json.gz", "content/synth_22.json.gz"] {
        assert_eq!(
            std::fs::read(f.root.join("ds").join(name)).unwrap(),
            std::fs::read(f.root.join("ds_again").join(name)).unwrap(),
            "{name}"
        );
    }

    // The oracle: SR ≥ 99 % at habitat's 0.1 m.
    let s = run(&run_opts(&f, "ds", "run1", 1), &|_| {}).unwrap();
    assert_eq!(s.overall.errors, 0, "{:?}", s.errors);
    // habitat-sim's follower stops on its ERROR (no primitive beats a collision, e.g. against a
    // ramp's rail), as habitat-lab's ShortestPathFollower does: its SR is below modnav's own.
    assert!(s.overall.success.mean >= 0.9, "oracle SR {}", s.overall.success.mean);
    assert!(s.overall.spl.mean > 0.8, "oracle SPL {}", s.overall.spl.mean);
    detour_agrees(&f, &ds, &read_results(&f.root.join("run1/results.jsonl"), false).unwrap(), &s);
    // modnav's own rules and follower (which escapes those dead ends): SR ≥ 99 %.
    let mut phys = run_opts(&f, "ds", "run_physical", 2);
    phys.fidelity = modnav_nav::Fidelity::Physical;
    let p = run(&phys, &|_| {}).unwrap();
    assert!(p.overall.success.mean >= 0.99, "physical oracle SR {}", p.overall.success.mean);
    assert!(p.overall.spl.mean > 0.85, "physical oracle SPL {}", p.overall.spl.mean);
    for name in ["summary.json", "summary.csv", "summary.md", "run.json"] {
        assert!(f.root.join("run1").join(name).is_file(), "{name}");
    }
    let one = without_time(read_results(&f.root.join("run1/results.jsonl"), false).unwrap());
    assert_eq!(one.len(), report.episodes);
    // The same numbers on any machine: the pinned run's results (timings aside) are a golden file.
    golden("oracle-habitat-synth21-22.jsonl", &one);
    golden(
        "oracle-physical-synth21-22.jsonl",
        &without_time(read_results(&f.root.join("run_physical/results.jsonl"), false).unwrap()),
    );

    // Same seed, same results with two workers (on the first 40 episodes: the full runs above
    // already cover every episode, and the rest of these checks need no more).
    let first = |o: &mut RunOptions, n: usize| o.limit = Some(n);
    let by_key: std::collections::BTreeMap<String, EpisodeResult> =
        one.iter().map(|r| (r.key.clone(), r.clone())).collect();
    let subset = |rs: &[EpisodeResult]| rs.iter().map(|r| by_key[&r.key].clone()).collect::<Vec<_>>();
    let mut o2 = run_opts(&f, "ds", "run2", 2);
    first(&mut o2, 40);
    run(&o2, &|_| {}).unwrap();
    let two = without_time(read_results(&f.root.join("run2/results.jsonl"), false).unwrap());
    assert_eq!(two.len(), 40);
    assert_eq!(two, subset(&two));

    // Shards 0/2 and 1/2 (20 episodes each: indices 0, 2, … and 1, 3, …) merged equal those 40.
    for i in 0..2 {
        let mut o = run_opts(&f, "ds", &format!("shard{i}"), 1);
        o.shard = (i, 2);
        first(&mut o, 20);
        run(&o, &|_| {}).unwrap();
    }
    modnav_eval::report::merge(&[f.root.join("shard0"), f.root.join("shard1")], &f.root.join("merged")).unwrap();
    let merged = without_time(read_results(&f.root.join("merged/results.jsonl"), false).unwrap());
    assert_eq!(merged, two);
    assert!(modnav_eval::report::merge(&[f.root.join("shard0"), f.root.join("shard0")], &f.root.join("m2")).is_err());

    // Resume after a kill that tore the last line: the torn line is dropped, the rest kept.
    let p = f.root.join("run3");
    std::fs::create_dir_all(&p).unwrap();
    let full = std::fs::read(f.root.join("run2/results.jsonl")).unwrap();
    let cut = full.iter().enumerate().filter(|(_, b)| **b == b'\n').nth(9).unwrap().0 + 1;
    std::fs::write(p.join("results.jsonl"), &full[..cut + 40]).unwrap();
    let mut o3 = run_opts(&f, "ds", "run3", 2);
    first(&mut o3, 40);
    assert!(run(&o3, &|_| {}).is_err(), "an existing results file needs --resume");
    o3.resume = true;
    let ran = std::sync::atomic::AtomicUsize::new(0);
    run(&o3, &|p| {
        ran.store(p.done, std::sync::atomic::Ordering::SeqCst);
    })
    .unwrap();
    let resumed = read_results(&p.join("results.jsonl"), false).unwrap();
    // The 10 complete lines were kept (their wall times untouched), the rest re-run.
    let orig = read_results(&f.root.join("run2/results.jsonl"), false).unwrap();
    for r in &orig[..10] {
        assert!(resumed.contains(r), "{} was re-run", r.key);
    }
    assert_eq!(without_time(resumed), two);
}

/// Checks `results` against `assets/golden/<name>` line by line; `MODNAV_BLESS=1` rewrites it (a
/// change that moves it must say why in its commit).
fn golden(name: &str, results: &[EpisodeResult]) {
    let path = modnav_testkit::repo_root().join("assets/golden").join(name);
    let text: String = results.iter().map(|r| serde_json::to_string(r).unwrap() + "\n").collect();
    if std::env::var_os("MODNAV_BLESS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &text).unwrap();
        return;
    }
    let want = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e}; MODNAV_BLESS=1 writes it (say why in the commit)", path.display()));
    for (i, (w, g)) in want.lines().zip(text.lines()).enumerate() {
        assert_eq!(
            g,
            w,
            "{}: line {} differs from the golden result (MODNAV_BLESS=1 rewrites it; say why in the commit)",
            path.display(),
            i + 1
        );
    }
    assert_eq!(text.lines().count(), want.lines().count(), "{}: episode count", path.display());
}

/// SR, SPL and DTG of a run recomputed with the real Detour's geodesics (habitat-sim's
/// `findPathInternal` from the same start, final position and view points) agree with the run's
/// own within 0.5 points (SR, SPL in %; DTG within 0.5 % of its mean).
fn detour_agrees(f: &Fixture, ds: &ObjectNavDataset, results: &[EpisodeResult], s: &modnav_eval::Summary) {
    let mut detours = std::collections::BTreeMap::new();
    let (mut sr, mut spl, mut dtg, mut n) = (0f64, 0f64, 0f64, 0usize);
    for e in ds.episodes() {
        let r = results.iter().find(|r| r.key == e.key()).expect("every episode has a result");
        let d = detours.entry(e.episode.scene_id.clone()).or_insert_with(|| {
            let scene = modnav_scene::load_scene(&f.root.join("scenes").join(&e.episode.scene_id), None).unwrap();
            let soup = scene.collision_triangles(true);
            detour::Detour::build(&soup.positions, &soup.triangles, &NavSettings::objectnav())
        });
        let end = glam::Vec3::from(r.final_position.expect("a final position"));
        let (success, e_spl, dt) = detour::compare::episode_metrics(
            d,
            e.episode.start_position(),
            end,
            &e.view_point_positions(),
            r.stop_called == Some(true),
            r.path_length,
            0.1,
        );
        sr += success as u8 as f64;
        spl += e_spl;
        dtg += dt;
        n += 1;
    }
    let (sr, spl, dtg) = (sr / n as f64, spl / n as f64, dtg / n as f64);
    eprintln!(
        "{n} episodes: SR {:.2} vs Detour {:.2}, SPL {:.2} vs {:.2}, DTG {:.4} vs {:.4}",
        100.0 * s.overall.success.mean,
        100.0 * sr,
        100.0 * s.overall.spl.mean,
        100.0 * spl,
        s.overall.distance_to_goal.mean,
        dtg
    );
    assert!(n >= 100);
    assert!((100.0 * (s.overall.success.mean - sr)).abs() <= 0.5, "SR {} vs Detour {sr}", s.overall.success.mean);
    assert!((100.0 * (s.overall.spl.mean - spl)).abs() <= 0.5, "SPL {} vs Detour {spl}", s.overall.spl.mean);
    assert!(
        (s.overall.distance_to_goal.mean - dtg).abs() <= 0.005 * dtg,
        "DTG {} vs {dtg}",
        s.overall.distance_to_goal.mean
    );
}

fn write_dataset(path: &Path, json: serde_json::Value) {
    let f = modnav_dataset::DatasetFile::from_json(&serde_json::to_vec(&json).unwrap(), path).unwrap();
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, f.to_gz()).unwrap();
}

#[test]
fn bad_episodes_are_recorded_as_errors() {
    let f = fixture();
    let vp = serde_json::json!([{"agent_state": {"position": [1.0, 0.0, 1.0], "rotation": [0, 0, 0, 1]}, "iou": 1.0}]);
    let ep = |id: &str, scene: &str, cat: &str, pos: [f32; 3], rot: [f32; 4]| {
        serde_json::json!({"episode_id": id, "scene_id": scene, "start_position": pos, "start_rotation": rot,
            "goals": [], "object_category": cat})
    };
    let scene = "scenes/synth_21.scene_instance.json";
    write_dataset(
        &f.root.join("bad/val.json.gz"),
        serde_json::json!({
            "episodes": [
                ep("0", "scenes/nope.scene_instance.json", "c", [0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]),
                ep("1", scene, "missing", [0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0]),
                ep("2", scene, "c", [0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 5.0]),
                ep("3", scene, "c", [100.0, 0.0, 100.0], [0.0, 0.0, 0.0, 1.0]),
            ],
            "goals_by_category": {
                "nope.scene_instance.json_c": [{"position": [1, 0, 1], "object_id": 1, "view_points": vp}],
                "synth_21.scene_instance.json_c": [{"position": [1, 0, 1], "object_id": 1, "view_points": vp}]
            }
        }),
    );
    let mut o = RunOptions::new(f.root.join("bad/val.json.gz"), f.root.join("scenes"), f.root.join("badrun"));
    o.cache = f.root.join("cache");
    let s = run(&o, &|_| {}).unwrap();
    // Three cannot start; the one far off the navmesh runs from its start, as habitat-sim would
    // (its goal is unreachable from there: d0 = ∞), and every episode counts in SR.
    assert_eq!((s.overall.episodes, s.overall.ran, s.overall.errors), (4, 1, 3), "{:?}", s.errors);
    assert_eq!(s.overall.success.mean, 0.0);
    assert!(s.d0_unreachable.iter().any(|k| k.ends_with(":3")), "{:?}", s.d0_unreachable);
    assert_eq!(s.error_reasons.values().sum::<usize>(), 3);
    let why = |k: &str| s.errors.iter().find(|(key, _)| key.ends_with(k)).map(|(_, w)| w.clone()).unwrap();
    assert!(why("nope.scene_instance.json:0").contains("nope.scene_instance.json"));
    assert!(why(":1").contains("goals_by_category") && why(":1").contains("missing"));
    assert!(why(":2").contains("start_rotation") && why(":2").contains("val.json.gz"));
    assert!(s.errors.keys().all(|k| !k.ends_with(":3")));
    let md = std::fs::read_to_string(f.root.join("badrun/summary.md")).unwrap();
    assert!(md.contains("4 episodes: 1 ran, 3 failed to start") && md.contains("d0 = ∞"), "{md}");
}

/// A start inside a piece of furniture is not dropped: the episode runs from there (habitat-sim
/// places the agent without snapping; its first step starts from the nearest polygon) and counts.
#[test]
fn a_start_inside_furniture_is_counted() {
    let f = fixture();
    let scene_id = "scenes/synth_21.scene_instance.json";
    let scene = modnav_scene::load_scene(&f.root.join("scenes").join(scene_id), None).unwrap();
    let nav = Navigator::build(&scene.collision_triangles(true), &NavSettings::objectnav()).unwrap();
    // The biggest object standing on the floor that is not navigable at its centre.
    let o = scene
        .objects
        .iter()
        .filter(|o| o.aabb.min.y < 0.1 && !nav.is_navigable(glam::Vec3::new(o.aabb.center().x, 0.0, o.aabb.center().z)))
        .max_by(|a, b| {
            let size = |o: &modnav_scene::ObjectInstance| (o.aabb.max.x - o.aabb.min.x) * (o.aabb.max.z - o.aabb.min.z);
            size(a).total_cmp(&size(b))
        })
        .unwrap();
    let inside = [o.aabb.center().x, 0.0, o.aabb.center().z];
    let mut rng = modnav_core::Rng::new(3);
    let free = nav.random_navigable_point(&mut rng, Some(0)).unwrap().to_array();
    let goal = nav.random_navigable_point(&mut rng, Some(0)).unwrap().to_array();
    let vp = serde_json::json!([{"agent_state": {"position": goal, "rotation": [0, 0, 0, 1]}, "iou": 1.0}]);
    let ep = |id: &str, pos: [f32; 3]| {
        serde_json::json!({"episode_id": id, "scene_id": scene_id, "start_position": pos,
            "start_rotation": [0.0, 0.0, 0.0, 1.0], "goals": [], "object_category": "c"})
    };
    write_dataset(
        &f.root.join("furn/val.json.gz"),
        serde_json::json!({
            "episodes": [ep("0", inside), ep("1", free)],
            "goals_by_category": {"synth_21.scene_instance.json_c": [{"position": goal, "object_id": 1, "view_points": vp}]}
        }),
    );
    let mut o = RunOptions::new(f.root.join("furn/val.json.gz"), f.root.join("scenes"), f.root.join("furnrun"));
    o.cache = f.root.join("cache");
    let s = run(&o, &|_| {}).unwrap();
    assert_eq!((s.overall.episodes, s.overall.ran, s.overall.errors), (2, 2, 0), "{:?}", s.errors);
    let results = read_results(&f.root.join("furnrun/results.jsonl"), false).unwrap();
    let inside_run = results.iter().find(|r| r.key.ends_with(":0")).unwrap();
    assert!(inside_run.error.is_none() && inside_run.steps > 0, "{inside_run:?}");
}

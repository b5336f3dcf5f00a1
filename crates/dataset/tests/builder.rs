//! `dataset build --resume`: finished objects are read back from the work folder, not recomputed,
//! and a complete build leaves no work folder behind.

use modnav_dataset::builder::{build, BuildOptions, Los};
use modnav_dataset::ObjectNavDataset;

#[test]
fn resume_reuses_finished_objects() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    modnav_scene::synth::generate(
        &modnav_scene::synth::GenOptions { seed: 51, rooms: 2, floors: 1, detail: 1 },
        &root.join("scenes"),
    )
    .unwrap();
    let opts = |out: &str| {
        let mut o = BuildOptions::new(root.join("scenes"), root.join(out));
        o.los = Los::Raycast;
        o.cache = root.join("cache");
        o.seed = 3;
        o
    };
    let full = build(&opts("a"), &|_| {}).unwrap();
    assert!(!root.join("a/.work").exists(), "work folder removed after a complete build");
    assert!(build(&opts("a"), &|_| {}).is_err(), "an existing dataset is not overwritten without --resume");

    // An interrupted build: objects 1 and 2 finished (recorded here with no accepted candidate, so
    // reuse is visible), nothing else.
    let work = root.join("b/.work/synth_51");
    std::fs::create_dir_all(&work).unwrap();
    for id in [1, 2] {
        std::fs::write(work.join(format!("{id}.json")), b"[]").unwrap();
    }
    let mut o = opts("b");
    o.resume = true;
    let resumed = build(&o, &|_| {}).unwrap();
    let skipped: Vec<u32> = resumed.skipped.iter().map(|s| s.1).collect();
    assert!(skipped.contains(&1) && skipped.contains(&2), "{skipped:?}");
    assert_eq!(resumed.objects, full.objects);
    // Every other object's episode is the same as in the uninterrupted build.
    let (a, b) = (
        ObjectNavDataset::load(&root.join("a/val.json.gz")).unwrap(),
        ObjectNavDataset::load(&root.join("b/val.json.gz")).unwrap(),
    );
    let key = |d: &ObjectNavDataset| -> Vec<(String, String)> {
        d.episodes()
            .iter()
            .map(|e| (e.episode.object_category.clone(), serde_json::to_string(&e.episode.start_position).unwrap()))
            .collect()
    };
    let (ka, kb) = (key(&a), key(&b));
    assert!(kb.iter().all(|e| ka.contains(e)), "resumed episodes differ");
    assert!(ka.len() > kb.len());
}

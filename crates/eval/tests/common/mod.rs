//! What the evaluation's integration tests share.

use modnav_dataset::builder::{build, BuildOptions, Los};
use std::path::Path;

/// A generated three-room apartment (seed 71) in `root/scenes` and its long-tail dataset in
/// `root/ds` (view points by ray casting; navmeshes cached in `root/cache`).
pub fn apartment_and_dataset(root: &Path) {
    modnav_scene::synth::generate(
        &modnav_scene::synth::GenOptions { seed: 71, rooms: 3, floors: 1, detail: 1 },
        &root.join("scenes"),
    )
    .unwrap();
    let mut b = BuildOptions::new(root.join("scenes"), root.join("ds"));
    b.rare = true;
    b.los = Los::Raycast;
    b.cache = root.join("cache");
    build(&b, &|_| {}).unwrap();
}

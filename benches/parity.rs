//! The navigation parity report: modnav's `habitat` and `physical` navmeshes against the real
//! Recast/Detour habitat-sim builds (`recastnavigation-sys`, driven as `PathFinder` drives it; the
//! oracle in `crates/nav/tests/detour/`), and oracle-follower episodes scored with Detour's
//! geodesics. Writes one markdown report (stdout, and `--out FILE`).
//!
//! ```text
//! cargo bench -p modnav_eval --bench parity -- [SCENE…] [--pairs N] [--steps N]
//!     [--episodes-per-object N] [--out FILE]
//! ```
//!
//! Without SCENE: three generated apartments (seeds 0 and 1 with one floor, seed 3 with two) and
//! the render benchmark's rooms (`scripts/make_perf_scenes.py`, ~100k and ~1M triangles). A SCENE
//! is any scene modnav loads (scene instance, GLB, OBJ). Per scene and fidelity: walkable plan
//! area, islands of at least 1 m², reachability of `--pairs` random pairs (default 200), geodesic
//! error (mean, p95, worst), `--steps` `try_step` calls next to walls (default 1000) ending within
//! 1 cm of habitat-sim's, and the build time against Recast + Detour's (each the fastest of three,
//! interleaved). Then the oracle follower on a generated HSSD-rare-style dataset (two apartments,
//! `--episodes-per-object` per rare object, default 2; 0 skips it) in both fidelities: SR, SPL and
//! DTG from modnav's run and recomputed with Detour from the same trajectories.

#[path = "../crates/nav/tests/detour/mod.rs"]
mod detour;

use detour::compare::{self, Comparison};
use detour::Detour;
use modnav_nav::{Fidelity, NavSettings, Navigator, TriangleSoup};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

struct Args {
    scenes: Vec<PathBuf>,
    pairs: usize,
    steps: usize,
    episodes_per_object: usize,
    out: Option<PathBuf>,
}

fn parse() -> Result<Args, String> {
    let mut a = Args { scenes: Vec::new(), pairs: 200, steps: 1000, episodes_per_object: 2, out: None };
    let mut it = std::env::args().skip(1);
    while let Some(x) = it.next() {
        let mut value = |name: &str| it.next().ok_or_else(|| format!("{name} needs a value"));
        match x.as_str() {
            "--bench" => {}
            "--pairs" => a.pairs = value("--pairs")?.parse().map_err(|e| format!("--pairs: {e}"))?,
            "--steps" => a.steps = value("--steps")?.parse().map_err(|e| format!("--steps: {e}"))?,
            "--episodes-per-object" => {
                a.episodes_per_object =
                    value("--episodes-per-object")?.parse().map_err(|e| format!("--episodes-per-object: {e}"))?
            }
            "--out" => a.out = Some(value("--out")?.into()),
            s if s.starts_with("--") => return Err(format!("unknown option {s}")),
            s => a.scenes.push(s.into()),
        }
    }
    Ok(a)
}

/// The fastest of three interleaved builds of each: (modnav habitat, its seconds, Detour, its seconds).
fn build_both(soup: &TriangleSoup, s: &NavSettings) -> (Navigator, f64, Detour, f64) {
    let (mut best_o, mut best_t) = (f64::INFINITY, f64::INFINITY);
    let (mut ours, mut theirs) = (None, None);
    for _ in 0..3 {
        let t0 = Instant::now();
        let o = Navigator::build(soup, s).expect("habitat navmesh");
        best_o = best_o.min(t0.elapsed().as_secs_f64());
        ours = Some(o);
        let t = Detour::build(&soup.positions, &soup.triangles, s);
        best_t = best_t.min(t.build_s);
        theirs = Some(t);
    }
    (ours.unwrap(), best_o, theirs.unwrap(), best_t)
}

fn row(out: &mut String, scene: &str, tris: usize, fidelity: &str, c: &Comparison, build: (f64, f64)) {
    let _ = writeln!(
        out,
        "| {scene} | {tris} | {fidelity} | {:.2} / {:.2} | {} / {} | {} of {} | {:.3} / {:.3} / {:.3} | {} of {} ({} blocked), worst {:.1e} m | {:.3} / {:.3} | {:.2} |",
        c.plan_area.0,
        c.plan_area.1,
        c.islands.0,
        c.islands.1,
        c.reach_disagree,
        c.pairs,
        100.0 * c.geo_mean(),
        100.0 * c.geo_p95(),
        100.0 * c.geo_worst(),
        c.steps_within(0.01),
        c.steps,
        c.blocked,
        c.step_worst(),
        build.0,
        build.1,
        build.0 / build.1
    );
}

fn scenes(a: &Args, tmp: &Path) -> Vec<(String, PathBuf)> {
    if !a.scenes.is_empty() {
        return a.scenes.iter().map(|p| (p.display().to_string(), p.clone())).collect();
    }
    let mut v = Vec::new();
    for (seed, floors) in [(0u64, 1u32), (1, 1), (3, 2)] {
        let r = modnav_scene::synth::generate(
            &modnav_scene::synth::GenOptions { seed, rooms: 4, floors, detail: 1 },
            &tmp.join(format!("apt{seed}")),
        )
        .expect("generate an apartment");
        v.push((format!("apartment seed {seed}, {floors} floor(s)"), r.scene_instance));
    }
    match modnav_testkit::perf_scenes() {
        Some(dir) => {
            for f in ["room_100k.obj", "room_1m.obj"] {
                v.push((f.to_string(), dir.join(f)));
            }
        }
        None => eprintln!("python3 with numpy is missing: the perf rooms are left out"),
    }
    v
}

fn navmesh_table(a: &Args, tmp: &Path, out: &mut String) {
    let _ = writeln!(
        out,
        "| scene | triangles | fidelity | plan area m² (modnav / Detour) | islands ≥ 1 m² (modnav / Detour) | pairs reachable in only one | geodesic error % (mean / p95 / worst) | try_step within 1 cm of Detour | build s (modnav / Recast+Detour) | ratio |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|---|---|---|---|---|");
    for (name, path) in scenes(a, tmp) {
        let scene = match modnav_scene::load_scene(&path, None) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("{}: {e}", path.display());
                std::process::exit(2);
            }
        };
        let s = NavSettings::objectnav();
        let soup = scene.collision_triangles(s.include_static_objects);
        let (habitat, h_s, theirs, t_s) = build_both(&soup, &s);
        let pairs = compare::random_pairs(&habitat, 7, a.pairs);
        let steps = compare::wall_steps(&habitat, 8, a.steps);
        let c = compare::compare(&habitat, &theirs, &pairs, &steps);
        row(out, &name, soup.triangles.len(), "habitat", &c, (h_s, t_s));
        let phys_settings = NavSettings { fidelity: Fidelity::Physical, ..s };
        let t0 = Instant::now();
        let physical = Navigator::build(&soup, &phys_settings).expect("physical navmesh");
        let p_s = t0.elapsed().as_secs_f64();
        let c = compare::compare(&physical, &theirs, &pairs, &steps);
        row(out, &name, soup.triangles.len(), "physical", &c, (p_s, t_s));
        eprintln!("{name}: done");
    }
}

fn episodes_table(a: &Args, tmp: &Path, out: &mut String) {
    use modnav_dataset::builder::{build, BuildOptions, Los};
    let root = tmp.join("episodes");
    for (seed, floors) in [(21u64, 1u32), (22, 2)] {
        modnav_scene::synth::generate(
            &modnav_scene::synth::GenOptions { seed, rooms: 4, floors, detail: 1 },
            &root.join("scenes"),
        )
        .expect("generate an apartment");
    }
    let mut bo = BuildOptions::new(root.join("scenes"), root.join("ds"));
    bo.rare = true;
    bo.seed = 5;
    bo.los = Los::Raycast;
    bo.episodes_per_object = a.episodes_per_object;
    bo.cache = root.join("cache");
    build(&bo, &|_| {}).expect("dataset");
    let ds = modnav_dataset::ObjectNavDataset::load(&root.join("ds/val.json.gz")).expect("dataset");
    let _ = writeln!(
        out,
        "\n| fidelity | episodes | SR % (modnav / Detour) | SPL % (modnav / Detour) | DTG m (modnav / Detour) |"
    );
    let _ = writeln!(out, "|---|---|---|---|---|");
    let mut detours = std::collections::BTreeMap::new();
    for fidelity in [Fidelity::Habitat, Fidelity::Physical] {
        let name = format!("{fidelity:?}").to_lowercase();
        let mut o = modnav_eval::RunOptions::new(
            root.join("ds/val.json.gz"),
            root.join("scenes"),
            root.join(format!("run_{name}")),
        );
        o.cache = root.join("cache");
        o.fidelity = fidelity;
        let s = modnav_eval::run(&o, &|_| {}).expect("oracle run");
        let results = modnav_eval::results::read_results(&root.join(format!("run_{name}/results.jsonl")), false)
            .expect("results");
        let (mut sr, mut spl, mut dtg, mut n) = (0f64, 0f64, 0f64, 0usize);
        for e in ds.episodes() {
            let Some(r) = results.iter().find(|r| r.key == e.key()) else { continue };
            let d = detours.entry(e.episode.scene_id.clone()).or_insert_with(|| {
                let scene =
                    modnav_scene::load_scene(&root.join("scenes").join(&e.episode.scene_id), None).expect("scene");
                let soup = scene.collision_triangles(true);
                Detour::build(&soup.positions, &soup.triangles, &NavSettings::objectnav())
            });
            let end = r.final_position.map(glam::Vec3::from).unwrap_or(e.episode.start_position());
            let (ok, e_spl, dt) = compare::episode_metrics(
                d,
                e.episode.start_position(),
                end,
                &e.view_point_positions(),
                r.stop_called == Some(true),
                r.path_length,
                0.1,
            );
            sr += ok as u8 as f64;
            spl += e_spl;
            dtg += dt;
            n += 1;
        }
        let n = n.max(1) as f64;
        let _ = writeln!(
            out,
            "| {name} | {} | {:.2} / {:.2} | {:.2} / {:.2} | {:.4} / {:.4} |",
            s.overall.episodes,
            100.0 * s.overall.success.mean,
            100.0 * sr / n,
            100.0 * s.overall.spl.mean,
            100.0 * spl / n,
            s.overall.distance_to_goal.mean,
            dtg / n
        );
    }
}

fn main() {
    let a = match parse() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("parity: {e}\nusage: cargo bench -p modnav_eval --bench parity -- [SCENE…] [--pairs N] [--steps N] [--episodes-per-object N] [--out FILE]");
            std::process::exit(2);
        }
    };
    let tmp = tempfile::tempdir().expect("temp dir");
    let mut out = String::new();
    let _ = writeln!(
        out,
        "modnav navigation parity against Recast/Detour 1.6.0 (recastnavigation-sys 1.0.3), {} pairs, {} steps, {} worker thread(s) for modnav's build (Recast: one)\n",
        a.pairs,
        a.steps,
        rayon::current_num_threads()
    );
    navmesh_table(&a, tmp.path(), &mut out);
    if a.episodes_per_object > 0 {
        episodes_table(&a, tmp.path(), &mut out);
    }
    print!("{out}");
    if let Some(p) = &a.out {
        if let Err(e) = modnav_core::fs::write_atomic(p, out.as_bytes()) {
            eprintln!("{e}");
            std::process::exit(1);
        }
    }
}

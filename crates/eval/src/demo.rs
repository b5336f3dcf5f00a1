//! `modnav demo`: the product's main job on its embedded default, end to end.
//!
//! 1. Scenes: two generated single-floor apartments (seeds 1 and 2, four rooms) with rare named
//!    objects, written in Habitat's formats under `OUT/synth/` (kept when present).
//! 2. Episodes: an HSSD-rare-style long-tail dataset built from them (view points by line of sight,
//!    `OUT/dataset/val.json.gz`, kept when present); the demo runs every `stride`-th episode.
//! 3. Runs, each a resumable `modnav eval` folder under `OUT/runs/`: `oracle`, `frontier`, `random`,
//!    `imprint` and `imprint-static` for each query mode the encoder supports (`image`; `text` and
//!    `both` need a text tower), with catalogue retrieval, a picture per episode, a video per failed
//!    episode (static episodes take no step: no video) and each run's contact sheet `episodes.html`.
//! 4. Tables shaped like the thesis' Table 7.6 (dynamic: SR and SPL at 0.1/0.3/0.5/1.0 m),
//!    Table 7.2 (static: SR@1/2/3 m and DTG for the top-1/3/5 cells) and Table 7.7 (the goal
//!    maps' update time and memory: IMPRINT grid vs VLFM value map), and paired comparisons of the
//!    map policies on the same episodes ([`comparisons`]: `eval compare`'s paired bootstrap and
//!    McNemar's test), in `OUT/tables.md`; the first static episode's similarity map is copied to
//!    `OUT/similarity.png`.

use crate::options::{EncoderChoice, RetrievalChoice, RunOptions};
use crate::report::Summary;
use crate::runner::{run, Progress};
use crate::{EvalError, PolicyKind};
use modnav_map::QueryMode;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What the demo runs.
#[derive(Debug, Clone)]
pub struct DemoOptions {
    /// Output folder.
    pub out: PathBuf,
    /// Encoder of the map policies.
    pub encoder: EncoderChoice,
    /// Worker threads.
    pub workers: usize,
    /// About how many episodes each run evaluates.
    pub episodes: usize,
    /// Sensor resolution.
    pub width: u32,
    /// Sensor resolution.
    pub height: u32,
    /// Step limit.
    pub max_steps: u32,
    /// Seed of scenes, episodes and policies.
    pub seed: u64,
    /// Episode videos (default: of the failed episodes).
    pub video: crate::media::VideoChoice,
    /// Query images of the map policies (default: the held-out catalogue).
    pub retrieval: RetrievalChoice,
    /// The web search of `retrieval = web`.
    pub web: crate::options::WebOptions,
    /// The generated apartments: (seed, floors, rooms per floor).
    pub apartments: Vec<(u64, u32, u32)>,
    /// Episodes per long-tail object in the dataset.
    pub episodes_per_object: usize,
    /// Only these runs (names under `OUT/runs/`, e.g. `oracle`, `imprint-image`); all when empty.
    pub only: Vec<String>,
    /// Fail when the dataset holds fewer episodes than this.
    pub min_episodes: usize,
}

/// The thesis-sized evaluation of `modnav demo --full`: eight generated apartments (seeds
/// 201–208, disjoint from the demo's 1–2 and the calibration split's 101–102; the even seeds have two floors), four rooms per floor, two episodes per long-tail
/// object, every episode evaluated (no stride): at least as many episodes as the thesis' Table 7.6
/// (700 of HSSD-rare); the demo fails rather than run fewer than [`FULL_MIN_EPISODES`].
pub fn full(out: PathBuf) -> DemoOptions {
    let mut o = DemoOptions::new(out);
    o.apartments = (201..=208).map(|s| (s, if s % 2 == 0 { 2 } else { 1 }, 4)).collect();
    o.episodes_per_object = 2;
    o.episodes = usize::MAX;
    o.min_episodes = FULL_MIN_EPISODES;
    o.video = crate::media::VideoChoice::None;
    o
}

/// The fewest episodes `modnav demo --full` runs.
pub const FULL_MIN_EPISODES: usize = 700;

impl DemoOptions {
    /// The embedded default for `out`: appearance encoder, 2 workers, ~24 episodes, 160×120.
    pub fn new(out: PathBuf) -> Self {
        Self {
            out,
            encoder: EncoderChoice::Appearance,
            workers: 2,
            episodes: 24,
            width: 160,
            height: 120,
            max_steps: 500,
            seed: 0,
            video: crate::media::VideoChoice::Failures,
            retrieval: RetrievalChoice::Catalog,
            web: Default::default(),
            apartments: vec![(1, 1, 4), (2, 1, 4)],
            episodes_per_object: 1,
            only: Vec::new(),
            min_episodes: 0,
        }
    }
}

/// One finished run of the demo.
#[derive(Debug, Clone)]
pub struct DemoRun {
    /// Folder name under `OUT/runs/`.
    pub name: String,
    /// Policy.
    pub policy: PolicyKind,
    /// Query mode (map policies).
    pub mode: Option<QueryMode>,
    /// Its summary.
    pub summary: Summary,
}

/// What the demo produced.
#[derive(Debug, Clone)]
pub struct DemoReport {
    /// Every run.
    pub runs: Vec<DemoRun>,
    /// The three tables as Markdown (also in `OUT/tables.md`).
    pub tables: String,
}

/// A stage of the demo for progress display: its name and the runner's progress.
pub type DemoProgress<'a> = &'a (dyn Fn(&str, &Progress) + Sync);

/// Runs the demo.
pub fn run_demo(opts: &DemoOptions, progress: DemoProgress<'_>) -> Result<DemoReport, EvalError> {
    let plan = plan(opts)?;
    let synth = opts.out.join("synth");
    let cache = opts.out.join("cache");
    for &(seed, floors, rooms) in &opts.apartments {
        let si = synth.join("scenes").join(format!("synth_{seed}.scene_instance.json"));
        if !si.is_file() {
            progress(&format!("generating scene synth_{seed}"), &Progress::default());
            modnav_scene::synth::generate(&modnav_scene::synth::GenOptions { seed, rooms, floors, detail: 1 }, &synth)
                .map_err(|source| EvalError::Scene { scene: format!("synth_{seed}"), source })?;
        }
    }
    let ds_dir = opts.out.join("dataset");
    let split = ds_dir.join("val.json.gz");
    if !split.is_file() {
        progress("building the long-tail episode dataset", &Progress::default());
        let mut b = modnav_dataset::builder::BuildOptions::new(synth.clone(), ds_dir.clone());
        b.rare = true;
        b.seed = opts.seed;
        b.workers = opts.workers;
        b.resume = true;
        b.cache = cache.clone();
        b.episodes_per_object = opts.episodes_per_object;
        modnav_dataset::builder::build(&b, &|_| {})?;
    }
    let total = modnav_dataset::ObjectNavDataset::load(&split)?.episodes().len();
    if total < opts.min_episodes {
        return Err(EvalError::Demo(format!(
            "{}: {total} episodes, this evaluation needs at least {}",
            split.display(),
            opts.min_episodes
        )));
    }
    let stride = total.div_ceil(opts.episodes.max(1)).max(1);
    let mut runs = Vec::new();
    for (name, policy, mode) in plan {
        let mut o = RunOptions::new(split.clone(), synth.clone(), opts.out.join("runs").join(&name));
        o.policy = policy;
        o.workers = opts.workers;
        o.shard = (0, stride);
        o.resume = true;
        o.seed = opts.seed;
        o.max_steps = opts.max_steps;
        o.cache = cache.clone();
        o.agent.width = opts.width;
        o.agent.image_height = opts.height;
        o.encoder = opts.encoder.clone();
        o.retrieval = opts.retrieval.clone();
        o.web = opts.web.clone();
        o.episode_images = true;
        o.video = opts.video;
        // The thesis' 1 m success distance; the oracle stops at habitat-lab's 0.1 m.
        o.metrics.success_distance = if policy == PolicyKind::Oracle { 0.1 } else { 1.0 };
        if let Some(m) = mode {
            o.explore.query_mode = m;
        }
        let summary = run(&o, &|p| progress(&name, p))?;
        runs.push(DemoRun { name, policy, mode, summary });
    }
    let encoder = runs
        .iter()
        .find_map(|r| r.summary.query.clone())
        .and_then(|q| q.rsplit_once("encoder ").map(|x| x.1.to_string()));
    let mut tables = format!(
        "Query images: {}; encoder {}.\n\n",
        opts.retrieval.label(),
        encoder.unwrap_or_else(|| match &opts.encoder {
            // No map policy ran (e.g. `--policies oracle`): name the encoder as chosen.
            EncoderChoice::Appearance => "appearance".into(),
            EncoderChoice::GroundTruth => crate::ground_truth::NAME.into(),
            EncoderChoice::Onnx(p) => p.display().to_string(),
        })
    );
    tables += &self::tables(&runs);
    tables += &comparisons(&runs, &opts.out.join("runs"))?;
    modnav_core::write_atomic(&opts.out.join("tables.md"), tables.as_bytes())?;
    if let Some(first) = runs.iter().find(|r| r.policy == PolicyKind::ImprintStatic) {
        if let Some(png) = first_png(&opts.out.join("runs").join(&first.name).join("episodes")) {
            let bytes = std::fs::read(&png).map_err(|source| EvalError::Io { path: png.clone(), source })?;
            modnav_core::write_atomic(&opts.out.join("similarity.png"), &bytes)?;
        }
    }
    Ok(DemoReport { runs, tables })
}

/// The demo's runs, in order: (folder name under `OUT/runs/`, policy, query mode), filtered by
/// `opts.only` (an unknown name is an error listing the valid ones).
pub fn plan(opts: &DemoOptions) -> Result<Vec<(String, PolicyKind, Option<QueryMode>)>, EvalError> {
    // The encoder choice alone says whether it has a text tower (no model is loaded here).
    let supports_text = opts.encoder.supports_text();
    // Ground-truth perception embeds every query as the goal, so one mode says it all (text: no
    // retrieval), and it has no static runs (a scene's static map is built before any goal is known).
    let ground_truth = opts.encoder == EncoderChoice::GroundTruth;
    let modes: Vec<QueryMode> = if ground_truth {
        vec![QueryMode::Text]
    } else if supports_text {
        vec![QueryMode::Text, QueryMode::Image, QueryMode::Both]
    } else {
        vec![QueryMode::Image]
    };
    let mut plan: Vec<(String, PolicyKind, Option<QueryMode>)> = vec![
        ("oracle".into(), PolicyKind::Oracle, None),
        // VLFM's text prompt where the encoder has a text tower, else image–frame similarity.
        ("frontier".into(), PolicyKind::Frontier, supports_text.then_some(QueryMode::Text)),
        ("random".into(), PolicyKind::Random, Some(if ground_truth { QueryMode::Text } else { QueryMode::Image })),
    ];
    for m in &modes {
        plan.push((format!("imprint-{}", crate::explore::mode_key(*m)), PolicyKind::Imprint, Some(*m)));
    }
    for m in modes.iter().filter(|_| !ground_truth) {
        plan.push((format!("imprint-static-{}", crate::explore::mode_key(*m)), PolicyKind::ImprintStatic, Some(*m)));
    }
    if let Some(bad) = opts.only.iter().find(|n| !plan.iter().any(|p| &p.0 == *n)) {
        let names: Vec<&str> = plan.iter().map(|p| p.0.as_str()).collect();
        return Err(EvalError::Demo(format!("--policies: no run `{bad}` (expected one of {})", names.join(", "))));
    }
    plan.retain(|p| opts.only.is_empty() || opts.only.contains(&p.0));
    Ok(plan)
}

fn first_png(dir: &Path) -> Option<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .collect();
    v.sort();
    v.into_iter().next()
}

fn pct(m: &crate::report::MeanCi) -> String {
    if m.mean.is_nan() {
        "–".into()
    } else {
        format!("{:.1}", 100.0 * m.mean)
    }
}

/// The demo's three tables from its runs.
pub fn tables(runs: &[DemoRun]) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "### Dynamic ObjectNav (shaped like Table 7.6): SR / SPL % at each success distance\n");
    let _ = writeln!(
        out,
        "| policy | query | episodes | SR@0.1 | SPL@0.1 | SR@0.3 | SPL@0.3 | SR@0.5 | SPL@0.5 | SR@1.0 | SPL@1.0 | steps/episode |"
    );
    let _ = writeln!(out, "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for r in runs.iter().filter(|r| r.policy != PolicyKind::ImprintStatic) {
        let mode = r.mode.map(crate::explore::mode_key).unwrap_or("–");
        let _ = write!(out, "| {} | {} | {} |", r.policy.name(), mode, r.summary.overall.episodes);
        for a in &r.summary.at_distances {
            let _ = write!(out, " {} | {} |", pct(&a.success), pct(&a.spl));
        }
        let _ = writeln!(out, " {:.0} |", r.summary.overall.steps.mean);
    }
    let _ = writeln!(out, "\n### Why the dynamic episodes ended (failure taxonomy, `diagnostics` in results.jsonl)\n");
    let classes = crate::explore::diagnose::Failure::ALL;
    let _ = writeln!(
        out,
        "| policy | query | {} | collisions % of steps | most in a row |",
        classes.iter().map(|f| f.key()).collect::<Vec<_>>().join(" | ")
    );
    let _ = writeln!(out, "|---|---|{}---:|---:|", "---:|".repeat(classes.len()));
    for r in runs.iter().filter(|r| r.policy != PolicyKind::ImprintStatic) {
        let mode = r.mode.map(crate::explore::mode_key).unwrap_or("–");
        let s = &r.summary;
        let _ = write!(out, "| {} | {mode} |", r.policy.name());
        for f in classes {
            match (s.failures.is_empty(), s.failures.get(f.key())) {
                (true, _) => out.push_str(" – |"),
                (false, n) => {
                    let _ = write!(out, " {} |", n.unwrap_or(&0));
                }
            }
        }
        let share = s.collision_share.map_or("–".to_string(), |c| format!("{:.1}", 100.0 * c));
        let run = s.longest_collision_run.map_or("–".to_string(), |n| n.to_string());
        let _ = writeln!(out, " {share} | {run} |");
    }
    let _ = writeln!(out, "\n### Static IMPRINT (shaped like Table 7.2): whole scene mapped, top-k cells\n");
    let _ = writeln!(out, "| query | top-k | SR@1 m % | SR@2 m % | SR@3 m % | DTG m |");
    let _ = writeln!(out, "|---|---:|---:|---:|---:|---:|");
    for r in runs.iter().filter(|r| r.policy == PolicyKind::ImprintStatic) {
        for row in &r.summary.static_table {
            let _ = write!(out, "| {} | {} |", r.mode.map(crate::explore::mode_key).unwrap_or("–"), row.k);
            for (_, m) in &row.success {
                let _ = write!(out, " {} |", pct(m));
            }
            let _ = writeln!(out, " {:.2} |", row.dtg.mean);
        }
    }
    let _ = writeln!(out, "\n### Goal maps (shaped like Table 7.7): update time and memory on the same episodes\n");
    let _ = writeln!(out, "| map | policy | goal-map update ms/frame | all maps ms/frame | goal map MiB/episode |");
    let _ = writeln!(out, "|---|---|---:|---:|---:|");
    for r in runs.iter().filter(|r| matches!(r.policy, PolicyKind::Frontier | PolicyKind::Imprint)) {
        let map = if r.policy == PolicyKind::Frontier { "VLFM value map (5 cm)" } else { "IMPRINT grid (1 m)" };
        let t = &r.summary.time;
        let _ = writeln!(
            out,
            "| {map} | {} | {:.3} | {:.3} | {:.2} |",
            r.name,
            t.goal_map_ms,
            t.map_ms,
            r.summary.map_bytes.mean / 1048576.0
        );
    }
    out
}

/// Paired comparisons of the map policies on the same episodes (`eval compare`): each IMPRINT
/// run against `random` (the same pipeline with the frontier drawn at random) and against
/// `frontier`, and `frontier` against `random`, at the map policies' 1 m success distance.
pub fn comparisons(runs: &[DemoRun], runs_dir: &Path) -> Result<String, EvalError> {
    let find = |p: PolicyKind| runs.iter().find(|r| r.policy == p);
    let mut pairs: Vec<(&DemoRun, &DemoRun)> = Vec::new();
    for b in runs.iter().filter(|r| r.policy == PolicyKind::Imprint) {
        for a in [find(PolicyKind::Random), find(PolicyKind::Frontier)].into_iter().flatten() {
            pairs.push((a, b));
        }
    }
    if let (Some(a), Some(b)) = (find(PolicyKind::Random), find(PolicyKind::Frontier)) {
        pairs.push((a, b));
    }
    let mut out = String::new();
    if pairs.is_empty() {
        return Ok(out);
    }
    let boot = crate::compare::Bootstrap::default();
    let _ = writeln!(out, "\n### Paired comparisons (`modnav eval compare`, success at 1 m, the same episodes)\n");
    let _ = writeln!(out, "| B vs A | paired episodes | SR A % | SR B % | ΔSR points [95 %] | ΔSPL points [95 %] | A only / B only | McNemar p |");
    let _ = writeln!(out, "|---|---:|---:|---:|---|---|---:|---:|");
    for (a, b) in pairs {
        let c = crate::compare::compare(&runs_dir.join(&a.name), &runs_dir.join(&b.name), boot)?;
        let d =
            |m: &crate::report::MeanCi| format!("{:+.1} [{:+.1}, {:+.1}]", 100.0 * m.mean, 100.0 * m.lo, 100.0 * m.hi);
        let _ = writeln!(
            out,
            "| {} vs {} | {} | {} | {} | {} | {} | {} / {} | {:.3} |",
            b.name,
            a.name,
            c.paired,
            pct(&c.a.success),
            pct(&c.b.success),
            d(&c.delta_success),
            d(&c.delta_spl),
            c.mcnemar.a_only,
            c.mcnemar.b_only,
            c.mcnemar.p_value
        );
    }
    let _ = writeln!(
        out,
        "\nΔ = B − A. Intervals: paired bootstrap over episodes ({} resamples, seed {}); McNemar's exact test on success (two-sided).",
        boot.resamples, boot.seed
    );
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn full_is_eight_apartments_of_one_and_two_floors() {
        let o = full(PathBuf::from("out/full"));
        assert_eq!(o.apartments.len(), 8);
        let floors: std::collections::BTreeSet<u32> = o.apartments.iter().map(|a| a.1).collect();
        assert_eq!(floors, [1, 2].into_iter().collect());
        // Disjoint from the demo's apartments (1, 2) and from the calibration split's (101, 102:
        // the thresholds must not be measured on the scenes they are evaluated on).
        assert!(o.apartments.iter().all(|a| ![1, 2, 101, 102].contains(&a.0)));
        assert_eq!((o.min_episodes, o.episodes), (FULL_MIN_EPISODES, usize::MAX));
    }

    #[test]
    fn policies_filter_the_plan_and_name_the_choices() {
        let mut o = DemoOptions::new(PathBuf::from("x"));
        let names = |o: &DemoOptions| plan(o).unwrap().into_iter().map(|p| p.0).collect::<Vec<_>>();
        assert_eq!(names(&o), ["oracle", "frontier", "random", "imprint-image", "imprint-static-image"]);
        o.only = vec!["imprint-image".into(), "oracle".into()];
        assert_eq!(names(&o), ["oracle", "imprint-image"], "in the demo's order");
        o.only = vec!["imprint-text".into()];
        let e = plan(&o).unwrap_err().to_string();
        assert!(e.contains("no run `imprint-text`") && e.contains("imprint-static-image"), "{e}");
    }
}

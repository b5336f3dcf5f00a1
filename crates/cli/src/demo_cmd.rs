//! `modnav demo`: the end-to-end demo (library code in `modnav_eval::demo`).

use anyhow::Result;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use modnav_eval::demo::{run_demo, DemoOptions};
use modnav_eval::options::{parse_resolution, EncoderChoice};
use std::path::PathBuf;

/// `modnav demo` arguments.
#[derive(Args)]
pub struct DemoArgs {
    /// Output folder (scenes, dataset, runs, tables.md, similarity.png); kept parts are reused
    /// [default: out/demo, with --full out/full].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Encoder: `conse` (the default: the ConSE text–image surrogate the set-up step installs, so the demo runs text, image and both queries), `appearance` (built in, no files, image queries only), `efficientnet` (installed by the set-up step), `ground-truth` (perception from the semantic sensor: measures exploration and navigation apart from recognition; dynamic runs only) or a model.toml.
    #[arg(long, default_value = "conse")]
    encoder: String,
    /// Worker threads.
    #[arg(long, default_value_t = 2)]
    workers: usize,
    /// About how many episodes per run.
    #[arg(long, default_value_t = 24)]
    episodes: usize,
    /// Sensor resolution WxH.
    #[arg(long, default_value = "160x120")]
    resolution: String,
    /// Step limit per episode.
    #[arg(long, default_value_t = 500)]
    max_steps: u32,
    /// Episode videos: of the `failures` (default; `none` with `--full`), `all` or `none`.
    #[arg(long)]
    video: Option<modnav_eval::media::VideoChoice>,
    /// Query images: `catalog` (held-out models, never the goal), `catalog-self` (the goal's own
    /// model: an upper bound), `web` or a folder DIR/<query>/ (as `modnav eval --retrieval`).
    #[arg(long, default_value = "catalog")]
    retrieval: String,
    /// Web search of `--retrieval web`: google, searxng or generic (as `modnav eval`).
    #[arg(long)]
    web_provider: Option<String>,
    /// The web search's URL (SearXNG's base URL, or a generic template).
    #[arg(long)]
    web_url: Option<String>,
    /// Replay the retrieval cache only (no network).
    #[arg(long)]
    offline: bool,
    /// The thesis-sized evaluation instead: eight generated apartments (1–2 floors), at least 700
    /// long-tail episodes, every episode of every run (default output folder `out/full`, no
    /// videos unless `--video` says so; `--episodes` is ignored).
    #[arg(long)]
    full: bool,
    /// Only these runs (comma-separated names, e.g. `oracle,imprint-image`; default: all of
    /// oracle, frontier, random, imprint-<mode>, imprint-static-<mode>).
    #[arg(long, value_delimiter = ',')]
    policies: Vec<String>,
}

/// Runs the demo and prints its tables.
pub fn run(a: DemoArgs) -> Result<()> {
    let out = a.out.clone().unwrap_or_else(|| PathBuf::from(if a.full { "out/full" } else { "out/demo" }));
    let mut o = if a.full { modnav_eval::demo::full(out.clone()) } else { DemoOptions::new(out.clone()) };
    o.workers = a.workers;
    if !a.full {
        o.episodes = a.episodes;
    }
    o.max_steps = a.max_steps;
    if let Some(v) = a.video {
        o.video = v;
    }
    o.only = a.policies.clone();
    (o.width, o.height) = parse_resolution(&a.resolution)?;
    o.encoder = EncoderChoice::from_name(&a.encoder)?;
    o.retrieval = modnav_eval::options::RetrievalChoice::from_name(&a.retrieval);
    if let Some(p) = a.web_provider {
        o.web.provider = p;
    }
    o.web.url = a.web_url;
    o.web.offline = a.offline;
    let pb = ProgressBar::new(0);
    pb.set_style(
        ProgressStyle::with_template("{prefix:>22} [{bar:30}] {pos}/{len} episodes {msg} [{elapsed}]")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let t0 = std::time::Instant::now();
    let report = run_demo(&o, &|stage, p| {
        if pb.prefix() != stage {
            pb.set_prefix(stage.to_string());
            pb.reset_elapsed();
        }
        pb.set_length(p.total as u64);
        pb.set_position(p.done as u64);
        let ran = (p.done - p.errors).max(1) as f64;
        pb.set_message(format!("SR {:.1}%", 100.0 * p.successes as f64 / ran));
    })?;
    pb.finish_and_clear();
    print!("{}", report.tables);
    println!(
        "\n{} runs in {:.0} s; tables: {}, similarity map: {}, episodes (pictures, videos): {}/runs/*/episodes.html",
        report.runs.len(),
        t0.elapsed().as_secs_f64(),
        out.join("tables.md").display(),
        out.join("similarity.png").display(),
        out.display()
    );
    Ok(())
}

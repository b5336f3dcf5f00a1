//! `modnav eval …`: the evaluation runner, `merge` and `compare`.

use anyhow::{bail, Result};
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use modnav_eval::options::{parse_resolution, parse_shard, EncoderChoice, RetrievalChoice};
use modnav_eval::{run, RunOptions, SensorChoice};
use std::path::PathBuf;

#[derive(Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct EvalArgs {
    #[command(subcommand)]
    command: Option<EvalCommand>,
    #[command(flatten)]
    run: RunArgs,
}

#[derive(Subcommand)]
enum EvalCommand {
    /// Combine the results of several runs (e.g. `--shard` outputs) into one folder.
    Merge {
        /// Run folders holding results.jsonl.
        #[arg(required = true)]
        inputs: Vec<PathBuf>,
        /// Output folder.
        #[arg(long)]
        out: PathBuf,
    },
    /// Compare two runs on the same episodes: per-run SR/SPL/SoftSPL, paired differences with
    /// paired-bootstrap 95 % intervals, McNemar's exact test on success.
    Compare {
        /// Run A (folder holding results.jsonl, or the file).
        a: PathBuf,
        /// Run B.
        b: PathBuf,
        /// Bootstrap resamples.
        #[arg(long, default_value_t = 10_000)]
        resamples: usize,
        /// Seed of the bootstrap resampling.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Print JSON instead of Markdown.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Args)]
struct RunArgs {
    /// A run configuration (TOML; keys as in run.toml). With it, settings come from the file and
    /// `--set` only (plus `--resume`).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Override one setting by its dotted key, e.g. `--set explore.images=5` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// One run per value, each in OUT/KEY=VALUE/, e.g. `--sweep explore.images=1,3,5,10,15`.
    #[arg(long, value_name = "KEY=V1,V2,...")]
    sweep: Option<String>,
    /// ObjectNav dataset: the split file `<split>.json.gz` or its folder.
    #[arg(long)]
    dataset: Option<PathBuf>,
    /// Where scene ids are resolved.
    #[arg(long)]
    scenes: Option<PathBuf>,
    /// Policy: oracle, frontier, random, imprint, imprint-static; or your own agent:
    /// `exec:CMD` (a program speaking the agent protocol) or `onnx:FILE` (an ONNX policy's
    /// manifest); docs/agents.md.
    #[arg(long, default_value = "oracle")]
    agent: modnav_eval::AgentArg,
    /// `exec` agents: seconds the agent may take per answer.
    #[arg(long, default_value_t = 30.0)]
    agent_timeout: f64,
    /// `exec` agents: `npy` (rgb/depth as .npy files) or `none` (GPS, compass and goal only).
    #[arg(long, default_value = "npy")]
    agent_frames: modnav_eval::agents::Frames,
    /// Output folder (results.jsonl, summary.{json,csv,md}, run.json).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads, each with its own simulator.
    #[arg(long, default_value_t = 1)]
    workers: usize,
    /// i/n: run the episodes whose index ≡ i (mod n); `auto`: this Slurm array task's share.
    #[arg(long, default_value = "0/1")]
    shard: String,
    /// Skip episodes already in results.jsonl.
    #[arg(long)]
    resume: bool,
    /// Seed of the policies' random choices.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Step limit per episode.
    #[arg(long, default_value_t = 500)]
    max_steps: u32,
    /// Success distance in metres (habitat-lab ObjectNav 0.1; the thesis 1.0).
    #[arg(long, default_value_t = 0.1)]
    success_distance: f32,
    /// Sensor resolution WxH.
    #[arg(long, default_value = "640x480")]
    resolution: String,
    /// Navmesh rules: `habitat` (habitat-sim's, the default) or `physical` (docs/navigation.md).
    #[arg(long, default_value = "habitat")]
    fidelity: modnav_nav::Fidelity,
    /// Rendering: auto (when the policy needs images), none, gpu.
    #[arg(long, default_value = "auto")]
    sensors: SensorChoice,
    /// Render every worker's observations on one shared device, the workers' poses batched into
    /// one submission per round (the same images).
    #[arg(long)]
    shared_sensors: bool,
    /// Run at most N episodes.
    #[arg(long)]
    limit: Option<usize>,
    /// Navmesh cache folder.
    #[arg(long)]
    cache: Option<PathBuf>,
    /// Encoder of the exploration policies: `appearance`, `efficientnet` or `conse` (installed by the set-up step; conse has a text tower), `ground-truth` (the semantic sensor says where the goal is: the GT-perception ablation) or a model.toml.
    #[arg(long, default_value = "appearance")]
    encoder: String,
    /// Query images: `catalog` (held-out models that fit the description, never the goal), `catalog-self` (the goal's own model: an upper bound), `web` (see --web-provider) or a folder DIR/<query>/*.jpg|png (`modnav retrieve --out DIR` writes it).
    #[arg(long, default_value = "catalog")]
    retrieval: String,
    /// Web search of `--retrieval web`: `google` (GOOGLE_API_KEY, GOOGLE_CSE_ID), `searxng` (with
    /// --web-url BASE) or `generic` (--web-url TEMPLATE); more keys with `--set web.KEY=VALUE`.
    #[arg(long)]
    web_provider: Option<String>,
    /// The web search's URL: SearXNG's base URL, or the template of a generic provider.
    #[arg(long)]
    web_url: Option<String>,
    /// Replay the retrieval cache only (no network); the run stops before its first episode
    /// naming the first query the cache lacks.
    #[arg(long)]
    offline: bool,
    /// What IMPRINT queries with (also `--query`): `text` (needs a text tower, e.g. --encoder
    /// conse), `image` or `both`; `frontier` with text or both scores frames against VLFM's prompt.
    #[arg(long, alias = "query")]
    query_mode: Option<String>,
    /// Navigate when the best place scores at least this (IMPRINT: 0.40).
    #[arg(long)]
    threshold: Option<f32>,
    /// Retrieved images per query.
    #[arg(long)]
    images: Option<usize>,
    /// Episode videos `OUT/episodes/<key>.gif`: `failures`, `all` or `none` (docs/simulation.md).
    #[arg(long, default_value = "none")]
    video: modnav_eval::media::VideoChoice,
    /// Write a picture per episode `OUT/episodes/<key>.png` (title, legend, scale, world frame).
    #[arg(long)]
    pictures: bool,
}

pub fn run_cmd(args: EvalArgs) -> Result<()> {
    match args.command {
        Some(EvalCommand::Merge { inputs, out }) => {
            let s = modnav_eval::report::merge(&inputs, &out)?;
            print!("{}", modnav_eval::report::markdown(&s));
            return Ok(());
        }
        Some(EvalCommand::Compare { a, b, resamples, seed, json }) => {
            if resamples == 0 {
                bail!("--resamples must be at least 1");
            }
            let boot = modnav_eval::compare::Bootstrap { resamples, seed };
            let c = modnav_eval::compare::compare(&a, &b, boot)?;
            if json {
                println!("{}", serde_json::to_string_pretty(&c)?);
            } else {
                print!("{}", modnav_eval::compare::markdown(&c));
            }
            return Ok(());
        }
        None => {}
    }
    let a = args.run;
    if a.config.is_some() || !a.sets.is_empty() || a.sweep.is_some() {
        if a.dataset.is_some() || a.scenes.is_some() || a.out.is_some() {
            bail!("with --config/--set/--sweep, give dataset, scenes and out in the file or as --set dataset=…");
        }
        let points = match &a.sweep {
            Some(spec) => modnav_eval::config::sweep(a.config.as_deref(), &a.sets, spec)?,
            None => {
                let o = modnav_eval::config::load(a.config.as_deref(), &a.sets)?;
                vec![modnav_eval::config::SweepPoint { name: String::new(), options: o }]
            }
        };
        for mut p in points {
            p.options.resume |= a.resume;
            p.options.web.offline |= a.offline;
            if p.options.dataset.as_os_str().is_empty() || p.options.out.as_os_str().is_empty() {
                bail!("the run configuration needs `dataset`, `scenes` and `out`");
            }
            if !p.name.is_empty() {
                println!("## {}", p.name);
            }
            run_one(&p.options)?;
        }
        return Ok(());
    }
    let (Some(dataset), Some(scenes), Some(out)) = (a.dataset, a.scenes, a.out) else {
        bail!("modnav eval needs --dataset, --scenes and --out (or the `merge` subcommand)");
    };
    let mut opts = RunOptions::new(dataset, scenes, out.clone());
    a.agent.apply(&mut opts);
    opts.external.timeout_s = a.agent_timeout;
    opts.external.frames = a.agent_frames;
    opts.workers = a.workers;
    opts.resume = a.resume;
    opts.seed = a.seed;
    opts.max_steps = a.max_steps;
    opts.metrics.success_distance = a.success_distance;
    opts.sensors = a.sensors;
    opts.shared_sensors = a.shared_sensors;
    opts.limit = a.limit;
    opts.encoder = EncoderChoice::from_name(&a.encoder)?;
    opts.retrieval = RetrievalChoice::from_name(&a.retrieval);
    if let Some(p) = a.web_provider {
        opts.web.provider = p;
    }
    opts.web.url = a.web_url;
    opts.web.offline = a.offline;
    if let Some(m) = a.query_mode {
        opts.explore.query_mode = match m.as_str() {
            "text" => modnav_map::QueryMode::Text,
            "image" => modnav_map::QueryMode::Image,
            "both" => modnav_map::QueryMode::Both,
            _ => bail!("--query-mode {m}: expected text, image or both"),
        };
    }
    if let Some(t) = a.threshold {
        opts.explore.threshold = Some(t);
    }
    if let Some(n) = a.images {
        opts.explore.images = n;
    }
    if let Some(c) = a.cache {
        opts.cache = c;
    }
    opts.shard = parse_shard(&a.shard)?;
    opts.fidelity = a.fidelity;
    opts.video = a.video;
    opts.episode_images = a.pictures;
    (opts.agent.width, opts.agent.image_height) = parse_resolution(&a.resolution)?;
    run_one(&opts)
}

fn run_one(opts: &RunOptions) -> Result<()> {
    let out = opts.out.clone();
    let pb = ProgressBar::new(0);
    pb.set_style(
        ProgressStyle::with_template("[{bar:30}] {pos}/{len} episodes {msg} [{elapsed} < {eta}]")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let summary = run(opts, &|p| {
        pb.set_length(p.total as u64);
        pb.set_position(p.done as u64);
        let ran = (p.done - p.errors).max(1) as f64;
        pb.set_message(format!(
            "SR {:.1}% SPL {:.3}{}",
            100.0 * p.successes as f64 / ran,
            p.spl_sum / ran,
            if p.errors > 0 { format!(" ({} errors)", p.errors) } else { String::new() }
        ));
    })?;
    pb.finish_and_clear();
    print!("{}", modnav_eval::report::markdown(&summary));
    println!("results: {}", out.join("results.jsonl").display());
    let sheet = out.join(modnav_eval::media::sheet::SHEET);
    if sheet.is_file() {
        println!("episodes: {}", sheet.display());
    }
    Ok(())
}

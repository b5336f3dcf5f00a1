//! What a run is: [`RunOptions`] (saved as `run.json` / `run.toml` beside the results) and the
//! choices it names — sensors, encoder, query-image source — with the command-line spellings of
//! each (`--resolution WxH`, `--shard i/n`, `--encoder`, `--retrieval`).

use crate::policy::PolicyKind;
use crate::EvalError;
use modnav_core::InputError;
use modnav_nav::{Fidelity, NavSettings};
use modnav_sim::{AgentConfig, MetricConfig};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Which sensors the simulator renders.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SensorChoice {
    /// Images when the policy needs them, none otherwise.
    Auto,
    /// Never render.
    None,
    /// Always render with wgpu (to time the simulator with its sensors).
    Gpu,
}

impl std::str::FromStr for SensorChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "auto" => Ok(Self::Auto),
            "none" => Ok(Self::None),
            "gpu" => Ok(Self::Gpu),
            o => Err(format!("unknown sensors `{o}` (expected auto, none or gpu)")),
        }
    }
}

/// Everything a run needs; saved as `run.json` beside the results.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunOptions {
    /// The dataset's split file (or its folder).
    pub dataset: PathBuf,
    /// Where scene ids are resolved.
    pub scenes: PathBuf,
    /// Output folder.
    pub out: PathBuf,
    /// The policy.
    pub policy: PolicyKind,
    /// Navmesh rules: `habitat` (habitat-sim's Recast/Detour rules: SR/SPL as habitat-sim
    /// reports them) or `physical` (modnav's exact rules); docs/navigation.md.
    #[serde(default)]
    pub fidelity: Fidelity,
    /// Agent and sensors.
    pub agent: AgentConfig,
    /// Measures.
    pub metrics: MetricConfig,
    /// Worker threads (each with its own simulator).
    pub workers: usize,
    /// `(i, n)`: run the episodes whose index ≡ i (mod n).
    pub shard: (usize, usize),
    /// Skip episodes already in `results.jsonl`.
    pub resume: bool,
    /// Seed of every policy's random choices (per episode: a stream named by its key).
    pub seed: u64,
    /// Step limit per episode.
    pub max_steps: u32,
    /// Rendering.
    pub sensors: SensorChoice,
    /// Render every worker's observations on one shared device, the workers' poses batched into
    /// one submission per round (`modnav_render::SensorService`; the same images).
    #[serde(default)]
    pub shared_sensors: bool,
    /// Navmesh cache folder.
    pub cache: PathBuf,
    /// Run at most this many episodes (after sharding), for quick looks.
    pub limit: Option<usize>,
    /// Exploration policy settings.
    #[serde(default)]
    pub explore: crate::explore::ExploreOptions,
    /// Encoder of the exploration policies.
    #[serde(default = "appearance")]
    pub encoder: EncoderChoice,
    /// Query image source of the exploration policies.
    #[serde(default = "catalog")]
    pub retrieval: RetrievalChoice,
    /// The web search of `retrieval = "web"`.
    #[serde(default)]
    pub web: WebOptions,
    /// How `imprint-static` covers a scene.
    #[serde(default)]
    pub coverage: crate::static_map::CoverageOptions,
    /// Write a picture per episode to `episodes/<key>.png` (every policy; docs/simulation.md).
    #[serde(default)]
    pub episode_images: bool,
    /// Which episodes get a video `episodes/<key>.gif` (`none`, `failures`, `all`).
    #[serde(default)]
    pub video: crate::media::VideoChoice,
    /// The user's own agent of `policy = "exec"` or `"onnx"` (docs/agents.md).
    #[serde(default)]
    pub external: crate::agents::ExternalAgent,
}

fn appearance() -> EncoderChoice {
    EncoderChoice::Appearance
}

fn catalog() -> RetrievalChoice {
    RetrievalChoice::Catalog
}

impl RunOptions {
    /// Options with habitat-lab ObjectNav defaults for `dataset`, `scenes` and `out`.
    pub fn new(dataset: PathBuf, scenes: PathBuf, out: PathBuf) -> Self {
        Self {
            dataset,
            scenes,
            out,
            policy: PolicyKind::Oracle,
            fidelity: Fidelity::Habitat,
            agent: AgentConfig::default(),
            metrics: MetricConfig::default(),
            workers: 1,
            shard: (0, 1),
            resume: false,
            seed: 0,
            max_steps: 500,
            sensors: SensorChoice::Auto,
            shared_sensors: false,
            cache: modnav_nav::io::default_cache_dir(),
            limit: None,
            explore: Default::default(),
            encoder: EncoderChoice::Appearance,
            retrieval: RetrievalChoice::Catalog,
            web: WebOptions::default(),
            coverage: Default::default(),
            episode_images: false,
            video: crate::media::VideoChoice::None,
            external: Default::default(),
        }
    }

    /// Checks what a run cannot start without: `shard` is `i/n` with `0 ≤ i < n`, and the agent
    /// and sensors are valid.
    pub fn validate(&self) -> Result<(), EvalError> {
        let (si, sn) = self.shard;
        if sn == 0 || si >= sn {
            return Err(InputError::new("", "--shard", "i/n with 0 ≤ i < n").found(format!("{si}/{sn}")).into());
        }
        self.agent.validate()?;
        Ok(())
    }

    /// The navmesh settings of the agent (habitat-lab rebuilds the navmesh for the agent's size).
    pub fn nav_settings(&self) -> NavSettings {
        NavSettings {
            fidelity: self.fidelity,
            agent_radius: self.agent.radius,
            agent_height: self.agent.height,
            ..NavSettings::objectnav()
        }
    }
}

/// The encoder of the exploration policies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EncoderChoice {
    /// The built-in appearance encoder.
    Appearance,
    /// An ONNX model described by this `model.toml`.
    Onnx(PathBuf),
    /// Ground-truth perception from the semantic sensor (`--encoder ground-truth`): measures
    /// exploration and navigation apart from recognition ([`crate::ground_truth`]).
    #[serde(rename = "ground-truth")]
    GroundTruth,
}

/// Where query images come from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RetrievalChoice {
    /// Renders of held-out models that fit the description, never the goal's template or mesh
    /// (the generator's `heldout/` catalogue; other templates of the category for HSSD scenes).
    Catalog,
    /// Renders of the goal object's own model: the query images show the answer, an upper bound.
    #[serde(rename = "catalog-self")]
    CatalogSelf,
    /// `DIR/<query>/*.{jpg,png}` (what `modnav retrieve --out DIR` writes).
    Dir(PathBuf),
    /// A web image search through the on-disk cache, as the run's `[web]` section describes.
    Web,
}

fn google() -> String {
    "google".into()
}
fn ten() -> f64 {
    10.0
}
fn sixty() -> f64 {
    60.0
}

/// The web image search of `retrieval = "web"` (run.toml `[web]`; `--set web.KEY=VALUE`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WebOptions {
    /// `google` (Custom Search JSON API, pages of ≤ 10), `searxng` (its JSON API at `url`) or
    /// `generic` (`url` is the template).
    #[serde(default = "google")]
    pub provider: String,
    /// The search URL template (`{query}`, `{n}`, `{start}`, `{page}`, `{key}`, `{cx}`); for
    /// `searxng`, the instance's base URL.
    pub url: Option<String>,
    /// Environment variable with the API key (`{key}`).
    pub key_env: Option<String>,
    /// Environment variable with the engine id (`{cx}`).
    pub engine_env: Option<String>,
    /// JSON pointer to the results array.
    pub results: Option<String>,
    /// JSON pointer, inside one result, to its image URL.
    pub link: Option<String>,
    /// Cache folder (default `$MODNAV_CACHE/retrieval`, else `~/.cache/modnav/retrieval`).
    pub cache: Option<PathBuf>,
    /// Replay the cache only: no network; the run stops before its first episode naming the
    /// first query the cache lacks.
    pub offline: bool,
    /// Per-request timeout, seconds.
    #[serde(default = "ten")]
    pub timeout_s: f64,
    /// Overall time per query (search pages and downloads), seconds.
    #[serde(default = "sixty")]
    pub deadline_s: f64,
}

impl Default for WebOptions {
    fn default() -> Self {
        Self {
            provider: google(),
            url: None,
            key_env: None,
            engine_env: None,
            results: None,
            link: None,
            cache: None,
            offline: false,
            timeout_s: ten(),
            deadline_s: sixty(),
        }
    }
}

impl WebOptions {
    /// The search client's settings; errors name the `web.*` key.
    pub fn config(&self) -> Result<modnav_retrieve::web::WebConfig, EvalError> {
        use modnav_retrieve::web::WebConfig;
        let url = |what: &str| {
            self.url
                .clone()
                .ok_or_else(|| EvalError::from(InputError::new("run config", "web.url", what).found("nothing")))
        };
        let mut c = match self.provider.as_str() {
            "google" => {
                let mut c = WebConfig::google();
                if let Some(u) = &self.url {
                    c.url_template = u.clone();
                }
                c
            }
            "searxng" => WebConfig::searxng(&url("the SearXNG instance's base URL, e.g. http://127.0.0.1:8888")?),
            "generic" => WebConfig::generic(&url("the search URL template with {query} (and {n}, {page} or {start})")?),
            p => {
                return Err(InputError::new("run config", "web.provider", "google, searxng or generic").found(p).into())
            }
        };
        if let Some(k) = &self.key_env {
            c.key_env = Some(k.clone());
        }
        if let Some(k) = &self.engine_env {
            c.engine_env = Some(k.clone());
        }
        if let Some(p) = &self.results {
            c.results = p.clone();
        }
        if let Some(p) = &self.link {
            c.link = p.clone();
        }
        if !(self.timeout_s > 0.0 && self.deadline_s > 0.0) {
            return Err(InputError::new("run config", "web.timeout_s / web.deadline_s", "positive seconds")
                .found(format!("{} / {}", self.timeout_s, self.deadline_s))
                .into());
        }
        c.timeout = std::time::Duration::from_secs_f64(self.timeout_s);
        c.deadline = std::time::Duration::from_secs_f64(self.deadline_s);
        c.offline = self.offline;
        Ok(c)
    }

    /// The cache folder.
    pub fn cache_root(&self) -> PathBuf {
        self.cache.clone().unwrap_or_else(modnav_retrieve::cache::Cache::default_root)
    }
}

impl EncoderChoice {
    /// `appearance` (built in), `efficientnet` (the image model the set-up step installs under
    /// `.tools/models/efficientnet-lite0/`), `conse` (the ConSE text–image surrogate it installs
    /// under `.tools/models/conse/`), `ground-truth` (perception from the semantic sensor, the "GT
    /// semantics" ablation) or the path of a `model.toml`.
    pub fn from_name(name: &str) -> Result<Self, EvalError> {
        let installed = |dir: &str, what: &str| {
            let m = modnav_core::fs::tools_dir().map(|t| t.join("models").join(dir).join("model.toml"));
            match m {
                Some(m) if m.is_file() => Ok(EncoderChoice::Onnx(m)),
                _ => Err(InputError::new(
                    "--encoder",
                    name,
                    format!("{what} installed by the README's set-up command (scripts/setup-deps.sh) under .tools/models/{dir}/, or MODNAV_TOOLS naming the .tools folder"),
                )
                .found("no such model")
                .into()),
            }
        };
        match name {
            "appearance" => Ok(EncoderChoice::Appearance),
            crate::ground_truth::NAME => Ok(EncoderChoice::GroundTruth),
            "efficientnet" => installed("efficientnet-lite0", "the EfficientNet-Lite0 model"),
            "conse" => installed("conse", "the ConSE surrogate (EfficientNet-Lite0 × all-MiniLM-L6-v2)"),
            path => Ok(EncoderChoice::Onnx(PathBuf::from(path))),
        }
    }

    /// Loads the encoder.
    pub fn open(&self) -> Result<std::sync::Arc<dyn modnav_embed::Encoder>, EvalError> {
        Ok(match self {
            EncoderChoice::Appearance => std::sync::Arc::new(modnav_embed::AppearanceEncoder),
            EncoderChoice::Onnx(p) => std::sync::Arc::new(modnav_embed::OnnxEncoder::open(p)?),
            EncoderChoice::GroundTruth => std::sync::Arc::new(crate::ground_truth::GroundTruthEncoder),
        })
    }

    /// Whether the encoder has a text tower (without loading its models).
    pub fn supports_text(&self) -> bool {
        match self {
            EncoderChoice::Appearance => false,
            EncoderChoice::GroundTruth => true,
            EncoderChoice::Onnx(p) => {
                modnav_embed::manifest::Manifest::read(p).map(|m| m.text.is_some()).unwrap_or(false)
            }
        }
    }
}

impl RetrievalChoice {
    /// `catalog`, `catalog-self`, `web` or a folder `DIR/<query>/*.{jpg,png}`.
    pub fn from_name(name: &str) -> Self {
        match name {
            "catalog" => RetrievalChoice::Catalog,
            "catalog-self" => RetrievalChoice::CatalogSelf,
            "web" => RetrievalChoice::Web,
            dir => RetrievalChoice::Dir(PathBuf::from(dir)),
        }
    }

    /// How tables name the query images: `catalog-self` carries its upper-bound label.
    pub fn label(&self) -> String {
        match self {
            RetrievalChoice::Catalog => "held-out catalogue renders".into(),
            RetrievalChoice::CatalogSelf => "catalog-self: renders of the goal itself (upper bound)".into(),
            RetrievalChoice::Dir(d) => format!("images from {}", d.display()),
            RetrievalChoice::Web => "a web image search".into(),
        }
    }
}

/// `WxH` (e.g. `640x480`), as `--resolution` takes it.
pub fn parse_resolution(s: &str) -> Result<(u32, u32), EvalError> {
    s.split_once('x')
        .and_then(|(w, h)| Some((w.trim().parse().ok()?, h.trim().parse().ok()?)))
        .filter(|&(w, h): &(u32, u32)| w > 0 && h > 0)
        .ok_or_else(|| InputError::new("--resolution", "", "WxH with positive integers, e.g. 640x480").found(s).into())
}

/// `i/n` with `0 ≤ i < n`, as `--shard` takes it, or `auto`: the Slurm array task this process is
/// (`SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN` of `SLURM_ARRAY_TASK_COUNT`; docs/cluster.md).
pub fn parse_shard(s: &str) -> Result<(usize, usize), EvalError> {
    parse_shard_with(s, &|k| std::env::var(k).ok())
}

/// [`parse_shard`] reading the Slurm variables through `env`.
pub fn parse_shard_with(s: &str, env: &dyn Fn(&str) -> Option<String>) -> Result<(usize, usize), EvalError> {
    if s.trim() == "auto" {
        let var = |k: &str| -> Result<usize, EvalError> {
            let v = env(k).ok_or_else(|| {
                InputError::new("--shard", k, "set by Slurm for an array job (sbatch --array); outside one give i/n")
                    .found("auto")
            })?;
            v.trim().parse().map_err(|_| InputError::new("--shard", k, "a whole number").found(&v).into())
        };
        let (id, count) = (var("SLURM_ARRAY_TASK_ID")?, var("SLURM_ARRAY_TASK_COUNT")?);
        let min = if env("SLURM_ARRAY_TASK_MIN").is_some() { var("SLURM_ARRAY_TASK_MIN")? } else { 0 };
        let i = id.checked_sub(min).filter(|&i| i < count).ok_or_else(|| {
            InputError::new(
                "--shard",
                "SLURM_ARRAY_TASK_ID",
                "a contiguous array: SLURM_ARRAY_TASK_MIN ≤ id < MIN + SLURM_ARRAY_TASK_COUNT",
            )
            .found(format!("id {id}, min {min}, count {count}"))
        })?;
        return Ok((i, count));
    }
    s.split_once('/')
        .and_then(|(i, n)| Some((i.trim().parse().ok()?, n.trim().parse().ok()?)))
        .filter(|&(i, n): &(usize, usize)| i < n)
        .ok_or_else(|| InputError::new("--shard", "", "i/n with 0 ≤ i < n, e.g. 0/4").found(s).into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flag_spellings_parse_and_bad_ones_name_the_flag() {
        assert_eq!(parse_resolution("160x120").unwrap(), (160, 120));
        assert_eq!(parse_shard("1/4").unwrap(), (1, 4));
        for (bad, flag) in [("160", "--resolution"), ("0x5", "--resolution")] {
            let e = parse_resolution(bad).unwrap_err().to_string();
            assert!(e.contains(flag) && e.contains(bad), "{e}");
        }
        for bad in ["4/4", "a/2", "3"] {
            assert!(parse_shard(bad).unwrap_err().to_string().contains("--shard"), "{bad}");
        }
        // `auto` under a Slurm array `--array=1-4` (task 3 is shard 2 of 4), and outside one.
        let slurm = |k: &str| match k {
            "SLURM_ARRAY_TASK_ID" => Some("3".to_string()),
            "SLURM_ARRAY_TASK_COUNT" => Some("4".to_string()),
            "SLURM_ARRAY_TASK_MIN" => Some("1".to_string()),
            _ => None,
        };
        assert_eq!(parse_shard_with("auto", &slurm).unwrap(), (2, 4));
        let no_min = |k: &str| if k == "SLURM_ARRAY_TASK_MIN" { None } else { slurm(k) };
        assert_eq!(parse_shard_with("auto", &no_min).unwrap(), (3, 4));
        let e = parse_shard_with("auto", &|_| None).unwrap_err().to_string();
        assert!(e.contains("--shard") && e.contains("SLURM_ARRAY_TASK_ID"), "{e}");
        let gap = |k: &str| if k == "SLURM_ARRAY_TASK_ID" { Some("9".to_string()) } else { slurm(k) };
        assert!(parse_shard_with("auto", &gap).unwrap_err().to_string().contains("contiguous"));
        assert_eq!(RetrievalChoice::from_name("catalog"), RetrievalChoice::Catalog);
        assert_eq!(RetrievalChoice::from_name("catalog-self"), RetrievalChoice::CatalogSelf);
        assert_eq!(EncoderChoice::from_name("m/model.toml").unwrap(), EncoderChoice::Onnx("m/model.toml".into()));
    }
}

/// `--agent` as the command line spells it: a built-in policy's name, `exec:CMD` (a program
/// speaking the agent protocol) or `onnx:FILE` (an ONNX policy's manifest or model).
#[derive(Debug, Clone, PartialEq)]
pub struct AgentArg {
    /// The policy.
    pub kind: PolicyKind,
    /// `exec`'s command or `onnx`'s file (empty for built-in policies).
    pub target: String,
}

impl std::str::FromStr for AgentArg {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        for (prefix, kind) in [("exec:", PolicyKind::Exec), ("onnx:", PolicyKind::Onnx)] {
            if let Some(t) = s.strip_prefix(prefix) {
                if t.trim().is_empty() {
                    return Err(format!(
                        "`{s}`: give the {} after `{prefix}`",
                        if kind == PolicyKind::Exec { "command" } else { "policy file" }
                    ));
                }
                return Ok(AgentArg { kind, target: t.to_string() });
            }
        }
        Ok(AgentArg { kind: s.parse()?, target: String::new() })
    }
}

impl AgentArg {
    /// Sets the run's policy (and, for `exec`/`onnx`, its command or file).
    pub fn apply(&self, opts: &mut RunOptions) {
        opts.policy = self.kind;
        match self.kind {
            PolicyKind::Exec => opts.external.command = self.target.clone(),
            PolicyKind::Onnx => opts.external.onnx = self.target.clone().into(),
            _ => {}
        }
    }
}

//! `--agent onnx:FILE`: a policy network run natively by ONNX Runtime, one forward pass per step,
//! described by a small manifest (`policy.toml`; docs/agents.md):
//!
//! ```toml
//! model = "policy.onnx"          # relative to the manifest
//! output = "logits"              # [1, A]: one score per action
//! actions = ["stop", "move_forward", "turn_left", "turn_right"]  # logit index → action
//! choice = "argmax"              # or "sample" (softmax, seeded per episode)
//! [inputs]                       # observation → the model's input name (leave out what it lacks)
//! rgb = "rgb"                    # [1, H, W, 3] uint8
//! depth = "depth"                # [1, H, W, 1] float32 (habitat-lab's normalised depth)
//! gps = "gps"                    # [1, 2] float32
//! compass = "compass"            # [1, 1] float32
//! objectgoal = "objectgoal"      # [1, 1] int64
//! prev_action = "prev_actions"   # [1, 1] int64: index into `actions` of the last action (0 first)
//! not_done = "masks"             # [1, 1] float32: 0 at an episode's first step, 1 after
//! [[state]]                      # recurrent state: zeros at reset, `output` fed back as `input`
//! input = "h_in"
//! output = "h_out"
//! shape = [1, 1, 512]
//! ```

use super::{ExternalAgent, HabitatObservations};
use modnav_core::{InputError, Rng};
use modnav_embed::onnx::{Feed, Graph};
use modnav_sim::{Action, EpisodeSpec, Observation, Simulator};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// How the action is chosen from the scores.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Choice {
    /// The highest score (deterministic).
    #[default]
    Argmax,
    /// A draw from the softmax of the scores, seeded per episode.
    Sample,
}

/// Which observation feeds which model input (names of the model's inputs).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Inputs {
    /// `[1, H, W, 3]` uint8.
    pub rgb: Option<String>,
    /// `[1, H, W, 1]` float32.
    pub depth: Option<String>,
    /// `[1, 2]` float32.
    pub gps: Option<String>,
    /// `[1, 1]` float32.
    pub compass: Option<String>,
    /// `[1, 1]` int64.
    pub objectgoal: Option<String>,
    /// `[1, 1]` int64.
    pub prev_action: Option<String>,
    /// `[1, 1]` float32.
    pub not_done: Option<String>,
}

/// One recurrent state tensor.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct State {
    /// The input it is fed to.
    pub input: String,
    /// The output it is read back from.
    pub output: String,
    /// Its shape (float32, zeros at reset).
    pub shape: Vec<i64>,
}

/// A policy manifest (`policy.toml`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolicyManifest {
    /// The ONNX file, relative to the manifest.
    pub model: PathBuf,
    /// The scores' output name.
    #[serde(default = "logits")]
    pub output: String,
    /// Action of each score, by habitat-lab name.
    #[serde(default = "habitat_actions")]
    pub actions: Vec<String>,
    /// Argmax or sample.
    #[serde(default)]
    pub choice: Choice,
    /// Observation inputs.
    #[serde(default)]
    pub inputs: Inputs,
    /// Recurrent state.
    #[serde(default)]
    pub state: Vec<State>,
    /// The manifest's folder (set on load).
    #[serde(skip)]
    pub dir: PathBuf,
}

fn logits() -> String {
    "logits".into()
}

fn habitat_actions() -> Vec<String> {
    ["stop", "move_forward", "turn_left", "turn_right"].map(String::from).to_vec()
}

impl PolicyManifest {
    /// Reads `path` (a `.toml` manifest, or an `.onnx` file with its manifest beside it under the
    /// same stem); errors name the file and field.
    pub fn load(path: &Path) -> Result<(Self, Vec<Action>), InputError> {
        let path =
            if path.extension().is_some_and(|e| e == "onnx") { path.with_extension("toml") } else { path.into() };
        let text = std::fs::read_to_string(&path)
            .map_err(|e| InputError::new(&path, "", "a policy manifest (docs/agents.md)").found(e))?;
        let mut m: PolicyManifest = toml::from_str(&text)
            .map_err(|e| InputError::new(&path, "", "a policy manifest (docs/agents.md)").found(e))?;
        m.dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let mut actions = Vec::new();
        for (i, a) in m.actions.iter().enumerate() {
            actions.push(Action::from_name(a).ok_or_else(|| {
                InputError::new(
                    &path,
                    format!("actions[{i}]"),
                    "a habitat-lab action name (stop, move_forward, turn_left, turn_right, look_up, look_down)",
                )
                .found(a)
            })?);
        }
        if actions.is_empty() {
            return Err(InputError::new(&path, "actions", "at least one action"));
        }
        for (i, s) in m.state.iter().enumerate() {
            if s.shape.iter().any(|d| *d <= 0) {
                return Err(InputError::new(&path, format!("state[{i}].shape"), "positive dimensions")
                    .found(format!("{:?}", s.shape)));
            }
        }
        Ok((m, actions))
    }
}

/// The ONNX policy of a worker.
pub struct OnnxPolicy {
    manifest: PolicyManifest,
    actions: Vec<Action>,
    graph: Graph,
    ext: ExternalAgent,
    state: Vec<Vec<f32>>,
    prev: i64,
    first: bool,
    objectgoal: i64,
    rng: Rng,
}

impl OnnxPolicy {
    /// Loads the manifest and the model (errors name the file).
    pub fn open(ext: &ExternalAgent) -> Result<Self, crate::EvalError> {
        let (manifest, actions) = PolicyManifest::load(&ext.onnx)?;
        let graph = Graph::open(&manifest.dir.join(&manifest.model))?;
        Ok(Self {
            state: manifest.state.iter().map(|s| vec![0.0; s.shape.iter().product::<i64>() as usize]).collect(),
            manifest,
            actions,
            graph,
            ext: ext.clone(),
            prev: 0,
            first: true,
            objectgoal: -1,
            rng: Rng::new(0),
        })
    }

    fn forward(&mut self, o: &HabitatObservations<'_>) -> Result<Vec<f32>, String> {
        let m = &self.manifest;
        let i = &m.inputs;
        let mut feed: Vec<(String, Feed)> = Vec::new();
        let mut put = |name: &Option<String>, f: Feed| {
            if let Some(n) = name {
                feed.push((n.clone(), f));
            }
        };
        if let Some(rgb) = o.rgb {
            let flat: Vec<u8> = rgb.data.iter().flatten().copied().collect();
            put(&i.rgb, Feed::U8(vec![1, rgb.height as i64, rgb.width as i64, 3], flat));
        }
        if let Some(d) = &o.depth {
            put(&i.depth, Feed::F32(vec![1, d.height as i64, d.width as i64, 1], d.data.clone()));
        }
        put(&i.gps, Feed::F32(vec![1, 2], o.gps.to_vec()));
        put(&i.compass, Feed::F32(vec![1, 1], vec![o.compass]));
        put(&i.not_done, Feed::F32(vec![1, 1], vec![if self.first { 0.0 } else { 1.0 }]));
        put(&i.objectgoal, Feed::I64(vec![1, 1], vec![o.objectgoal]));
        put(&i.prev_action, Feed::I64(vec![1, 1], vec![self.prev]));
        for (s, v) in m.state.iter().zip(&self.state) {
            feed.push((s.input.clone(), Feed::F32(s.shape.clone(), v.clone())));
        }
        let names: Vec<&str> =
            std::iter::once(m.output.as_str()).chain(m.state.iter().map(|s| s.output.as_str())).collect();
        let mut out = self.graph.run(feed, &names).map_err(|e| e.to_string())?.into_iter();
        let scores = out.next().unwrap_or_default();
        for ((s, old), v) in m.state.iter().zip(self.state.iter_mut()).zip(out) {
            if v.len() != old.len() {
                return Err(format!(
                    "state output `{}` has {} values, the manifest's shape {:?} has {}",
                    s.output,
                    v.len(),
                    s.shape,
                    old.len()
                ));
            }
            *old = v;
        }
        if scores.len() != self.actions.len() {
            return Err(format!(
                "output `{}` has {} scores for {} actions",
                m.output,
                scores.len(),
                self.actions.len()
            ));
        }
        Ok(scores)
    }

    fn choose(&mut self, scores: &[f32]) -> usize {
        let best = (0..scores.len()).fold(0, |b, k| if scores[k] > scores[b] { k } else { b });
        match self.manifest.choice {
            Choice::Argmax => best,
            Choice::Sample => {
                let w: Vec<f64> = scores.iter().map(|s| ((s - scores[best]) as f64).exp()).collect();
                let mut u = self.rng.f32() as f64 * w.iter().sum::<f64>();
                for (k, wk) in w.iter().enumerate() {
                    if u < *wk {
                        return k;
                    }
                    u -= wk;
                }
                best
            }
        }
    }
}

impl crate::Policy for OnnxPolicy {
    fn name(&self) -> &str {
        "onnx"
    }
    fn needs_images(&self) -> bool {
        self.manifest.inputs.rgb.is_some() || self.manifest.inputs.depth.is_some()
    }
    fn reset(&mut self, spec: &EpisodeSpec, _sim: &Simulator, rng: Rng) {
        self.state.iter_mut().for_each(|s| s.fill(0.0));
        self.prev = 0;
        self.first = true;
        self.objectgoal = super::objectgoal_id(spec);
        self.rng = rng;
    }
    fn act(&mut self, obs: &Observation, sim: &Simulator) -> Action {
        self.try_act(obs, sim).unwrap_or(Action::Stop)
    }
    fn try_act(&mut self, obs: &Observation, sim: &Simulator) -> Result<Action, String> {
        let o = HabitatObservations::new(obs, &sim.config, &self.ext, self.objectgoal);
        let scores = self.forward(&o).map_err(|e| format!("{}: {e}", self.manifest.model.display()))?;
        let k = self.choose(&scores);
        self.prev = k as i64;
        self.first = false;
        Ok(self.actions[k])
    }
}

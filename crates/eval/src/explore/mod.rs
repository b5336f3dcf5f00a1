//! Map-based exploration policies: `frontier` (VLFM-style value map), `random` (random frontier
//! choice, the baseline) and `imprint` (the IMPRINT similarity grid).
//!
//! Every step the policy updates its own maps from the observation (the obstacle/frontier map from
//! depth; the value map with the frame's image–query similarity; the IMPRINT grid with the frame's
//! embedding), after an initial look-around of 12 left turns. It then picks a target in the
//! episodic map frame and moves with the greedy geodesic follower planning on its **own** navigable
//! map (unknown counts as free, as VLFM's), re-planned every few steps on a window around what it
//! has seen:
//!
//! * explore: the frontier waypoint with the best score (value map at the waypoint; IMPRINT: mean
//!   score of the 3 embedded cells nearest to it; random: a seeded random frontier, kept until it is
//!   reached or gone);
//! * navigate: when the best place's score is at least the threshold, or after `force_after`
//!   steps, or when no frontier is left: go to the best place and STOP within `stop_radius` (1 m)
//!   of it; a better place re-targets. The threshold is `threshold` when set, else the encoder's
//!   calibrated [`Encoder::navigate_threshold`], else IMPRINT's 0.40 (BLIP-2's value).
//!
//! `random` is IMPRINT with its frontier scoring replaced by a seeded random choice (same grid,
//! same switching and stopping): the ablation that shows what the similarity-guided exploration
//! adds.
//!
//! The query is the category's retrieved images embedded with the run's encoder (`image` mode), as
//! IMPRINT's image queries; text and both modes need an encoder with a text tower.

use crate::policy::{MapView, Policy, PolicyTiming, Similarity};
use crate::EvalError;
use glam::{Affine2, Vec2, Vec3};
use modnav_core::{MapPose, Pose, Rgb8, Rng};
use modnav_embed::Encoder;
use modnav_map::embedding::{EmbeddingGridConfig, EmbeddingGridMap};
use modnav_map::geometry::{CameraPose, FrameGeometry, SensorSpec};
use modnav_map::interface::{FrontierSource, GoalScorer, Mapper, Payload, Queryable};
use modnav_map::obstacle::{ObstacleMap, ObstacleMapConfig};
use modnav_map::query::{score, Query, QueryMode, Reduction};
use modnav_map::value::{ValueMap, ValueMapConfig};
use modnav_sim::{Action, EpisodeSpec, GreedyFollower, GridSpace, Observation, Simulator};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::sync::Arc;
use std::time::Instant;

/// Which exploration policy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ExploreKind {
    /// VLFM-style: frontiers scored by the value map.
    Frontier,
    /// Random frontier choice (baseline).
    Random,
    /// IMPRINT's similarity grid.
    Imprint,
}

/// Settings of the exploration policies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExploreOptions {
    /// Navigate when the best place scores at least this (default: the encoder's calibrated value,
    /// else IMPRINT's 0.40).
    pub threshold: Option<f32>,
    /// STOP within this distance of the target place, metres (the thesis: 1.0, inclusive).
    pub stop_radius: f32,
    /// Force navigation to the best place after this many steps.
    pub force_after: u32,
    /// Initial left turns.
    pub look_around: u32,
    /// Re-plan every this many steps.
    pub replan_every: u32,
    /// Retrieved images per query.
    pub images: usize,
    /// Query vectors used.
    pub query_mode: QueryMode,
    /// Reduction of the similarities.
    pub reduction: Reduction,
    /// IMPRINT cell size, metres.
    pub cell_m: f32,
    /// Side of the square maps centred on the start, metres (VLFM: 50).
    pub map_size_m: f32,
    /// How IMPRINT scores a frontier: `{ mean_of_nearest = 3 }` (the thesis code) or `"own_cell"`
    /// (the thesis text).
    pub place_score: modnav_map::PlaceScore,
    /// `frontier`'s text prompt in the text and both modes (`{}` = the target): VLFM's.
    pub vlfm_prompt: String,
    /// Back-project every this-many-th depth pixel and row into the maps (default: the widest
    /// step that still hits every 5 cm obstacle cell in range, [`SensorSpec::pixel_stride`]: 1 at
    /// 160×120, 3 at 640×480); 1 projects every pixel.
    pub pixel_stride: Option<u32>,
}

impl Default for ExploreOptions {
    fn default() -> Self {
        Self {
            threshold: None,
            stop_radius: 1.0,
            force_after: 400,
            look_around: 12,
            replan_every: 6,
            images: 15,
            query_mode: QueryMode::Image,
            reduction: Reduction::Mean,
            cell_m: 1.0,
            map_size_m: 50.0,
            place_score: modnav_map::PlaceScore::MeanOfNearest(3),
            vlfm_prompt: VLFM_PROMPT.into(),
            pixel_stride: None,
        }
    }
}

/// VLFM's text prompt (its value map scores frames against it); `{}` is the target.
pub const VLFM_PROMPT: &str = "Seems like there is a {} ahead.";

/// `template` (e.g. [`VLFM_PROMPT`]) for a target: `{}` replaced by the long-tail description
/// without its `Category: ` prefix.
pub fn vlfm_prompt(template: &str, category: &str) -> String {
    let target = category.split_once(": ").map_or(category, |(_, d)| d).trim();
    template.replace("{}", target)
}

/// The key of a query mode in `navigate_threshold` tables: `image`, `text`, `both`.
pub fn mode_key(m: QueryMode) -> &'static str {
    match m {
        QueryMode::Text => "text",
        QueryMode::Image => "image",
        QueryMode::Both => "both",
    }
}

/// IMPRINT's navigate threshold (for BLIP-2's unprojected features; mapping-methods.md §5.4).
pub const IMPRINT_THRESHOLD: f32 = 0.40;

/// Images for a category in a scene (the run's retrieval source).
pub type Retriever = Arc<dyn Fn(&Simulator, &str, usize) -> Result<Vec<Rgb8>, EvalError> + Send + Sync>;

/// Colours of the agent's own map in pictures and videos.
const OBSTACLE: [u8; 3] = [20, 20, 20];
const NOT_NAVIGABLE: [u8; 3] = [120, 120, 120];
const EXPLORED: [u8; 3] = [175, 210, 245];

/// An exploration policy.
pub struct ExplorePolicy {
    kind: ExploreKind,
    opts: ExploreOptions,
    encoder: Arc<dyn Encoder>,
    retrieve: Retriever,
    start: Pose,
    obstacle: Option<ObstacleMap>,
    value: Option<ValueMap>,
    grid: Option<EmbeddingGridMap>,
    query: Option<Query>,
    query_cache: HashMap<(String, String), Query>,
    rng: Rng,
    steps: u32,
    target: Option<(f32, f32)>,
    navigating: bool,
    follower: GreedyFollower,
    plan: Option<(GridSpace, u32)>,
    trail: Vec<(f32, f32)>,
    /// The frontier waypoints of the last decision (map frame), for pictures.
    frontiers: Vec<(f32, f32)>,
    /// The obstacle map's frontiers and the map revision they were extracted at.
    frontier_cache: Option<(u64, std::sync::Arc<Vec<modnav_map::interface::Frontier>>)>,
    /// Time per part in the current episode.
    pub timing: PolicyTiming,
    /// Why the last episode could not set up its query, if it could not.
    pub setup_error: Option<EvalError>,
}

impl ExplorePolicy {
    /// A policy of `kind` with `encoder` and `retrieve`.
    pub fn new(kind: ExploreKind, opts: ExploreOptions, encoder: Arc<dyn Encoder>, retrieve: Retriever) -> Self {
        Self {
            kind,
            opts,
            encoder,
            retrieve,
            start: Pose::IDENTITY,
            obstacle: None,
            value: None,
            grid: None,
            query: None,
            query_cache: HashMap::new(),
            rng: Rng::new(0),
            steps: 0,
            target: None,
            navigating: false,
            follower: GreedyFollower::new(0.3, 0.25, 30.0),
            plan: None,
            trail: Vec::new(),
            frontiers: Vec::new(),
            frontier_cache: None,
            timing: PolicyTiming::default(),
            setup_error: None,
        }
    }

    /// The IMPRINT grid of the current episode.
    pub fn grid(&self) -> Option<&EmbeddingGridMap> {
        self.grid.as_ref()
    }

    /// The obstacle map of the current episode.
    pub fn obstacle_map(&self) -> Option<&ObstacleMap> {
        self.obstacle.as_ref()
    }

    /// The current target in the map frame and whether it is a goal (not a frontier).
    pub fn target(&self) -> Option<((f32, f32), bool)> {
        self.target.map(|t| (t, self.navigating))
    }

    /// The episode's start pose (the map frame's anchor).
    pub fn start(&self) -> Pose {
        self.start
    }

    /// The goal map's similarity to the query in the world frame: IMPRINT's grid (and random's)
    /// per cell, the value map's values where it has confidence.
    fn similarity_view(&self) -> Option<Similarity<'_>> {
        let to_map = MapPose::points_from_world(&self.start);
        let q = self.query.as_ref()?;
        if let Some(g) = &self.grid {
            return Similarity::of_cells(g.scores(), g.config().cells, to_map, q.mode);
        }
        let v = self.value.as_ref()?;
        let (values, conf) = (v.values(), v.confidences());
        let range = values
            .data
            .iter()
            .zip(&conf.data)
            .filter(|(_, c)| **c > 0.0)
            .fold((f32::MAX, f32::MIN), |(a, b), (s, _)| (a.min(*s), b.max(*s)));
        let score = move |p: Vec3| {
            let m = to_map(p);
            let c = values.spec.cell_of(m.x, m.y)?;
            (conf.get(c)? > 0.0).then(|| values.get(c)).flatten()
        };
        (range.0 <= range.1).then(|| Similarity { score: Box::new(score), range, query: q.mode.label().to_string() })
    }

    fn map_xy(&self, world: Vec3) -> (f32, f32) {
        let p = MapPose::point_from_world(world, &self.start);
        (p.x, p.y)
    }

    /// The best place to go and its score.
    fn best_place(&self) -> Option<((f32, f32), f32)> {
        match self.kind {
            ExploreKind::Imprint | ExploreKind::Random => self.grid.as_ref()?.top_k(1).first().map(|t| (t.1, t.2)),
            ExploreKind::Frontier => self.value.as_ref()?.top_k(1).first().map(|t| (t.1, t.2)),
        }
    }

    fn frontier_scores(&self, fs: &[modnav_map::interface::Frontier]) -> Vec<f32> {
        let xy: Vec<(f32, f32)> = fs.iter().map(|f| f.xy).collect();
        match self.kind {
            ExploreKind::Imprint => match &self.grid {
                Some(g) => g.score_places(&xy).into_iter().map(|v| v.unwrap_or(0.0)).collect(),
                None => vec![0.0; xy.len()],
            },
            ExploreKind::Frontier => xy
                .iter()
                .map(|p| self.value.as_ref().and_then(|v| v.score_near(p.0, p.1, 0.5)).unwrap_or(0.0))
                .collect(),
            ExploreKind::Random => vec![0.0; xy.len()],
        }
    }

    /// A GridSpace over a window of the obstacle map's navigable layer, planning to `goal`.
    fn plan_to(&self, agent: (f32, f32), goal: (f32, f32)) -> Option<GridSpace> {
        let om = self.obstacle.as_ref()?;
        let nav = om.navigable();
        let spec = nav.spec;
        let (ca, cg) = (spec.cell_of(agent.0, agent.1)?, spec.cell_of(goal.0, goal.1)?);
        // Window: every cell the map changed, agent and goal, plus a 1 m margin.
        let (mut lo, mut hi) = ((ca.ix.min(cg.ix), ca.iy.min(cg.iy)), (ca.ix.max(cg.ix), ca.iy.max(cg.iy)));
        if let Some((a, b)) = om.extent() {
            lo = (lo.0.min(a.ix), lo.1.min(a.iy));
            hi = (hi.0.max(b.ix), hi.1.max(b.iy));
        }
        let m = (1.0 / spec.cell_m).ceil() as i32;
        let (x0, y0) = ((lo.0 - m).max(0), (lo.1 - m).max(0));
        let (x1, y1) = ((hi.0 + m).min(spec.width as i32 - 1), (hi.1 + m).min(spec.height as i32 - 1));
        let (w, h) = ((x1 - x0 + 1) as usize, (y1 - y0 + 1) as usize);
        let mut free = vec![false; w * h];
        for r in 0..h {
            for c in 0..w {
                let cell = modnav_map::grid::Cell { ix: x0 + c as i32, iy: y0 + r as i32 };
                free[r * w + c] = nav.get(cell).unwrap_or(false);
            }
        }
        // The agent's own cell is always free (it stands there).
        let (ac, ar) = ((ca.ix - x0) as usize, (ca.iy - y0) as usize);
        free[ar * w + ac] = true;
        // World (x, z) → window (column, row): affine, found from three points.
        let f = |p: Vec3| {
            let (x, y) = self.map_xy(p);
            Vec2::new(
                x / spec.cell_m + spec.origin_x as f32 - x0 as f32,
                y / spec.cell_m + spec.origin_y as f32 - y0 as f32,
            )
        };
        let o = f(self.start.position);
        let ex = f(self.start.position + Vec3::X) - o;
        let ez = f(self.start.position + Vec3::Z) - o;
        let world_to_grid = Affine2::from_mat2_translation(
            glam::Mat2::from_cols(ex, ez),
            o - ex * self.start.position.x - ez * self.start.position.z,
        );
        let gw = MapPose::point_to_world(Vec3::new(goal.0, goal.1, 0.0), &self.start);
        Some(GridSpace::new(free, w, h, spec.cell_m, world_to_grid, &[gw]))
    }

    fn setup_query(&mut self, spec: &EpisodeSpec, sim: &Simulator) -> Result<Query, EvalError> {
        let key = (sim.scene.source.display().to_string(), spec.category.clone());
        if let Some(q) = self.query_cache.get(&key) {
            return Ok(q.clone());
        }
        let q = if self.kind == ExploreKind::Frontier && self.opts.query_mode != QueryMode::Image {
            // VLFM's value map: each frame's similarity to a text prompt about the target.
            let prompt = vlfm_prompt(&self.opts.vlfm_prompt, &spec.category);
            let text = self.encoder.embed_text(&[prompt.as_str()])?.remove(0);
            Query { text: Some(text), images: Vec::new(), mode: QueryMode::Text, reduction: Reduction::Mean }
        } else {
            build_query(self.encoder.as_ref(), &self.retrieve, &self.opts, spec, sim)?
        };
        self.query_cache.insert(key, q.clone());
        Ok(q)
    }
}

/// The query of an episode: its category's text and/or retrieved images embedded with `encoder`,
/// as `opts.query_mode` and `opts.reduction` need.
pub fn build_query(
    encoder: &dyn Encoder,
    retrieve: &Retriever,
    opts: &ExploreOptions,
    spec: &EpisodeSpec,
    sim: &Simulator,
) -> Result<Query, EvalError> {
    let needs_text =
        matches!(opts.query_mode, QueryMode::Text | QueryMode::Both) || opts.reduction == Reduction::Hybrid;
    let text = if needs_text { Some(encoder.embed_text(&[spec.category.as_str()])?.remove(0)) } else { None };
    let images = if matches!(opts.query_mode, QueryMode::Image | QueryMode::Both) || opts.reduction == Reduction::Hybrid
    {
        let imgs = retrieve(sim, &spec.category, opts.images)?;
        if imgs.is_empty() {
            return Err(EvalError::NoQueryImages(spec.category.clone()));
        }
        encoder.embed_images(&imgs)?
    } else {
        Vec::new()
    };
    Ok(Query { text, images, mode: opts.query_mode, reduction: opts.reduction })
}

impl Policy for ExplorePolicy {
    fn name(&self) -> &str {
        match self.kind {
            ExploreKind::Frontier => crate::PolicyKind::Frontier.name(),
            ExploreKind::Random => crate::PolicyKind::Random.name(),
            ExploreKind::Imprint => crate::PolicyKind::Imprint.name(),
        }
    }

    fn needs_images(&self) -> bool {
        true
    }

    fn setup_error(&self) -> Option<&EvalError> {
        self.setup_error.as_ref()
    }

    fn timing(&self) -> PolicyTiming {
        self.timing
    }

    fn map_view(&self, with_similarity: bool) -> Option<MapView<'_>> {
        let om = self.obstacle.as_ref()?;
        let (obs, nav, ex) = (om.obstacles(), om.navigable(), om.explored());
        let spec = obs.spec;
        let to_map = MapPose::points_from_world(&self.start);
        let cell = move |p: Vec3| {
            let m = to_map(p);
            spec.cell_of(m.x, m.y)
        };
        let layer = move |p: Vec3| {
            let c = cell(p)?;
            if obs.get(c) == Some(true) {
                Some(OBSTACLE)
            } else if nav.get(c) == Some(false) {
                Some(NOT_NAVIGABLE)
            } else if ex.get(c) == Some(true) {
                Some(EXPLORED)
            } else {
                None
            }
        };
        let world = |xy: (f32, f32)| MapPose::point_to_world(Vec3::new(xy.0, xy.1, 0.0), &self.start);
        let top: Vec<Vec3> = match (&self.grid, &self.value) {
            (Some(g), _) => g.top_k(3).into_iter().map(|t| world(t.1)).collect(),
            (None, Some(v)) => v.top_k(3).into_iter().map(|t| world(t.1)).collect(),
            _ => Vec::new(),
        };
        let similarity = if with_similarity { self.similarity_view() } else { None };
        Some(MapView {
            layer: Some(Box::new(layer)),
            legend: vec![
                ("obstacle (agent's map)", OBSTACLE),
                ("not navigable (agent's map)", NOT_NAVIGABLE),
                ("explored (agent's map)", EXPLORED),
            ],
            frontiers: self.frontiers.iter().map(|f| world(*f)).collect(),
            top,
            target: self.target.map(|t| (world(t), self.navigating)),
            similarity,
        })
    }

    fn map_bytes(&self) -> Option<usize> {
        let v = self.value.as_ref().map(|m| m.get_map().bytes).unwrap_or(0);
        let g = self.grid.as_ref().map(|m| m.get_map().bytes).unwrap_or(0);
        Some(v + g)
    }

    fn reset(&mut self, spec: &EpisodeSpec, sim: &Simulator, rng: Rng) {
        self.start = Pose::from_yaw(spec.start_position, modnav_core::frame::yaw_of(spec.start_rotation));
        let c = &sim.config;
        let sensor = SensorSpec { intrinsics: *sim.intrinsics(), min_depth: c.min_depth, max_depth: c.max_depth };
        let fine = modnav_map::grid::GridSpec::centred(0.05, self.opts.map_size_m, modnav_map::grid::Centring::Corner);
        let mut ocfg = ObstacleMapConfig::vlfm_hm3d(sensor);
        ocfg.grid = fine;
        ocfg.agent_radius = c.radius;
        ocfg.max_height = c.height;
        self.obstacle = Some(ObstacleMap::new(ocfg));
        self.value = (self.kind == ExploreKind::Frontier).then(|| {
            let mut v = ValueMapConfig::vlfm(sensor);
            v.grid = fine;
            ValueMap::new(v)
        });
        self.grid = matches!(self.kind, ExploreKind::Imprint | ExploreKind::Random).then(|| {
            let mut g = EmbeddingGridConfig::with_cell(sensor, self.opts.cell_m);
            g.place_score = self.opts.place_score;
            EmbeddingGridMap::new(g)
        });
        self.rng = rng;
        self.steps = 0;
        self.target = None;
        self.navigating = false;
        self.plan = None;
        self.trail.clear();
        self.frontiers.clear();
        self.frontier_cache = None;
        self.follower = GreedyFollower::new(0.3, c.forward_step, c.turn_angle_deg);
        self.follower.escape_on_error = true;
        self.timing = PolicyTiming::default();
        self.setup_error = None;
        self.query = None;
        match self.setup_query(spec, sim) {
            Ok(q) => {
                if let Some(g) = &mut self.grid {
                    if let Err(e) = g.set_query(q.clone()) {
                        self.setup_error = Some(e.into());
                    }
                }
                self.query = Some(q);
            }
            Err(e) => self.setup_error = Some(e),
        }
    }

    fn act(&mut self, obs: &Observation, sim: &Simulator) -> Action {
        self.steps += 1;
        if self.setup_error.is_some() {
            return Action::Stop;
        }
        let (Some(rgb), Some(depth)) = (&obs.rgb, &obs.depth) else { return Action::Stop };
        let here = self.map_xy(obs.state.position);
        self.trail.push(here);
        let cam = MapPose::from_world(&obs.camera, &self.start);
        let pose = CameraPose { x: cam.x, y: cam.y, z: cam.z, yaw: cam.yaw, pitch: obs.state.tilt };
        let t0 = Instant::now();
        let emb = self.encoder.embed_images(std::slice::from_ref(rgb)).ok().map(|mut v| v.remove(0));
        self.timing.encode_s += t0.elapsed().as_secs_f64();
        let t1 = Instant::now();
        // One back-projection feeds every map (they share the sensor).
        let geo = self.obstacle.as_ref().and_then(|om| {
            let sensor = *om.sensor();
            let stride = self.opts.pixel_stride.unwrap_or_else(|| sensor.pixel_stride(om.config().grid.cell_m));
            FrameGeometry::strided(depth, &sensor, pose, stride).ok()
        });
        if let (Some(om), Some(geo)) = (&mut self.obstacle, &geo) {
            let _ = om.update_geometry(rgb, geo, &Payload::None);
        }
        let tg = Instant::now();
        if let (Some(vm), Some(e), Some(q), Some(geo)) = (&mut self.value, &emb, &self.query, &geo) {
            let s = score(q, e);
            let _ = vm.update_geometry(rgb, geo, &Payload::Score(s));
        }
        if let (Some(g), Some(e), Some(geo)) = (&mut self.grid, &emb, &geo) {
            let _ = g.update_geometry(rgb, geo, &Payload::Global(e));
        }
        self.timing.goal_map_s += tg.elapsed().as_secs_f64();
        self.timing.map_s += t1.elapsed().as_secs_f64();
        if self.steps <= self.opts.look_around {
            return Action::TurnLeft;
        }
        let t2 = Instant::now();
        let action = self.decide(obs, sim);
        self.timing.plan_s += t2.elapsed().as_secs_f64();
        action
    }
}

impl ExplorePolicy {
    fn decide(&mut self, obs: &Observation, _sim: &Simulator) -> Action {
        let agent = self.map_xy(obs.state.position);
        // Extracted again only when the map changed since the last decision (the same frontiers).
        let revision = self.obstacle.as_ref().map(|o| o.revision());
        if self.frontier_cache.as_ref().map(|c| c.0) != revision {
            self.frontier_cache = self.obstacle.as_ref().map(|o| (o.revision(), std::sync::Arc::new(o.frontiers())));
        }
        // Shared, not copied: the list is read while `self` is borrowed mutably below.
        let frontiers = self.frontier_cache.as_ref().map(|c| c.1.clone()).unwrap_or_default();
        self.frontiers.clear();
        self.frontiers.extend(frontiers.iter().map(|f| f.xy));
        // Navigate to the best place when it is good enough, late, or nothing is left to explore.
        let best = self.best_place();
        let mode = mode_key(self.opts.query_mode);
        let threshold = self.opts.threshold.or(self.encoder.navigate_threshold(mode)).unwrap_or(IMPRINT_THRESHOLD);
        let go = best.filter(|(_, s)| *s >= threshold || self.steps >= self.opts.force_after || frontiers.is_empty());
        if let Some((xy, _)) = go {
            if self.target != Some(xy) || !self.navigating {
                self.plan = None;
            }
            self.target = Some(xy);
            self.navigating = true;
        } else if self.navigating {
            self.navigating = false;
            self.target = None;
            self.plan = None;
        }
        if self.navigating {
            let t = self.target.unwrap_or(agent);
            if (t.0 - agent.0).hypot(t.1 - agent.1) <= self.opts.stop_radius {
                return Action::Stop;
            }
        } else {
            // Keep the current frontier while it exists and is not reached.
            let keep = self.target.filter(|t| {
                frontiers.iter().any(|f| (f.xy.0 - t.0).hypot(f.xy.1 - t.1) < 0.5)
                    && (t.0 - agent.0).hypot(t.1 - agent.1) > 0.5
            });
            let choice = match keep {
                Some(t) if self.kind == ExploreKind::Random => Some(t),
                _ if frontiers.is_empty() => None,
                _ if self.kind == ExploreKind::Random => Some(frontiers[self.rng.below(frontiers.len())].xy),
                _ => frontiers
                    .iter()
                    .zip(self.frontier_scores(&frontiers))
                    .map(|(f, s)| (f.xy, s))
                    .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0 .0.total_cmp(&a.0 .0)))
                    .map(|(xy, _)| xy),
            };
            match choice {
                None => return Action::Stop,
                Some(xy) => {
                    if self.target != Some(xy) {
                        self.plan = None;
                    }
                    self.target = Some(xy);
                }
            }
        }
        let target = self.target.unwrap_or(agent);
        let stale = self.plan.as_ref().is_none_or(|(_, at)| self.steps >= at + self.opts.replan_every);
        if stale {
            self.plan = self.plan_to(agent, target).map(|g| (g, self.steps));
        }
        let Some((space, _)) = &self.plan else { return Action::TurnLeft };
        match self.follower.next_action(space, obs.state.position, obs.state.rotation) {
            Some(Action::Stop) | None if self.navigating => {
                // As close to the goal place as the agent's own map lets it get.
                Action::Stop
            }
            Some(Action::Stop) | None => {
                // Reached (or cannot reach) a frontier: look around and pick another one.
                self.target = None;
                self.plan = None;
                Action::TurnLeft
            }
            Some(a) => a,
        }
    }
}

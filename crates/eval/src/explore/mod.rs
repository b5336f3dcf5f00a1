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
//! * navigate: when the best place's score is at least the threshold, or when no frontier is left
//!   (or, with `force_after = N`, after N steps; off by default, as in the thesis): go to the
//!   best place and STOP within `stop_radius` (1 m) of it; a better place re-targets. The
//!   threshold is `threshold` when set, else the encoder's calibrated
//!   [`Encoder::navigate_threshold`], else IMPRINT's 0.40 (BLIP-2's value).
//!
//! Getting there ([`plan`]): the follower goes to the point nearest the chosen place that the
//! agent can reach on its own map (a place inside furniture or past a wall projects to its
//! reachable side, within `target_reach_m`), and STOPs there when that is as near as the map lets
//! it get. A plan that fails never ends the episode: the place (or frontier) is given up and the
//! next best one chosen, or the agent goes on exploring. The own map keeps the agent's radius plus
//! `clearance_m` clear of what it has mapped (at least the navmesh's erosion), maps obstacles from
//! `obstacle_min_height` up (furniture the navmesh's climb blocks), and blocks for planning the
//! point a collided step could not reach, then replans. Plans are also renewed whenever the map changed.
//!
//! Every episode records what it did and why it failed ([`diagnose`]).
//!
//! `random` is IMPRINT with its frontier scoring replaced by a seeded random choice (same grid,
//! same switching and stopping): the ablation that shows what the similarity-guided exploration
//! adds.
//!
//! The query is the category's retrieved images embedded with the run's encoder (`image` mode), as
//! IMPRINT's image queries; text and both modes need an encoder with a text tower. With
//! `--encoder ground-truth` the frames' embeddings come from the semantic sensor instead
//! ([`crate::ground_truth`]).

mod decide;
pub mod diagnose;
mod options;
mod view;
pub use options::{mode_key, vlfm_prompt, ExploreOptions, FailedFrontier, VLFM_PROMPT};
pub(crate) mod plan;

use crate::ground_truth as gt;
use crate::policy::{MapView, Policy, PolicyTiming, Similarity};
use crate::EvalError;
use diagnose::Diagnostics;
use glam::Vec3;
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

/// Ranked places looked at past the given-up ones.
const PLACES: usize = 64;

/// The place being navigated to is kept while it scores at least this share of the best.
const KEEP_PLACE: f32 = 0.5;

/// Ground-truth goal points are kept on cells of this side, metres.
const GOAL_POINT_CELL: f32 = 0.1;

/// IMPRINT's navigate threshold (for BLIP-2's unprojected features; mapping-methods.md §5.4).
pub const IMPRINT_THRESHOLD: f32 = 0.40;

/// Images for a category in a scene (the run's retrieval source).
pub type Retriever = Arc<dyn Fn(&Simulator, &str, usize) -> Result<Vec<Rgb8>, EvalError> + Send + Sync>;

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
    /// Perception from the semantic sensor instead of the encoder ([`crate::ground_truth`]).
    ground_truth: bool,
    /// The episode's goal instance ids and positions (world).
    goal_ids: Vec<i64>,
    goal_positions: Vec<Vec3>,
    /// Goal points seen (map frame, 10 cm cells): ground-truth `frontier`'s detections.
    goal_points: std::collections::BTreeSet<(i32, i32)>,
    /// The chosen place while navigating (map frame); `target` is where the follower goes.
    place: Option<(f32, f32)>,
    /// Places given up (map frame).
    given_up: Vec<(f32, f32)>,
    /// Frontiers given up since the last time every frontier was (map frame).
    given_up_frontiers: Vec<(f32, f32)>,
    /// The obstacle map revision the current plan was made at.
    plan_revision: u64,
    /// What the episode did.
    diag: Diagnostics,
    /// Poses (position, yaw) whose forward move collided, while the agent stays there.
    blocked: Vec<(Vec3, f32)>,
    /// Failed plans to the current place.
    place_failures: u32,
    /// Points a step collided on the way to (map frame): blocked for planning.
    bumps: Vec<(f32, f32)>,
}

fn yaw_of(q: glam::Quat) -> f32 {
    modnav_core::frame::yaw_of(q)
}

/// |a − b| as an angle, radians in [0, π].
fn angle_diff(a: f32, b: f32) -> f32 {
    ((a - b + std::f32::consts::PI).rem_euclid(std::f32::consts::TAU) - std::f32::consts::PI).abs()
}

/// Given-up places and frontiers are avoided within this distance, metres.
const GIVE_UP_RADIUS: f32 = 0.75;

/// Whether `xy` lies within [`GIVE_UP_RADIUS`] of one of `points`.
fn near_any(points: &[(f32, f32)], xy: (f32, f32)) -> bool {
    points.iter().any(|g| (g.0 - xy.0).hypot(g.1 - xy.1) < GIVE_UP_RADIUS)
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
            ground_truth: false,
            goal_ids: Vec::new(),
            goal_positions: Vec::new(),
            goal_points: Default::default(),
            place: None,
            given_up: Vec::new(),
            given_up_frontiers: Vec::new(),
            plan_revision: 0,
            diag: Diagnostics::default(),
            blocked: Vec::new(),
            place_failures: 0,
            bumps: Vec::new(),
        }
    }

    /// Perceives from the semantic sensor (`--encoder ground-truth`) instead of the encoder.
    pub fn with_ground_truth(mut self, on: bool) -> Self {
        self.ground_truth = on;
        self
    }

    /// A turn towards the current target (left when there is none).
    fn turn_towards_target(&self, obs: &Observation) -> Action {
        let Some(t) = self.target else { return Action::TurnLeft };
        let w = MapPose::point_to_world(Vec3::new(t.0, t.1, 0.0), &self.start);
        let d = w - obs.state.position;
        // Habitat: yaw about +Y, forward −Z; the heading to `d` is atan2(−dx, −dz).
        let want = (-d.x).atan2(-d.z);
        let diff = (want - yaw_of(obs.state.rotation) + std::f32::consts::PI).rem_euclid(std::f32::consts::TAU)
            - std::f32::consts::PI;
        if diff >= 0.0 {
            Action::TurnLeft
        } else {
            Action::TurnRight
        }
    }

    /// What the current episode did so far.
    pub fn diagnostics(&self) -> &Diagnostics {
        &self.diag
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

    fn map_xy(&self, world: Vec3) -> (f32, f32) {
        let p = MapPose::point_from_world(world, &self.start);
        (p.x, p.y)
    }

    /// Whether place `xy` (map frame) lies near a given-up one.
    fn is_given_up(&self, xy: (f32, f32)) -> bool {
        near_any(&self.given_up, xy)
    }

    /// Whether frontier `xy` (map frame) lies near a given-up one.
    fn frontier_given_up(&self, xy: (f32, f32)) -> bool {
        near_any(&self.given_up_frontiers, xy)
    }

    /// Whether a forward move from `pos` with heading `yaw` already collided (the agent has not
    /// moved since).
    fn heading_blocked(&self, pos: Vec3, yaw: f32) -> bool {
        self.blocked.iter().any(|b| b.0.distance(pos) <= 0.01 && angle_diff(b.1, yaw) < 0.05)
    }

    /// The best place to go and its score, past the given-up ones. Ground-truth `frontier` goes to
    /// the seen goal point nearest the agent (VLFM's detector), scored 1.
    fn best_place(&self, agent: (f32, f32), threshold: f32) -> Option<((f32, f32), f32)> {
        if self.ground_truth && self.kind == ExploreKind::Frontier {
            if let (true, Some(p)) = (self.navigating, self.place) {
                let cell = ((p.0 / GOAL_POINT_CELL).floor() as i32, (p.1 / GOAL_POINT_CELL).floor() as i32);
                if self.goal_points.contains(&cell) && !self.is_given_up(p) {
                    return Some((p, 1.0));
                }
            }
            return self
                .goal_points
                .iter()
                .map(|&(x, y)| ((x as f32 + 0.5) * GOAL_POINT_CELL, (y as f32 + 0.5) * GOAL_POINT_CELL))
                .filter(|p| !self.is_given_up(*p))
                .min_by(|a, b| {
                    let (da, db) = ((a.0 - agent.0).hypot(a.1 - agent.1), (b.0 - agent.0).hypot(b.1 - agent.1));
                    da.total_cmp(&db)
                })
                .map(|p| (p, 1.0));
        }
        let ranked = match self.kind {
            ExploreKind::Imprint | ExploreKind::Random => self.grid.as_ref()?.top_k(PLACES),
            ExploreKind::Frontier => self.value.as_ref()?.top_k(PLACES),
        };
        let mut open = ranked.into_iter().map(|t| (t.1, t.2)).filter(|(xy, _)| !self.is_given_up(*xy));
        let best = open.next()?;
        // Hysteresis: the place being navigated to stays chosen while it still passes the
        // threshold and scores at least `KEEP_PLACE` of the best (scores move as each new frame is
        // averaged in, and two close cells would otherwise trade places at every turn).
        if let (true, Some(p)) = (self.navigating, self.place) {
            if p == best.0 {
                return Some(best);
            }
            if let Some(kept) =
                open.find(|(xy, _)| *xy == p).filter(|(_, s)| *s >= threshold && *s >= KEEP_PLACE * best.1)
            {
                return Some(kept);
            }
        }
        Some(best)
    }

    /// The score of each frontier waypoint `xy` (map frame).
    fn frontier_scores(&self, xy: &[(f32, f32)]) -> Vec<f32> {
        match self.kind {
            ExploreKind::Imprint => match &self.grid {
                Some(g) => g.score_places(xy).into_iter().map(|v| v.unwrap_or(0.0)).collect(),
                None => vec![0.0; xy.len()],
            },
            ExploreKind::Frontier => xy
                .iter()
                .map(|p| self.value.as_ref().and_then(|v| v.score_near(p.0, p.1, 0.5)).unwrap_or(0.0))
                .collect(),
            ExploreKind::Random => vec![0.0; xy.len()],
        }
    }

    /// The follower's space from `agent` to `goal` on the own map (map frame).
    fn plan_to(&self, agent: (f32, f32), goal: (f32, f32)) -> Option<GridSpace> {
        Some(plan::Window::new(self.obstacle.as_ref()?, agent, goal, &self.bumps)?.space(&self.start, goal))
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

    fn sensors(&self) -> modnav_render::Sensors {
        // The semantic sensor is ground truth: the policy reads it only with ground-truth
        // perception; the failure taxonomy (did it ever see the goal?) reads it always.
        modnav_render::Sensors { rgb: true, depth: true, semantic: true }
    }

    fn setup_error(&self) -> Option<&EvalError> {
        self.setup_error.as_ref()
    }

    fn timing(&self) -> PolicyTiming {
        self.timing
    }

    fn map_view(&self, with_similarity: bool) -> Option<MapView<'_>> {
        self.view(with_similarity)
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
        ocfg.agent_radius = c.radius + self.opts.clearance_m;
        ocfg.min_height = self.opts.obstacle_min_height;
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
        self.goal_ids = spec.goal_object_ids.clone();
        self.goal_positions = spec.goal_positions.clone();
        self.goal_points.clear();
        self.place = None;
        self.given_up.clear();
        self.given_up_frontiers.clear();
        self.plan_revision = 0;
        self.diag = Diagnostics::default();
        self.blocked.clear();
        self.place_failures = 0;
        self.bumps.clear();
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
        if self.steps > 1 {
            self.diag.step(obs.collided);
        }
        if self.setup_error.is_some() {
            return Action::Stop;
        }
        let (Some(rgb), Some(depth)) = (&obs.rgb, &obs.depth) else { return Action::Stop };
        let goal_pixels = obs.semantic.as_ref().map_or(0, |s| gt::goal_pixels(s, &self.goal_ids));
        if goal_pixels > 0 && self.diag.goal_seen_step.is_none() {
            self.diag.goal_seen_step = Some(self.steps);
        }
        let here = self.map_xy(obs.state.position);
        self.trail.push(here);
        let cam = MapPose::from_world(&obs.camera, &self.start);
        let pose = CameraPose { x: cam.x, y: cam.y, z: cam.z, yaw: cam.yaw, pitch: obs.state.tilt };
        let t0 = Instant::now();
        let (emb, patches) = match (&obs.semantic, self.ground_truth) {
            (Some(sem), true) => (
                Some(gt::frame_embedding(sem, &self.goal_ids)),
                (self.grid.is_some()).then(|| gt::patch_embeddings(sem, &self.goal_ids, gt::PATCHES)),
            ),
            (None, true) => (None, None),
            (_, false) => (self.encoder.embed_images(std::slice::from_ref(rgb)).ok().map(|mut v| v.remove(0)), None),
        };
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
        // A step that collided hit something the map does not show: the point it could not step
        // to is blocked for planning from now on (one cell around it, not dilated: a doorway stays
        // open), and the plan is renewed.
        if obs.collided {
            let ahead = obs.state.position + obs.state.rotation * Vec3::NEG_Z * sim.config.forward_step;
            self.bumps.push(self.map_xy(ahead));
            self.plan = None;
        }
        if let (true, Some(sem), Some(geo), true) =
            (self.ground_truth, &obs.semantic, &geo, goal_pixels > 0 && self.kind == ExploreKind::Frontier)
        {
            for p in &geo.points {
                if gt::goal_pixels_at(sem, &self.goal_ids, p.u, p.v) {
                    let c = ((p.p.x / GOAL_POINT_CELL).floor() as i32, (p.p.y / GOAL_POINT_CELL).floor() as i32);
                    self.goal_points.insert(c);
                }
            }
        }
        let tg = Instant::now();
        if let (Some(vm), Some(e), Some(q), Some(geo)) = (&mut self.value, &emb, &self.query, &geo) {
            let s = score(q, e);
            let _ = vm.update_geometry(rgb, geo, &Payload::Score(s));
        }
        if let (Some(g), Some(geo)) = (&mut self.grid, &geo) {
            let payload = match (&patches, &emb) {
                (Some(p), _) => Some(Payload::Patches { grid: gt::PATCHES, dim: 2, data: p }),
                (None, Some(e)) => Some(Payload::Global(e)),
                (None, None) => None,
            };
            if let Some(payload) = payload {
                let _ = g.update_geometry(rgb, geo, &payload);
            }
        }
        self.timing.goal_map_s += tg.elapsed().as_secs_f64();
        self.timing.map_s += t1.elapsed().as_secs_f64();
        if self.steps <= self.opts.look_around {
            return Action::TurnLeft;
        }
        let t2 = Instant::now();
        let mut action = self.decide(obs);
        // Never the same blocked move twice: after a collision, a forward move from the same
        // pose and heading turns instead (towards the target), whatever the plan says.
        if obs.collided {
            self.blocked.push((obs.state.position, yaw_of(obs.state.rotation)));
        } else if self.blocked.first().is_some_and(|b| b.0.distance(obs.state.position) > 0.01) {
            self.blocked.clear();
        }
        if action == Action::MoveForward && self.heading_blocked(obs.state.position, yaw_of(obs.state.rotation)) {
            action = self.turn_towards_target(obs);
        }
        self.timing.plan_s += t2.elapsed().as_secs_f64();
        action
    }

    fn finish(&mut self, m: &modnav_sim::Measures) {
        self.diag.collisions = m.collisions;
        self.diag.classify(m.success, m.stop_called);
    }

    fn diagnostics(&self) -> Option<serde_json::Value> {
        serde_json::to_value(&self.diag).ok()
    }
}

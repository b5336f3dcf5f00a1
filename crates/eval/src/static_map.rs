//! IMPRINT's static evaluation: map the whole scene first, then predict where the object is.
//!
//! The scene is covered from a set of navigable poses: on every island of at least
//! `min_island_m2`, navmesh cells are taken in index order and kept when they are at least
//! `spacing_m` from every kept one, so every navigable cell is within `spacing_m` of a pose; at each
//! pose the agent turns through `headings` headings and every frame updates an IMPRINT grid (one
//! grid per island, anchored at the island's height, so floors never mix). This is what an
//! exploration covering all navigable space would see, without its path dependence; it depends on
//! the scene only, so every episode of a scene shares one map whatever the number of workers.
//!
//! An episode's prediction is the top-k cells for its query over all of the scene's grids;
//! SR@{1,2,3} m and DTG for k ∈ {1,3,5} follow `modnav_sim::metrics::static_metrics` (horizontal
//! distance from the nearest of the k cell centres to the nearest goal instance, success `≤`).

use crate::policy::PolicyTiming;
use crate::EvalError;
use glam::{Quat, Vec3};
use modnav_core::{MapPose, Pose};
use modnav_embed::Encoder;
use modnav_map::embedding::{EmbeddingGridConfig, EmbeddingGridMap};
use modnav_map::geometry::{CameraPose, SensorSpec};
use modnav_map::interface::{Mapper, Payload};
use modnav_map::Query;
use modnav_sim::Simulator;
use serde::{Deserialize, Serialize};

/// How the scene is covered.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CoverageOptions {
    /// Largest distance from any navigable cell to a mapping pose, metres.
    pub spacing_m: f32,
    /// Headings per pose.
    pub headings: u32,
    /// Islands smaller than this are not mapped, m².
    pub min_island_m2: f32,
}

impl Default for CoverageOptions {
    fn default() -> Self {
        Self { spacing_m: 1.5, headings: 12, min_island_m2: 2.0 }
    }
}

/// One island's grid.
#[derive(Debug, Clone)]
pub struct FloorMap {
    /// The island.
    pub island: usize,
    /// The map frame's anchor: yaw 0 at (0, island height, 0).
    pub anchor: Pose,
    /// The IMPRINT grid.
    pub grid: EmbeddingGridMap,
    /// Mapping poses (world).
    pub poses: Vec<Vec3>,
}

/// A whole scene mapped for static evaluation.
#[derive(Debug, Clone)]
pub struct SceneMap {
    /// One grid per mapped island.
    pub floors: Vec<FloorMap>,
    /// Frames rendered and embedded.
    pub frames: usize,
    /// Seconds spent mapping.
    pub seconds: f64,
}

/// The mapping poses: per island (≥ `min_island_m2`), cells at least `spacing_m` apart.
pub fn coverage_poses(nav: &modnav_nav::Navigator, opts: &CoverageOptions) -> Vec<(usize, Vec<Vec3>)> {
    let mut per: Vec<Vec<Vec3>> = vec![Vec::new(); nav.num_islands()];
    let s2 = opts.spacing_m * opts.spacing_m;
    for (isl, p) in nav.floor_points() {
        if isl >= per.len() || nav.island_area(isl) < opts.min_island_m2 {
            continue;
        }
        let far = per[isl].iter().all(|q| {
            let d = *q - p;
            d.x * d.x + d.z * d.z >= s2 || d.y.abs() > 1.0
        });
        if far {
            per[isl].push(p);
        }
    }
    per.into_iter().enumerate().filter(|(_, v)| !v.is_empty()).collect()
}

/// Maps the scene of `sim` (which must render RGB and depth) with `encoder` into grids of `cell_m`.
pub fn map_scene(
    sim: &mut Simulator,
    encoder: &dyn Encoder,
    cell_m: f32,
    opts: &CoverageOptions,
) -> Result<SceneMap, EvalError> {
    let t0 = std::time::Instant::now();
    let c = &sim.config;
    let sensor = SensorSpec { intrinsics: *sim.intrinsics(), min_depth: c.min_depth, max_depth: c.max_depth };
    let poses = coverage_poses(&sim.nav, opts);
    if poses.is_empty() {
        return Err(EvalError::NothingToMap {
            scene: sim.scene.source.display().to_string(),
            min_island_m2: opts.min_island_m2,
        });
    }
    let mut floors = Vec::new();
    let mut frames = 0;
    for (island, pts) in poses {
        let anchor = Pose::from_yaw(Vec3::new(0.0, pts[0].y, 0.0), 0.0);
        let mut grid = EmbeddingGridMap::new(EmbeddingGridConfig::with_cell(sensor, cell_m));
        for p in &pts {
            for h in 0..opts.headings.max(1) {
                let yaw = std::f32::consts::TAU * h as f32 / opts.headings.max(1) as f32;
                let obs = sim.reset(*p, Quat::from_rotation_y(yaw))?;
                let (Some(rgb), Some(depth)) = (&obs.rgb, &obs.depth) else {
                    return Err(EvalError::NeedsImages("static mapping"));
                };
                let emb = encoder.embed_images(std::slice::from_ref(rgb))?.remove(0);
                let cam = MapPose::from_world(&obs.camera, &anchor);
                let pose = CameraPose { x: cam.x, y: cam.y, z: cam.z, yaw: cam.yaw, pitch: obs.state.tilt };
                grid.update_map(rgb, depth, &pose, &Payload::Global(&emb))?;
                frames += 1;
            }
        }
        floors.push(FloorMap { island, anchor, grid, poses: pts });
    }
    Ok(SceneMap { floors, frames, seconds: t0.elapsed().as_secs_f64() })
}

impl SceneMap {
    /// The `k` best cells for `query` over every floor: world positions (cell centre at the
    /// island's height) and scores, best first (ties: floor order, then cell order).
    pub fn predict(&self, query: &Query, k: usize) -> Result<Vec<(Vec3, f32)>, EvalError> {
        let mut all = Vec::new();
        for f in &self.floors {
            for (_, (x, y), s) in f.grid.top_k_for(query, k)? {
                all.push((MapPose::point_to_world(Vec3::new(x, y, 0.0), &f.anchor), s));
            }
        }
        all.sort_by(|a, b| b.1.total_cmp(&a.1));
        all.truncate(k);
        Ok(all)
    }

    /// Embedded cells over all floors.
    pub fn cells(&self) -> usize {
        self.floors.iter().map(|f| f.grid.len()).sum()
    }
}

type SceneMaps = std::sync::Mutex<
    std::collections::BTreeMap<
        String,
        std::sync::Arc<std::sync::OnceLock<Result<std::sync::Arc<SceneMap>, std::sync::Arc<EvalError>>>>,
    >,
>;

/// Scene maps shared by every worker of a run (each scene is mapped once).
#[derive(Default)]
pub struct SceneMapCache(SceneMaps);

impl SceneMapCache {
    /// The map of `sim`'s scene, mapping it with `sim` the first time.
    pub fn get_or_map(
        &self,
        sim: &mut Simulator,
        encoder: &dyn Encoder,
        cell_m: f32,
        opts: &CoverageOptions,
    ) -> Result<std::sync::Arc<SceneMap>, EvalError> {
        let key = sim.scene.source.display().to_string();
        let cell = {
            let mut m = self.0.lock().unwrap_or_else(|p| p.into_inner());
            m.entry(key).or_default().clone()
        };
        cell.get_or_init(|| map_scene(sim, encoder, cell_m, opts).map(std::sync::Arc::new).map_err(std::sync::Arc::new))
            .clone()
            .map_err(EvalError::Shared)
    }
}

/// The `imprint-static` policy: maps the scene (once per scene and run), then predicts the top-k
/// cells for the episode's query; it takes no step.
pub struct StaticPolicy {
    opts: crate::explore::ExploreOptions,
    coverage: CoverageOptions,
    encoder: std::sync::Arc<dyn Encoder>,
    retrieve: crate::explore::Retriever,
    maps: std::sync::Arc<SceneMapCache>,
    map: Option<std::sync::Arc<SceneMap>>,
    predictions: Option<Vec<(Vec3, f32)>>,
    query: Option<Query>,
    error: Option<EvalError>,
    timing: PolicyTiming,
}

/// Predictions kept per episode (the largest k of the static table).
pub const STATIC_K: usize = 5;

impl StaticPolicy {
    /// A static policy sharing `maps` with the run's other workers.
    pub fn new(
        opts: crate::explore::ExploreOptions,
        coverage: CoverageOptions,
        encoder: std::sync::Arc<dyn Encoder>,
        retrieve: crate::explore::Retriever,
        maps: std::sync::Arc<SceneMapCache>,
    ) -> Self {
        Self {
            opts,
            coverage,
            encoder,
            retrieve,
            maps,
            map: None,
            predictions: None,
            query: None,
            error: None,
            timing: Default::default(),
        }
    }

    /// The scene map of the current episode.
    pub fn scene_map(&self) -> Option<&SceneMap> {
        self.map.as_deref()
    }
}

impl crate::Policy for StaticPolicy {
    fn name(&self) -> &str {
        crate::PolicyKind::ImprintStatic.name()
    }
    fn needs_images(&self) -> bool {
        true
    }
    fn prepare(&mut self, sim: &mut Simulator) {
        let t0 = std::time::Instant::now();
        match self.maps.get_or_map(sim, self.encoder.as_ref(), self.opts.cell_m, &self.coverage) {
            Ok(m) => {
                self.map = Some(m);
                self.error = None;
            }
            Err(e) => {
                self.map = None;
                self.error = Some(e);
            }
        }
        self.timing = PolicyTiming { map_s: t0.elapsed().as_secs_f64(), ..Default::default() };
    }
    fn reset(&mut self, spec: &modnav_sim::EpisodeSpec, sim: &Simulator, _rng: modnav_core::Rng) {
        self.predictions = None;
        let Some(map) = &self.map else { return };
        let t0 = std::time::Instant::now();
        let q = crate::explore::build_query(self.encoder.as_ref(), &self.retrieve, &self.opts, spec, sim);
        self.timing.encode_s += t0.elapsed().as_secs_f64();
        match q.and_then(|q| map.predict(&q, STATIC_K).map(|p| (q, p))) {
            Ok((q, p)) => {
                self.predictions = Some(p);
                self.query = Some(q);
            }
            Err(e) => self.error = Some(e),
        }
    }
    fn act(&mut self, _obs: &modnav_sim::Observation, _sim: &Simulator) -> modnav_sim::Action {
        modnav_sim::Action::Stop
    }
    fn setup_error(&self) -> Option<&EvalError> {
        self.error.as_ref()
    }
    fn timing(&self) -> PolicyTiming {
        self.timing
    }
    fn map_view(&self, _with_similarity: bool) -> Option<crate::policy::MapView<'_>> {
        let map = self.map.as_ref()?;
        let q = self.query.as_ref()?;
        let pred: Vec<Vec3> = self.predictions.as_ref()?.iter().map(|p| p.0).collect();
        // The floor of the best prediction.
        let f = map
            .floors
            .iter()
            .find(|f| pred.first().is_some_and(|p| (p.y - f.anchor.position.y).abs() < 0.5))
            .or(map.floors.first())?;
        f.grid.check_query(q).ok()?;
        let to_map = MapPose::points_from_world(&f.anchor);
        let similarity =
            crate::policy::Similarity::of_cells(f.grid.scores_for(q), f.grid.config().cells, to_map, q.mode);
        Some(crate::policy::MapView { top: pred, similarity, ..Default::default() })
    }

    fn map_bytes(&self) -> Option<usize> {
        self.map.as_ref().map(|m| m.floors.iter().map(|f| f.grid.get_map().bytes).sum())
    }
    fn static_predictions(&self) -> Option<Vec<(Vec3, f32)>> {
        self.predictions.clone()
    }
}

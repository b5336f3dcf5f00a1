//! IMPRINT's sparse grid of image embeddings.
//!
//! * **Cells**: `cell_m` squares (0.2, 0.5 or 1 m) centred on lattice points (`Centring::Lattice`:
//!   1 m cells are centred on integer metres, as in the thesis code), stored sparsely.
//! * **FOV cells** of a frame: every back-projected point (any height) and the floor seen up to
//!   each column's farthest depth are rasterised on a fine grid (5 cm), closed morphologically
//!   (7×7 fine cells = 35 cm), and a lattice point is in the FOV when its fine cell is **strictly
//!   inside** the closed region (set, and all four 4-neighbours set: boundary points are excluded).
//! * **Updates**: a global embedding per frame written to every FOV cell, or patch embeddings
//!   projected by their corners (SED-style: a patch joins a cell when at least
//!   `patch_overlap` of its ground footprint lies in the cell); rule [`UpdateRule`].
//! * **Queries**: a text embedding and N image embeddings; one cosine-similarity grid per query
//!   vector, reduced by [`Reduction`]; top-k with a deterministic tie-break (score descending, then
//!   cell index ascending); the navigate switch is `top score ≥ threshold` (inclusive).

use crate::error::MapError;
use crate::geometry::{clip, cone_confidence, polygon_area, FrameGeometry, SensorSpec};
use crate::grid::{BitGrid, Cell, Centring, GridSpec};
use crate::interface::{GoalScorer, LayerView, MapLayers, Mapper, Payload, Queryable, UpdateStats};
use crate::query::{mean, score, Query, QueryMode, Reduction};
use crate::raster;
use modnav_core::cosine;
use modnav_core::Rgb8;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// How a cell merges a new embedding.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum UpdateRule {
    /// The thesis code: `new = (old + frame)/2` (an EMA with factor ½; first write stores the frame).
    HalfEma,
    /// Running mean over every write.
    RunningMean,
    /// Mean weighted by the value-map cone confidence at the cell.
    ConfidenceWeighted,
}

/// Ranked cells: `(cell, metric centre, score)`, best first.
pub type Ranked = Vec<(Cell, (f32, f32), f32)>;

/// How a frontier (or any place) is scored from the grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlaceScore {
    /// Mean score of the `k` embedded cells nearest to the place (the thesis code, k = 3).
    MeanOfNearest(usize),
    /// The score of the cell holding the place (the thesis text).
    OwnCell,
}

/// Embedding grid configuration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EmbeddingGridConfig {
    /// The sparse cell lattice.
    pub cells: GridSpec,
    /// The fine raster for FOV regions.
    pub fine: GridSpec,
    /// Closing kernel on the fine raster (cells).
    pub closing: usize,
    /// The depth sensor.
    pub sensor: SensorSpec,
    /// Update rule.
    pub rule: UpdateRule,
    /// Patch-to-cell overlap fraction for patch embeddings.
    pub patch_overlap: f32,
    /// Place scoring rule for frontiers.
    pub place_score: PlaceScore,
    /// Navigate when the best cell's score is at least this.
    pub threshold: f32,
}

impl EmbeddingGridConfig {
    /// The thesis preset: 1 m lattice cells over 50 m, 5 cm fine raster, 7×7 closing, half-EMA,
    /// mean of the 3 nearest cells, threshold 0.40.
    pub fn imprint(sensor: SensorSpec) -> Self {
        Self::with_cell(sensor, 1.0)
    }

    /// The thesis preset with another cell size (0.2, 0.5, 1 m …).
    pub fn with_cell(sensor: SensorSpec, cell_m: f32) -> Self {
        Self {
            cells: GridSpec::centred(cell_m, 50.0, Centring::Lattice),
            fine: GridSpec::centred(0.05, 50.0, Centring::Corner),
            closing: 7,
            sensor,
            rule: UpdateRule::HalfEma,
            patch_overlap: 0.5,
            place_score: PlaceScore::MeanOfNearest(3),
            threshold: 0.40,
        }
    }
}

#[derive(Debug, Clone)]
struct Entry {
    emb: Vec<f32>,
    writes: u32,
    weight: f32,
    /// `score(query, emb)` for the map's query, kept current on every write and query change
    /// (NaN without a query): scoring every cell again for each decision was most of a step's
    /// goal-scoring cost.
    score: f32,
}

/// IMPRINT's sparse embedding grid.
#[derive(Debug, Clone)]
pub struct EmbeddingGridMap {
    cfg: EmbeddingGridConfig,
    cells: BTreeMap<Cell, Entry>,
    dim: Option<usize>,
    query: Option<Query>,
    trajectory: Vec<(f32, f32)>,
}

impl EmbeddingGridMap {
    /// An empty map.
    pub fn new(cfg: EmbeddingGridConfig) -> Self {
        Self { cfg, cells: BTreeMap::new(), dim: None, query: None, trajectory: Vec::new() }
    }

    /// Number of embedded cells.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Whether no cell holds an embedding.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// The embedding of cell `c`.
    pub fn embedding(&self, c: Cell) -> Option<&[f32]> {
        self.cells.get(&c).map(|e| e.emb.as_slice())
    }

    /// Bytes held by the embeddings (cells × dim × 4, plus the key and bookkeeping per cell).
    pub fn embedding_bytes(&self) -> usize {
        self.cells
            .values()
            .map(|e| e.emb.capacity() * 4 + std::mem::size_of::<Cell>() + std::mem::size_of::<Entry>())
            .sum()
    }

    /// The lattice cells strictly inside this frame's closed field-of-view region.
    pub fn fov_cells(&self, geo: &FrameGeometry) -> Vec<Cell> {
        let full = self.cfg.fine;
        let k = geo.sensor.intrinsics;
        let (x, y, yaw) = (geo.pose.x, geo.pose.y, geo.pose.yaw);
        // The floor in front of each column, out to its farthest depth (the newly revealed area).
        let rays: Vec<(f32, f32)> = (0..k.width)
            .filter_map(|u| {
                let d = geo.column_max_depth[u as usize];
                (d > 0.0).then(|| {
                    let a = geo.column_angle(u);
                    (yaw + a, d / a.cos())
                })
            })
            .collect();
        // Work on the window holding every point and ray, with a margin wider than the closing
        // (outside it nothing is set, so the closing there is the whole grid's).
        let (mut lo, mut hi) = ((x, y), (x, y));
        let mut grow = |px: f32, py: f32| {
            lo = (lo.0.min(px), lo.1.min(py));
            hi = (hi.0.max(px), hi.1.max(py));
        };
        for p in &geo.points {
            grow(p.p.x, p.p.y);
        }
        for (a, r) in &rays {
            grow(x + r * a.cos(), y + r * a.sin());
        }
        let m = 2 * self.cfg.closing as i32 + 2;
        let cell_index = |v: f32, o: i32| modnav_core::vector::floor(v / full.cell_m) as i32 + o;
        let (x0, y0) = ((cell_index(lo.0, full.origin_x) - m).max(0), (cell_index(lo.1, full.origin_y) - m).max(0));
        let x1 = (cell_index(hi.0, full.origin_x) + m).min(full.width as i32 - 1);
        let y1 = (cell_index(hi.1, full.origin_y) + m).min(full.height as i32 - 1);
        if x1 < x0 || y1 < y0 || !hi.0.is_finite() || !hi.1.is_finite() {
            return Vec::new();
        }
        let fine = GridSpec {
            width: (x1 - x0 + 1) as u32,
            height: (y1 - y0 + 1) as u32,
            origin_x: full.origin_x - x0,
            origin_y: full.origin_y - y0,
            ..full
        };
        let mut seen = BitGrid::new(fine);
        for p in &geo.points {
            if let Some(c) = fine.cell_of(p.p.x, p.p.y) {
                seen.set(c, true);
            }
        }
        for (a, r) in rays {
            raster::march(&fine, x, y, a, r, |c| {
                seen.set(c, true);
                true
            });
        }
        let closed = raster::close(&seen, self.cfg.closing);
        let inside = |c: Cell| {
            closed.get(c) == Some(true)
                && [(1, 0), (-1, 0), (0, 1), (0, -1)]
                    .iter()
                    .all(|(dx, dy)| closed.get(Cell { ix: c.ix + dx, iy: c.iy + dy }) == Some(true))
        };
        let spec = self.cfg.cells;
        let mut out = Vec::new();
        // Lattice points inside the bounding box of the set fine cells.
        let (mut lo, mut hi) = ((f32::MAX, f32::MAX), (f32::MIN, f32::MIN));
        for (i, _) in closed.data.iter().enumerate().filter(|(_, b)| **b) {
            let (cx, cy) = fine.center(fine.cell_at(i));
            lo = (lo.0.min(cx), lo.1.min(cy));
            hi = (hi.0.max(cx), hi.1.max(cy));
        }
        if lo.0 > hi.0 {
            return out;
        }
        let (a0, a1) = ((lo.0 / spec.cell_m).floor() as i32, (hi.0 / spec.cell_m).ceil() as i32);
        let (b0, b1) = ((lo.1 / spec.cell_m).floor() as i32, (hi.1 / spec.cell_m).ceil() as i32);
        for a in a0..=a1 {
            for b in b0..=b1 {
                let c = Cell { ix: a + spec.origin_x, iy: b + spec.origin_y };
                if !spec.contains(c) {
                    continue;
                }
                let (px, py) = spec.center(c);
                if fine.cell_of(px, py).is_some_and(inside) {
                    out.push(c);
                }
            }
        }
        out
    }

    fn write(&mut self, c: Cell, e: &[f32], weight: f32) {
        let query = &self.query;
        let scored = |emb: &[f32]| query.as_ref().map_or(f32::NAN, |q| score(q, emb));
        match self.cells.get_mut(&c) {
            None => {
                self.cells.insert(c, Entry { emb: e.to_vec(), writes: 1, weight, score: scored(e) });
            }
            Some(entry) => {
                let n = entry.writes as f32;
                for (o, v) in entry.emb.iter_mut().zip(e) {
                    *o = match self.cfg.rule {
                        UpdateRule::HalfEma => (*o + v) / 2.0,
                        UpdateRule::RunningMean => *o + (v - *o) / (n + 1.0),
                        UpdateRule::ConfidenceWeighted => {
                            (entry.weight * *o + weight * v) / (entry.weight + weight).max(1e-12)
                        }
                    };
                }
                entry.writes += 1;
                entry.weight += weight;
                entry.score = scored(&entry.emb);
            }
        }
    }

    fn check_dim(&mut self, d: usize) -> Result<(), MapError> {
        match self.dim {
            Some(have) if have != d => Err(MapError::Payload(format!("embedding dimension {d}, the map holds {have}"))),
            _ => {
                self.dim = Some(d);
                Ok(())
            }
        }
    }

    /// Patch embeddings projected by their four image corners; returns the per-cell frame means.
    fn patch_cells(
        &self,
        geo: &FrameGeometry,
        depth_at: &dyn Fn(u32, u32) -> Option<glam::Vec3>,
        grid: u32,
        dim: usize,
        data: &[f32],
    ) -> BTreeMap<Cell, (Vec<f32>, u32)> {
        let k = geo.sensor.intrinsics;
        let spec = self.cfg.cells;
        let mut acc: BTreeMap<Cell, (Vec<f32>, u32)> = BTreeMap::new();
        for py in 0..grid {
            for px in 0..grid {
                let (u0, u1) = (px * k.width / grid, ((px + 1) * k.width / grid).max(px * k.width / grid + 1) - 1);
                let (v0, v1) = (py * k.height / grid, ((py + 1) * k.height / grid).max(py * k.height / grid + 1) - 1);
                let corners = [(u0, v0), (u1, v0), (u1, v1), (u0, v1)].map(|(u, v)| depth_at(u, v));
                let Some(quad) = corners.iter().map(|c| c.map(|p| (p.x, p.y))).collect::<Option<Vec<_>>>() else {
                    continue;
                };
                let area = polygon_area(&quad);
                if area < 1e-9 {
                    continue;
                }
                let e = &data[((py * grid + px) as usize) * dim..((py * grid + px) as usize + 1) * dim];
                let (lo, hi) = quad.iter().fold(((f32::MAX, f32::MAX), (f32::MIN, f32::MIN)), |(l, h), p| {
                    ((l.0.min(p.0), l.1.min(p.1)), (h.0.max(p.0), h.1.max(p.1)))
                });
                let s = spec.cell_m;
                for a in ((lo.0 / s).round() as i32)..=((hi.0 / s).round() as i32) {
                    for b in ((lo.1 / s).round() as i32)..=((hi.1 / s).round() as i32) {
                        let c = Cell { ix: a + spec.origin_x, iy: b + spec.origin_y };
                        if !spec.contains(c) {
                            continue;
                        }
                        let (cx, cy) = spec.center(c);
                        let square = [
                            (cx - s / 2.0, cy - s / 2.0),
                            (cx + s / 2.0, cy - s / 2.0),
                            (cx + s / 2.0, cy + s / 2.0),
                            (cx - s / 2.0, cy + s / 2.0),
                        ];
                        let inter = polygon_area(&clip(&quad, &square));
                        if inter / area >= self.cfg.patch_overlap {
                            let slot = acc.entry(c).or_insert_with(|| (vec![0.0; dim], 0));
                            for (o, v) in slot.0.iter_mut().zip(e) {
                                *o += v;
                            }
                            slot.1 += 1;
                        }
                    }
                }
            }
        }
        acc
    }

    /// One similarity grid per query vector in use (text first, then images, as the mode selects):
    /// `(cell, cosine)` for every embedded cell. [`EmbeddingGridMap::scores`] reduces them.
    pub fn similarity_grids(&self) -> Vec<Vec<(Cell, f32)>> {
        let Some(q) = &self.query else { return Vec::new() };
        let mut vectors: Vec<&Vec<f32>> = Vec::new();
        if matches!(q.mode, QueryMode::Text | QueryMode::Both) || q.reduction == Reduction::Hybrid {
            vectors.extend(q.text.as_ref());
        }
        if matches!(q.mode, QueryMode::Image | QueryMode::Both) || q.reduction == Reduction::Hybrid {
            vectors.extend(q.images.iter());
        }
        vectors.iter().map(|v| self.cells.iter().map(|(c, e)| (*c, cosine(v, &e.emb))).collect()).collect()
    }

    /// [`GoalScorer::score_near`] for many places at once (the cells are scored once).
    pub fn score_places(&self, places: &[(f32, f32)]) -> Vec<Option<f32>> {
        if self.query.is_none() {
            return vec![None; places.len()];
        }
        let scored: Vec<(Cell, (f32, f32), f32)> =
            self.scores().into_iter().map(|(c, v)| (c, self.cfg.cells.center(c), v)).collect();
        places
            .iter()
            .map(|&(x, y)| match self.cfg.place_score {
                PlaceScore::OwnCell => {
                    let c = self.cfg.cells.cell_of(x, y)?;
                    scored.iter().find(|t| t.0 == c).map(|t| t.2)
                }
                PlaceScore::MeanOfNearest(n) => {
                    if scored.is_empty() {
                        return None;
                    }
                    let mut d: Vec<(f32, Cell, f32)> =
                        scored.iter().map(|(c, (cx, cy), v)| ((cx - x).hypot(cy - y), *c, *v)).collect();
                    // The n nearest by (distance, cell), a total order: selected, then sorted, they
                    // are the first n of the fully sorted list, in its order.
                    let order = |a: &(f32, Cell, f32), b: &(f32, Cell, f32)| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
                    let n = n.max(1);
                    if d.len() > n {
                        d.select_nth_unstable_by(n - 1, order);
                        d.truncate(n);
                    }
                    d.sort_by(order);
                    let take: Vec<f32> = d.iter().map(|t| t.2).collect();
                    Some(mean(&take))
                }
            })
            .collect()
    }

    /// Per-cell scores for the current query (empty without a query).
    pub fn scores(&self) -> Vec<(Cell, f32)> {
        match &self.query {
            // The cached `score(query, emb)` of each cell: the same values `scores_for` computes.
            Some(_) => self.cells.iter().map(|(c, e)| (*c, e.score)).collect(),
            None => Vec::new(),
        }
    }

    /// Per-cell scores for `query`, leaving the map's own query alone: one map answers many
    /// queries without being copied. Unchecked: call [`EmbeddingGridMap::check_query`] first (as
    /// [`EmbeddingGridMap::top_k_for`] does).
    pub fn scores_for(&self, query: &Query) -> Vec<(Cell, f32)> {
        self.cells.iter().map(|(c, e)| (*c, score(query, &e.emb))).collect()
    }

    /// [`GoalScorer::top_k`] for `query` without setting it.
    pub fn top_k_for(&self, query: &Query, k: usize) -> Result<Ranked, MapError> {
        self.check_query(query)?;
        Ok(self.ranked(self.scores_for(query), k))
    }

    /// The `k` best of `scores`: score descending, ties by cell ascending, with metric centres.
    fn ranked(&self, mut s: Vec<(Cell, f32)>, k: usize) -> Ranked {
        s.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        s.into_iter().take(k).map(|(c, v)| (c, self.cfg.cells.center(c), v)).collect()
    }

    /// Whether `query` has the vectors its mode needs, all of the map's dimension.
    pub fn check_query(&self, query: &Query) -> Result<(), MapError> {
        let need_text = matches!(query.mode, QueryMode::Text | QueryMode::Both) || query.reduction == Reduction::Hybrid;
        let need_images =
            matches!(query.mode, QueryMode::Image | QueryMode::Both) || query.reduction == Reduction::Hybrid;
        if need_text && query.text.is_none() {
            return Err(MapError::Query("this mode needs a text embedding".into()));
        }
        if need_images && query.images.is_empty() {
            return Err(MapError::Query("this mode needs at least one image embedding".into()));
        }
        let dims: Vec<usize> = query.text.iter().map(|t| t.len()).chain(query.images.iter().map(|i| i.len())).collect();
        if let Some(d) = self.dim.or(dims.first().copied()) {
            if dims.iter().any(|x| *x != d) {
                return Err(MapError::Query(format!("query vectors must all have dimension {d}")));
            }
        }
        Ok(())
    }

    /// The thesis' switch: navigate when the best score is at least the threshold.
    pub fn should_navigate(&self) -> bool {
        self.top_k(1).first().is_some_and(|t| t.2 >= self.cfg.threshold)
    }

    /// Stores `cells` directly (as first writes), bypassing the FOV step: loads a precomputed grid
    /// (static evaluation) or known cells in tests.
    pub fn insert_cells(&mut self, cells: &[(Cell, Vec<f32>)]) {
        for (c, e) in cells {
            self.dim = Some(e.len());
            let score = self.query.as_ref().map_or(f32::NAN, |q| score(q, e));
            self.cells.insert(*c, Entry { emb: e.clone(), writes: 1, weight: 1.0, score });
        }
    }

    /// The configuration.
    pub fn config(&self) -> &EmbeddingGridConfig {
        &self.cfg
    }
}

impl Mapper for EmbeddingGridMap {
    fn name(&self) -> &'static str {
        "imprint_grid"
    }

    fn sensor(&self) -> &SensorSpec {
        &self.cfg.sensor
    }

    fn update_geometry(
        &mut self,
        _rgb: &Rgb8,
        geo: &FrameGeometry,
        payload: &Payload<'_>,
    ) -> Result<UpdateStats, MapError> {
        let mut stats = UpdateStats { points: geo.points.len(), ..Default::default() };
        self.trajectory.push((geo.pose.x, geo.pose.y));
        match *payload {
            Payload::Global(e) => {
                self.check_dim(e.len())?;
                let cells = self.fov_cells(geo);
                let hfov = geo.sensor.intrinsics.hfov;
                for c in cells {
                    let (cx, cy) = self.cfg.cells.center(c);
                    let (s, co) = geo.pose.yaw.sin_cos();
                    let (dx, dy) = (cx - geo.pose.x, cy - geo.pose.y);
                    let phi = (-dx * s + dy * co).atan2(dx * co + dy * s);
                    let w = cone_confidence(phi, hfov, 0.25).max(0.25);
                    self.write(c, e, w);
                    stats.cells_written += 1;
                }
            }
            Payload::Patches { grid, dim, data } => {
                self.check_dim(dim)?;
                if grid == 0 || data.len() != (grid * grid) as usize * dim {
                    return Err(MapError::Payload(format!(
                        "{} floats for a {grid}×{grid} patch grid of dim {dim}",
                        data.len()
                    )));
                }
                let k = geo.sensor.intrinsics;
                let mut index = vec![u32::MAX; (k.width * k.height) as usize];
                for (i, p) in geo.points.iter().enumerate() {
                    index[(p.v * k.width + p.u) as usize] = i as u32;
                }
                let at = |u: u32, v: u32| {
                    let i = index[(v * k.width + u) as usize];
                    (i != u32::MAX).then(|| geo.points[i as usize].p)
                };
                for (c, (sum, n)) in self.patch_cells(geo, &at, grid, dim, data) {
                    let m: Vec<f32> = sum.iter().map(|v| v / n as f32).collect();
                    self.write(c, &m, n as f32);
                    stats.cells_written += 1;
                }
            }
            Payload::None => {}
            _ => return Err(MapError::Payload("the embedding grid takes Payload::Global or Payload::Patches".into())),
        }
        Ok(stats)
    }

    fn get_map(&self) -> MapLayers<'_> {
        MapLayers {
            spec: self.cfg.cells,
            layers: vec![LayerView::Embedding(
                "embedding",
                self.cells.iter().map(|(c, e)| (*c, e.emb.as_slice())).collect(),
            )],
            bytes: self.embedding_bytes(),
        }
    }

    fn reset(&mut self) {
        self.cells.clear();
        self.dim = None;
        self.trajectory.clear();
    }

    fn visualize_map(&self) -> Rgb8 {
        let spec = self.cfg.cells;
        let mut mask = BitGrid::new(spec);
        for c in self.cells.keys() {
            mask.set(*c, true);
        }
        let scores = self.scores();
        let (lo, hi) = scores.iter().fold((f32::MAX, f32::MIN), |(a, b), (_, s)| (a.min(*s), b.max(*s)));
        let by_cell: BTreeMap<Cell, f32> = scores.into_iter().collect();
        let mut canvas = crate::viz::Canvas::new(spec, &[&mask]);
        canvas.paint(|c| {
            let e = self.cells.get(&c)?;
            Some(match by_cell.get(&c) {
                Some(s) => modnav_core::draw::heat((s - lo) / (hi - lo).max(1e-6)),
                None => modnav_core::draw::heat((e.writes as f32 / 10.0).min(1.0)),
            })
        });
        for (rank, (_, xy, _)) in self.top_k(3).iter().enumerate() {
            canvas.dot(*xy, [[255, 255, 255], [230, 230, 230], [200, 200, 200]][rank]);
        }
        canvas.path(&self.trajectory, [0, 0, 0]);
        canvas.finish()
    }

    fn metadata(&self) -> serde_json::Value {
        serde_json::json!({"mapper": self.name(), "config": self.cfg, "query": self.query.as_ref().map(|q| serde_json::json!({"mode": q.mode, "reduction": q.reduction, "images": q.images.len(), "text": q.text.is_some()}))})
    }
}

impl Queryable for EmbeddingGridMap {
    fn set_query(&mut self, query: Query) -> Result<(), MapError> {
        self.check_query(&query)?;
        for e in self.cells.values_mut() {
            e.score = score(&query, &e.emb);
        }
        self.query = Some(query);
        Ok(())
    }
}

impl GoalScorer for EmbeddingGridMap {
    fn top_k(&self, k: usize) -> Vec<(Cell, (f32, f32), f32)> {
        self.ranked(self.scores(), k)
    }

    /// Scores a place by [`PlaceScore`] (`radius_m` is unused: the rule fixes the neighbourhood).
    fn score_near(&self, x: f32, y: f32, _radius_m: f32) -> Option<f32> {
        self.score_places(&[(x, y)]).remove(0)
    }
}

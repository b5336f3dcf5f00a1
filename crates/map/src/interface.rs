//! ModNav's mapper interface: construct from a config, `update_map(rgb, depth, pose)`, `get_map`,
//! `reset`, `visualize_map`, plus capability traits for frontiers, scoring and queries.

use crate::error::MapError;
use crate::geometry::{CameraPose, FrameGeometry, SensorSpec};
use crate::grid::{BitGrid, Cell, F32Grid, GridSpec};
use crate::query::Query;
use modnav_core::{DepthF32, Image, Rgb8};
use serde::Serialize;

/// Optional per-frame data that some mappers consume.
#[derive(Debug, Clone, Copy)]
pub enum Payload<'a> {
    /// Nothing.
    None,
    /// One scalar for the whole frame (e.g. an image–query similarity for the value map).
    Score(f32),
    /// A per-pixel class index (0 = no class; class `c` lights semantic channel `c − 1`).
    ClassMask(&'a Image<u16>),
    /// One global embedding for the frame.
    Global(&'a [f32]),
    /// Patch embeddings on a `grid × grid` lattice over the image, row-major, `dim` floats each.
    Patches {
        /// Patches per side.
        grid: u32,
        /// Embedding dimension.
        dim: usize,
        /// `grid·grid·dim` floats.
        data: &'a [f32],
    },
}

/// What one update did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct UpdateStats {
    /// Valid points back-projected.
    pub points: usize,
    /// Points or cells that fell outside the map (counted, dropped, never wrapped).
    pub dropped_outside: usize,
    /// Cells written this update.
    pub cells_written: usize,
}

/// One named layer of a map.
#[derive(Debug, Clone)]
pub enum LayerView<'a> {
    /// A boolean layer.
    Bool(&'static str, &'a BitGrid),
    /// A float layer.
    F32(&'static str, &'a F32Grid),
    /// Sparse embeddings: cell → vector.
    Embedding(&'static str, Vec<(Cell, &'a [f32])>),
}

impl LayerView<'_> {
    /// The layer's name.
    pub fn name(&self) -> &'static str {
        match self {
            LayerView::Bool(n, _) | LayerView::F32(n, _) | LayerView::Embedding(n, _) => n,
        }
    }
}

/// `get_map`'s answer: the grid, named layers and the bytes the map holds.
#[derive(Debug, Clone)]
pub struct MapLayers<'a> {
    /// The grid the layers live on.
    pub spec: GridSpec,
    /// Named layers.
    pub layers: Vec<LayerView<'a>>,
    /// Heap bytes the map uses.
    pub bytes: usize,
}

impl<'a> MapLayers<'a> {
    /// The layer called `name`.
    pub fn layer(&self, name: &str) -> Option<&LayerView<'a>> {
        self.layers.iter().find(|l| l.name() == name)
    }
}

/// A ModNav mapper.
pub trait Mapper {
    /// Short name, e.g. `vlfm_obstacle`.
    fn name(&self) -> &'static str;
    /// The depth sensor this mapper was configured for.
    fn sensor(&self) -> &SensorSpec;
    /// Updates from a frame's shared geometry (the path used when several mappers share one frame).
    fn update_geometry(
        &mut self,
        rgb: &Rgb8,
        geo: &FrameGeometry,
        payload: &Payload<'_>,
    ) -> Result<UpdateStats, MapError>;
    /// ModNav's `update_map(rgb, depth, pose)`: back-projects once, then [`Mapper::update_geometry`].
    fn update_map(
        &mut self,
        rgb: &Rgb8,
        depth: &DepthF32,
        pose: &CameraPose,
        payload: &Payload<'_>,
    ) -> Result<UpdateStats, MapError> {
        let geo = FrameGeometry::new(depth, self.sensor(), *pose)?;
        self.update_geometry(rgb, &geo, payload)
    }
    /// ModNav's `get_map`.
    fn get_map(&self) -> MapLayers<'_>;
    /// ModNav's `reset`: forget everything (new episode).
    fn reset(&mut self);
    /// ModNav's `visualize_map`: a top-down picture, x (forward) up, y (left) to the left.
    fn visualize_map(&self) -> Rgb8;
    /// Configuration and fidelity switches, recorded in run metadata.
    fn metadata(&self) -> serde_json::Value;
}

/// A frontier: its cells and a waypoint.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Frontier {
    /// Cells of the frontier group.
    pub cells: Vec<Cell>,
    /// Waypoint cell (the group cell nearest to the group's centroid).
    pub waypoint: Cell,
    /// Waypoint in metres (map frame).
    pub xy: (f32, f32),
}

/// Maps that produce frontiers.
pub trait FrontierSource {
    /// Navigable cells (unknown counts as navigable).
    fn navigable(&self) -> &BitGrid;
    /// Explored cells.
    fn explored(&self) -> &BitGrid;
    /// Current frontiers.
    fn frontiers(&self) -> Vec<Frontier>;
}

/// Maps that score places.
pub trait GoalScorer {
    /// The `k` best cells (score descending, ties by cell index ascending), with metric centres.
    fn top_k(&self, k: usize) -> Vec<(Cell, (f32, f32), f32)>;
    /// A score for the place `(x, y)` (method-specific rule), `None` when nothing is known there.
    fn score_near(&self, x: f32, y: f32, radius_m: f32) -> Option<f32>;
}

/// Maps that take a query (text and/or image embeddings).
pub trait Queryable {
    /// Sets the query used by [`GoalScorer`].
    fn set_query(&mut self, query: Query) -> Result<(), MapError>;
}

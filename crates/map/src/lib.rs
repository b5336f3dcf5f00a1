//! ModNav mappers behind one interface ([`Mapper`]): VLFM's obstacle/frontier map
//! ([`ObstacleMap`]) and value map ([`ValueMap`]), SemExp's 2D semantic map ([`SemanticMap`]),
//! and IMPRINT's sparse embedding grid ([`EmbeddingGridMap`]).
//!
//! Mappers consume observations only (RGB, depth in metres, the camera pose in the episodic map
//! frame, an optional payload); they never see the simulator. One shared geometry step
//! ([`FrameGeometry`]) back-projects each frame once. Grids state their rounding ([`GridSpec`]);
//! points outside a map are counted and dropped, never wrapped.
//!
//! * [`interface`] — [`Mapper`] and the capability traits ([`FrontierSource`], [`GoalScorer`],
//!   [`Queryable`]); [`query`] — the [`Query`] they take; [`error`] — [`MapError`].
//! * [`geometry`] — the per-frame back-projection and the shared geometry (cone confidence,
//!   polygon clipping); [`grid`], [`raster`], [`frontier`] — grids, rasterising, frontiers.
//! * [`obstacle`], [`value`], [`semantic`], [`embedding`] — the four mappers; [`viz`] — pictures.
//! * [`bench`] — update times and memory (`modnav bench map`).

pub mod bench;
pub mod bench_frames;
pub mod embedding;
pub mod error;
pub mod frontier;
pub mod geometry;
pub mod grid;
pub mod interface;
pub mod obstacle;
pub mod query;
pub mod raster;
pub mod semantic;
pub mod value;
pub mod viz;

pub use embedding::{EmbeddingGridConfig, EmbeddingGridMap, PlaceScore, UpdateRule};
pub use error::MapError;
pub use geometry::{CameraPose, FrameGeometry, SensorSpec};
pub use grid::{BitGrid, Cell, Centring, F32Grid, GridSpec};
pub use interface::{
    Frontier, FrontierSource, GoalScorer, LayerView, MapLayers, Mapper, Payload, Queryable, UpdateStats,
};
pub use obstacle::{ObstacleMap, ObstacleMapConfig};
pub use query::{Query, QueryMode, Reduction};
pub use semantic::{SemanticMap, SemanticMapConfig};
pub use value::{ValueMap, ValueMapConfig};

//! ModNav mappers behind one interface ([`Mapper`]): VLFM's obstacle/frontier map
//! ([`ObstacleMap`]) and value map ([`ValueMap`]), SemExp's 2D semantic map ([`SemanticMap`]),
//! and IMPRINT's sparse embedding grid ([`EmbeddingGridMap`]).
//!
//! Mappers consume observations only (RGB, depth in metres, the camera pose in the episodic map
//! frame, an optional payload); they never see the simulator. One shared geometry step
//! ([`FrameGeometry`]) back-projects each frame once. Grids state their rounding ([`GridSpec`]);
//! points outside a map are counted and dropped, never wrapped.

pub mod bench_frames;
pub mod embedding;
pub mod frontier;
pub mod geometry;
pub mod grid;
pub mod interface;
pub mod obstacle;
pub mod raster;
pub mod semantic;
pub mod value;
pub mod viz;

pub use embedding::{EmbeddingGridConfig, EmbeddingGridMap, Query, Reduction, UpdateRule};
pub use geometry::{CameraPose, FrameGeometry, SensorSpec};
pub use grid::{BitGrid, Cell, Centring, F32Grid, GridSpec};
pub use interface::{
    Frontier, FrontierSource, GoalScorer, LayerView, MapError, MapLayers, Mapper, Payload, Queryable, UpdateStats,
};
pub use obstacle::{ObstacleMap, ObstacleMapConfig};
pub use semantic::{SemanticMap, SemanticMapConfig};
pub use value::{ValueMap, ValueMapConfig};

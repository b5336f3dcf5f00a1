//! Scenes for modnav: loaders that all produce one [`Scene`] in the Habitat world frame, and the
//! synthetic apartment generator that writes Habitat scene datasets.
//!
//! * [`load_scene`] — any supported file: `.glb/.gltf` ([`gltf`], including gltfpack's meshopt,
//!   quantization and KTX2), `.obj` ([`obj`]), `.scene_instance.json` ([`habitat`]).
//! * [`synth`] — `modnav scene gen`: multi-room apartments written as HSSD-style datasets.
//! * [`convert`] — `modnav assets convert`: rewrites KTX2 textures as PNG with `basisu`.
//! * [`model`] — the [`Scene`], [`Mesh`], [`Material`], [`ObjectInstance`] types;
//!   [`Scene::collision_triangles`] is what a navmesh is built from.
//! * [`export`] — triangle soups (a navmesh's surface) as GLB; [`bench`] — load times.

pub mod asset;
pub mod bench;
pub mod convert;
pub mod error;
pub mod export;
pub mod gltf;
pub mod habitat;
pub mod load;
pub mod model;
pub mod obj;
pub mod synth;

pub use asset::load_asset;
pub use error::{Result, SceneError};
pub use load::load_scene;
pub use model::{
    Aabb, Asset, Material, Mesh, MotionType, ObjectInstance, Owner, Region, Scene, Texture, TranslationOrigin,
};

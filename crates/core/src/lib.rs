//! Core types shared by every modnav crate: the Habitat world frame, poses and the two quaternion
//! orders, camera intrinsics, image buffers, the episodic map frame used by mappers, and errors.
//!
//! Nothing here depends on a heavy library; every other crate depends on this one.
//!
//! * [`frame`] — world-frame axes and the **only** place quaternions are converted between the
//!   scene-instance order `[w,x,y,z]` and the episode order `[x,y,z,w]`.
//! * [`pose`] — [`Pose`] in the world frame and [`MapPose`] in the episodic map frame.
//! * [`camera`] — [`Intrinsics`] from a horizontal field of view and a resolution.
//! * [`image`] — [`Image`] buffers: [`Rgb8`], [`DepthF32`] (metres), [`SemanticU32`].
//! * [`error`] — [`InputError`], naming file, field and what was expected.
//! * [`rng`] — [`Rng`], the seedable generator behind every random choice.
//! * [`hash`] — [`fnv1a`], the stable content hash behind every cache key.
//! * [`fs`] — [`fs::write_atomic`] (whole files or nothing), [`fs::cache_dir`] (the one cache-folder
//!   rule), [`fs::peak_rss_bytes`].
//! * [`vector`] — [`cosine`], [`vector::normalize`]: embedding arithmetic.
//! * [`npy`] — NumPy `.npy` arrays; [`image::encode_png`] — the one PNG writer.
//! * [`draw`] — the drawing toolkit of every picture (marks, colours, scale bars).
//! * [`mesh`] — [`TriangleSoup`], what navmeshes are built from and exporters write.

pub mod camera;
pub mod draw;
pub mod error;
pub mod frame;
pub mod fs;
pub mod hash;
pub mod image;
pub mod mesh;
pub mod npy;
pub mod pose;
pub mod rng;
pub mod vector;

pub use camera::Intrinsics;
pub use error::{InputError, Result};
pub use frame::{quat_from_episode, quat_from_scene_instance, quat_to_episode, quat_to_scene_instance};
pub use fs::{write_atomic, FileError};
pub use glam;
pub use hash::{fnv1a, Fnv1a};
pub use image::{encode_png, linear_to_srgb, srgb_to_linear, DepthF32, Image, Rgb8, SemanticU32};
pub use mesh::TriangleSoup;
pub use pose::{MapPose, Pose};
pub use rng::Rng;
pub use vector::cosine;

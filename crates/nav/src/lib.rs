//! The navigable surface of a scene, built from its triangles (a [`TriangleSoup`]:
//! `Scene::collision_triangles` in `modnav_scene`; this crate never sees a scene), and the
//! queries every ObjectNav metric needs: snapping, navigability, islands, seeded random points,
//! geodesic distances and paths (point to point and to many goals), and `try_step`, with one of
//! two rule sets ([`Fidelity`]):
//!
//! * `habitat` ([`habitat`]) — habitat-sim's: Recast's voxel pipeline with habitat-sim's settings
//!   and Detour's queries; the evaluation default.
//! * `physical` ([`NavMesh::build`]) — modnav's exact rules: heightfield voxelisation with float
//!   heights ([`heightfield`]), filters, links, erosion by the agent radius, islands ([`navmesh`]),
//!   exact any-angle geodesics over a corner visibility graph ([`query`]).
//!
//! * [`NavSettings`] — habitat-sim's NavMeshSettings (names, defaults, JSON) and the fidelity.
//! * [`Navigator`] — every query, whichever the fidelity: [`Navigator::build`],
//!   [`Navigator::geodesic_distance`], [`Navigator::find_path`], [`Navigator::try_step`].
//! * [`io`] — the navmesh file format and cache ([`io::load_or_build`]), the surface as triangles.
//! * [`picture`] — top-down pictures (islands, geometry, scale bar).

pub mod bench;
pub mod habitat;
pub mod heightfield;
pub mod io;
pub mod navigator;
pub mod navmesh;
pub mod picture;
pub mod query;
pub mod settings;

pub use navigator::Navigator;
pub use navmesh::{NavMesh, Node};
pub use query::{CornerGraph, Path};
pub use settings::{Fidelity, NavSettings};

pub use modnav_core::TriangleSoup;

/// Why a navmesh could not be built or queried.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NavError {
    /// Bad settings.
    #[error("navmesh settings: {0}")]
    Settings(String),
    /// The scene has no navigable surface with these settings.
    #[error("no navigable surface: {0}")]
    NoSurface(String),
}

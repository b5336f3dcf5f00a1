//! The navigable surface of a scene, built with parry3d from its triangles (a [`TriangleSoup`]:
//! `Scene::collision_triangles` in `modnav_scene`; this crate never sees a scene), and the
//! queries every ObjectNav metric needs: snapping, navigability, islands, seeded random points,
//! any-angle geodesic distances and paths (point to point and to many goals), and `try_step`.
//!
//! * [`NavSettings`] — habitat-sim's NavMeshSettings (names, defaults, JSON).
//! * [`NavMesh::build`] — heightfield voxelisation ([`heightfield`]), walkable spans, filters,
//!   links, erosion by the agent radius, small pieces dropped, islands ([`navmesh`]).
//! * [`Navigator`] — a navmesh with its corner visibility graph: [`Navigator::geodesic_distance`],
//!   [`Navigator::geodesic_distance_to_any`], [`Navigator::find_path`] ([`query`]).
//! * [`io`] — the navmesh file format and cache ([`io::load_or_build`]), the surface as triangles.
//! * [`picture`] — top-down pictures (islands, geometry, scale bar).

pub mod bench;
pub mod heightfield;
pub mod io;
pub mod navmesh;
pub mod picture;
pub mod query;
pub mod settings;

pub use navmesh::{NavMesh, Node};
pub use query::{CornerGraph, Path};
pub use settings::NavSettings;

use glam::Vec3;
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

/// A navmesh and its corner visibility graph, ready for geodesic queries.
#[derive(Debug, Clone)]
pub struct Navigator {
    /// The navigable surface.
    pub mesh: NavMesh,
    /// The corner visibility graph.
    pub graph: CornerGraph,
}

impl Navigator {
    /// Wraps a navmesh, building its visibility graph.
    pub fn new(mesh: NavMesh) -> Self {
        let graph = mesh.corner_graph();
        Self { mesh, graph }
    }

    /// Geodesic distance between `a` and `b` (both snapped first); infinity when unreachable.
    pub fn geodesic_distance(&self, a: Vec3, b: Vec3) -> f32 {
        self.find_path(a, b).length
    }

    /// Geodesic distance from `a` to the nearest of `goals`; infinity when none is reachable.
    pub fn geodesic_distance_to_any(&self, a: Vec3, goals: &[Vec3]) -> f32 {
        self.mesh.shortest_path_to_any(&self.graph, a, goals).0.length
    }

    /// The shortest path from `a` to `b` as a world polyline (endpoints snapped, as habitat-sim's `find_path`).
    pub fn find_path(&self, a: Vec3, b: Vec3) -> Path {
        self.mesh.shortest_path_to_any(&self.graph, a, &[b]).0
    }
}

//! [`Navigator`]: every navigation query the simulator, the metrics and the dataset builder ask,
//! answered by the navmesh of the settings' [`Fidelity`]: habitat-sim's polygon navmesh with
//! Detour's rules ([`crate::habitat`]) or modnav's exact cell navmesh with any-angle geodesics
//! ([`NavMesh`] + [`CornerGraph`]).

use crate::habitat::{self, PolyMesh};
use crate::navmesh::NavMesh;
use crate::query::{CornerGraph, Path};
use crate::settings::{Fidelity, NavSettings};
use crate::{NavError, TriangleSoup};
use glam::Vec3;
use modnav_core::Rng;

/// A navmesh ready for queries.
#[derive(Debug, Clone)]
pub struct Navigator {
    surface: Surface,
}

#[derive(Debug, Clone)]
enum Surface {
    Physical { mesh: NavMesh, graph: CornerGraph },
    Habitat(PolyMesh),
}

impl Navigator {
    /// Wraps a `physical` cell navmesh, building its corner visibility graph.
    pub fn new(mesh: NavMesh) -> Self {
        let graph = mesh.corner_graph();
        Self { surface: Surface::Physical { mesh, graph } }
    }

    /// Wraps a `habitat` polygon navmesh.
    pub fn habitat(mesh: PolyMesh) -> Self {
        Self { surface: Surface::Habitat(mesh) }
    }

    /// Builds the navmesh of `soup` with `settings` (its fidelity decides which).
    pub fn build(soup: &TriangleSoup, settings: &NavSettings) -> Result<Self, NavError> {
        match settings.fidelity {
            Fidelity::Physical => Ok(Self::new(NavMesh::build(soup, settings)?)),
            Fidelity::Habitat => Ok(Self::habitat(habitat::build(&soup.positions, &soup.triangles, settings)?)),
        }
    }

    /// The settings it was built with.
    pub fn settings(&self) -> &NavSettings {
        match &self.surface {
            Surface::Physical { mesh, .. } => &mesh.settings,
            Surface::Habitat(m) => &m.settings,
        }
    }

    /// Its fidelity.
    pub fn fidelity(&self) -> Fidelity {
        match &self.surface {
            Surface::Physical { .. } => Fidelity::Physical,
            Surface::Habitat(_) => Fidelity::Habitat,
        }
    }

    /// The `physical` cell navmesh, if that is what this is.
    pub fn cells(&self) -> Option<&NavMesh> {
        match &self.surface {
            Surface::Physical { mesh, .. } => Some(mesh),
            Surface::Habitat(_) => None,
        }
    }

    /// The `physical` corner visibility graph, if this is a cell navmesh.
    pub fn corner_graph(&self) -> Option<&CornerGraph> {
        match &self.surface {
            Surface::Physical { graph, .. } => Some(graph),
            Surface::Habitat(_) => None,
        }
    }

    /// The `habitat` polygon navmesh, if that is what this is.
    pub fn polys(&self) -> Option<&PolyMesh> {
        match &self.surface {
            Surface::Habitat(m) => Some(m),
            Surface::Physical { .. } => None,
        }
    }

    /// The navmesh point nearest to `p` and its island (habitat: `findNearestPoly` with
    /// half-extents (2, 4, 2), polygons right below or above within the climb first).
    pub fn snap(&self, p: Vec3) -> Option<(Vec3, usize)> {
        match &self.surface {
            Surface::Physical { mesh, .. } => mesh.snap(p).map(|(q, n)| (q, mesh.island[n as usize] as usize)),
            Surface::Habitat(m) => m.project(p).map(|(r, q)| (q, m.polys[r as usize].island as usize)),
        }
    }

    /// [`Navigator::snap`] without the island.
    pub fn snap_point(&self, p: Vec3) -> Option<Vec3> {
        self.snap(p).map(|s| s.0)
    }

    /// habitat-sim's `isNavigable` (habitat: the snapped point within 0.5 m in height and 1 cm in
    /// xz; physical: [`NavMesh::is_navigable`]).
    pub fn is_navigable(&self, p: Vec3) -> bool {
        match &self.surface {
            Surface::Physical { mesh, .. } => mesh.is_navigable(p),
            Surface::Habitat(_) => {
                self.snap(p).is_some_and(|(q, _)| (q.y - p.y).abs() <= 0.5 && (q.x - p.x).hypot(q.z - p.z) <= 0.01)
            }
        }
    }

    /// The island of the navmesh point nearest to `p`.
    pub fn island_of(&self, p: Vec3) -> Option<usize> {
        self.snap(p).map(|s| s.1)
    }

    /// Number of islands.
    pub fn num_islands(&self) -> usize {
        match &self.surface {
            Surface::Physical { mesh, .. } => mesh.num_islands(),
            Surface::Habitat(m) => m.num_islands(),
        }
    }

    /// Island `i`'s area, m² (habitat: the 3-D area habitat-sim's island system adds up; physical:
    /// plan area).
    pub fn island_area(&self, i: usize) -> f32 {
        match &self.surface {
            Surface::Physical { mesh, .. } => mesh.island_area(i),
            Surface::Habitat(m) => m.island_areas.get(i).copied().unwrap_or(0.0),
        }
    }

    /// Walkable plan (xz) area, m².
    pub fn area(&self) -> f32 {
        match &self.surface {
            Surface::Physical { mesh, .. } => mesh.area(),
            Surface::Habitat(m) => m.plan_area(),
        }
    }

    /// Plan (xz) area of each island, m².
    pub fn island_plan_areas(&self) -> Vec<f32> {
        match &self.surface {
            Surface::Physical { mesh, .. } => (0..mesh.num_islands()).map(|i| mesh.island_area(i)).collect(),
            Surface::Habitat(m) => m.island_plan_areas(),
        }
    }

    /// Walkable 3-D area, m² (physical: the plan area of its flat cells).
    pub fn area_3d(&self) -> f32 {
        match &self.surface {
            Surface::Physical { mesh, .. } => mesh.area(),
            Surface::Habitat(m) => m.area_3d(),
        }
    }

    /// A seeded random navigable point (on `island` when given), uniform over the surface.
    pub fn random_navigable_point(&self, rng: &mut Rng, island: Option<usize>) -> Option<Vec3> {
        match &self.surface {
            Surface::Physical { mesh, .. } => mesh.random_navigable_point(rng, island),
            Surface::Habitat(m) => habitat::random_point(m, rng, island),
        }
    }

    /// The shortest path from `a` to the nearest of `goals` and which goal (habitat: each goal's
    /// Detour path, the shortest kept, as habitat-sim's multi-goal search).
    pub fn shortest_path_to_any(&self, a: Vec3, goals: &[Vec3]) -> (Path, Option<usize>) {
        match &self.surface {
            Surface::Physical { mesh, graph } => mesh.shortest_path_to_any(graph, a, goals),
            Surface::Habitat(m) => habitat::shortest_path_to_any(m, a, goals),
        }
    }

    /// Geodesic distance between `a` and `b`; infinity when unreachable.
    pub fn geodesic_distance(&self, a: Vec3, b: Vec3) -> f32 {
        self.find_path(a, b).length
    }

    /// Geodesic distance from `a` to the nearest of `goals`; infinity when none is reachable.
    pub fn geodesic_distance_to_any(&self, a: Vec3, goals: &[Vec3]) -> f32 {
        self.shortest_path_to_any(a, goals).0.length
    }

    /// The shortest path from `a` to `b` (habitat: Detour's straight path between the requested
    /// points; physical: the exact any-angle path between the snapped points).
    pub fn find_path(&self, a: Vec3, b: Vec3) -> Path {
        self.shortest_path_to_any(a, &[b]).0
    }

    /// One step from `from` towards `to` (habitat: habitat-sim's `tryStep`; physical:
    /// [`NavMesh::try_step`]); `sliding` slides along walls instead of stopping at them.
    pub fn try_step(&self, from: Vec3, to: Vec3, sliding: bool) -> Vec3 {
        match &self.surface {
            Surface::Physical { mesh, .. } => mesh.try_step(from, to, sliding),
            Surface::Habitat(m) => habitat::step::try_step(m, from, to, sliding),
        }
    }

    /// Distance from `p` to the nearest obstacle within `max_search` (habitat: `findDistanceToWall`
    /// from the snapped point, `max_search` when none; infinity when `p` does not snap).
    pub fn distance_to_closest_obstacle(&self, p: Vec3, max_search: f32) -> f32 {
        match &self.surface {
            Surface::Physical { mesh, .. } => mesh.distance_to_closest_obstacle(p, max_search),
            Surface::Habitat(m) => match m.project(p) {
                Some((r, q)) => habitat::step::distance_to_wall(m, r, q, max_search),
                None => f32::INFINITY,
            },
        }
    }

    /// Floor points covering the navmesh and their islands: every cell (physical), or a lattice of
    /// the cell size over every enabled polygon (habitat).
    pub fn floor_points(&self) -> Vec<(usize, Vec3)> {
        match &self.surface {
            Surface::Physical { mesh, .. } => {
                (0..mesh.nodes.len()).map(|i| (mesh.island[i] as usize, mesh.node_point(i as u32))).collect()
            }
            Surface::Habitat(m) => habitat::lattice_points(m, m.settings.cell_size),
        }
    }

    /// Heap bytes of the navmesh (and graph).
    pub fn heap_bytes(&self) -> usize {
        match &self.surface {
            Surface::Physical { mesh, graph } => mesh.heap_bytes() + graph.corners.len() * 16,
            Surface::Habitat(m) => m.heap_bytes(),
        }
    }
}

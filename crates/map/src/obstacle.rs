//! VLFM's obstacle map: obstacles from a height band, navigable = not (obstacles dilated by the
//! agent radius), explored from the field-of-view sector, frontiers.
//!
//! **Explored area (fixed).** Each update casts rays across the horizontal field of view from the
//! camera, out to `max_depth`, and marks every cell a ray crosses before it reaches an obstacle
//! cell. VLFM instead keeps the connected piece of (sector ∩ navigable) nearest the agent, which
//! reveals nothing when the agent stands in the dilated buffer zone around an obstacle (within
//! the agent radius of a wall: "contour more than 3 px away") and nothing when no obstacle is in
//! the cone. Both quirks are available behind [`Fidelity`] switches, off by default and reported
//! by [`Mapper::metadata`].

use crate::error::MapError;
use crate::frontier;
use crate::geometry::{FrameGeometry, SensorSpec};
use crate::grid::{BitGrid, Cell, Centring, GridSpec};
use crate::interface::{Frontier, FrontierSource, LayerView, MapLayers, Mapper, Payload, UpdateStats};
use crate::raster;
use modnav_core::Rgb8;
use serde::{Deserialize, Serialize};

/// VLFM behaviours reproduced on request (all off = fixed behaviour).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Fidelity {
    /// Reveal nothing when no obstacle lies in the view cone (VLFM `reveal_fog_of_war`).
    pub explored_needs_obstacle: bool,
    /// Reveal nothing when the agent stands in the dilated buffer zone (the thesis' explored-area bug).
    pub buffer_zone_reveals_nothing: bool,
}

/// Obstacle map configuration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ObstacleMapConfig {
    /// The grid.
    pub grid: GridSpec,
    /// The depth sensor.
    pub sensor: SensorSpec,
    /// Lowest point height that counts as an obstacle (metres above the start's floor).
    pub min_height: f32,
    /// Highest point height that counts as an obstacle.
    pub max_height: f32,
    /// Agent radius (metres); obstacles are dilated by a square of `int(2r/cell)` (made odd) cells.
    pub agent_radius: f32,
    /// Unexplored pockets smaller than this (m²) yield no frontier.
    pub pocket_area_m2: f32,
    /// VLFM quirks.
    pub fidelity: Fidelity,
}

impl ObstacleMapConfig {
    /// VLFM's HM3D preset: 5 cm cells over 50 m, band 0.61–0.88 m, radius 0.18 m, pockets 1.5 m².
    pub fn vlfm_hm3d(sensor: SensorSpec) -> Self {
        Self {
            grid: GridSpec::centred(0.05, 50.0, Centring::Corner),
            sensor,
            min_height: 0.61,
            max_height: 0.88,
            agent_radius: 0.18,
            pocket_area_m2: 1.5,
            fidelity: Fidelity::default(),
        }
    }

    /// The dilation kernel side in cells (VLFM: `int(2r/cell)`, +1 if even).
    pub fn kernel(&self) -> usize {
        let k = (2.0 * self.agent_radius / self.grid.cell_m + 1e-4) as usize;
        if k.is_multiple_of(2) {
            k + 1
        } else {
            k
        }
    }
}

/// VLFM's obstacle / navigable / explored / frontier map.
#[derive(Debug, Clone)]
pub struct ObstacleMap {
    cfg: ObstacleMapConfig,
    obstacles: BitGrid,
    navigable: BitGrid,
    explored: BitGrid,
    trajectory: Vec<(f32, f32)>,
    extent: Option<(Cell, Cell)>,
    revision: u64,
}

fn grow(extent: &mut Option<(Cell, Cell)>, c: Cell, r: i32) {
    let (lo, hi) = (Cell { ix: c.ix - r, iy: c.iy - r }, Cell { ix: c.ix + r, iy: c.iy + r });
    *extent = Some(match *extent {
        None => (lo, hi),
        Some((a, b)) => {
            (Cell { ix: a.ix.min(lo.ix), iy: a.iy.min(lo.iy) }, Cell { ix: b.ix.max(hi.ix), iy: b.iy.max(hi.iy) })
        }
    });
}

impl ObstacleMap {
    /// An empty map.
    pub fn new(cfg: ObstacleMapConfig) -> Self {
        let spec = cfg.grid;
        Self {
            cfg,
            obstacles: BitGrid::new(spec),
            navigable: BitGrid { spec, data: vec![true; spec.len()] },
            explored: BitGrid::new(spec),
            trajectory: Vec::new(),
            extent: None,
            revision: 0,
        }
    }

    /// Counts the updates that changed a cell of any layer: while it stays the same, so do the
    /// layers and [`FrontierSource::frontiers`] (a policy keeps its last frontiers until it moves).
    pub fn revision(&self) -> u64 {
        self.revision
    }

    /// The configuration.
    pub fn config(&self) -> &ObstacleMapConfig {
        &self.cfg
    }

    /// The bounding box (inclusive, possibly past the grid's edges) of every cell the map has
    /// changed: outside it every cell is navigable and unexplored. `None` before the first update.
    pub fn extent(&self) -> Option<(Cell, Cell)> {
        self.extent
    }

    /// Marks the cell under map point `(x, y)` as an obstacle (dilated like a depth point's), e.g.
    /// where a step collided with something depth did not show; returns whether it changed.
    pub fn mark_obstacle(&mut self, x: f32, y: f32) -> bool {
        let Some(c) = self.cfg.grid.cell_of(x, y) else { return false };
        if self.obstacles.get(c) != Some(false) {
            return false;
        }
        let k = self.cfg.kernel();
        self.obstacles.set(c, true);
        raster::stamp(&mut self.navigable, c, k, false);
        grow(&mut self.extent, c, ((k | 1) / 2) as i32);
        self.revision += 1;
        true
    }

    /// Raw obstacle cells.
    pub fn obstacles(&self) -> &BitGrid {
        &self.obstacles
    }

    /// Marks the cells visible from the camera this frame; returns how many became explored.
    fn reveal(&mut self, geo: &FrameGeometry) -> usize {
        let spec = self.cfg.grid;
        let (x, y, yaw) = (geo.pose.x, geo.pose.y, geo.pose.yaw);
        let hfov = geo.sensor.intrinsics.hfov;
        let range = geo.sensor.max_depth;
        if self.cfg.fidelity.buffer_zone_reveals_nothing
            && spec.cell_of(x, y).and_then(|c| self.navigable.get(c)) == Some(false)
        {
            return 0;
        }
        if self.cfg.fidelity.explored_needs_obstacle {
            let any = raster::sector_cells(&spec, x, y, yaw, hfov, range)
                .into_iter()
                .any(|c| self.navigable.get(c) == Some(false));
            if !any {
                return 0;
            }
        }
        let n_rays = ((hfov * range) / (spec.cell_m * 0.5)).ceil().max(2.0) as usize;
        let mut newly = 0;
        for i in 0..=n_rays {
            let a = yaw - hfov / 2.0 + hfov * i as f32 / n_rays as f32;
            let (obstacles, explored, extent) = (&self.obstacles, &mut self.explored, &mut self.extent);
            raster::march_exact(&spec, x, y, a, range, |c| {
                if obstacles.get(c) == Some(true) {
                    return false;
                }
                if explored.get(c) == Some(false) {
                    explored.set(c, true);
                    grow(extent, c, 0);
                    newly += 1;
                }
                true
            });
        }
        newly
    }
}

impl Mapper for ObstacleMap {
    fn name(&self) -> &'static str {
        "vlfm_obstacle"
    }

    fn sensor(&self) -> &SensorSpec {
        &self.cfg.sensor
    }

    fn update_geometry(
        &mut self,
        _rgb: &Rgb8,
        geo: &FrameGeometry,
        _payload: &Payload<'_>,
    ) -> Result<UpdateStats, MapError> {
        let mut stats = UpdateStats { points: geo.points.len(), ..Default::default() };
        let k = self.cfg.kernel();
        for p in &geo.points {
            if p.p.z < self.cfg.min_height || p.p.z > self.cfg.max_height {
                continue;
            }
            match self.cfg.grid.cell_of(p.p.x, p.p.y) {
                Some(c) => {
                    if self.obstacles.get(c) == Some(false) {
                        self.obstacles.set(c, true);
                        stats.cells_written += 1;
                        // Navigable is the complement of the dilated obstacles: clear the block.
                        raster::stamp(&mut self.navigable, c, k, false);
                        grow(&mut self.extent, c, ((k | 1) / 2) as i32);
                    }
                }
                None => stats.dropped_outside += 1,
            }
        }
        stats.cells_written += self.reveal(geo);
        if stats.cells_written > 0 {
            self.revision += 1;
        }
        self.trajectory.push((geo.pose.x, geo.pose.y));
        Ok(stats)
    }

    fn get_map(&self) -> MapLayers<'_> {
        MapLayers {
            spec: self.cfg.grid,
            layers: vec![
                LayerView::Bool("obstacles", &self.obstacles),
                LayerView::Bool("navigable", &self.navigable),
                LayerView::Bool("explored", &self.explored),
            ],
            bytes: self.obstacles.bytes() + self.navigable.bytes() + self.explored.bytes(),
        }
    }

    fn reset(&mut self) {
        *self = Self::new(self.cfg);
    }

    fn visualize_map(&self) -> Rgb8 {
        let mut canvas = crate::viz::Canvas::new(self.cfg.grid, &[&self.explored, &self.obstacles]);
        canvas.paint(|c| {
            if self.obstacles.get(c) == Some(true) {
                Some([20, 20, 20])
            } else if self.navigable.get(c) == Some(false) {
                Some([110, 110, 110])
            } else if self.explored.get(c) == Some(true) {
                Some([190, 220, 250])
            } else {
                None
            }
        });
        for f in self.frontiers() {
            for c in &f.cells {
                canvas.cell(*c, [220, 40, 40]);
            }
            canvas.dot(f.xy, [200, 0, 200]);
        }
        canvas.path(&self.trajectory, [30, 130, 30]);
        canvas.finish()
    }

    fn metadata(&self) -> serde_json::Value {
        serde_json::json!({"mapper": self.name(), "config": self.cfg, "kernel_cells": self.cfg.kernel(),
                           "explored_rule": "ray cast to the first obstacle cell across the hfov, out to max_depth"})
    }
}

impl FrontierSource for ObstacleMap {
    fn navigable(&self) -> &BitGrid {
        &self.navigable
    }

    fn explored(&self) -> &BitGrid {
        &self.explored
    }

    fn frontiers(&self) -> Vec<Frontier> {
        // Only the changed window can hold frontiers (a margin of 2 cells keeps the result equal to
        // the whole-grid computation, see `frontier::frontiers_in`).
        match self.extent {
            None => Vec::new(),
            Some((lo, hi)) => frontier::frontiers_in(
                &self.navigable,
                &self.explored,
                self.cfg.pocket_area_m2,
                (Cell { ix: lo.ix - 2, iy: lo.iy - 2 }, Cell { ix: hi.ix + 2, iy: hi.iy + 2 }),
            ),
        }
    }
}

/// The frontier cell nearest `c` (for tests and policies).
pub fn nearest_frontier(fs: &[Frontier], c: Cell) -> Option<&Frontier> {
    fs.iter().min_by_key(|f| (f.waypoint.ix - c.ix).pow(2) + (f.waypoint.iy - c.iy).pow(2))
}

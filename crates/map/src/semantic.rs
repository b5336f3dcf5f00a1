//! SemExp's 2D semantic map: points binned by height into obstacle, explored and C category
//! channels, thresholded per frame and fused by element-wise max (nothing is ever cleared).
//!
//! Channels: 0 obstacle, 1 explored, 2 current location, 3 past locations, 4.. categories.
//! Obstacles and categories come only from points inside the obstacle height band; explored from
//! points at any height. SemExp integrates relative pose deltas itself ([`compose_delta`],
//! [`SemanticMap::update_relative`]); absolute poses work through [`Mapper::update_map`].
//! Depth enters in metres: SemExp's de-normalisation error (50 + 500·dₙ cm) is not reproduced.

use crate::error::MapError;
use crate::geometry::{CameraPose, FrameGeometry, SensorSpec};
use crate::grid::{BitGrid, Cell, Centring, F32Grid, GridSpec};
use crate::interface::{LayerView, MapLayers, Mapper, Payload, UpdateStats};
use modnav_core::{pose::wrap_angle, DepthF32, Rgb8};
use serde::{Deserialize, Serialize};

/// Semantic map configuration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SemanticMapConfig {
    /// The grid.
    pub grid: GridSpec,
    /// The depth sensor.
    pub sensor: SensorSpec,
    /// Obstacle band: lowest height (metres).
    pub min_height: f32,
    /// Obstacle band: highest height (metres, exclusive).
    pub max_height: f32,
    /// Number of category channels.
    pub num_categories: usize,
    /// Points per cell and frame for a full obstacle (SemExp `map_pred_threshold`).
    pub map_threshold: f32,
    /// Points per cell and frame for full explored (`exp_pred_threshold`).
    pub explored_threshold: f32,
    /// Points per cell and frame for a full category (`cat_pred_threshold`).
    pub category_threshold: f32,
}

impl SemanticMapConfig {
    /// SemExp's preset: 5 cm over 24 m, band 0.25–0.88 m, 16 categories, thresholds 1/1/5.
    pub fn semexp(sensor: SensorSpec) -> Self {
        Self {
            grid: GridSpec::centred(0.05, 24.0, Centring::Corner),
            sensor,
            min_height: 0.25,
            max_height: 0.88,
            num_categories: 16,
            map_threshold: 1.0,
            explored_threshold: 1.0,
            category_threshold: 5.0,
        }
    }
}

/// SemExp's pose update from a relative delta `(dx forward, dy left, dθ)` in the agent's frame.
pub fn compose_delta(pose: (f32, f32, f32), delta: (f32, f32, f32)) -> (f32, f32, f32) {
    let (x, y, o) = pose;
    let (dx, dy, dt) = delta;
    let (s, c) = o.sin_cos();
    (x + dx * c - dy * s, y + dx * s + dy * c, wrap_angle(o + dt))
}

/// SemExp's semantic map.
#[derive(Debug, Clone)]
pub struct SemanticMap {
    cfg: SemanticMapConfig,
    channels: Vec<F32Grid>,
    pose: (f32, f32, f32),
    trajectory: Vec<(f32, f32)>,
}

const NAMES: [&str; 4] = ["obstacle", "explored", "current_location", "past_locations"];

impl SemanticMap {
    /// An empty map with the agent at the origin.
    pub fn new(cfg: SemanticMapConfig) -> Self {
        Self {
            cfg,
            channels: (0..4 + cfg.num_categories).map(|_| F32Grid::new(cfg.grid)).collect(),
            pose: (0.0, 0.0, 0.0),
            trajectory: Vec::new(),
        }
    }

    /// Channel `i` (0 obstacle, 1 explored, 2 current, 3 past, 4 + k category k).
    pub fn channel(&self, i: usize) -> &F32Grid {
        &self.channels[i]
    }

    /// The pose integrated from deltas (x, y, yaw).
    pub fn pose(&self) -> (f32, f32, f32) {
        self.pose
    }

    /// SemExp's update: integrate `delta`, then map the frame from the integrated pose.
    pub fn update_relative(
        &mut self,
        rgb: &Rgb8,
        depth: &DepthF32,
        camera_height: f32,
        delta: (f32, f32, f32),
        payload: &Payload<'_>,
    ) -> Result<UpdateStats, MapError> {
        let p = compose_delta(self.pose, delta);
        let pose = CameraPose::level(p.0, p.1, camera_height, p.2);
        let geo = FrameGeometry::new(depth, &self.cfg.sensor, pose)?;
        self.update_geometry(rgb, &geo, payload)
    }
}

impl Mapper for SemanticMap {
    fn name(&self) -> &'static str {
        "semexp_semantic"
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
        let mask = match payload {
            Payload::None => None,
            Payload::ClassMask(m) => {
                let k = geo.sensor.intrinsics;
                if m.width != k.width || m.height != k.height {
                    return Err(MapError::Payload(format!(
                        "class mask is {}x{}, depth is {}x{}",
                        m.width, m.height, k.width, k.height
                    )));
                }
                Some(*m)
            }
            _ => return Err(MapError::Payload("the semantic map takes Payload::ClassMask or Payload::None".into())),
        };
        let spec = self.cfg.grid;
        let nc = self.cfg.num_categories;
        let mut obstacle = vec![0f32; spec.len()];
        let mut explored = vec![0f32; spec.len()];
        let mut cats: Vec<Vec<f32>> = vec![Vec::new(); nc];
        let mut stats = UpdateStats { points: geo.points.len(), ..Default::default() };
        for p in &geo.points {
            let Some(c) = spec.cell_of(p.p.x, p.p.y) else {
                stats.dropped_outside += 1;
                continue;
            };
            let i = spec.index(c);
            explored[i] += 1.0;
            if p.p.z >= self.cfg.min_height && p.p.z < self.cfg.max_height {
                obstacle[i] += 1.0;
                if let Some(m) = mask {
                    let class = m.data[(p.v * m.width + p.u) as usize] as usize;
                    if (1..=nc).contains(&class) {
                        let ch = &mut cats[class - 1];
                        if ch.is_empty() {
                            ch.resize(spec.len(), 0.0);
                        }
                        ch[i] += 1.0;
                    }
                }
            }
        }
        let mut fuse = |dst: &mut F32Grid, counts: &[f32], thr: f32| {
            for (d, n) in dst.data.iter_mut().zip(counts) {
                let v = (n / thr).clamp(0.0, 1.0);
                if v > *d {
                    *d = v;
                    stats.cells_written += 1;
                }
            }
        };
        fuse(&mut self.channels[0], &obstacle, self.cfg.map_threshold);
        fuse(&mut self.channels[1], &explored, self.cfg.explored_threshold);
        for (k, counts) in cats.iter().enumerate().filter(|(_, c)| !c.is_empty()) {
            fuse(&mut self.channels[4 + k], counts, self.cfg.category_threshold);
        }
        // Current location: the agent's 3×3 block, this step only; past locations accumulate.
        self.channels[2].data.iter_mut().for_each(|v| *v = 0.0);
        if let Some(c) = spec.cell_of(geo.pose.x, geo.pose.y) {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let n = Cell { ix: c.ix + dx, iy: c.iy + dy };
                    self.channels[2].set(n, 1.0);
                    self.channels[3].set(n, 1.0);
                }
            }
        }
        self.pose = (geo.pose.x, geo.pose.y, geo.pose.yaw);
        self.trajectory.push((geo.pose.x, geo.pose.y));
        Ok(stats)
    }

    fn get_map(&self) -> MapLayers<'_> {
        let mut layers: Vec<LayerView<'_>> =
            NAMES.iter().zip(&self.channels).map(|(n, g)| LayerView::F32(n, g)).collect();
        for g in &self.channels[4..] {
            layers.push(LayerView::F32("category", g));
        }
        MapLayers { spec: self.cfg.grid, layers, bytes: self.channels.iter().map(|c| c.bytes()).sum() }
    }

    fn reset(&mut self) {
        *self = Self::new(self.cfg);
    }

    fn visualize_map(&self) -> Rgb8 {
        let spec = self.cfg.grid;
        let explored = BitGrid { spec, data: self.channels[1].data.iter().map(|v| *v > 0.0).collect() };
        let mut canvas = crate::viz::Canvas::new(spec, &[&explored]);
        canvas.paint(|c| {
            let i = spec.index(c);
            if let Some(k) = (0..self.cfg.num_categories).find(|k| self.channels[4 + k].data[i] > 0.0) {
                return Some(modnav_core::draw::palette(k));
            }
            if self.channels[0].data[i] > 0.0 {
                Some([40, 40, 40])
            } else if self.channels[1].data[i] > 0.0 {
                Some([235, 235, 235])
            } else {
                None
            }
        });
        canvas.path(&self.trajectory, [0, 90, 200]);
        canvas.finish()
    }

    fn metadata(&self) -> serde_json::Value {
        serde_json::json!({"mapper": self.name(), "config": self.cfg, "depth": "metres (SemExp's 50+500·dn cm bug not reproduced)"})
    }
}

/// Turns a semantic-sensor image of instance ids into a class mask through `category_of`
/// (instance id → class index, 1-based; ids it does not know map to 0 = no class).
pub fn class_mask_from_instances(
    instances: &modnav_core::SemanticU32,
    category_of: &dyn Fn(u32) -> Option<u16>,
) -> modnav_core::Image<u16> {
    modnav_core::Image {
        width: instances.width,
        height: instances.height,
        data: instances.data.iter().map(|id| if *id == 0 { 0 } else { category_of(*id).unwrap_or(0) }).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn instance_ids_map_to_classes() {
        let ids = modnav_core::SemanticU32::from_vec(3, 1, vec![0, 7, 9]).unwrap();
        let m = class_mask_from_instances(&ids, &|id| (id == 7).then_some(4));
        assert_eq!(m.data, vec![0, 4, 0]);
    }
}

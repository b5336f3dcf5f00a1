//! VLFM's value map: a per-frame image–query score spread over the visible cone with a
//! confidence `0.25 + 0.75·cos²(π·φ/hfov)` (φ = angle from the optical axis), fused by a
//! confidence-weighted mean.
//!
//! Visibility: a cell is in this frame's cone when its angle from the axis is within ±hfov/2, it
//! lies within `max_depth`, and its distance along the optical axis does not exceed the farthest
//! depth of the image column looking towards it (VLFM's per-column max; here the column is found
//! with the pinhole model, where VLFM spaces column angles linearly — a documented deviation).

use crate::error::MapError;
use crate::geometry::{cone_confidence, FrameGeometry, SensorSpec};
use crate::grid::{BitGrid, Cell, Centring, F32Grid, GridSpec};
use crate::interface::{GoalScorer, LayerView, MapLayers, Mapper, Payload, UpdateStats};
use crate::raster;
use modnav_core::Rgb8;
use serde::{Deserialize, Serialize};

/// How a new frame's values merge with the map.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Fusion {
    /// VLFM default: confidence-weighted mean; confidence becomes `(c_old² + c_new²)/(c_old + c_new)`;
    /// new confidences below the decision threshold and below the old confidence are ignored.
    WeightedMean,
    /// Overwrite value and confidence where the new confidence is higher.
    MaxConfidence,
    /// Overwrite wherever the frame sees.
    Replace,
    /// Weighted mean with every confidence equal to 1.
    EqualWeighting,
}

/// Value map configuration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ValueMapConfig {
    /// The grid.
    pub grid: GridSpec,
    /// The depth sensor.
    pub sensor: SensorSpec,
    /// Confidence at the edge of the field of view.
    pub min_confidence: f32,
    /// New confidences below this (and below the old one) are suppressed.
    pub decision_threshold: f32,
    /// Fusion rule.
    pub fusion: Fusion,
}

impl ValueMapConfig {
    /// VLFM's preset: 5 cm over 50 m, min confidence 0.25, decision threshold 0.35, weighted mean.
    pub fn vlfm(sensor: SensorSpec) -> Self {
        Self {
            grid: GridSpec::centred(0.05, 50.0, Centring::Corner),
            sensor,
            min_confidence: 0.25,
            decision_threshold: 0.35,
            fusion: Fusion::WeightedMean,
        }
    }
}

/// Fuses one cell: returns the new (value, confidence).
pub fn fuse(
    fusion: Fusion,
    decision_threshold: f32,
    (v_old, c_old): (f32, f32),
    (v_new, c_new): (f32, f32),
) -> (f32, f32) {
    match fusion {
        Fusion::WeightedMean => {
            let c_new = if c_new < decision_threshold && c_new < c_old { 0.0 } else { c_new };
            let s = c_old + c_new;
            if s <= 0.0 {
                return (v_old, c_old);
            }
            ((c_old * v_old + c_new * v_new) / s, (c_old * c_old + c_new * c_new) / s)
        }
        Fusion::MaxConfidence => {
            if c_new > c_old {
                (v_new, c_new)
            } else {
                (v_old, c_old)
            }
        }
        Fusion::Replace => (v_new, c_new),
        Fusion::EqualWeighting => {
            if c_old <= 0.0 {
                (v_new, 1.0)
            } else {
                ((v_old + v_new) / 2.0, 1.0)
            }
        }
    }
}

/// VLFM's value map.
#[derive(Debug, Clone)]
pub struct ValueMap {
    cfg: ValueMapConfig,
    value: F32Grid,
    confidence: F32Grid,
    seen: BitGrid,
    trajectory: Vec<(f32, f32)>,
}

impl ValueMap {
    /// An empty map.
    pub fn new(cfg: ValueMapConfig) -> Self {
        Self {
            cfg,
            value: F32Grid::new(cfg.grid),
            confidence: F32Grid::new(cfg.grid),
            seen: BitGrid::new(cfg.grid),
            trajectory: Vec::new(),
        }
    }

    /// The cells this frame sees, with their cone confidence.
    pub fn frame_cone(&self, geo: &FrameGeometry) -> Vec<(Cell, f32)> {
        let spec = self.cfg.grid;
        let k = geo.sensor.intrinsics;
        let (x, y, yaw) = (geo.pose.x, geo.pose.y, geo.pose.yaw);
        let (hfov, f, w) = (k.hfov, k.focal(), k.width as f32);
        let mut out = Vec::new();
        for c in raster::sector_cells(&spec, x, y, yaw, hfov, geo.sensor.max_depth) {
            let (cx, cy) = spec.center(c);
            let (dx, dy) = (cx - x, cy - y);
            let (s, co) = yaw.sin_cos();
            let (fwd, left) = (dx * co + dy * s, -dx * s + dy * co);
            if fwd <= 0.0 {
                continue;
            }
            let phi = left.atan2(fwd);
            // Column looking towards the cell: u + 0.5 = cx − f·tan(φ).
            let u = ((w * 0.5 - f * phi.tan()) - 0.5).round().clamp(0.0, w - 1.0) as usize;
            let limit = geo.column_max_depth[u];
            if limit <= 0.0 || fwd > limit {
                continue;
            }
            out.push((c, cone_confidence(phi, hfov, self.cfg.min_confidence)));
        }
        out
    }

    /// Value layer.
    pub fn values(&self) -> &F32Grid {
        &self.value
    }

    /// Confidence layer.
    pub fn confidences(&self) -> &F32Grid {
        &self.confidence
    }
}

impl Mapper for ValueMap {
    fn name(&self) -> &'static str {
        "vlfm_value"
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
        let Payload::Score(score) = *payload else {
            return Err(MapError::Payload(
                "the value map needs Payload::Score (one image–query score per frame)".into(),
            ));
        };
        if !score.is_finite() {
            return Err(MapError::Payload(format!("non-finite score {score}")));
        }
        let mut stats = UpdateStats { points: geo.points.len(), ..Default::default() };
        for (c, conf) in self.frame_cone(geo) {
            let i = self.cfg.grid.index(c);
            let (v, cf) = fuse(
                self.cfg.fusion,
                self.cfg.decision_threshold,
                (self.value.data[i], self.confidence.data[i]),
                (score, conf),
            );
            let (v, cf) = (if v.is_nan() { 0.0 } else { v }, if cf.is_nan() { 0.0 } else { cf });
            self.value.data[i] = v;
            self.confidence.data[i] = cf;
            self.seen.data[i] |= cf > 0.0;
            stats.cells_written += 1;
        }
        self.trajectory.push((geo.pose.x, geo.pose.y));
        Ok(stats)
    }

    fn get_map(&self) -> MapLayers<'_> {
        MapLayers {
            spec: self.cfg.grid,
            layers: vec![LayerView::F32("value", &self.value), LayerView::F32("confidence", &self.confidence)],
            bytes: self.value.bytes() + self.confidence.bytes() + self.seen.bytes(),
        }
    }

    fn reset(&mut self) {
        *self = Self::new(self.cfg);
    }

    fn visualize_map(&self) -> Rgb8 {
        let mut canvas = crate::viz::Canvas::new(self.cfg.grid, &[&self.seen]);
        let (lo, hi) = self
            .value
            .data
            .iter()
            .zip(&self.seen.data)
            .filter(|(_, s)| **s)
            .fold((f32::MAX, f32::MIN), |(a, b), (v, _)| (a.min(*v), b.max(*v)));
        let span = (hi - lo).max(1e-6);
        canvas.paint(|c| {
            (self.seen.get(c) == Some(true))
                .then(|| modnav_core::draw::heat((self.value.get(c).unwrap_or(0.0) - lo) / span))
        });
        canvas.path(&self.trajectory, [255, 255, 255]);
        canvas.finish()
    }

    fn metadata(&self) -> serde_json::Value {
        serde_json::json!({"mapper": self.name(), "config": self.cfg, "column_angles": "pinhole (VLFM: linear in column index)"})
    }
}

impl GoalScorer for ValueMap {
    fn top_k(&self, k: usize) -> Vec<(Cell, (f32, f32), f32)> {
        let mut v: Vec<(Cell, f32)> = (0..self.cfg.grid.len())
            .filter(|&i| self.seen.data[i])
            .map(|i| (self.cfg.grid.cell_at(i), self.value.data[i]))
            .collect();
        v.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        v.into_iter().take(k).map(|(c, s)| (c, self.cfg.grid.center(c), s)).collect()
    }

    /// VLFM's frontier value: the median of the non-zero values within `radius_m`.
    fn score_near(&self, x: f32, y: f32, radius_m: f32) -> Option<f32> {
        let spec = self.cfg.grid;
        let c0 = spec.cell_of(x, y)?;
        let r = (radius_m / spec.cell_m).ceil() as i32;
        let mut vals = Vec::new();
        for dy in -r..=r {
            for dx in -r..=r {
                let c = Cell { ix: c0.ix + dx, iy: c0.iy + dy };
                let (cx, cy) = spec.center(c);
                if (cx - x).hypot(cy - y) > radius_m {
                    continue;
                }
                if let Some(v) = self.value.get(c).filter(|v| *v != 0.0) {
                    vals.push(v);
                }
            }
        }
        if vals.is_empty() {
            return None;
        }
        vals.sort_by(f32::total_cmp);
        let n = vals.len();
        Some(if n % 2 == 1 { vals[n / 2] } else { 0.5 * (vals[n / 2 - 1] + vals[n / 2]) })
    }
}

//! Episode media: what a researcher looks at when a policy fails.
//!
//! * [`picture`]: `episodes/<name>.png`, the episode drawn top-down in the **world frame** (north =
//!   −Z up, +X right, as the scene is authored) with a title, a legend for every mark, a 1 m scale
//!   bar and, for map policies with a goal map, the similarity to the query with its colour bar;
//!   `episodes/<name>.json` beside it says where the world lies in the picture.
//! * [`video`]: `episodes/<name>.gif`, one frame per observation of the run (RGB, depth, the
//!   top-down map with the agent, its path so far, the goal's view points and the policy's target,
//!   best places and frontiers; a caption with step, action, distance to goal and the query).
//! * [`sheet`]: `episodes.html`, one thumbnail per episode, sortable, linking to both.
//!
//! Everything here is drawn from what the run already computed (its observations, the policy's
//! maps, the episode's measures); with pictures and videos off none of it runs.

pub mod picture;
pub mod sheet;
pub mod video;

use glam::{Vec2, Vec3, Vec3Swizzles};
use modnav_core::{draw, Rgb8};
use modnav_nav::Navigator;
use modnav_scene::Scene;
use serde::{Deserialize, Serialize};

/// Which episodes get a video (`--video`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum VideoChoice {
    /// No video (nothing is recorded).
    #[default]
    None,
    /// Episodes that did not succeed (their frames are recorded for every episode, and dropped
    /// when it succeeds).
    Failures,
    /// Every episode.
    All,
}

impl std::str::FromStr for VideoChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "none" => Ok(Self::None),
            "failures" => Ok(Self::Failures),
            "all" => Ok(Self::All),
            o => Err(format!("unknown video choice `{o}` (expected failures, all or none)")),
        }
    }
}

/// The file stem of an episode's media: its key with every character other than ASCII letters,
/// digits, `-` and `_` replaced by `_`.
pub fn file_stem(key: &str) -> String {
    key.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' }).collect()
}

/// A top-down view of the world: pixel `(u, v)` = `(left + (x − x0)·s, top + (z − z0)·s)` with
/// `s = px_per_m`: north (−Z) up, +X to the right.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WorldFrame {
    /// World x at the panel's left edge.
    pub x0: f32,
    /// World z at the panel's top edge.
    pub z0: f32,
    /// Pixels per metre.
    pub px_per_m: f32,
    /// Panel width, pixels.
    pub width: u32,
    /// Panel height, pixels.
    pub height: u32,
    /// The panel's left edge in the whole image.
    pub left: u32,
    /// The panel's top edge in the whole image.
    pub top: u32,
}

impl WorldFrame {
    /// The frame showing `lo..hi` (world x, z) with `long_px` pixels along the longer side.
    pub fn fit(lo: Vec2, hi: Vec2, long_px: u32) -> Self {
        let ext = (hi - lo).max(Vec2::splat(1.0));
        let s = long_px as f32 / ext.x.max(ext.y);
        Self {
            x0: lo.x,
            z0: lo.y,
            px_per_m: s,
            width: ((ext.x * s).round() as u32).max(1),
            height: ((ext.y * s).round() as u32).max(1),
            left: 0,
            top: 0,
        }
    }

    /// The same frame placed at `(left, top)` of a larger image.
    pub fn at(self, left: u32, top: u32) -> Self {
        Self { left, top, ..self }
    }

    /// The image pixel of a world point (may lie outside the panel).
    pub fn pixel(&self, p: Vec3) -> (i64, i64) {
        (
            self.left as i64 + ((p.x - self.x0) * self.px_per_m).floor() as i64,
            self.top as i64 + ((p.z - self.z0) * self.px_per_m).floor() as i64,
        )
    }

    /// Whether an image pixel lies in the panel.
    pub fn contains(&self, u: i64, v: i64) -> bool {
        let (l, t) = (self.left as i64, self.top as i64);
        u >= l && v >= t && u < l + self.width as i64 && v < t + self.height as i64
    }

    /// The world point at the centre of panel pixel `(u, v)` (panel coordinates), at height `y`.
    pub fn world(&self, u: u32, v: u32, y: f32) -> Vec3 {
        Vec3::new(self.x0 + (u as f32 + 0.5) / self.px_per_m, y, self.z0 + (v as f32 + 0.5) / self.px_per_m)
    }
}

/// Colours and sizes shared by pictures and video frames (the legend names them).
pub mod marks {
    /// Outside the navmesh.
    pub const BACKGROUND: [u8; 3] = [250, 250, 250];
    /// Navigable floor (the navmesh of the episode's floor).
    pub const FLOOR: [u8; 3] = [214, 228, 214];
    /// Scene geometry in the agent's obstacle height band: walls, furniture.
    pub const WALL: [u8; 3] = [150, 60, 30];
    /// The agent's path.
    pub const PATH: [u8; 3] = [30, 120, 30];
    /// The start.
    pub const START: [u8; 3] = [0, 90, 230];
    /// Where the agent is (video) or ended (picture).
    pub const AGENT: [u8; 3] = [0, 0, 0];
    /// Goal object positions.
    pub const GOAL: [u8; 3] = [225, 20, 20];
    /// The goal's view points (success is measured to them).
    pub const VIEW_POINT: [u8; 3] = [255, 140, 170];
    /// Frontier waypoints.
    pub const FRONTIER: [u8; 3] = [0, 175, 200];
    /// The policy's best places (top cells, predictions).
    pub const TOP: [u8; 3] = [245, 130, 20];
    /// The policy's current target.
    pub const TARGET: [u8; 3] = [200, 0, 200];
}

/// The floor an episode is drawn on: where the navmesh is near the start's height, and the scene's
/// walls and furniture in the agent's obstacle height band (drawn over the agent's map, so that
/// what the agent mapped can be compared with what is there).
pub struct FloorPlan {
    /// Floor height (the start's).
    pub y: f32,
    /// World (x, z) bounds of the drawing.
    pub lo: Vec2,
    /// World (x, z) bounds of the drawing.
    pub hi: Vec2,
    /// Projected edges of the scene's triangles in the band.
    walls: Vec<(Vec2, Vec2)>,
}

/// Heights above the floor whose geometry [`FloorPlan`] draws as walls and furniture (the obstacle
/// maps' band lies inside it).
pub const WALL_BAND: (f32, f32) = (0.3, 1.5);

/// Height range (relative to the start) of the navmesh drawn as the episode's floor.
const FLOOR_BAND: (f32, f32) = (-0.6, 0.6);

impl FloorPlan {
    /// The floor of height `y` in `scene` / `nav` (bounds: its navmesh and walls, plus 0.5 m).
    pub fn new(scene: &Scene, nav: &Navigator, y: f32) -> Self {
        let soup = scene.triangles();
        let (b0, b1) = (y + WALL_BAND.0, y + WALL_BAND.1);
        let mut walls = Vec::new();
        for t in &soup.triangles {
            let v = t.map(|i| soup.positions[i as usize]);
            let (lo, hi) = (v[0].y.min(v[1].y).min(v[2].y), v[0].y.max(v[1].y).max(v[2].y));
            if hi < b0 || lo > b1 {
                continue;
            }
            for k in 0..3 {
                let (a, b) = (v[k].xz(), v[(k + 1) % 3].xz());
                if a.distance(b) > 0.01 {
                    walls.push((a, b));
                }
            }
        }
        let (mut lo, mut hi) = (Vec2::splat(f32::MAX), Vec2::splat(f32::MIN));
        let mut grow = |p: Vec2| {
            lo = lo.min(p);
            hi = hi.max(p);
        };
        // The navmesh of this floor, at 4 px/m over the scene's bounds.
        let b = scene.bounds();
        let (slo, shi) = (b.min, b.max);
        let s = 4.0;
        modnav_nav::picture::for_each_pixel(nav, (slo.x, slo.z), s, floor_heights(y), |u, v, _| {
            grow(Vec2::new(slo.x + u as f32 / s, slo.z + v as f32 / s));
            grow(Vec2::new(slo.x + (u + 1) as f32 / s, slo.z + (v + 1) as f32 / s));
        });
        for (a, b) in &walls {
            let inside = |p: &Vec2| p.x >= slo.x && p.y >= slo.z && p.x <= shi.x && p.y <= shi.z;
            if inside(a) && inside(b) {
                grow(*a);
                grow(*b);
            }
        }
        if lo.x > hi.x {
            (lo, hi) = (Vec2::ZERO, Vec2::ONE);
        }
        Self { y, lo: lo - 0.5, hi: hi + 0.5, walls }
    }

    /// The drawing's bounds for `spec`'s episode: grown to include its start, the goals on this
    /// floor and the agent's positions `trail` (with 0.5 m to spare).
    pub fn episode_bounds(&self, spec: &modnav_sim::EpisodeSpec, trail: &[Vec3]) -> (Vec2, Vec2) {
        let goals = spec.goal_positions.iter().filter(|g| (g.y - self.y).abs() < 2.0);
        std::iter::once(&spec.start_position)
            .chain(trail)
            .chain(goals)
            .fold((self.lo, self.hi), |(lo, hi), p| (lo.min(p.xz() - 0.5), hi.max(p.xz() + 0.5)))
    }

    /// The floor's navigable area painted into `img` at `frame` (background elsewhere in the
    /// panel).
    pub fn paint_floor(&self, nav: &Navigator, frame: &WorldFrame, img: &mut Rgb8) {
        let (l, t) = (frame.left as i64, frame.top as i64);
        draw::fill_rect(img, l, t, l + frame.width as i64, t + frame.height as i64, marks::BACKGROUND);
        modnav_nav::picture::for_each_pixel(
            nav,
            (frame.x0, frame.z0),
            frame.px_per_m,
            floor_heights(self.y),
            |u, v, _| {
                if u >= 0 && v >= 0 && (u as u32) < frame.width && (v as u32) < frame.height {
                    draw::put(img, l + u, t + v, marks::FLOOR);
                }
            },
        );
    }

    /// The walls and furniture, `width` pixels wide, clipped to the panel.
    pub fn paint_walls(&self, frame: &WorldFrame, img: &mut Rgb8, width: u32) {
        let px = |p: Vec2| {
            let (u, v) = frame.pixel(Vec3::new(p.x, 0.0, p.y));
            (u as f32, v as f32)
        };
        for (a, b) in &self.walls {
            let (pa, pb) = (px(*a), px(*b));
            let inside = |p: (f32, f32)| frame.contains(p.0 as i64, p.1 as i64);
            if inside(pa) || inside(pb) {
                line_in(img, frame, pa, pb, width, marks::WALL);
            }
        }
    }
}

/// The navmesh heights drawn as the floor at height `y`.
fn floor_heights(y: f32) -> std::ops::RangeInclusive<f32> {
    y + FLOOR_BAND.0..=y + FLOOR_BAND.1
}

/// A line clipped to the panel of `frame`.
pub fn line_in(img: &mut Rgb8, frame: &WorldFrame, a: (f32, f32), b: (f32, f32), width: u32, rgb: [u8; 3]) {
    let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as usize).max(1);
    let h = width as i64 / 2;
    for i in 0..=n {
        let t = i as f32 / n as f32;
        let (x, y) = ((a.0 + (b.0 - a.0) * t).round() as i64, (a.1 + (b.1 - a.1) * t).round() as i64);
        for dy in 0..width.max(1) as i64 {
            for dx in 0..width.max(1) as i64 {
                if frame.contains(x - h + dx, y - h + dy) {
                    draw::put(img, x - h + dx, y - h + dy, rgb);
                }
            }
        }
    }
}

/// A disc clipped to the panel of `frame`.
pub fn disc_in(img: &mut Rgb8, frame: &WorldFrame, p: Vec3, r: i64, rgb: [u8; 3]) {
    let (cx, cy) = frame.pixel(p);
    for dy in -r..=r {
        for dx in -r..=r {
            if dx * dx + dy * dy <= r * r && frame.contains(cx + dx, cy + dy) {
                draw::put(img, cx + dx, cy + dy, rgb);
            }
        }
    }
}

/// `a` blended towards `b` by `t ∈ [0, 1]` (rounded to the nearest of 1/256 steps).
pub fn blend(a: [u8; 3], b: [u8; 3], t: f32) -> [u8; 3] {
    let w = (t.clamp(0.0, 1.0) * 256.0) as u32;
    [0, 1, 2].map(|k| ((a[k] as u32 * (256 - w) + b[k] as u32 * w + 128) >> 8) as u8)
}

/// Paints the policy's map layer over the panel (blended, so the floor stays visible), sampled at
/// the centre of every `block`×`block` pixel block (1 in pictures, 2 in video frames).
pub fn paint_layer(
    img: &mut Rgb8,
    frame: &WorldFrame,
    y: f32,
    layer: Option<&(dyn Fn(Vec3) -> Option<[u8; 3]> + '_)>,
    block: u32,
) {
    let Some(layer) = layer else { return };
    let b = block.max(1);
    for v0 in (0..frame.height).step_by(b as usize) {
        for u0 in (0..frame.width).step_by(b as usize) {
            let (cu, cv) = ((u0 + b / 2).min(frame.width - 1), (v0 + b / 2).min(frame.height - 1));
            let Some(c) = layer(frame.world(cu, cv, y)) else { continue };
            for v in v0..(v0 + b).min(frame.height) {
                for u in u0..(u0 + b).min(frame.width) {
                    if let Some(p) = img.get_mut(frame.left + u, frame.top + v) {
                        *p = blend(*p, c, 0.7);
                    }
                }
            }
        }
    }
}

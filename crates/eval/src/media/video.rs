//! Episode videos: an animated GIF (every browser and image viewer plays it), one frame per
//! observation of the run — frame 0 is the reset observation, frame `k` the observation after
//! step `k`, so a video has `steps + 1` frames — at 10 frames per second, looping.
//!
//! Frame layout: the RGB observation above the depth (both at the evaluation's resolution W×H,
//! depth in grey from near = white to `max_depth` = black, no hit = black) on the left; on the
//! right the top-down map (side 2H, at most 480 px and at least H; world frame as in the episode picture) with the agent and its
//! heading, its path so far, the goal's view points and goals, and the policy's target, best places
//! and frontiers; under both a caption of two lines:
//! `step k | <action that led here> | DTG d m` and `query: <what> of "<goal>"`.
//!
//! Frames are encoded as they come (LZW into memory, a fixed 256-colour palette: a 6×6×6 colour
//! cube and 40 greys), so an episode's video costs its compressed size in memory; with
//! `--video failures` it is written only when the episode does not succeed.

use super::picture::draw_marks_scaled;
use super::{paint_layer, FloorPlan, WorldFrame};
use crate::policy::MapView;
use glam::Vec3;
use modnav_core::{draw, DepthF32, Rgb8};
use modnav_nav::Navigator;
use modnav_sim::{EpisodeSpec, Observation};

/// Caption strip height, pixels (two 8 px lines).
pub const CAPTION_PX: u32 = 24;
/// The map panel's side: twice the observation's height, at most this (and at least the height).
pub const MAP_MAX_PX: u32 = 480;
/// Frame delay, hundredths of a second.
const DELAY_CS: u16 = 10;

/// The palette of every frame: index `36r + 6g + b` for the colour cube (levels 0, 51, …, 255),
/// `216 + i` for grey `round(255 i / 39)`.
pub fn palette() -> Vec<u8> {
    let mut p = Vec::with_capacity(768);
    for r in 0..6u32 {
        for g in 0..6u32 {
            for b in 0..6u32 {
                p.extend([r * 51, g * 51, b * 51].map(|v| v as u8));
            }
        }
    }
    for i in 0..40u32 {
        let v = ((255 * i) as f32 / 39.0).round() as u8;
        p.extend([v, v, v]);
    }
    p
}

/// The palette index of a colour: nearly grey colours (channel spread < 12) on the grey ramp, the
/// others in the colour cube (nearest level per channel).
pub fn quantize(c: [u8; 3]) -> u8 {
    let (lo, hi) = (c.iter().min().copied().unwrap_or(0), c.iter().max().copied().unwrap_or(0));
    if hi - lo < 12 {
        // round(mean · 39 / 255) in integers.
        let sum = c[0] as u32 + c[1] as u32 + c[2] as u32;
        216 + ((sum * 39 * 2 + 3 * 255) / (3 * 255 * 2)) as u8
    } else {
        let l = |v: u8| ((v as u32 + 25) / 51) as u8;
        36 * l(c[0]) + 6 * l(c[1]) + l(c[2])
    }
}

/// The depth picture of a frame: grey from white (0 m) to black (`max_depth`), black where
/// nothing was hit.
pub fn depth_grey(depth: &DepthF32, max_depth: f32) -> Rgb8 {
    let data = depth
        .data
        .iter()
        .map(|d| {
            if *d <= 0.0 || !d.is_finite() {
                [0, 0, 0]
            } else {
                let v = (255.0 * (1.0 - (d / max_depth).clamp(0.0, 1.0))).round() as u8;
                [v, v, v]
            }
        })
        .collect();
    Rgb8::from_vec(depth.width, depth.height, data).expect("same size")
}

/// What one frame's caption says.
pub struct Caption<'a> {
    /// Steps taken so far.
    pub step: u32,
    /// The action that led to this observation (`None` at reset).
    pub action: Option<&'a str>,
    /// Distance to goal, metres (`None`: unreachable).
    pub dtg: Option<f32>,
    /// The query, e.g. `images of "rare_teapot"`.
    pub query: &'a str,
}

impl<'a> Caption<'a> {
    /// The caption of the observation after `m.steps` steps, reached by action `last`.
    pub fn after(m: &modnav_sim::Measures, last: Option<&'a str>, query: &'a str) -> Self {
        let dtg = m.distance_to_goal.is_finite().then_some(m.distance_to_goal);
        Self { step: m.steps, action: last, dtg, query }
    }

    /// The caption's two lines.
    pub fn lines(&self) -> [String; 2] {
        let dtg = self.dtg.map(|d| format!("{d:.2} m")).unwrap_or_else(|| "inf".into());
        [
            format!("step {} | {} | DTG {dtg}", self.step, self.action.unwrap_or("start")),
            format!("query: {}", self.query),
        ]
    }
}

/// Draws a caption strip `width` pixels wide: white 8 px text on black.
pub fn caption_strip(width: u32, caption: &Caption<'_>) -> Rgb8 {
    let mut img = Rgb8::filled(width, CAPTION_PX, [0, 0, 0]);
    for (i, l) in caption.lines().iter().enumerate() {
        draw::text(&mut img, 4, 3 + i as i64 * 10, l, 1, [255, 255, 255]);
    }
    img
}

/// An episode's video being recorded.
pub struct VideoRecorder {
    encoder: gif::Encoder<Vec<u8>>,
    /// RGB/depth panel size.
    wh: (u32, u32),
    map: WorldFrame,
    floor: Rgb8,
    /// Pixels of the walls in the map panel (drawn once, laid over the policy's map each frame).
    walls: Vec<u32>,
    frame_size: (u32, u32),
    max_depth: f32,
    frames: u32,
    indices: Vec<u8>,
}

impl VideoRecorder {
    /// A recorder for observations of `w`×`h` pixels on `plan`'s floor (bounds grown to `spec`'s
    /// start and goals).
    pub fn new(plan: &FloorPlan, nav: &Navigator, spec: &EpisodeSpec, w: u32, h: u32, max_depth: f32) -> Self {
        let (lo, hi) = plan.episode_bounds(spec, &[]);
        let side = (2 * h).min(MAP_MAX_PX).max(h);
        let fit = WorldFrame::fit(lo, hi, side);
        // Centre the map in its side × side panel.
        let map = fit.at(w + (side - fit.width) / 2, (side - fit.height) / 2);
        let frame_size = (w + side, 2 * h + CAPTION_PX);
        let mut floor = Rgb8::filled(frame_size.0, frame_size.1, [255, 255, 255]);
        plan.paint_floor(nav, &map, &mut floor);
        let mut mask = Rgb8::filled(frame_size.0, frame_size.1, [0, 0, 0]);
        plan.paint_walls(&map, &mut mask, 1);
        let walls: Vec<u32> =
            mask.data.iter().enumerate().filter(|(_, p)| **p != [0, 0, 0]).map(|(i, _)| i as u32).collect();
        for i in &walls {
            floor.data[*i as usize] = super::marks::WALL;
        }
        let mut encoder = gif::Encoder::new(Vec::new(), frame_size.0 as u16, frame_size.1 as u16, &palette())
            .expect("writing to memory");
        let _ = encoder.set_repeat(gif::Repeat::Infinite);
        Self {
            encoder,
            wh: (w, h),
            map,
            floor,
            walls,
            frame_size,
            max_depth,
            frames: 0,
            indices: vec![0; (frame_size.0 * frame_size.1) as usize],
        }
    }

    /// Frames recorded so far.
    pub fn frames(&self) -> u32 {
        self.frames
    }

    /// Adds the frame of `obs` (the policy's map `view` drawn at floor height `y`, the agent's
    /// positions so far `trail`).
    pub fn push(
        &mut self,
        y: f32,
        spec: &EpisodeSpec,
        obs: &Observation,
        view: Option<&MapView<'_>>,
        trail: &[Vec3],
        caption: &Caption<'_>,
    ) {
        let h = self.wh.1;
        let mut img = self.floor.clone();
        let blit = |img: &mut Rgb8, src: &Rgb8, x0: u32, y0: u32| {
            let w = src.width.min(img.width.saturating_sub(x0)) as usize;
            for y in 0..src.height.min(img.height.saturating_sub(y0)) {
                let d = ((y0 + y) * img.width + x0) as usize;
                img.data[d..d + w].copy_from_slice(&src.row(y)[..w]);
            }
        };
        if let Some(rgb) = &obs.rgb {
            blit(&mut img, rgb, 0, 0);
        }
        if let Some(d) = &obs.depth {
            blit(&mut img, &depth_grey(d, self.max_depth), 0, h);
        }
        if view.is_some_and(|v| v.layer.is_some()) {
            paint_layer(&mut img, &self.map, y, view.and_then(|v| v.layer.as_deref()), 2);
            for i in &self.walls {
                img.data[*i as usize] = super::marks::WALL;
            }
        }
        let k = (self.map.px_per_m / 60.0).clamp(0.35, 1.0);
        draw_marks_scaled(&mut img, &self.map, spec, trail, view, k);
        // The agent's heading.
        let fwd = obs.state.rotation * Vec3::NEG_Z;
        let (ax, ay) = self.map.pixel(obs.state.position);
        let (hx, hy) = self.map.pixel(obs.state.position + fwd * 0.5);
        super::line_in(&mut img, &self.map, (ax as f32, ay as f32), (hx as f32, hy as f32), 2, super::marks::AGENT);
        blit(&mut img, &caption_strip(self.frame_size.0, caption), 0, 2 * h);
        for (i, p) in img.data.iter().enumerate() {
            self.indices[i] = quantize(*p);
        }
        let frame = gif::Frame {
            width: self.frame_size.0 as u16,
            height: self.frame_size.1 as u16,
            delay: DELAY_CS,
            buffer: std::borrow::Cow::Borrowed(&self.indices),
            ..Default::default()
        };
        if self.encoder.write_frame(&frame).is_ok() {
            self.frames += 1;
        }
    }

    /// The encoded GIF.
    pub fn finish(self) -> Vec<u8> {
        self.encoder.into_inner().unwrap_or_default()
    }
}

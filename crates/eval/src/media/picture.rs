//! The episode picture: the episode's floor top-down in the world frame (north = −Z up), the
//! policy's own map over it, the scene's walls over that, then the goal's view points, the path,
//! frontiers, best places, target, start, end and goals; a title with the episode's result, a
//! legend for every mark drawn, a 1 m scale bar; for policies with a goal map, a second panel of
//! the similarity to the query with a colour bar.

use super::{blend, disc_in, line_in, marks, paint_layer, FloorPlan, WorldFrame};
use crate::policy::MapView;
use crate::results::EpisodeResult;
use glam::Vec3;
use modnav_core::{draw, Rgb8};
use modnav_nav::Navigator;
use modnav_sim::EpisodeSpec;
use serde::{Deserialize, Serialize};

/// Pixels along the longer side of each map panel.
pub const PANEL_PX: u32 = 800;
/// Text scale (the 8×8 font drawn at 2×: 16 px lines).
const TEXT: u32 = 2;
const LINE: i64 = 8 * TEXT as i64 + 6;
const PAD: u32 = 12;

/// Where things are in a picture (`episodes/<name>.json`): the map panel's and the similarity
/// panel's world frames.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PictureMeta {
    /// Picture width, pixels.
    pub width: u32,
    /// Picture height, pixels.
    pub height: u32,
    /// The map panel.
    pub map: WorldFrame,
    /// The similarity panel, when drawn.
    pub similarity: Option<WorldFrame>,
    /// Legend entries in order.
    pub legend: Vec<LegendEntry>,
    /// The agent's positions drawn as the path (world), one per observation.
    pub path: Vec<[f32; 3]>,
}

/// One legend entry of a picture.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LegendEntry {
    /// What the mark means.
    pub label: String,
    /// The centre pixel of its swatch (drawn in the mark's colour).
    pub swatch: [u32; 2],
}

/// What one episode picture shows.
pub struct EpisodePicture<'a> {
    /// The episode.
    pub spec: &'a EpisodeSpec,
    /// Its result (title).
    pub result: &'a EpisodeResult,
    /// The agent's positions, one per observation.
    pub trail: &'a [Vec3],
    /// The policy's map.
    pub view: Option<MapView<'a>>,
}

enum Mark {
    Area,
    Line,
    Disc(i64),
}

/// Radii (picture pixels) of the discs.
const R_GOAL: i64 = 9;
const R_START: i64 = 8;
const R_AGENT: i64 = 6;
const R_TARGET: i64 = 7;
const R_TOP: i64 = 6;
const R_FRONTIER: i64 = 4;
const R_VIEW: i64 = 3;

/// The result line of the title.
fn result_line(r: &EpisodeResult) -> String {
    let yes = |b: Option<bool>| match b {
        Some(true) => "yes",
        Some(false) => "no",
        None => "-",
    };
    let dtg = r.distance_to_goal.map(|d| format!("{d:.2} m")).unwrap_or_else(|| "-".into());
    match &r.static_eval {
        Some(_) => format!("{} | top-1 within 1 m: {} | DTG {dtg}", r.policy, yes(r.success)),
        None => format!(
            "{} | success: {} | SPL {:.2} | steps {} | DTG {dtg}",
            r.policy,
            yes(r.success),
            r.spl.unwrap_or(0.0),
            r.steps
        ),
    }
}

/// Draws the picture of one episode.
pub fn draw(plan: &FloorPlan, nav: &Navigator, ep: &EpisodePicture<'_>) -> (Rgb8, PictureMeta) {
    let spec = ep.spec;
    let (lo, hi) = plan.episode_bounds(spec, ep.trail);
    let frame0 = WorldFrame::fit(lo, hi, PANEL_PX);
    let title = [
        format!("{} | episode {} | goal \"{}\"", spec.scene_id, spec.episode_id, spec.category),
        result_line(ep.result),
    ];
    let sim = ep.view.as_ref().and_then(|v| v.similarity.as_ref());
    let top = PAD + 2 * LINE as u32 + PAD + LINE as u32;
    let map = frame0.at(PAD, top);
    let simf = sim.map(|_| frame0.at(PAD + map.width + PAD * 2, top));

    // Legend entries present in this picture.
    let view = ep.view.as_ref();
    let mut legend: Vec<(String, [u8; 3], Mark)> = vec![
        ("navigable floor (navmesh)".into(), marks::FLOOR, Mark::Area),
        ("walls, furniture (scene, 0.3-1.5 m)".into(), marks::WALL, Mark::Line),
    ];
    if let Some(v) = view {
        for (name, c) in &v.legend {
            legend.push((name.to_string(), blend(marks::FLOOR, *c, 0.7), Mark::Area));
        }
    }
    legend.push(("goal view points".into(), marks::VIEW_POINT, Mark::Disc(R_VIEW)));
    if !ep.trail.is_empty() {
        legend.push(("path".into(), marks::PATH, Mark::Line));
    }
    if let Some(v) = view {
        if !v.frontiers.is_empty() {
            legend.push(("frontiers (last decision)".into(), marks::FRONTIER, Mark::Disc(R_FRONTIER)));
        }
        if !v.top.is_empty() {
            let what = if ep.result.static_eval.is_some() { "predictions (top-k)" } else { "best places (goal map)" };
            legend.push((what.into(), marks::TOP, Mark::Disc(R_TOP)));
        }
        if let Some((_, goal)) = v.target {
            let what = if goal { "target (goal place)" } else { "target (frontier)" };
            legend.push((what.into(), marks::TARGET, Mark::Disc(R_TARGET)));
        }
    }
    legend.push(("start".into(), marks::START, Mark::Disc(R_START)));
    if !ep.trail.is_empty() {
        legend.push(("end".into(), marks::AGENT, Mark::Disc(R_AGENT)));
    }
    legend.push(("goal object".into(), marks::GOAL, Mark::Disc(R_GOAL)));

    let legend_w = legend.iter().map(|(l, ..)| draw::text_width(l, TEXT)).max().unwrap_or(0) as u32 + 40 + PAD;
    let right = simf.map(|f| f.left + f.width).unwrap_or(map.left + map.width);
    let bar_h = 70u32;
    let width = (right + PAD * 2 + legend_w).max(draw::text_width(&title[0], TEXT) as u32 + 2 * PAD);
    let height = (top + map.height + bar_h).max(top + legend.len() as u32 * LINE as u32 + PAD);
    let mut img = Rgb8::filled(width, height, [255, 255, 255]);

    // Title.
    for (i, t) in title.iter().enumerate() {
        draw::text(&mut img, PAD as i64, PAD as i64 + i as i64 * LINE, t, TEXT, [0, 0, 0]);
    }
    let panel_title = |img: &mut Rgb8, f: &WorldFrame, s: &str| {
        draw::text(img, f.left as i64, f.top as i64 - LINE, s, TEXT, [40, 40, 40]);
    };
    panel_title(&mut img, &map, "top-down, world frame (north = -Z up, +X right)");

    // Map panel.
    plan.paint_floor(nav, &map, &mut img);
    paint_layer(&mut img, &map, plan.y, view.and_then(|v| v.layer.as_deref()), 1);
    plan.paint_walls(&map, &mut img, 2);
    draw_marks_scaled(&mut img, &map, spec, ep.trail, view, 1.0);

    // Similarity panel and its colour bar.
    if let (Some(s), Some(f)) = (sim, simf) {
        plan.paint_floor(nav, &f, &mut img);
        let (a, b) = s.range;
        for v in 0..f.height {
            for u in 0..f.width {
                if let Some(x) = (s.score)(f.world(u, v, plan.y)) {
                    let t = if b > a { (x - a) / (b - a) } else { 1.0 };
                    draw::put(&mut img, (f.left + u) as i64, (f.top + v) as i64, draw::heat(t));
                }
            }
        }
        plan.paint_walls(&f, &mut img, 1);
        for g in &spec.goal_positions {
            disc_in(&mut img, &f, *g, R_GOAL, marks::GOAL);
        }
        if let Some(v) = view {
            for p in &v.top {
                disc_in(&mut img, &f, *p, R_TOP, marks::TOP);
            }
        }
        panel_title(&mut img, &f, &format!("similarity to {} of \"{}\"", s.query, spec.category));
        // Colour bar under the panel.
        let (x0, y0) = (f.left as i64, (f.top + f.height) as i64 + 10);
        let w = (f.width as i64).min(400);
        for i in 0..w {
            let c = draw::heat(i as f32 / (w - 1).max(1) as f32);
            draw::fill_rect(&mut img, x0 + i, y0, x0 + i + 1, y0 + 14, c);
        }
        let lo_s = format!("{a:.3}");
        draw::text(&mut img, x0, y0 + 18, &lo_s, TEXT, [0, 0, 0]);
        let hi_s = format!("{b:.3}");
        draw::text(&mut img, x0 + w - draw::text_width(&hi_s, TEXT), y0 + 18, &hi_s, TEXT, [0, 0, 0]);
    }

    // Scale bar: 1 m under the map panel.
    let (sx, sy) = (map.left as i64, (map.top + map.height) as i64 + 22);
    let len = map.px_per_m.round() as i64;
    draw::scale_bar(&mut img, sx, sy, len, [0, 0, 0]);
    draw::text(&mut img, sx + len + 10, sy - 8, "1 m", TEXT, [0, 0, 0]);

    // Legend.
    let lx = (right + PAD * 2) as i64;
    let mut entries = Vec::new();
    for (i, (label, c, m)) in legend.iter().enumerate() {
        let y = top as i64 + i as i64 * LINE;
        let cy = y + 8;
        match m {
            Mark::Area => draw::fill_rect(&mut img, lx, y, lx + 24, y + 16, *c),
            Mark::Line => draw::fill_rect(&mut img, lx, cy - 1, lx + 24, cy + 2, *c),
            Mark::Disc(r) => draw::disc(&mut img, lx + 12, cy, *r, *c),
        }
        draw::text(&mut img, lx + 32, y, label, TEXT, [0, 0, 0]);
        entries.push(LegendEntry { label: label.clone(), swatch: [(lx + 12) as u32, cy as u32] });
    }
    let meta = PictureMeta {
        width,
        height,
        map,
        similarity: simf,
        legend: entries,
        path: ep.trail.iter().map(|p| p.to_array()).collect(),
    };
    (img, meta)
}

/// The marks over a map panel (pictures and video frames share the order and the sizes, scaled
/// by `k`): view points, path, frontiers, best places, target, start, agent, goals.
pub(crate) fn draw_marks_scaled(
    img: &mut Rgb8,
    f: &WorldFrame,
    spec: &EpisodeSpec,
    trail: &[Vec3],
    view: Option<&MapView<'_>>,
    k: f32,
) {
    let r = |v: i64| ((v as f32 * k).round() as i64).max(1);
    for p in &spec.view_points {
        disc_in(img, f, *p, r(R_VIEW), marks::VIEW_POINT);
    }
    let px = |p: &Vec3| {
        let (u, v) = f.pixel(*p);
        (u as f32, v as f32)
    };
    for w in trail.windows(2) {
        line_in(img, f, px(&w[0]), px(&w[1]), r(3) as u32, marks::PATH);
    }
    if let Some(v) = view {
        for p in &v.frontiers {
            disc_in(img, f, *p, r(R_FRONTIER), marks::FRONTIER);
        }
        for p in &v.top {
            disc_in(img, f, *p, r(R_TOP), marks::TOP);
        }
        if let Some((t, _)) = v.target {
            disc_in(img, f, t, r(R_TARGET), marks::TARGET);
        }
    }
    disc_in(img, f, spec.start_position, r(R_START), marks::START);
    if let Some(end) = trail.last() {
        disc_in(img, f, *end, r(R_AGENT), marks::AGENT);
    }
    for g in &spec.goal_positions {
        disc_in(img, f, *g, r(R_GOAL), marks::GOAL);
    }
}

//! Episode media on generated scenes: the picture shows the goal, the start and the path where the
//! episode's own positions put them, in the colours its legend gives; a video has one frame per
//! observation and its first caption names the reset; `--video failures` writes exactly the failed
//! episodes' videos; every link of the contact sheet resolves to a file.

mod common;

use modnav_eval::media::{picture::PictureMeta, video, VideoChoice, WorldFrame};
use modnav_eval::results::{read_results, EpisodeResult};
use modnav_eval::{run, PolicyKind, RunOptions};
use std::path::{Path, PathBuf};

fn options(root: &Path, out: &str) -> RunOptions {
    let mut o = RunOptions::new(root.join("ds/val.json.gz"), root.join("scenes"), root.join(out));
    o.cache = root.join("cache");
    o.policy = PolicyKind::Oracle;
    o.limit = Some(3);
    o
}

fn spec_of(root: &Path, key: &str) -> modnav_sim::EpisodeSpec {
    let ds = modnav_dataset::ObjectNavDataset::load(&root.join("ds/val.json.gz")).unwrap();
    let ep = ds.episodes().into_iter().find(|e| e.key() == key).unwrap();
    modnav_eval::episodes::spec(&ep).unwrap()
}

fn stem(out: &Path, r: &EpisodeResult) -> PathBuf {
    out.join("episodes").join(modnav_eval::media::file_stem(&r.key))
}

/// The pixel of world point (x, z) in a panel, by the panel's own definition.
fn pixel(f: &WorldFrame, x: f32, z: f32) -> (u32, u32) {
    (
        (f.left as f32 + ((x - f.x0) * f.px_per_m).floor()) as u32,
        (f.top as f32 + ((z - f.z0) * f.px_per_m).floor()) as u32,
    )
}

/// Every `href` and `src` of the page resolves to a file under `out`; returns how many there are.
fn links_resolve(out: &Path, html: &str) -> usize {
    let mut links = 0;
    for attr in ["href=\"", "src=\""] {
        for (i, _) in html.match_indices(attr) {
            let rest = &html[i + attr.len()..];
            let target = &rest[..rest.find('"').unwrap()];
            assert!(out.join(target).is_file(), "{target} resolves");
            links += 1;
        }
    }
    links
}

#[test]
fn pictures_put_goal_start_and_path_where_the_episode_was_and_the_sheet_links_resolve() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    common::apartment_and_dataset(root);
    let mut o = options(root, "pics");
    o.episode_images = true;
    run(&o, &|_| {}).unwrap();
    let out = root.join("pics");
    let rs = read_results(&out.join("results.jsonl"), false).unwrap();
    assert_eq!(rs.len(), 3);
    let mut checked_path = 0;
    for r in &rs {
        assert!(r.error.is_none(), "{r:?}");
        let spec = spec_of(root, &r.key);
        let img = modnav_retrieve::decode(&std::fs::read(stem(&out, r).with_extension("png")).unwrap()).unwrap();
        let meta: PictureMeta =
            serde_json::from_slice(&std::fs::read(stem(&out, r).with_extension("json")).unwrap()).unwrap();
        assert_eq!((img.width, img.height), (meta.width, meta.height));
        assert!(img.width.max(img.height) >= 800, "large enough to read: {}×{}", img.width, img.height);
        // The legend's own swatches give the colours to look for.
        let colour_of = |label: &str| {
            let e = meta.legend.iter().find(|e| e.label == label).unwrap_or_else(|| panic!("legend has `{label}`"));
            *img.get(e.swatch[0], e.swatch[1]).unwrap()
        };
        let (goal, start, end, path) =
            (colour_of("goal object"), colour_of("start"), colour_of("end"), colour_of("path"));
        assert!(goal != start && start != path && path != end && goal != end);
        let at = |x: f32, z: f32| {
            let (u, v) = pixel(&meta.map, x, z);
            *img.get(u, v).unwrap()
        };
        // Goals are drawn last: their pixel is the goal colour.
        for g in &spec.goal_positions {
            assert_eq!(at(g.x, g.z), goal, "goal at {g}");
        }
        // Marks are discs of ≤ 9 px: a mark more than 0.3 m (≥ 20 px at ≥ 66 px/m) from the
        // marks drawn after it shows its own colour.
        let near_goal = |x: f32, z: f32| spec.goal_positions.iter().any(|g| (g.x - x).hypot(g.z - z) < 0.3);
        let s = spec.start_position;
        assert!(meta.map.px_per_m >= 66.0, "{}", meta.map.px_per_m);
        if !near_goal(s.x, s.z) {
            assert_eq!(at(s.x, s.z), start, "start at {s}");
        }
        let f = r.final_position.unwrap();
        if !near_goal(f[0], f[2]) {
            assert_eq!(at(f[0], f[2]), end, "end at {f:?}");
        }
        // The path: the recorded positions run from the dataset's start to the result's end, one
        // per observation, and show the path colour away from the other marks.
        assert_eq!(meta.path.len() as u32, r.steps + 1);
        assert!(glam::Vec3::from(meta.path[0]).distance(s) < 1e-4);
        assert_eq!(meta.path.last().copied(), r.final_position);
        for p in &meta.path {
            let clear = |q: [f32; 3]| (q[0] - p[0]).hypot(q[2] - p[2]) > 0.3;
            if clear(s.to_array())
                && clear(f)
                && !near_goal(p[0], p[2])
                && spec.view_points.iter().all(|v| clear(v.to_array()))
            {
                assert_eq!(at(p[0], p[2]), path, "path at {p:?}");
                checked_path += 1;
            }
        }
    }
    assert!(checked_path > 10, "path pixels checked: {checked_path}");

    // The contact sheet: one row per episode, every link and image resolves to a file.
    let html = std::fs::read_to_string(out.join("episodes.html")).unwrap();
    assert_eq!(html.matches("<tr><td>").count(), rs.len());
    let links = links_resolve(&out, &html);
    assert_eq!(links, 2 * rs.len(), "a link and a thumbnail per picture (no videos asked for)");
    assert!(!html.contains("<script src") && !html.contains("http"), "no external script or resource");
    let md = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(md.contains("(episodes.html)"), "summary.md links to the sheet");
}

#[test]
fn videos_have_a_frame_per_observation_and_failures_get_theirs() {
    if modnav_testkit::available("a wgpu adapter", modnav_render::Renderer::from_env()).is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path();
    common::apartment_and_dataset(root);
    let mut o = options(root, "all");
    (o.agent.width, o.agent.image_height) = (64, 48);
    o.max_steps = 15;
    o.video = VideoChoice::All;
    run(&o, &|_| {}).unwrap();
    let out = root.join("all");
    let rs = read_results(&out.join("results.jsonl"), false).unwrap();
    for r in &rs {
        let bytes = std::fs::read(stem(&out, r).with_extension("gif")).unwrap();
        let mut opts = gif::DecodeOptions::new();
        opts.set_color_output(gif::ColorOutput::RGBA);
        let mut d = opts.read_info(&bytes[..]).unwrap();
        let (w, h) = (d.width() as u32, d.height() as u32);
        // RGB over depth on the left (64 × 96), the 96 × 96 map on the right, the caption below.
        assert_eq!((w, h), (64 + 96, 96 + video::CAPTION_PX));
        let mut frames = 0;
        let mut first: Option<Vec<u8>> = None;
        while let Some(f) = d.read_next_frame().unwrap() {
            assert_eq!((f.width as u32, f.height as u32), (w, h));
            if first.is_none() {
                first = Some(f.buffer.to_vec());
            }
            frames += 1;
        }
        assert_eq!(frames, r.steps + 1, "{}: a frame per observation", r.key);
        // The first caption: step 0, the reset, the distance to goal at reset.
        let expected = video::caption_strip(
            w,
            &video::Caption {
                step: 0,
                action: None,
                dtg: r.d0.map(|d| d as f32),
                query: "none (the oracle plans on the true navmesh)",
            },
        );
        let first = first.unwrap();
        let text = format!("step 0 | start | DTG {:.2} m", r.d0.unwrap());
        assert_eq!(video::Caption { step: 0, action: None, dtg: r.d0.map(|d| d as f32), query: "" }.lines()[0], text);
        for y in 0..video::CAPTION_PX {
            for x in 0..w {
                let i = (((2 * 48 + y) * w + x) * 4) as usize;
                let want = expected.get(x, y).unwrap();
                assert_eq!(&first[i..i + 3], want, "caption pixel ({x}, {y})");
            }
        }
    }
    // Failures only: a video exactly for the episodes that did not succeed.
    let mut o = options(root, "failures");
    (o.agent.width, o.agent.image_height) = (64, 48);
    o.max_steps = 15;
    o.video = VideoChoice::Failures;
    run(&o, &|_| {}).unwrap();
    let out = root.join("failures");
    let rs = read_results(&out.join("results.jsonl"), false).unwrap();
    assert!(rs.iter().any(|r| r.success == Some(false)), "15 steps leave some episode unfinished");
    for r in &rs {
        assert_eq!(stem(&out, r).with_extension("gif").is_file(), r.success == Some(false), "{}", r.key);
    }
    let html = std::fs::read_to_string(out.join("episodes.html")).unwrap();
    let failed = rs.iter().filter(|r| r.success == Some(false)).count();
    assert_eq!(html.matches(">video</a>").count(), failed);
    assert_eq!(links_resolve(&out, &html), failed, "no pictures asked for: the links are the videos");
}

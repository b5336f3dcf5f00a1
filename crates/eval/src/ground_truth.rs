//! Ground-truth perception (`--encoder ground-truth`): the standard "GT semantics" ablation of
//! ObjectNav papers, which measures exploration and navigation apart from recognition.
//!
//! The semantic sensor reports instance ids, and a goal's `object_id` is the id it reports for the
//! goal (`modnav_dataset::builder`). A frame's perception is then the share of its pixels that
//! belong to a goal instance, in a 2-D embedding space where the query is `[1, 0]` (a query image
//! or text is "all goal") and a region with goal share `s` embeds as `[s, √(1 − s²)]`: its cosine
//! with the query is exactly `s`, 0 where no goal is seen. IMPRINT's grid gets one such embedding
//! per image patch ([`PATCHES`]² of them), so its cells hold the goal where the goal's pixels
//! back-project; the value map gets the frame's share, and `frontier` — VLFM's detector — goes to
//! the goal pixels' own 3-D points once it sees one.
//!
//! Any score above 0 is goal evidence and a non-goal region scores exactly 0, so the navigate
//! threshold is [`THRESHOLD`], "any goal pixel".

use modnav_core::{Rgb8, SemanticU32};
use modnav_embed::{Embedding, Encoder, Result};

/// The encoder name runs and summaries report.
pub const NAME: &str = "ground-truth";

/// Patches per image side fed to IMPRINT's grid.
pub const PATCHES: u32 = 16;

/// The navigate threshold: any goal evidence (non-goal regions score exactly 0).
pub const THRESHOLD: f32 = 1e-3;

/// The query side of ground-truth perception: every query image and text embeds as the goal
/// (`[1, 0]`); frames are embedded from the semantic sensor by the policy ([`frame_embedding`],
/// [`patch_embeddings`]), never from RGB.
#[derive(Debug, Clone, Copy, Default)]
pub struct GroundTruthEncoder;

/// `[s, √(1 − s²)]`: unit length, cosine `s` with the query `[1, 0]`.
pub fn embed_share(s: f32) -> [f32; 2] {
    let s = s.clamp(0.0, 1.0);
    [s, (1.0 - s * s).max(0.0).sqrt()]
}

impl Encoder for GroundTruthEncoder {
    fn name(&self) -> &str {
        NAME
    }
    fn dim(&self) -> usize {
        2
    }
    fn supports_text(&self) -> bool {
        true
    }
    fn embed_images(&self, images: &[Rgb8]) -> Result<Vec<Embedding>> {
        Ok(images.iter().map(|_| vec![1.0, 0.0]).collect())
    }
    fn embed_text(&self, texts: &[&str]) -> Result<Vec<Embedding>> {
        Ok(texts.iter().map(|_| vec![1.0, 0.0]).collect())
    }
    fn navigate_threshold(&self, _mode: &str) -> Option<f32> {
        Some(THRESHOLD)
    }
    fn navigate_threshold_source(&self) -> Option<String> {
        Some("ground-truth perception: any goal pixel (non-goal regions score exactly 0)".into())
    }
}

/// Whether instance `id` is one of `goals`.
fn is_goal(id: u32, goals: &[i64]) -> bool {
    id != 0 && goals.contains(&(id as i64))
}

/// The number of pixels of `sem` that show a goal instance.
pub fn goal_pixels(sem: &SemanticU32, goals: &[i64]) -> usize {
    sem.data.iter().filter(|&&id| is_goal(id, goals)).count()
}

/// Whether pixel `(u, v)` of `sem` shows a goal instance.
pub fn goal_pixels_at(sem: &SemanticU32, goals: &[i64], u: u32, v: u32) -> bool {
    u < sem.width && v < sem.height && is_goal(sem.data[(v * sem.width + u) as usize], goals)
}

/// The frame's embedding: its goal share.
pub fn frame_embedding(sem: &SemanticU32, goals: &[i64]) -> Vec<f32> {
    let n = sem.data.len().max(1);
    embed_share(goal_pixels(sem, goals) as f32 / n as f32).to_vec()
}

/// `grid × grid` patch embeddings (row-major, 2 floats each), on the lattice
/// `modnav_map`'s `Payload::Patches` uses (patch `px` spans columns `px·W/grid ..`).
pub fn patch_embeddings(sem: &SemanticU32, goals: &[i64], grid: u32) -> Vec<f32> {
    let (w, h) = (sem.width, sem.height);
    let mut out = Vec::with_capacity((grid * grid * 2) as usize);
    for py in 0..grid {
        let (v0, v1) = (py * h / grid, ((py + 1) * h / grid).max(py * h / grid + 1));
        for px in 0..grid {
            let (u0, u1) = (px * w / grid, ((px + 1) * w / grid).max(px * w / grid + 1));
            let (mut goal, mut all) = (0usize, 0usize);
            for v in v0..v1.min(h) {
                for u in u0..u1.min(w) {
                    all += 1;
                    goal += is_goal(sem.data[(v * w + u) as usize], goals) as usize;
                }
            }
            out.extend(embed_share(goal as f32 / all.max(1) as f32));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use modnav_map::query::{score, Query, QueryMode, Reduction};

    fn query() -> Query {
        let e = GroundTruthEncoder;
        Query {
            text: Some(e.embed_text(&["x"]).unwrap().remove(0)),
            images: e.embed_images(&[Rgb8::filled(1, 1, [0, 0, 0])]).unwrap(),
            mode: QueryMode::Both,
            reduction: Reduction::Mean,
        }
    }

    #[test]
    fn a_region_scores_its_goal_share() {
        // 4×2 image, goal id 7 on 3 of 8 pixels, another object (9) and the stage (0) elsewhere.
        let sem = SemanticU32::from_vec(4, 2, vec![7, 7, 9, 0, 7, 0, 0, 9]).unwrap();
        let q = query();
        assert!((score(&q, &frame_embedding(&sem, &[7])) - 3.0 / 8.0).abs() < 1e-6);
        assert_eq!(score(&q, &frame_embedding(&sem, &[5])), 0.0);
        // 2×2 patches of 2×1 pixels: [7,7] [9,0] / [7,0] [0,9].
        let p = patch_embeddings(&sem, &[7, 9], 2);
        let shares: Vec<f32> = p.chunks(2).map(|e| score(&q, e)).collect();
        let want = [1.0, 0.5, 0.5, 0.5];
        for (s, w) in shares.iter().zip(want) {
            assert!((s - w).abs() < 1e-6, "{shares:?}");
        }
        // The stage (id 0) is never a goal, even if a dataset named object 0.
        assert_eq!(goal_pixels(&sem, &[0]), 0);
    }
}

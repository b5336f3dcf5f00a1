//! `modnav calibrate`: measures IMPRINT's navigate threshold for an encoder and query mode.
//!
//! IMPRINT switches from exploring to navigating when the best place's similarity to the query
//! reaches a threshold (0.40 for BLIP-2's space); every other embedding space needs its own. On a
//! dataset, the frames the agent's camera sees from each goal's view points (facing the goal) are
//! the positives of that episode's query, and the frames at the view points of the scene's other
//! goals — objects with a different description — its negatives. The threshold reported is the
//! one that best separates them (Youden's J = TPR − FPR, the largest; ties: the lowest), with the
//! ROC AUC (Mann–Whitney) and both sides' means, so a user sees how separable the space is at all.
//! Frame-level similarity stands in for the cell-level score the policy thresholds (a cell's
//! score aggregates the frames that saw it).

use crate::explore::build_query;
use crate::options::RunOptions;
use crate::EvalError;
use glam::{Quat, Vec3};
use modnav_sim::{EpisodeSpec, SensorBackend, Simulator};
use serde::Serialize;
use std::collections::BTreeMap;
use std::sync::Arc;

/// The appearance encoder's calibration file, relative to the repository root.
pub use modnav_embed::appearance::CALIBRATION_FILE as APPEARANCE_CALIBRATION;

/// What calibration measured.
#[derive(Debug, Clone, Serialize)]
pub struct Calibration {
    /// Encoder name.
    pub encoder: String,
    /// Query mode and source, as summaries name them.
    pub query: String,
    /// Episodes (queries) used.
    pub episodes: usize,
    /// Positive (goal-view) frame scores.
    pub positives: usize,
    /// Negative (other-goal) frame scores.
    pub negatives: usize,
    /// The threshold with the largest Youden's J.
    pub threshold: f32,
    /// True-positive rate at the threshold.
    pub tpr: f64,
    /// False-positive rate at the threshold.
    pub fpr: f64,
    /// ROC area under the curve.
    pub auc: f64,
    /// The AUC's 95 % interval (Hanley–McNeil; frames of one goal are not independent, so it is
    /// if anything too narrow).
    pub auc_ci: (f64, f64),
    /// Whether goal and non-goal frames are separable at all: the interval lies above 0.5. When
    /// not, the threshold is no better than chance and `modnav calibrate --write` refuses it.
    pub separable: bool,
    /// Mean positive score.
    pub positive_mean: f64,
    /// Mean negative score.
    pub negative_mean: f64,
}

/// Youden's-J threshold, its TPR and FPR, and the ROC AUC of `pos` against `neg`.
pub fn separate(pos: &[f32], neg: &[f32]) -> Option<(f32, f64, f64, f64)> {
    if pos.is_empty() || neg.is_empty() {
        return None;
    }
    let mut cand: Vec<f32> = pos.iter().chain(neg).copied().collect();
    cand.sort_by(f32::total_cmp);
    cand.dedup();
    let rate = |xs: &[f32], t: f32| xs.iter().filter(|&&x| x >= t).count() as f64 / xs.len() as f64;
    let mut best = (cand[0], -1.0f64, 0.0, 0.0);
    for &t in &cand {
        let (tp, fp) = (rate(pos, t), rate(neg, t));
        if tp - fp > best.1 + 1e-12 {
            best = (t, tp - fp, tp, fp);
        }
    }
    let mut u = 0.0;
    for &p in pos {
        for &n in neg {
            u += if p > n {
                1.0
            } else if p == n {
                0.5
            } else {
                0.0
            };
        }
    }
    Some((best.0, best.2, best.3, u / (pos.len() * neg.len()) as f64))
}

/// The 95 % interval of a ROC AUC from `pos` positives and `neg` negatives (Hanley & McNeil 1982:
/// `SE² = (A(1−A) + (P−1)(Q1−A²) + (N−1)(Q2−A²)) / (P·N)`, `Q1 = A/(2−A)`, `Q2 = 2A²/(1+A)`),
/// clamped to [0, 1].
pub fn auc_interval(auc: f64, pos: usize, neg: usize) -> (f64, f64) {
    let (p, n) = (pos.max(1) as f64, neg.max(1) as f64);
    let (q1, q2) = (auc / (2.0 - auc), 2.0 * auc * auc / (1.0 + auc));
    let var = (auc * (1.0 - auc) + (p - 1.0) * (q1 - auc * auc) + (n - 1.0) * (q2 - auc * auc)) / (p * n);
    let half = 1.96 * var.max(0.0).sqrt();
    ((auc - half).max(0.0), (auc + half).min(1.0))
}

/// The rotation facing from `from` towards `to` about +Y (Habitat: −Z forward).
fn facing(from: Vec3, to: Vec3) -> Quat {
    let d = to - from;
    Quat::from_rotation_y((-d.x).atan2(-d.z))
}

/// Calibrates on up to `episodes` episodes of `opts.dataset` (spread evenly), `views` view points
/// per goal, with `opts`' encoder, query mode, image source and sensor resolution.
pub fn calibrate(opts: &RunOptions, episodes: usize, views: usize) -> Result<Calibration, EvalError> {
    if opts.encoder == crate::EncoderChoice::GroundTruth {
        return Err(EvalError::EnvState(
            "--encoder ground-truth: ground-truth perception reads the semantic sensor and navigates on any goal pixel; it has no threshold to calibrate".into(),
        ));
    }
    let ds = modnav_dataset::ObjectNavDataset::load(&opts.dataset)?;
    let all: Vec<EpisodeSpec> = ds.episodes().iter().filter_map(|e| crate::episodes::spec(e).ok()).collect();
    let stride = all.len().div_ceil(episodes.max(1)).max(1);
    let chosen: Vec<&EpisodeSpec> = all.iter().step_by(stride).collect();
    let mut by_scene: BTreeMap<&str, Vec<&EpisodeSpec>> = BTreeMap::new();
    for s in &chosen {
        by_scene.entry(s.scene_id.as_str()).or_default().push(s);
    }
    let encoder = opts.encoder.open()?;
    let retrieve = crate::queries::retriever(opts, None)?;
    let (mut pos, mut neg) = (Vec::new(), Vec::new());
    for (scene_id, specs) in by_scene {
        let (scene, nav) = crate::runner::load_scene_nav(opts, scene_id)?;
        let scene = Arc::new(scene);
        let sensors = SensorBackend::gpu(&scene)?;
        let mut sim = Simulator::new(scene.clone(), Arc::new(nav), opts.agent.clone(), sensors)?;
        // Frames at every goal's view points (of all the scene's episodes), by description.
        let mut frames: Vec<(String, Vec<f32>)> = Vec::new();
        let mut described = std::collections::BTreeSet::new();
        for s in all.iter().filter(|s| s.scene_id == scene_id) {
            if !described.insert(s.category.clone()) {
                continue;
            }
            let mut images = Vec::new();
            for vp in s.view_points.iter().take(views) {
                let goal = s
                    .goal_positions
                    .iter()
                    .min_by(|a, b| a.distance(*vp).total_cmp(&b.distance(*vp)))
                    .copied()
                    .unwrap_or(*vp);
                let obs = sim.reset(*vp, facing(*vp, goal))?;
                if let Some(rgb) = obs.rgb {
                    images.push(rgb);
                }
            }
            for e in encoder.embed_images(&images)? {
                frames.push((s.category.clone(), e));
            }
        }
        for s in specs {
            let q = build_query(encoder.as_ref(), &retrieve, &opts.explore, s, &sim)?;
            for (d, e) in &frames {
                let v = modnav_map::query::score(&q, e);
                if *d == s.category {
                    pos.push(v);
                } else {
                    neg.push(v);
                }
            }
        }
    }
    let (threshold, tpr, fpr, auc) = separate(&pos, &neg).ok_or_else(|| {
        EvalError::from(
            modnav_core::InputError::new(
                &opts.dataset,
                "episodes",
                "episodes with goal view points in scenes with other goals",
            )
            .found(format!("{} positive and {} negative frames", pos.len(), neg.len())),
        )
    })?;
    let mean = |x: &[f32]| x.iter().map(|&v| v as f64).sum::<f64>() / x.len() as f64;
    let auc_ci = auc_interval(auc, pos.len(), neg.len());
    Ok(Calibration {
        auc_ci,
        separable: auc_ci.0 > 0.5,
        encoder: encoder.name().to_string(),
        query: crate::queries::query_label(&RunOptions { policy: crate::PolicyKind::Imprint, ..opts.clone() })
            .unwrap_or_default(),
        episodes: chosen.len(),
        positives: pos.len(),
        negatives: neg.len(),
        threshold,
        tpr,
        fpr,
        auc,
        positive_mean: mean(&pos),
        negative_mean: mean(&neg),
    })
}

/// Writes the threshold of query `mode` into `manifest`'s `navigate_threshold` table (keeping the
/// other modes' values) with `navigate_threshold_source = source`: the two top-level lines are
/// replaced, or added before the first `[table]`; atomically. Works on a `model.toml` and on
/// `assets/calibration/appearance.toml`.
pub fn write_threshold(manifest: &std::path::Path, mode: &str, t: f32, source: &str) -> Result<(), EvalError> {
    let text =
        std::fs::read_to_string(manifest).map_err(|source| EvalError::Io { path: manifest.to_path_buf(), source })?;
    let doc: toml::Table = toml::from_str(&text)
        .map_err(|e| modnav_core::InputError::new(manifest, "", "a TOML manifest").found(e.message()))?;
    let mut modes: BTreeMap<String, f64> = BTreeMap::new();
    match doc.get("navigate_threshold") {
        Some(toml::Value::Float(v)) => {
            modes.insert("image".into(), *v);
        }
        Some(toml::Value::Table(tb)) => {
            for (k, v) in tb {
                if let Some(v) = v.as_float() {
                    modes.insert(k.clone(), v);
                }
            }
        }
        _ => {}
    }
    modes.insert(mode.to_string(), t as f64);
    let inner: Vec<String> = modes.iter().map(|(k, v)| format!("{k} = {v:.3}")).collect();
    let mut sources: BTreeMap<String, String> = BTreeMap::new();
    if let Some(old) = doc.get("navigate_threshold_source").and_then(|v| v.as_str()) {
        // One entry per mode: "image: …; text: …".
        for part in old.split(" | ") {
            if let Some((m, s)) = part.split_once(": ").filter(|(m, _)| modes.contains_key(*m)) {
                sources.insert(m.to_string(), s.to_string());
            }
        }
    }
    sources.insert(mode.to_string(), source.replace('"', "'"));
    let src: Vec<String> = sources.iter().map(|(m, s)| format!("{m}: {s}")).collect();
    let lines = [
        format!("navigate_threshold = {{ {} }}", inner.join(", ")),
        format!("navigate_threshold_source = \"{}\"", src.join(" | ")),
    ];
    let mut out: Vec<String> = Vec::new();
    let mut top = true;
    let mut placed = false;
    for l in text.lines() {
        let trimmed = l.trim_start();
        if trimmed.starts_with('[') && top {
            top = false;
            out.extend(lines.iter().cloned());
            placed = true;
        }
        if top
            && (trimmed.starts_with("navigate_threshold ")
                || trimmed.starts_with("navigate_threshold=")
                || trimmed.starts_with("navigate_threshold_source"))
        {
            continue;
        }
        out.push(l.to_string());
    }
    if !placed {
        out.extend(lines.iter().cloned());
    }
    modnav_core::write_atomic(manifest, (out.join("\n") + "\n").as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn youden_threshold_and_auc_by_hand() {
        // pos {0.9, 0.8, 0.4}, neg {0.5, 0.3, 0.2}: at 0.8 TPR 2/3 FPR 0 (J 0.667); at 0.4 TPR 1
        // FPR 1/3 (J 0.667, not larger); AUC = 8/9 (0.4 loses to 0.5 only).
        // Hanley–McNeil by hand: A = 0.5, 10 + 10 → Q1 = Q2 = 1/3, SE² = (0.25 + 2·9·(1/3 − 0.25)) / 100.
        let (lo, hi) = auc_interval(0.5, 10, 10);
        let se = ((0.25 + 18.0 * (1.0 / 3.0 - 0.25)) / 100.0f64).sqrt();
        assert!((lo - (0.5 - 1.96 * se)).abs() < 1e-9 && (hi - (0.5 + 1.96 * se)).abs() < 1e-9, "{lo} {hi}");
        assert!((lo - 0.2407).abs() < 1e-3);
        // Perfect separation on many frames: the interval is narrow and above 0.5.
        let (lo, hi) = auc_interval(1.0, 200, 200);
        assert!(lo > 0.99 && hi == 1.0);
        let (t, tpr, fpr, auc) = separate(&[0.9, 0.8, 0.4], &[0.5, 0.3, 0.2]).unwrap();
        assert!((t - 0.4).abs() < 1e-6 || (t - 0.8).abs() < 1e-6);
        assert!((tpr - fpr - 2.0 / 3.0).abs() < 1e-9);
        assert!((auc - 8.0 / 9.0).abs() < 1e-9);
        let (t, tpr, fpr, auc) = separate(&[1.0, 0.9], &[0.1, 0.2]).unwrap();
        assert_eq!((t, tpr, fpr, auc), (0.9, 1.0, 0.0, 1.0));
        assert!(separate(&[], &[0.1]).is_none());
    }

    #[test]
    fn facing_turns_minus_z_towards_the_target() {
        let q = facing(Vec3::ZERO, Vec3::new(1.0, 0.0, 0.0));
        assert!((q * Vec3::NEG_Z - Vec3::X).length() < 1e-5);
        let q = facing(Vec3::new(1.0, 0.0, 1.0), Vec3::new(1.0, 2.0, 5.0));
        assert!((q * Vec3::NEG_Z - Vec3::Z).length() < 1e-5);
    }

    #[test]
    fn threshold_is_written_into_the_manifest() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("model.toml");
        std::fs::write(&p, "name = \"m\"\ndim = 4\nnavigate_threshold = 0.55\n\n[image]\nfile = \"a\"\n").unwrap();
        write_threshold(&p, "text", 0.2994, "data A").unwrap();
        write_threshold(&p, "both", 0.61, "data B").unwrap();
        let t = std::fs::read_to_string(&p).unwrap();
        assert_eq!(t.lines().filter(|l| l.starts_with("navigate_threshold =")).count(), 1, "{t}");
        assert_eq!(t.lines().filter(|l| l.starts_with("navigate_threshold_source =")).count(), 1, "{t}");
        let doc: toml::Table = toml::from_str(&t).unwrap();
        let nt = doc["navigate_threshold"].as_table().unwrap();
        assert_eq!(nt["image"].as_float(), Some(0.55));
        assert_eq!(nt["text"].as_float(), Some(0.299));
        assert_eq!(nt["both"].as_float(), Some(0.61));
        assert_eq!(doc["navigate_threshold_source"].as_str(), Some("both: data B | text: data A"));
        assert!(t.contains("[image]\nfile"));
        // The manifest still reads, with the thresholds per mode.
        assert_eq!(doc["dim"].as_integer(), Some(4));
    }
}

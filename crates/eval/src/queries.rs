//! Where a run's queries come from: the query-image source of `opts.retrieval` (held-out or
//! own-model catalogue, a folder, a web search through the cache), the record of every query's
//! images (`OUT/retrieval.jsonl`), and the summary's description of what the queries were made of.

use crate::options::{RetrievalChoice, RunOptions};
use crate::{EvalError, PolicyKind};
use modnav_sim::Simulator;
use std::collections::BTreeMap;
use std::sync::{Arc, Mutex};

/// The run's query-image source (`opts.retrieval`), recording every query's images to `log`.
pub fn retriever(opts: &RunOptions, log: Option<std::path::PathBuf>) -> Result<crate::explore::Retriever, EvalError> {
    let seed = opts.seed;
    let log = RetrievalLog::new(log);
    let retrieve: crate::explore::Retriever = match &opts.retrieval {
        RetrievalChoice::Dir(d) => {
            let src = modnav_retrieve::folder::FolderSource { root: d.clone() };
            Arc::new(move |sim: &Simulator, q: &str, n: usize| {
                use modnav_retrieve::ImageSource;
                Ok(log.keep(sim, q, "dir", src.fetch(q, n)?))
            })
        }
        RetrievalChoice::Web => {
            let cache = modnav_retrieve::cache::Cache::new(opts.web.cache_root());
            let src = modnav_retrieve::web::WebSource::new(opts.web.config()?, cache)?;
            Arc::new(move |sim: &Simulator, q: &str, n: usize| {
                use modnav_retrieve::ImageSource;
                let name = src.name().to_string();
                Ok(log.keep(sim, q, &name, src.fetch(q, n)?))
            })
        }
        RetrievalChoice::Catalog | RetrievalChoice::CatalogSelf => {
            use modnav_retrieve::catalog::{CatalogMode, CatalogSource};
            let mode =
                if opts.retrieval == RetrievalChoice::Catalog { CatalogMode::HeldOut } else { CatalogMode::OwnModel };
            let sources: Mutex<BTreeMap<String, Arc<CatalogSource>>> = Mutex::new(BTreeMap::new());
            Arc::new(move |sim: &Simulator, q: &str, n: usize| {
                use modnav_retrieve::ImageSource;
                let key = sim.scene.source.display().to_string();
                let src = {
                    let mut m = sources.lock().unwrap_or_else(|p| p.into_inner());
                    match m.get(&key) {
                        Some(s) => s.clone(),
                        None => {
                            let s = Arc::new(CatalogSource::new(sim.scene.clone(), 224, seed, mode)?);
                            m.insert(key, s.clone());
                            s
                        }
                    }
                };
                let name = src.name().to_string();
                Ok(log.keep(sim, q, &name, src.fetch(q, n)?))
            })
        }
    };
    Ok(retrieve)
}

/// Whether the run's policy queries with retrieved images.
pub fn uses_images(opts: &RunOptions) -> bool {
    use modnav_map::{QueryMode, Reduction};
    let images = matches!(opts.explore.query_mode, QueryMode::Image | QueryMode::Both)
        || opts.explore.reduction == Reduction::Hybrid;
    match opts.policy {
        PolicyKind::Imprint | PolicyKind::ImprintStatic | PolicyKind::Random => images,
        PolicyKind::Frontier => opts.explore.query_mode == QueryMode::Image,
        PolicyKind::Oracle | PolicyKind::Exec | PolicyKind::Onnx | PolicyKind::Python => false,
    }
}

/// What a goal-map policy's queries are made of, for the summary: mode, image source, encoder.
pub fn query_label(opts: &RunOptions) -> Option<String> {
    use modnav_map::QueryMode;
    let encoder = match &opts.encoder {
        crate::EncoderChoice::Appearance => "appearance".to_string(),
        crate::EncoderChoice::GroundTruth => "ground-truth (semantic sensor)".to_string(),
        crate::EncoderChoice::Onnx(p) => {
            modnav_embed::manifest::Manifest::read(p).map(|m| m.name).unwrap_or_else(|_| p.display().to_string())
        }
    };
    if opts.policy == PolicyKind::Frontier && opts.explore.query_mode != QueryMode::Image {
        return Some(format!(
            "VLFM's text prompt \"{}\", encoder {encoder}",
            crate::explore::vlfm_prompt(&opts.explore.vlfm_prompt, "{target}")
        ));
    }
    if !matches!(
        opts.policy,
        PolicyKind::Imprint | PolicyKind::ImprintStatic | PolicyKind::Frontier | PolicyKind::Random
    ) {
        return None;
    }
    let images = || format!("{} images from {}", opts.explore.images, opts.retrieval.label());
    let what = match opts.explore.query_mode {
        QueryMode::Text => format!("the goal's description as text, encoder {encoder}"),
        QueryMode::Image => format!("{}, encoder {encoder}", images()),
        QueryMode::Both => format!("text and {}, encoder {encoder}", images()),
    };
    Some(if matches!(opts.policy, PolicyKind::Imprint | PolicyKind::Random) {
        let (t, from) = threshold_used(opts);
        format!("{what}; navigate threshold {t:.3} ({from})")
    } else {
        what
    })
}

/// The navigate threshold an IMPRINT run uses for its query mode and where it came from: the
/// run's `explore.threshold`, else the encoder's calibration (model.toml, or the appearance
/// encoder's compiled-in calibration file) with its recorded source, else IMPRINT's 0.40.
pub fn threshold_used(opts: &RunOptions) -> (f32, String) {
    if let Some(t) = opts.explore.threshold {
        return (t, "set by the run: --threshold / explore.threshold".into());
    }
    let mode = crate::explore::mode_key(opts.explore.query_mode);
    let (thr, src, file) = match &opts.encoder {
        crate::EncoderChoice::GroundTruth => {
            return (crate::ground_truth::THRESHOLD, "ground-truth perception: any goal pixel".into());
        }
        crate::EncoderChoice::Appearance => {
            let (t, s) = modnav_embed::appearance::calibration();
            (t, s, modnav_embed::appearance::CALIBRATION_FILE.to_string())
        }
        crate::EncoderChoice::Onnx(p) => match modnav_embed::manifest::Manifest::read(p) {
            Ok(m) => (m.navigate_threshold, m.navigate_threshold_source, p.display().to_string()),
            Err(_) => (None, None, p.display().to_string()),
        },
    };
    match thr.and_then(|t| t.for_mode(mode)) {
        Some(t) => (t, format!("{file}: {}", src.unwrap_or_else(|| "no source recorded".into()))),
        None => (
            crate::explore::IMPRINT_THRESHOLD,
            "IMPRINT's 0.40 for BLIP-2; not calibrated for this encoder and mode".into(),
        ),
    }
}

/// The file beside `results.jsonl` recording every query's images (see [`RetrievalLog`]).
pub const RETRIEVAL_LOG: &str = "retrieval.jsonl";

/// Records, once per (scene, query) and policy instance, which images a query got and where
/// they came from (`{"scene", "query", "source", "images": [{"provenance", "sha256"}], "errors"}`
/// per line of `OUT/retrieval.jsonl`), so a run can be audited: which models a catalogue
/// rendered, which URLs a web search returned.
struct RetrievalLog {
    path: Option<std::path::PathBuf>,
    seen: Mutex<std::collections::BTreeSet<(String, String)>>,
}

impl RetrievalLog {
    fn new(path: Option<std::path::PathBuf>) -> Self {
        Self { path, seen: Mutex::new(Default::default()) }
    }

    /// Records `got` (the first time) and returns its images.
    fn keep(
        &self,
        sim: &Simulator,
        query: &str,
        source: &str,
        got: modnav_retrieve::Fetched,
    ) -> Vec<modnav_core::Rgb8> {
        let scene = sim.scene.source.display().to_string();
        let first = self.seen.lock().unwrap_or_else(|p| p.into_inner()).insert((scene.clone(), query.to_string()));
        if let (true, Some(path)) = (first, &self.path) {
            let line = serde_json::json!({
                "scene": scene,
                "query": query,
                "source": source,
                "images": got.images.iter().map(|r| serde_json::json!({"provenance": r.provenance, "sha256": r.sha256})).collect::<Vec<_>>(),
                "errors": got.errors,
            });
            use std::io::Write;
            // One line per write, appended: concurrent workers interleave whole lines.
            let w = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(path)
                .and_then(|mut f| f.write_all(format!("{line}\n").as_bytes()));
            if let Err(e) = w {
                tracing::warn!("{}: {e}", path.display());
            }
        }
        got.images.into_iter().map(|r| r.image).collect()
    }
}

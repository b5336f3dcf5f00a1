//! `modnav calibrate`: IMPRINT's navigate threshold for an encoder and query mode, measured on a
//! dataset (library: `modnav_eval::calibrate`).

use anyhow::{bail, Result};
use clap::Args;
use modnav_eval::options::{parse_resolution, EncoderChoice, RetrievalChoice, RunOptions};
use std::path::PathBuf;

#[derive(Args)]
pub struct CalibrateArgs {
    /// ObjectNav dataset (split file or folder).
    #[arg(long)]
    dataset: PathBuf,
    /// Where scene ids are resolved.
    #[arg(long)]
    scenes: PathBuf,
    /// Encoder: appearance, efficientnet, conse or a model.toml.
    #[arg(long, default_value = "conse")]
    encoder: String,
    /// Query mode: text, image or both.
    #[arg(long, default_value = "image")]
    query_mode: String,
    /// Query images: catalog, catalog-self or a folder (as `modnav eval --retrieval`).
    #[arg(long, default_value = "catalog")]
    retrieval: String,
    /// Images per query.
    #[arg(long, default_value_t = 15)]
    images: usize,
    /// Sensor resolution WxH.
    #[arg(long, default_value = "160x120")]
    resolution: String,
    /// Episodes (queries) used, spread evenly over the dataset.
    #[arg(long, default_value_t = 24)]
    episodes: usize,
    /// View points rendered per goal description.
    #[arg(long, default_value_t = 3)]
    views: usize,
    /// Navmesh cache folder.
    #[arg(long)]
    cache: Option<PathBuf>,
    /// Write the threshold and its source into the encoder's model.toml (`navigate_threshold`, this
    /// query mode's entry; for the appearance encoder: assets/calibration/appearance.toml, compiled in).
    #[arg(long)]
    write: bool,
    /// With `--write`: write the threshold even when goal and non-goal frames are not separable
    /// (the AUC's 95 % interval reaches 0.5); the source then says so.
    #[arg(long)]
    force: bool,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(a: CalibrateArgs) -> Result<()> {
    let mut o = RunOptions::new(a.dataset, a.scenes, PathBuf::new());
    o.encoder = EncoderChoice::from_name(&a.encoder)?;
    o.retrieval = RetrievalChoice::from_name(&a.retrieval);
    o.explore.images = a.images;
    o.explore.query_mode = match a.query_mode.as_str() {
        "text" => modnav_map::QueryMode::Text,
        "image" => modnav_map::QueryMode::Image,
        "both" => modnav_map::QueryMode::Both,
        m => bail!("--query-mode {m}: expected text, image or both"),
    };
    (o.agent.width, o.agent.image_height) = parse_resolution(&a.resolution)?;
    if let Some(c) = a.cache {
        o.cache = c;
    }
    let c = modnav_eval::calibrate::calibrate(&o, a.episodes, a.views)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&c)?);
    } else {
        println!(
            "| encoder | query | episodes | positives | negatives | threshold | TPR | FPR | AUC [95% CI] | mean + | mean − |"
        );
        println!("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
        println!(
            "| {} | {} | {} | {} | {} | {:.3} | {:.2} | {:.2} | {:.3} [{:.3}, {:.3}] | {:.3} | {:.3} |",
            c.encoder,
            c.query,
            c.episodes,
            c.positives,
            c.negatives,
            c.threshold,
            c.tpr,
            c.fpr,
            c.auc,
            c.auc_ci.0,
            c.auc_ci.1,
            c.positive_mean,
            c.negative_mean
        );
    }
    if !c.separable {
        eprintln!(
            "WARNING: goal and non-goal frames are NOT separable with this encoder and query (AUC {:.3}, 95 % interval [{:.3}, {:.3}] reaches 0.5): any threshold is no better than chance, and a policy using it switches to navigating on frames that do not show the goal",
            c.auc, c.auc_ci.0, c.auc_ci.1
        );
    }
    if a.write && !c.separable && !a.force {
        bail!("--write: refused, the frames are not separable (AUC 95 % interval [{:.3}, {:.3}]); pass --force to write it anyway", c.auc_ci.0, c.auc_ci.1);
    }
    if a.write {
        let target = match &o.encoder {
            EncoderChoice::Onnx(m) => m.clone(),
            // The appearance encoder has no model.toml: its thresholds are a data file compiled in.
            EncoderChoice::Appearance => PathBuf::from(modnav_eval::calibrate::APPEARANCE_CALIBRATION),
            EncoderChoice::GroundTruth => {
                bail!("--write: ground-truth perception has a fixed threshold, nothing to write")
            }
        };
        if !target.is_file() {
            bail!("--write: {} not found (for the appearance encoder, run from the repository root)", target.display());
        }
        let source = format!(
            "modnav calibrate (max Youden's J, goal-view vs other-goal frames) on {}: {} episodes, {} / {} frames, TPR {:.2}, FPR {:.2}, AUC {:.3} [95% CI {:.3}, {:.3}]{}",
            o.dataset.display(),
            c.episodes,
            c.positives,
            c.negatives,
            c.tpr,
            c.fpr,
            c.auc,
            c.auc_ci.0,
            c.auc_ci.1,
            if c.separable { "" } else { " — NOT separable: no better than chance" }
        );
        modnav_eval::calibrate::write_threshold(&target, &a.query_mode, c.threshold, &source)?;
        eprintln!("wrote navigate_threshold.{} = {:.3} into {}", a.query_mode, c.threshold, target.display());
        // Installed models: also the repository's record, which the set-up step applies to a fresh install.
        let dir = std::path::Path::new("assets/calibration");
        if let (EncoderChoice::Onnx(m), true) = (&o.encoder, dir.is_dir()) {
            if let Some(name) = m.parent().and_then(|p| p.file_name()) {
                let record = dir.join(format!("{}.toml", name.to_string_lossy()));
                if !record.is_file() {
                    std::fs::write(
                        &record,
                        format!("# IMPRINT's navigate thresholds of the installed model `{}`, written by `modnav calibrate --write`;\n# scripts/setup-deps.sh puts them into its model.toml.\n", name.to_string_lossy()),
                    )?;
                }
                modnav_eval::calibrate::write_threshold(&record, &a.query_mode, c.threshold, &source)?;
                eprintln!("and into {}", record.display());
            }
        }
    }
    Ok(())
}

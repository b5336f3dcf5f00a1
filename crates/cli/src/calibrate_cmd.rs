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
    /// Write the threshold into the encoder's model.toml (`navigate_threshold`, this query mode's entry).
    #[arg(long)]
    write: bool,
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
            "| encoder | query | episodes | positives | negatives | threshold | TPR | FPR | AUC | mean + | mean − |"
        );
        println!("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
        println!(
            "| {} | {} | {} | {} | {} | {:.3} | {:.2} | {:.2} | {:.3} | {:.3} | {:.3} |",
            c.encoder,
            c.query,
            c.episodes,
            c.positives,
            c.negatives,
            c.threshold,
            c.tpr,
            c.fpr,
            c.auc,
            c.positive_mean,
            c.negative_mean
        );
    }
    if a.write {
        let EncoderChoice::Onnx(m) = &o.encoder else {
            bail!("--write needs an ONNX encoder with a model.toml (the appearance encoder has none)");
        };
        modnav_eval::calibrate::write_threshold(m, &a.query_mode, c.threshold)?;
        eprintln!("wrote navigate_threshold.{} = {:.3} into {}", a.query_mode, c.threshold, m.display());
    }
    Ok(())
}

//! `modnav embed`: what an encoder sees — texts and images in one space (library: `modnav_embed::inspect`).

use anyhow::Result;
use clap::{Args, Subcommand};
use modnav_eval::options::EncoderChoice;
use std::path::PathBuf;

#[derive(Args)]
pub struct EmbedArgs {
    #[command(subcommand)]
    command: EmbedCommand,
    /// Encoder: appearance, efficientnet, conse or the path of a model.toml.
    #[arg(long, global = true, default_value = "conse")]
    encoder: String,
    /// Print JSON (the vectors, every pair's cosine similarity, ConSE classes) instead of a table.
    #[arg(long, global = true)]
    json: bool,
    /// Classes listed per image (ConSE encoders).
    #[arg(long, global = true, default_value_t = 5)]
    top: usize,
}

#[derive(Subcommand)]
enum EmbedCommand {
    /// Embed texts (and, with --image, images) and compare them all.
    Text {
        /// Texts.
        #[arg(required = true)]
        texts: Vec<String>,
        /// Images to compare with.
        #[arg(long = "image")]
        images: Vec<PathBuf>,
    },
    /// Embed images (and, with --text, texts) and compare them all.
    Image {
        /// Image files (PNG, JPEG).
        #[arg(required = true)]
        images: Vec<PathBuf>,
        /// Texts to compare with.
        #[arg(long = "text")]
        texts: Vec<String>,
    },
}

pub fn run(a: EmbedArgs) -> Result<()> {
    let (texts, images) = match a.command {
        EmbedCommand::Text { texts, images } => (texts, images),
        EmbedCommand::Image { images, texts } => (texts, images),
    };
    let encoder = EncoderChoice::from_name(&a.encoder)?.open()?;
    let paths: Vec<&std::path::Path> = images.iter().map(PathBuf::as_path).collect();
    let c = modnav_embed::inspect::compare(encoder.as_ref(), &texts, &paths, a.top)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&c)?);
    } else {
        print!("{}", c.table());
    }
    Ok(())
}

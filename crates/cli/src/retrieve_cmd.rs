//! `modnav retrieve`: warm the retrieval cache and show what a query gets.

use anyhow::{bail, Context, Result};
use clap::Args;
use modnav_retrieve::cache::Cache;
use modnav_retrieve::web::{WebConfig, WebSource};
use modnav_retrieve::ImageSource;
use std::path::PathBuf;
use std::sync::Arc;

#[derive(Args)]
pub struct RetrieveArgs {
    /// Queries (e.g. "Drinkware: teal enamel camping mug").
    #[arg(required = true)]
    queries: Vec<String>,
    /// Images per query.
    #[arg(long, default_value_t = 15)]
    n: usize,
    /// Source: web (search API + cache), dir (DIR/<query>/*.jpg|png), catalog (held-out models that
    /// fit the description, never the goal) or catalog-self (the object's own model: an upper bound).
    #[arg(long, default_value = "web")]
    source: String,
    /// Read only the cache (web).
    #[arg(long)]
    offline: bool,
    /// Cache folder (default $MODNAV_CACHE/retrieval or ~/.cache/modnav/retrieval).
    #[arg(long)]
    cache: Option<PathBuf>,
    /// Web provider preset: google (Custom Search JSON API; GOOGLE_API_KEY, GOOGLE_CSE_ID) or generic.
    #[arg(long, default_value = "google")]
    provider: String,
    /// Search URL template with {query}, {n}, {key}, {cx} (generic provider).
    #[arg(long)]
    url_template: Option<String>,
    /// JSON pointer to the results array (generic default /results).
    #[arg(long)]
    results_pointer: Option<String>,
    /// JSON pointer to a result's image URL (generic default /url).
    #[arg(long)]
    link_pointer: Option<String>,
    /// Folder of the dir source.
    #[arg(long)]
    dir: Option<PathBuf>,
    /// Scene of the catalog source.
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Write the images as PNG files into this folder, as OUT/<query>/NN.png (what `--retrieval OUT`
    /// and the `dir` source read).
    #[arg(long)]
    out: Option<PathBuf>,
}

pub fn run(a: RetrieveArgs) -> Result<()> {
    let source: Box<dyn ImageSource> = match a.source.as_str() {
        "web" => {
            let mut c = match a.provider.as_str() {
                "google" => WebConfig::google(),
                "generic" => {
                    WebConfig::generic(a.url_template.as_deref().context("--provider generic needs --url-template")?)
                }
                p => bail!("unknown --provider {p} (expected google or generic)"),
            };
            if let Some(t) = a.url_template.filter(|_| a.provider == "google") {
                c.url_template = t;
            }
            if let Some(p) = a.results_pointer {
                c.results = p;
            }
            if let Some(p) = a.link_pointer {
                c.link = p;
            }
            c.offline = a.offline;
            Box::new(WebSource::new(c, Cache::new(a.cache.unwrap_or_else(Cache::default_root)))?)
        }
        "dir" => {
            Box::new(modnav_retrieve::folder::FolderSource { root: a.dir.context("--source dir needs --dir DIR")? })
        }
        "catalog" | "catalog-self" => {
            use modnav_retrieve::catalog::{CatalogMode, CatalogSource};
            let scene = a.scene.with_context(|| format!("--source {} needs --scene SCENE", a.source))?;
            let s = modnav_scene::load_scene(&scene, None)?;
            let mode = if a.source == "catalog" { CatalogMode::HeldOut } else { CatalogMode::OwnModel };
            Box::new(CatalogSource::new(Arc::new(s), 224, 0, mode)?)
        }
        s => bail!("unknown --source {s} (expected web, dir, catalog or catalog-self)"),
    };
    for q in &a.queries {
        let t0 = std::time::Instant::now();
        let got = source.fetch(q, a.n)?;
        println!(
            "{q}: {} image(s){} in {:.2} s",
            got.images.len(),
            if got.from_cache { " from the cache" } else { "" },
            t0.elapsed().as_secs_f64()
        );
        for (i, r) in got.images.iter().enumerate() {
            println!("  {} {}×{} {}", &r.sha256[..12], r.image.width, r.image.height, r.provenance);
            if let Some(dir) = &a.out {
                // The layout the `dir` source reads: DIR/<query>/NN.png.
                let d = modnav_retrieve::folder::FolderSource::query_dir(dir, q);
                modnav_core::write_atomic(&d.join(format!("{i:02}.png")), &modnav_core::encode_png(&r.image))?;
            }
        }
        for e in &got.errors {
            println!("  error {}: {}", e.source, e.reason);
        }
    }
    Ok(())
}

//! `DIR/<query>/*.{jpg,jpeg,png}`: images a user collected (or `modnav retrieve --out DIR`
//! wrote), sorted by file name. `<query>` is the query text itself, with `/` written as `_` and
//! a leading `.` as `_` ([`FolderSource::query_dir`]).

use crate::{decode, Fetched, ImageError, ImageSource, Result, RetrieveError, Retrieved};
use std::path::PathBuf;

/// A folder of image folders named by query.
#[derive(Debug, Clone)]
pub struct FolderSource {
    /// The root.
    pub root: PathBuf,
}

impl FolderSource {
    /// The folder of `query` under `root`: the query with `/` (and a leading `.`) replaced by `_`.
    pub fn query_dir(root: &std::path::Path, query: &str) -> PathBuf {
        let mut name: String = query.chars().map(|c| if c == '/' || c == '\0' { '_' } else { c }).collect();
        if name.starts_with('.') || name.is_empty() {
            name.replace_range(..name.chars().next().map_or(0, char::len_utf8), "_");
            if name.is_empty() {
                name.push('_');
            }
        }
        root.join(name)
    }
}

impl ImageSource for FolderSource {
    fn name(&self) -> &str {
        "dir"
    }

    fn fetch(&self, query: &str, n: usize) -> Result<Fetched> {
        let dir = Self::query_dir(&self.root, query);
        let rd = std::fs::read_dir(&dir).map_err(|source| RetrieveError::Io { path: dir.clone(), source })?;
        let mut files: Vec<PathBuf> = rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                matches!(
                    p.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref(),
                    Some("jpg" | "jpeg" | "png")
                )
            })
            .collect();
        files.sort();
        let mut out = Fetched::default();
        for p in files {
            if out.images.len() >= n {
                break;
            }
            let src = p.display().to_string();
            match std::fs::read(&p).map_err(|e| e.to_string()).and_then(|b| decode(&b).map(|im| (b, im))) {
                Ok((bytes, image)) => {
                    out.images.push(Retrieved { image, provenance: src, sha256: crate::sha256_hex(&bytes) })
                }
                Err(reason) => out.errors.push(ImageError { source: src, reason }),
            }
        }
        Ok(out)
    }
}

//! Queries of the IMPRINT grid and the value map: a text embedding and N image embeddings, which
//! of them are used ([`QueryMode`]) and how their similarities are reduced ([`Reduction`]).

use modnav_core::cosine;
use serde::{Deserialize, Serialize};

/// How one similarity grid per query vector is reduced to one score per cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Reduction {
    /// Arithmetic mean of the similarities.
    Mean,
    /// Harmonic mean `n / Σ 1/vᵢ`. Guard: similarities ≤ 1e-6 count as 1e-6, so any non-positive
    /// similarity drives the score to ≈ 0 (below every cell whose similarities are all positive).
    Harmonic,
    /// The thesis' hybrid: harmonic mean of (text similarity, arithmetic mean of image similarities).
    Hybrid,
}

/// Which query vectors are used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum QueryMode {
    /// The text embedding only.
    Text,
    /// The image embeddings only.
    Image,
    /// Text and images.
    Both,
}

impl QueryMode {
    /// What a query of this mode is made of, for captions: `text`, `images`, `text + images`.
    pub fn label(self) -> &'static str {
        match self {
            QueryMode::Text => "text",
            QueryMode::Image => "images",
            QueryMode::Both => "text + images",
        }
    }
}

/// A query: a text embedding and retrieved image embeddings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Query {
    /// Text embedding.
    pub text: Option<Vec<f32>>,
    /// Image embeddings.
    pub images: Vec<Vec<f32>>,
    /// Which are used.
    pub mode: QueryMode,
    /// Reduction over the used vectors.
    pub reduction: Reduction,
}

/// Arithmetic mean.
pub fn mean(v: &[f32]) -> f32 {
    v.iter().sum::<f32>() / v.len().max(1) as f32
}

/// Harmonic mean with the documented guard (values ≤ 1e-6 count as 1e-6).
pub fn harmonic(v: &[f32]) -> f32 {
    v.len() as f32 / v.iter().map(|x| 1.0 / x.max(1e-6)).sum::<f32>()
}

/// The reduced score of embedding `e` for query `q`.
pub fn score(q: &Query, e: &[f32]) -> f32 {
    let text = q.text.as_ref().map(|t| cosine(t, e));
    let imgs: Vec<f32> = q.images.iter().map(|i| cosine(i, e)).collect();
    let used: Vec<f32> = match q.mode {
        QueryMode::Text => text.into_iter().collect(),
        QueryMode::Image => imgs.clone(),
        QueryMode::Both => text.into_iter().chain(imgs.iter().copied()).collect(),
    };
    match q.reduction {
        Reduction::Mean => mean(&used),
        Reduction::Harmonic => harmonic(&used),
        Reduction::Hybrid => harmonic(&[text.unwrap_or(0.0), mean(&imgs)]),
    }
}

//! Texts and images side by side in one encoder's space: what `modnav embed` prints.
//!
//! [`compare`] embeds every given text and image and returns the vectors, the cosine similarity
//! between every pair (texts first, then images, in the order given) and, for ConSE encoders,
//! each image's most probable classes — the words the encoder "sees" in it.

use crate::{Encoder, Result};
use modnav_core::{cosine, InputError, Rgb8};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// One embedded input.
#[derive(Debug, Clone, Serialize)]
pub struct Item {
    /// `text` or `image`.
    pub kind: &'static str,
    /// The text, or the image's path.
    pub input: String,
    /// The embedding.
    pub vector: Vec<f32>,
    /// ConSE encoders: the image's most probable classes (name, probability).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub classes: Option<Vec<(String, f32)>>,
}

/// Every input's embedding and their pairwise cosine similarities.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// The encoder's name.
    pub encoder: String,
    /// Embedding dimension.
    pub dim: usize,
    /// Texts, then images.
    pub items: Vec<Item>,
    /// `similarity[i][j]` = cosine(items[i], items[j]).
    pub similarity: Vec<Vec<f32>>,
}

/// Reads an image file (PNG, JPEG, …) as RGB; the error names the file.
pub fn load_image(path: &Path) -> Result<Rgb8, InputError> {
    let im = image::open(path).map_err(|e| InputError::new(path, "", "a PNG or JPEG image").found(e))?.to_rgb8();
    Ok(Rgb8 { width: im.width(), height: im.height(), data: im.pixels().map(|p| p.0).collect() })
}

/// Embeds `texts` and the images at `images` with `encoder` (`top` classes per image for ConSE).
pub fn compare(encoder: &dyn Encoder, texts: &[String], images: &[&Path], top: usize) -> Result<Comparison> {
    let mut items = Vec::new();
    if !texts.is_empty() {
        let refs: Vec<&str> = texts.iter().map(String::as_str).collect();
        for (t, v) in texts.iter().zip(encoder.embed_text(&refs)?) {
            items.push(Item { kind: "text", input: t.clone(), vector: v, classes: None });
        }
    }
    if !images.is_empty() {
        let imgs = images.iter().map(|p| load_image(p)).collect::<Result<Vec<_>, _>>()?;
        let classes = encoder.image_classes(&imgs, top)?;
        for (i, (p, v)) in images.iter().zip(encoder.embed_images(&imgs)?).enumerate() {
            let c = classes.as_ref().map(|c| c[i].clone());
            items.push(Item { kind: "image", input: p.display().to_string(), vector: v, classes: c });
        }
    }
    let similarity = items.iter().map(|a| items.iter().map(|b| cosine(&a.vector, &b.vector)).collect()).collect();
    Ok(Comparison { encoder: encoder.name().to_string(), dim: encoder.dim(), items, similarity })
}

impl Comparison {
    /// A Markdown table of the similarities (rows and columns numbered as the legend lists the
    /// inputs), then each image's classes where the encoder has them.
    pub fn table(&self) -> String {
        let mut s = format!("encoder {} (dim {})\n\n", self.encoder, self.dim);
        for (i, it) in self.items.iter().enumerate() {
            let _ = writeln!(s, "[{}] {} {}", i + 1, it.kind, it.input);
        }
        s.push_str("\n| cosine |");
        for i in 0..self.items.len() {
            let _ = write!(s, " [{}] |", i + 1);
        }
        s.push_str("\n|---|");
        s.push_str(&"---:|".repeat(self.items.len()));
        s.push('\n');
        for (i, row) in self.similarity.iter().enumerate() {
            let _ = write!(s, "| [{}] |", i + 1);
            for v in row {
                let _ = write!(s, " {v:.3} |");
            }
            s.push('\n');
        }
        for (i, it) in self.items.iter().enumerate() {
            if let Some(c) = &it.classes {
                let list: Vec<String> = c.iter().map(|(n, p)| format!("{n} {p:.3}")).collect();
                let _ = writeln!(s, "\n[{}] classes: {}", i + 1, list.join(", "));
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::AppearanceEncoder;

    #[test]
    fn similarities_are_the_cosines_of_the_vectors_and_images_without_text_fail() {
        let dir = tempfile::tempdir().unwrap();
        let red = dir.path().join("red.png");
        let blue = dir.path().join("blue.png");
        image::RgbImage::from_pixel(16, 16, image::Rgb([220, 20, 20])).save(&red).unwrap();
        image::RgbImage::from_pixel(16, 16, image::Rgb([20, 20, 220])).save(&blue).unwrap();
        let c = compare(&AppearanceEncoder, &[], &[red.as_path(), blue.as_path(), red.as_path()], 3).unwrap();
        assert_eq!(c.items.len(), 3);
        assert!((c.similarity[0][0] - 1.0).abs() < 1e-5);
        assert!((c.similarity[0][2] - 1.0).abs() < 1e-5, "the same file twice");
        let by_hand: f32 = c.items[0].vector.iter().zip(&c.items[1].vector).map(|(a, b)| a * b).sum::<f32>()
            / (c.items[0].vector.iter().map(|a| a * a).sum::<f32>().sqrt()
                * c.items[1].vector.iter().map(|a| a * a).sum::<f32>().sqrt());
        assert!((c.similarity[0][1] - by_hand).abs() < 1e-5);
        assert!(c.table().contains("[2] image"));
        let e = compare(&AppearanceEncoder, &["a red mug".into()], &[], 3).unwrap_err().to_string();
        assert!(e.contains("no text tower"), "{e}");
        let missing = dir.path().join("nope.png");
        let e = compare(&AppearanceEncoder, &[], &[missing.as_path()], 3).unwrap_err().to_string();
        assert!(e.contains("nope.png"), "{e}");
    }
}

//! The ONNX Runtime backend (`ort` with `load-dynamic`): the runtime library comes from
//! `ORT_DYLIB_PATH`, else from the set-up step's `.tools/onnxruntime/` ([`runtime_library`]; the
//! set-up command installs it from the PyPI `onnxruntime` wheel).

use crate::manifest::Manifest;
use crate::preprocess::Preprocess;
use crate::{EmbedError, Embedding, Encoder, Result};
use modnav_core::vector::normalize as l2_normalize;
use modnav_core::Rgb8;
use ort::session::Session;
use ort::value::Tensor;
use std::path::Path;
use std::sync::{Mutex, OnceLock};

static ENV: OnceLock<std::result::Result<ort::environment::Environment, String>> = OnceLock::new();

/// ONNX Runtime's shared library: `$ORT_DYLIB_PATH` when set (it must exist), else
/// `onnxruntime/libonnxruntime.so` in [`modnav_core::fs::tools_dir`].
pub fn runtime_library() -> std::result::Result<std::path::PathBuf, String> {
    if let Some(p) = std::env::var_os("ORT_DYLIB_PATH").filter(|v| !v.is_empty()) {
        let p = std::path::PathBuf::from(p);
        return if p.exists() {
            Ok(p)
        } else {
            Err(format!("ORT_DYLIB_PATH={} does not exist: run scripts/setup-deps.sh", p.display()))
        };
    }
    let installed = modnav_core::fs::tools_dir().map(|t| t.join("onnxruntime/libonnxruntime.so"));
    match installed {
        Some(p) if p.exists() => Ok(p),
        _ => Err("libonnxruntime.so not found: ORT_DYLIB_PATH is not set and no .tools/onnxruntime/ was found (run the README's set-up command: it installs libonnxruntime.so from the PyPI wheel onnxruntime==1.32.0 into .tools/onnxruntime/), or set ORT_DYLIB_PATH".to_string()),
    }
}

/// The process-wide ONNX Runtime environment, loading [`runtime_library`].
pub fn environment() -> Result<ort::environment::Environment> {
    ENV.get_or_init(|| {
        let path = runtime_library()?;
        let path = path.display().to_string();
        ort::init_from(&path)
            .map_err(|e| format!("loading {path}: {e}"))?
            .with_name("modnav")
            .build()
            .map_err(|e| format!("creating the environment: {e}"))
    })
    .clone()
    .map_err(EmbedError::Runtime)
}

fn session(env: &ort::environment::Environment, file: &Path) -> Result<Session> {
    let model = |message: String| EmbedError::Model { model: file.display().to_string(), message };
    Session::builder(env)
        .map_err(|e| model(e.to_string()))?
        .with_intra_threads(1)
        .map_err(|e| model(e.to_string()))?
        .commit_from_file(file)
        .map_err(|e| model(e.to_string()))
}

/// A CLIP-style encoder run by ONNX Runtime, described by a [`Manifest`].
pub struct OnnxEncoder {
    /// The manifest.
    pub manifest: Manifest,
    image: Mutex<Session>,
    text: Option<(Mutex<Session>, tokenizers::Tokenizer)>,
    pre: Preprocess,
}

impl OnnxEncoder {
    /// Loads the towers named by `model.toml`.
    pub fn open(manifest_path: &Path) -> Result<Self> {
        let m = Manifest::read(manifest_path)?;
        let env = environment()?;
        let image = Mutex::new(session(&env, &m.dir.join(&m.image.file))?);
        let text = match &m.text {
            None => None,
            Some(t) => {
                let tok = tokenizers::Tokenizer::from_file(m.dir.join(&t.tokenizer)).map_err(|e| {
                    EmbedError::Model { model: m.dir.join(&t.tokenizer).display().to_string(), message: e.to_string() }
                })?;
                Some((Mutex::new(session(&env, &m.dir.join(&t.file))?), tok))
            }
        };
        let pre = Preprocess { size: m.image.size, resize_short: m.image.resize, mean: m.image.mean, std: m.image.std };
        Ok(Self { manifest: m, image, text, pre })
    }

    fn err(&self, message: impl std::fmt::Display) -> EmbedError {
        EmbedError::Model { model: self.manifest.name.clone(), message: message.to_string() }
    }

    /// Runs the image tower and returns the named output as rows (for outputs other than the
    /// embedding, e.g. a classifier's logits).
    pub fn image_output(&self, images: &[Rgb8], output: &str) -> Result<Vec<Vec<f32>>> {
        if images.is_empty() {
            return Ok(Vec::new());
        }
        let s = self.pre.size as i64;
        let mut data = Vec::with_capacity(images.len() * 3 * (s * s) as usize);
        for im in images {
            self.pre.push_nchw(im, &mut data);
        }
        let t = Tensor::from_array(([images.len() as i64, 3, s, s], data)).map_err(|e| self.err(e))?;
        let mut sess = self.image.lock().unwrap_or_else(|p| p.into_inner());
        let out = sess.run(ort::inputs![self.manifest.image.input.as_str() => t]).map_err(|e| self.err(e))?;
        let v = out.get(output).ok_or_else(|| self.err(format!("the model has no output `{output}`")))?;
        let (shape, y) = v.try_extract_tensor::<f32>().map_err(|e| self.err(e))?;
        let row = y.len() / images.len().max(1);
        if shape.first().copied() != Some(images.len() as i64) || row * images.len() != y.len() {
            return Err(self.err(format!("output `{output}` has shape {shape:?} for a batch of {}", images.len())));
        }
        Ok(y.chunks(row).map(|c| c.to_vec()).collect())
    }

    fn finish(&self, mut rows: Vec<Vec<f32>>) -> Result<Vec<Embedding>> {
        for r in &mut rows {
            if r.len() != self.manifest.dim {
                return Err(self.err(format!(
                    "embeddings have {} values, the manifest says dim = {}",
                    r.len(),
                    self.manifest.dim
                )));
            }
            if self.manifest.normalize {
                l2_normalize(r);
            }
        }
        Ok(rows)
    }
}

impl Encoder for OnnxEncoder {
    fn name(&self) -> &str {
        &self.manifest.name
    }
    fn dim(&self) -> usize {
        self.manifest.dim
    }
    fn navigate_threshold(&self) -> Option<f32> {
        self.manifest.navigate_threshold
    }
    fn supports_text(&self) -> bool {
        self.text.is_some()
    }
    fn embed_images(&self, images: &[Rgb8]) -> Result<Vec<Embedding>> {
        let rows = self.image_output(images, &self.manifest.image.output)?;
        self.finish(rows)
    }
    fn embed_text(&self, texts: &[&str]) -> Result<Vec<Embedding>> {
        let (Some((sess, tok)), Some(cfg)) = (&self.text, &self.manifest.text) else {
            return Err(EmbedError::NoText { encoder: self.manifest.name.clone() });
        };
        if texts.is_empty() {
            return Ok(Vec::new());
        }
        let l = cfg.max_length;
        let mut ids = vec![cfg.pad_id; texts.len() * l];
        let mut mask = vec![0i64; texts.len() * l];
        for (i, t) in texts.iter().enumerate() {
            let enc = tok.encode(*t, true).map_err(|e| self.err(e))?;
            for (j, id) in enc.get_ids().iter().take(l).enumerate() {
                ids[i * l + j] = *id as i64;
                mask[i * l + j] = 1;
            }
        }
        let shape = [texts.len() as i64, l as i64];
        let mut inputs =
            ort::inputs![cfg.input_ids.as_str() => Tensor::from_array((shape, ids)).map_err(|e| self.err(e))?];
        if !cfg.attention_mask.is_empty() {
            inputs.push((
                cfg.attention_mask.clone().into(),
                Tensor::from_array((shape, mask)).map_err(|e| self.err(e))?.into(),
            ));
        }
        let mut s = sess.lock().unwrap_or_else(|p| p.into_inner());
        let out = s.run(inputs).map_err(|e| self.err(e))?;
        let v = out
            .get(cfg.output.as_str())
            .ok_or_else(|| self.err(format!("the text model has no output `{}`", cfg.output)))?;
        let (_, y) = v.try_extract_tensor::<f32>().map_err(|e| self.err(e))?;
        let row = y.len() / texts.len();
        let rows = y.chunks(row.max(1)).map(|c| c.to_vec()).collect();
        self.finish(rows)
    }
}

//! The ONNX Runtime backend (`ort` with `load-dynamic`): the runtime library comes from
//! `ORT_DYLIB_PATH`, else from the set-up step's `.tools/onnxruntime/` ([`runtime_library`]; the
//! set-up command installs it from the PyPI `onnxruntime` wheel).

use crate::manifest::{Manifest, Padding};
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
    labels: Option<LabelSpace>,
    pre: Preprocess,
}

/// A ConSE label space: class names and their text embeddings (rows of `dim`).
struct LabelSpace {
    names: Vec<String>,
    rows: Vec<f32>,
}

fn read_label_space(m: &Manifest) -> Result<Option<LabelSpace>> {
    let Some(c) = &m.conse else { return Ok(None) };
    let lp = m.dir.join(&c.labels);
    let names: Vec<String> = std::fs::read_to_string(&lp)
        .map_err(|e| modnav_core::InputError::new(&lp, "", "class names, one per line").found(e))?
        .lines()
        .map(|l| l.trim().to_string())
        .filter(|l| !l.is_empty())
        .collect();
    let ep = m.dir.join(&c.label_embeddings);
    let bytes = std::fs::read(&ep)
        .map_err(|e| modnav_core::InputError::new(&ep, "", "little-endian f32 label embeddings").found(e))?;
    if bytes.len() != names.len() * m.dim * 4 {
        return Err(modnav_core::InputError::new(
            &ep,
            "conse.label_embeddings",
            format!("{} labels × dim {} × 4 bytes = {} bytes", names.len(), m.dim, names.len() * m.dim * 4),
        )
        .found(format!("{} bytes", bytes.len()))
        .into());
    }
    let rows = bytes.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
    Ok(Some(LabelSpace { names, rows }))
}

/// The `top` largest probabilities of `softmax(logits)` as (class index, probability), largest first.
pub fn top_probabilities(logits: &[f32], top: usize) -> Vec<(usize, f32)> {
    let max = logits.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let exp: Vec<f64> = logits.iter().map(|&l| ((l - max) as f64).exp()).collect();
    let sum: f64 = exp.iter().sum();
    let mut idx: Vec<usize> = (0..logits.len()).collect();
    idx.sort_by(|&a, &b| exp[b].total_cmp(&exp[a]).then(a.cmp(&b)));
    idx.into_iter().take(top).map(|i| (i, (exp[i] / sum) as f32)).collect()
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
                let mut tok = tokenizers::Tokenizer::from_file(m.dir.join(&t.tokenizer)).map_err(|e| {
                    EmbedError::Model { model: m.dir.join(&t.tokenizer).display().to_string(), message: e.to_string() }
                })?;
                tok.with_padding(None);
                tok.with_truncation(None).map_err(|e| EmbedError::Model {
                    model: m.dir.join(&t.tokenizer).display().to_string(),
                    message: e.to_string(),
                })?;
                Some((Mutex::new(session(&env, &m.dir.join(&t.file))?), tok))
            }
        };
        let pre = Preprocess { size: m.image.size, resize_short: m.image.resize, mean: m.image.mean, std: m.image.std };
        let labels = read_label_space(&m)?;
        Ok(Self { manifest: m, image, text, labels, pre })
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

    /// For a ConSE model, each image's most probable classes (name, probability), largest first;
    /// `None` for other models.
    pub fn top_classes(&self, images: &[Rgb8], top: usize) -> Result<Option<crate::ImageClasses>> {
        let Some(space) = &self.labels else { return Ok(None) };
        let rows = self.image_output(images, &self.manifest.image.output)?;
        Ok(Some(
            rows.iter()
                .map(|l| top_probabilities(l, top).into_iter().map(|(i, p)| (space.names[i].clone(), p)).collect())
                .collect(),
        ))
    }

    fn conse(&self, space: &LabelSpace, logits: Vec<Vec<f32>>) -> Result<Vec<Embedding>> {
        let top = self.manifest.conse.as_ref().map_or(5, |c| c.top);
        let d = self.manifest.dim;
        logits
            .into_iter()
            .map(|l| {
                if l.len() != space.names.len() {
                    return Err(self.err(format!(
                        "the classifier output `{}` has {} classes, conse.labels lists {}",
                        self.manifest.image.output,
                        l.len(),
                        space.names.len()
                    )));
                }
                let mut e = vec![0f32; d];
                for (c, p) in top_probabilities(&l, top) {
                    for (x, r) in e.iter_mut().zip(&space.rows[c * d..(c + 1) * d]) {
                        *x += p * r;
                    }
                }
                Ok(e)
            })
            .collect()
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
    fn navigate_threshold(&self, mode: &str) -> Option<f32> {
        self.manifest.navigate_threshold.as_ref().and_then(|t| t.for_mode(mode))
    }
    fn navigate_threshold_source(&self) -> Option<String> {
        self.manifest.navigate_threshold_source.clone()
    }
    fn supports_text(&self) -> bool {
        self.text.is_some()
    }
    fn image_classes(&self, images: &[Rgb8], top: usize) -> Result<Option<crate::ImageClasses>> {
        self.top_classes(images, top)
    }
    fn embed_images(&self, images: &[Rgb8]) -> Result<Vec<Embedding>> {
        let rows = self.image_output(images, &self.manifest.image.output)?;
        match &self.labels {
            Some(space) => {
                let e = self.conse(space, rows)?;
                self.finish(e)
            }
            None => self.finish(rows),
        }
    }
    fn embed_text(&self, texts: &[&str]) -> Result<Vec<Embedding>> {
        let (Some((sess, tok)), Some(cfg)) = (&self.text, &self.manifest.text) else {
            return Err(EmbedError::NoText { encoder: self.manifest.name.clone() });
        };
        if texts.is_empty() {
            return Ok(Vec::new());
        }
        // The tokenizer's own padding/truncation is off (see `open`): ids are the text's tokens,
        // truncated here to max_length and padded below to max_length or the batch's longest.
        let encs = texts.iter().map(|t| tok.encode(*t, true).map_err(|e| self.err(e))).collect::<Result<Vec<_>>>()?;
        let longest = encs.iter().map(|e| e.get_ids().len()).max().unwrap_or(0).min(cfg.max_length);
        let l = match cfg.pad {
            Padding::MaxLength => cfg.max_length,
            Padding::Longest => longest.max(1),
        };
        let mut ids = vec![cfg.pad_id; texts.len() * l];
        let mut mask = vec![0i64; texts.len() * l];
        for (i, enc) in encs.iter().enumerate() {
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

/// A tensor fed to a [`Graph`]: shape and values.
pub enum Feed {
    /// float32.
    F32(Vec<i64>, Vec<f32>),
    /// uint8.
    U8(Vec<i64>, Vec<u8>),
    /// int64.
    I64(Vec<i64>, Vec<i64>),
}

/// Any ONNX model run with named inputs, read back as float32 outputs (the ONNX policies of
/// `--agent onnx:` run through it, so ONNX Runtime stays in this crate).
pub struct Graph {
    session: Session,
    file: std::path::PathBuf,
}

impl Graph {
    /// Loads `file` on the process-wide runtime (one intra-op thread).
    pub fn open(file: &Path) -> Result<Self> {
        let env = environment()?;
        Ok(Self { session: session(&env, file)?, file: file.to_path_buf() })
    }

    /// Runs the model on `inputs`; the named `outputs`' values (float32, C order), in that order.
    pub fn run(&mut self, inputs: Vec<(String, Feed)>, outputs: &[&str]) -> Result<Vec<Vec<f32>>> {
        let err = |e: &dyn std::fmt::Display| EmbedError::Model {
            model: self.file.display().to_string(),
            message: e.to_string(),
        };
        let mut feed: Vec<(std::borrow::Cow<'_, str>, ort::session::SessionInputValue<'_>)> = Vec::new();
        for (name, f) in inputs {
            let v: ort::session::SessionInputValue<'_> = match f {
                Feed::F32(s, d) => Tensor::from_array((s, d)).map_err(|e| err(&e))?.into(),
                Feed::U8(s, d) => Tensor::from_array((s, d)).map_err(|e| err(&e))?.into(),
                Feed::I64(s, d) => Tensor::from_array((s, d)).map_err(|e| err(&e))?.into(),
            };
            feed.push((name.into(), v));
        }
        let out = self.session.run(feed).map_err(|e| err(&e))?;
        let mut values = Vec::with_capacity(outputs.len());
        for name in outputs {
            let v = out.get(*name).ok_or_else(|| err(&format!("the model has no output `{name}`")))?;
            values.push(v.try_extract_tensor::<f32>().map_err(|e| err(&e))?.1.to_vec());
        }
        Ok(values)
    }
}

//! Tiny ONNX models written byte by byte (protobuf wire format, no protobuf library), with the
//! input/output contract of CLIP exports, for tests and examples:
//!
//! * [`image_model`]: `pixel_values` `[N, 3, H, W]` → GlobalAveragePool → Flatten → MatMul `W`
//!   (`3 × dim`) → `image_embeds` `[N, dim]`: the embedding is `mean colour · W`.
//! * [`text_model`]: `input_ids`, `attention_mask` `[N, L]` (int64) → Gather from a `vocab × dim`
//!   table → × mask → ReduceSum over tokens → `text_embeds` `[N, dim]`: the sum of the tokens' rows.
//!
//! * [`policy_model`]: a recurrent policy for `--agent onnx:` tests: `h_in`, `compass` `[1, 1]` →
//!   `logits` = `[h_in, compass] · W + b` `[1, A]` and `h_out` = `h_in + 1` (a step counter).
//!
//! ONNX IR 8, opset 17.

fn varint(out: &mut Vec<u8>, mut v: u64) {
    loop {
        let b = (v & 0x7f) as u8;
        v >>= 7;
        if v == 0 {
            out.push(b);
            return;
        }
        out.push(b | 0x80);
    }
}

fn key(out: &mut Vec<u8>, field: u32, wire: u8) {
    varint(out, ((field as u64) << 3) | wire as u64);
}

fn int(out: &mut Vec<u8>, field: u32, v: i64) {
    key(out, field, 0);
    varint(out, v as u64);
}

fn bytes(out: &mut Vec<u8>, field: u32, b: &[u8]) {
    key(out, field, 2);
    varint(out, b.len() as u64);
    out.extend_from_slice(b);
}

fn string(out: &mut Vec<u8>, field: u32, s: &str) {
    bytes(out, field, s.as_bytes());
}

const FLOAT: i64 = 1;
const INT64: i64 = 7;

/// A tensor dimension: fixed or symbolic.
enum Dim<'a> {
    Fixed(i64),
    Param(&'a str),
}

fn value_info(name: &str, elem: i64, dims: &[Dim<'_>]) -> Vec<u8> {
    let mut shape = Vec::new();
    for d in dims {
        let mut dim = Vec::new();
        match d {
            Dim::Fixed(v) => int(&mut dim, 1, *v),
            Dim::Param(p) => string(&mut dim, 2, p),
        }
        bytes(&mut shape, 1, &dim);
    }
    let mut tensor = Vec::new();
    int(&mut tensor, 1, elem);
    bytes(&mut tensor, 2, &shape);
    let mut ty = Vec::new();
    bytes(&mut ty, 1, &tensor);
    let mut vi = Vec::new();
    string(&mut vi, 1, name);
    bytes(&mut vi, 2, &ty);
    vi
}

fn tensor_f32(name: &str, dims: &[i64], data: &[f32]) -> Vec<u8> {
    let mut t = Vec::new();
    for d in dims {
        int(&mut t, 1, *d);
    }
    int(&mut t, 2, FLOAT);
    string(&mut t, 8, name);
    let raw: Vec<u8> = data.iter().flat_map(|v| v.to_le_bytes()).collect();
    bytes(&mut t, 9, &raw);
    t
}

fn tensor_i64(name: &str, dims: &[i64], data: &[i64]) -> Vec<u8> {
    let mut t = Vec::new();
    for d in dims {
        int(&mut t, 1, *d);
    }
    int(&mut t, 2, INT64);
    string(&mut t, 8, name);
    let raw: Vec<u8> = data.iter().flat_map(|v| v.to_le_bytes()).collect();
    bytes(&mut t, 9, &raw);
    t
}

/// An attribute: (name, integer value).
fn attr_int(name: &str, v: i64) -> Vec<u8> {
    let mut a = Vec::new();
    string(&mut a, 1, name);
    int(&mut a, 3, v);
    int(&mut a, 20, 2); // AttributeProto.INT
    a
}

fn node(op: &str, inputs: &[&str], outputs: &[&str], attrs: &[Vec<u8>]) -> Vec<u8> {
    let mut n = Vec::new();
    for i in inputs {
        string(&mut n, 1, i);
    }
    for o in outputs {
        string(&mut n, 2, o);
    }
    string(&mut n, 4, op);
    for a in attrs {
        bytes(&mut n, 5, a);
    }
    n
}

fn model(nodes: &[Vec<u8>], inits: &[Vec<u8>], inputs: &[Vec<u8>], outputs: &[Vec<u8>]) -> Vec<u8> {
    let mut g = Vec::new();
    for n in nodes {
        bytes(&mut g, 1, n);
    }
    string(&mut g, 2, "tiny");
    for t in inits {
        bytes(&mut g, 5, t);
    }
    for i in inputs {
        bytes(&mut g, 11, i);
    }
    for o in outputs {
        bytes(&mut g, 12, o);
    }
    let mut m = Vec::new();
    int(&mut m, 1, 8); // ir_version
    string(&mut m, 2, "modnav-tiny");
    bytes(&mut m, 7, &g);
    let mut opset = Vec::new();
    string(&mut opset, 1, "");
    int(&mut opset, 2, 17);
    bytes(&mut m, 8, &opset);
    m
}

/// The image tower: embedding = mean colour (after preprocessing) · `w` (row-major `3 × dim`).
pub fn image_model(dim: usize, w: &[f32]) -> Vec<u8> {
    assert_eq!(w.len(), 3 * dim, "w must be 3 × dim");
    model(
        &[
            node("GlobalAveragePool", &["pixel_values"], &["pooled"], &[]),
            node("Flatten", &["pooled"], &["flat"], &[attr_int("axis", 1)]),
            node("MatMul", &["flat", "W"], &["image_embeds"], &[]),
        ],
        &[tensor_f32("W", &[3, dim as i64], w)],
        &[value_info("pixel_values", FLOAT, &[Dim::Param("N"), Dim::Fixed(3), Dim::Param("H"), Dim::Param("W")])],
        &[value_info("image_embeds", FLOAT, &[Dim::Param("N"), Dim::Fixed(dim as i64)])],
    )
}

/// The text tower: embedding = Σ over unmasked tokens of `table[id]` (row-major `vocab × dim`).
pub fn text_model(vocab: usize, dim: usize, table: &[f32]) -> Vec<u8> {
    assert_eq!(table.len(), vocab * dim, "table must be vocab × dim");
    model(
        &[
            node("Gather", &["E", "input_ids"], &["tok"], &[attr_int("axis", 0)]),
            node("Cast", &["attention_mask"], &["maskf"], &[attr_int("to", FLOAT)]),
            node("Unsqueeze", &["maskf", "ax2"], &["mask3"], &[]),
            node("Mul", &["tok", "mask3"], &["masked"], &[]),
            node("ReduceSum", &["masked", "ax1"], &["text_embeds"], &[attr_int("keepdims", 0)]),
        ],
        &[
            tensor_f32("E", &[vocab as i64, dim as i64], table),
            tensor_i64("ax2", &[1], &[2]),
            tensor_i64("ax1", &[1], &[1]),
        ],
        &[
            value_info("input_ids", INT64, &[Dim::Param("N"), Dim::Param("L")]),
            value_info("attention_mask", INT64, &[Dim::Param("N"), Dim::Param("L")]),
        ],
        &[value_info("text_embeds", FLOAT, &[Dim::Param("N"), Dim::Fixed(dim as i64)])],
    )
}

/// The policy: `logits = [h_in, compass] · w + b` (`w` row-major `2 × A`, `b` of `A`) and
/// `h_out = h_in + 1`, with `h_in`, `compass` and `h_out` of shape `[1, 1]`.
pub fn policy_model(w: &[f32], b: &[f32]) -> Vec<u8> {
    let a = b.len();
    assert_eq!(w.len(), 2 * a, "w must be 2 × A");
    model(
        &[
            node("Concat", &["h_in", "compass"], &["feat"], &[attr_int("axis", 1)]),
            node("MatMul", &["feat", "W"], &["wx"], &[]),
            node("Add", &["wx", "B"], &["logits"], &[]),
            node("Add", &["h_in", "one"], &["h_out"], &[]),
        ],
        &[tensor_f32("W", &[2, a as i64], w), tensor_f32("B", &[1, a as i64], b), tensor_f32("one", &[1, 1], &[1.0])],
        &[
            value_info("h_in", FLOAT, &[Dim::Fixed(1), Dim::Fixed(1)]),
            value_info("compass", FLOAT, &[Dim::Fixed(1), Dim::Fixed(1)]),
        ],
        &[
            value_info("logits", FLOAT, &[Dim::Fixed(1), Dim::Fixed(a as i64)]),
            value_info("h_out", FLOAT, &[Dim::Fixed(1), Dim::Fixed(1)]),
        ],
    )
}

/// A word-level `tokenizer.json` (lowercase, whitespace split) for `words`; id = index, `[UNK]` last.
pub fn word_tokenizer(words: &[&str]) -> String {
    let mut vocab: Vec<String> = words.iter().enumerate().map(|(i, w)| format!("\"{w}\": {i}")).collect();
    vocab.push(format!("\"[UNK]\": {}", words.len()));
    format!(
        r#"{{"version": "1.0", "truncation": null, "padding": null, "added_tokens": [],
  "normalizer": {{"type": "Lowercase"}}, "pre_tokenizer": {{"type": "Whitespace"}},
  "post_processor": null, "decoder": null,
  "model": {{"type": "WordLevel", "vocab": {{{}}}, "unk_token": "[UNK]"}}}}"#,
        vocab.join(", ")
    )
}

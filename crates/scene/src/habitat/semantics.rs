//! Semantics: the lexicon (`{"classes":[{"name","id"}]}`), `semantic_config` region annotations,
//! and HSSD's `semantics/objects.csv` (columns read by header name).

use super::json::{self, Obj};
use crate::error::{read_file, Result};
use crate::model::Region;
use modnav_core::InputError;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// One row of `objects.csv` that modnav uses.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ObjectMeta {
    /// `name`: the long-tail descriptive name.
    pub name: String,
    /// `main_category`.
    pub main_category: String,
    /// `wnsynsetkey`.
    pub wnsynsetkey: String,
    /// `super_category`.
    pub super_category: String,
}

/// Reads `objects.csv` keyed by `id`; columns are found by header name, in any order.
pub fn read_objects_csv(file: &Path) -> Result<HashMap<String, ObjectMeta>> {
    let bytes = read_file(file)?;
    let mut rdr = csv::ReaderBuilder::new().flexible(true).from_reader(bytes.as_slice());
    let headers = rdr.headers().map_err(|e| InputError::new(file, "header row", "a CSV header").found(e))?.clone();
    let col = |name: &str| headers.iter().position(|h| h.trim() == name);
    let id_col = col("id").ok_or_else(|| {
        InputError::new(file, "header row", "a column named `id`").found(headers.iter().collect::<Vec<_>>().join(","))
    })?;
    let (name, main, syn, sup) = (col("name"), col("main_category"), col("wnsynsetkey"), col("super_category"));
    let mut out = HashMap::new();
    for (i, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| InputError::new(file, format!("row {}", i + 2), "a CSV record").found(e))?;
        let get = |c: Option<usize>| c.and_then(|c| rec.get(c)).unwrap_or("").trim().to_string();
        let id = get(Some(id_col));
        if id.is_empty() {
            continue;
        }
        out.insert(
            id,
            ObjectMeta { name: get(name), main_category: get(main), wnsynsetkey: get(syn), super_category: get(sup) },
        );
    }
    Ok(out)
}

/// What a semantic descriptor file held: lexicon classes, regions, or a pointer to a lexicon.
#[derive(Debug, Clone, Default)]
pub struct SemanticFile {
    /// `classes` (id, name).
    pub classes: Vec<(u32, String)>,
    /// `region_annotations`.
    pub regions: Vec<Region>,
    /// `semantic_descriptor_filename`, resolved against the file's directory.
    pub descriptor: Option<PathBuf>,
}

/// Reads a lexicon or a `semantic_config` file.
pub fn read_semantic_file(file: &Path) -> Result<SemanticFile> {
    let v = json::parse(&read_file(file)?, file)?;
    let root = json::root(&v, file)?;
    let mut out = SemanticFile::default();
    for (i, c) in root.list("classes")?.iter().enumerate() {
        let path = format!("classes[{i}]");
        let o = c
            .as_object()
            .map(|map| Obj { map, file, path: &path })
            .ok_or_else(|| InputError::new(file, &path, "an object"))?;
        let id = o.u32("id")?.ok_or_else(|| InputError::new(file, o.field("id"), "an integer id"))?;
        out.classes.push((id, o.req_str("name")?.to_string()));
    }
    for (i, r) in root.list("region_annotations")?.iter().enumerate() {
        let path = format!("region_annotations[{i}]");
        let o = r
            .as_object()
            .map(|map| Obj { map, file, path: &path })
            .ok_or_else(|| InputError::new(file, &path, "an object"))?;
        let mut poly = Vec::new();
        for (j, p) in o.list("poly_loop")?.iter().enumerate() {
            let a = p.as_array().filter(|a| a.len() == 3).and_then(|a| {
                let v: Vec<f32> =
                    a.iter().filter_map(|x| x.as_f64().map(|f| f as f32)).filter(|f| f.is_finite()).collect();
                (v.len() == 3).then(|| glam::Vec3::new(v[0], v[1], v[2]))
            });
            poly.push(a.ok_or_else(|| InputError::new(file, format!("{path}.poly_loop[{j}]"), "3 finite numbers"))?);
        }
        out.regions.push(Region {
            name: o.str("name")?.unwrap_or("").to_string(),
            label: o.str("label")?.unwrap_or("").to_string(),
            poly_loop: poly,
            floor_height: o.f32("floor_height")?.unwrap_or(0.0),
            extrusion_height: o.f32("extrusion_height")?.unwrap_or(0.0),
        });
    }
    out.descriptor = root.str("semantic_descriptor_filename")?.map(|s| file.parent().unwrap_or(Path::new(".")).join(s));
    Ok(out)
}

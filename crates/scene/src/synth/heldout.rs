//! The generator's held-out retrieval catalogue: for every long-tail description a scene places,
//! models that fit the description but are placed in no scene (docs/encoders.md).

use super::furniture;
use super::glb_writer::write_glb;
use crate::Result;
use modnav_core::write_atomic;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::path::Path;

/// Held-out models written per long-tail description (see `write_heldout`).
pub const HELDOUT_MODELS: u32 = 3;
/// Held-out draws tried per description, to find models whose own name is the description.
const HELDOUT_DRAWS: u32 = 8;
/// The held-out catalogue's index, relative to the generator's output folder.
pub const HELDOUT_INDEX: &str = "heldout/index.json";

/// The offline retrieval catalogue: for every long-tail description placed in a scene,
/// [`HELDOUT_MODELS`] models that fit it but are placed in no scene
/// ([`furniture::build_heldout`]), `heldout/<goal template>/<k>.glb`, and `heldout/index.json`
/// (`{"descriptions": {description: {"category", "templates": [goal templates], "models":
/// [{"file", "name"}]}}}`), merged with what earlier scenes of the same output folder wrote.
pub(super) fn write_heldout(out: &Path, placed: &[(&str, &furniture::Template)]) -> Result<()> {
    let index_path = out.join(HELDOUT_INDEX);
    let mut index: BTreeMap<String, Value> = std::fs::read(&index_path)
        .ok()
        .and_then(|b| serde_json::from_slice::<Value>(&b).ok())
        .and_then(|v| serde_json::from_value(v["descriptions"].clone()).ok())
        .unwrap_or_default();
    let mut done = std::collections::BTreeSet::new();
    for &(id, t) in placed {
        if !done.insert(id.to_string()) {
            continue;
        }
        let entry = index
            .entry(t.name.clone())
            .or_insert_with(|| json!({"category": t.kind.category(), "templates": [], "models": []}));
        if entry["templates"].as_array().is_some_and(|a| a.iter().any(|v| v == id)) {
            continue;
        }
        entry["templates"].as_array_mut().expect("an array").push(json!(id));
        if !entry["models"].as_array().is_some_and(|a| a.is_empty()) {
            continue; // one set of held-out models per description
        }
        // Draws whose own name is the description first (its shape words too), then any.
        let draws: Vec<(u32, furniture::Template)> =
            (0..HELDOUT_DRAWS).map(|j| (j, furniture::build_heldout(t.kind, &t.name, j))).collect();
        let mut chosen: Vec<&(u32, furniture::Template)> = draws.iter().filter(|(_, h)| h.name == t.name).collect();
        chosen.extend(draws.iter().filter(|(_, h)| h.name != t.name));
        for (k, (_, h)) in chosen.into_iter().take(HELDOUT_MODELS as usize).enumerate() {
            let file = format!("heldout/{}/{k}.glb", id);
            write_atomic(&out.join(&file), &write_glb(&format!("{}-heldout-{k}", id), &h.parts, &h.materials))?;
            entry["models"].as_array_mut().expect("an array").push(json!({"file": file, "name": h.name}));
        }
    }
    let mut bytes = serde_json::to_vec_pretty(&json!({"descriptions": index})).expect("json");
    bytes.push(b'\n');
    write_atomic(&index_path, &bytes)?;
    Ok(())
}

//! Run configuration files: one TOML file describes a run (dataset, scenes, agent and sensors,
//! metrics, policy, mapper, encoder, retrieval), `--set key=value` overrides any field by its
//! dotted path, and `--sweep key=v1,v2,...` makes one run per value.
//!
//! The file's keys are [`RunOptions`]' fields (as `run.json` and `run.toml` write them): every key
//! the file or a `--set` names must exist (an unknown key is an error naming the file and the key),
//! everything left out keeps its default. A `--set` value is read as a TOML value (`3`, `0.5`,
//! `true`, `"text"`, `[0, 4]`) and, when it is not one, as a string (`--set policy=imprint`).
//! Relative paths are relative to the working directory, as on the command line.
//!
//! habitat-lab's key names are accepted where they map one to one ([`HABITAT_KEYS`]), in a file
//! (`[habitat.environment] max_episode_steps = 500`) or a `--set`
//! (`habitat.task.measurements.success.success_distance=1.0`); any other `habitat.` key is an
//! error naming it.

use crate::options::RunOptions;
use crate::EvalError;
use modnav_core::InputError;
use serde_json::Value;
use std::path::{Path, PathBuf};

fn input(file: &Path, field: &str, expected: &str, found: impl std::fmt::Display) -> EvalError {
    InputError::new(file, field, expected).found(found).into()
}

/// The default options as a JSON tree (every key a config may name).
fn defaults() -> Value {
    serde_json::to_value(RunOptions::new(PathBuf::new(), PathBuf::new(), PathBuf::new())).expect("options serialise")
}

/// Overlays `over` onto `base`; every key of `over` must exist in `base`.
fn merge(base: &mut Value, over: &Value, path: &str, file: &Path) -> Result<(), EvalError> {
    match (base, over) {
        (Value::Object(b), Value::Object(o)) => {
            for (k, v) in o {
                let here = if path.is_empty() { k.clone() } else { format!("{path}.{k}") };
                let Some(slot) = b.get_mut(k) else {
                    let mut known: Vec<&String> = b.keys().collect();
                    known.sort();
                    let known: Vec<&str> = known.iter().map(|s| s.as_str()).collect();
                    return Err(input(file, &here, &format!("one of: {}", known.join(", ")), "an unknown key"));
                };
                if slot.is_object() && v.is_object() {
                    merge(slot, v, &here, file)?;
                } else {
                    *slot = v.clone();
                }
            }
            Ok(())
        }
        (b, o) => {
            *b = o.clone();
            Ok(())
        }
    }
}

/// A `--set` value: a TOML value when it parses as one, else the text itself.
fn parse_value(text: &str) -> Value {
    match toml::from_str::<toml::Table>(&format!("v = {text}")) {
        Ok(t) => serde_json::to_value(&t["v"]).unwrap_or(Value::String(text.into())),
        Err(_) => Value::String(text.into()),
    }
}

/// habitat-lab config keys with a one-to-one modnav setting: (habitat-lab key, modnav key).
pub const HABITAT_KEYS: &[(&str, &str)] = &[
    ("habitat.seed", "seed"),
    ("habitat.environment.max_episode_steps", "max_steps"),
    ("habitat.dataset.data_path", "dataset"),
    ("habitat.dataset.scenes_dir", "scenes"),
    ("habitat.task.measurements.success.success_distance", "metrics.success_distance"),
    ("habitat.simulator.forward_step_size", "agent.forward_step"),
    ("habitat.simulator.turn_angle", "agent.turn_angle_deg"),
    ("habitat.simulator.tilt_angle", "agent.tilt_angle_deg"),
    ("habitat.simulator.agents.main_agent.height", "agent.height"),
    ("habitat.simulator.agents.main_agent.radius", "agent.radius"),
    ("habitat.simulator.agents.main_agent.sim_sensors.rgb_sensor.width", "agent.width"),
    ("habitat.simulator.agents.main_agent.sim_sensors.rgb_sensor.height", "agent.image_height"),
    ("habitat.simulator.agents.main_agent.sim_sensors.rgb_sensor.hfov", "agent.hfov_deg"),
    ("habitat.simulator.agents.main_agent.sim_sensors.depth_sensor.width", "agent.width"),
    ("habitat.simulator.agents.main_agent.sim_sensors.depth_sensor.height", "agent.image_height"),
    ("habitat.simulator.agents.main_agent.sim_sensors.depth_sensor.hfov", "agent.hfov_deg"),
    ("habitat.simulator.agents.main_agent.sim_sensors.depth_sensor.min_depth", "agent.min_depth"),
    ("habitat.simulator.agents.main_agent.sim_sensors.depth_sensor.max_depth", "agent.max_depth"),
    ("habitat.simulator.agents.main_agent.sim_sensors.depth_sensor.normalize_depth", "external.normalize_depth"),
];

/// Rewrites `over`'s `habitat.…` leaves to their modnav keys ([`HABITAT_KEYS`]); an unknown one
/// is an error naming it and `file`.
fn habitat_keys(over: &mut Value, file: &Path) -> Result<(), EvalError> {
    let Some(h) = over.as_object_mut().and_then(|o| o.remove("habitat")) else { return Ok(()) };
    fn leaves(v: &Value, path: String, out: &mut Vec<(String, Value)>) {
        match v {
            Value::Object(o) => o.iter().for_each(|(k, v)| leaves(v, format!("{path}.{k}"), out)),
            v => out.push((path, v.clone())),
        }
    }
    let mut found = Vec::new();
    leaves(&h, "habitat".into(), &mut found);
    for (key, value) in found {
        let Some((_, to)) = HABITAT_KEYS.iter().find(|(k, _)| *k == key) else {
            let known: Vec<&str> = HABITAT_KEYS.iter().map(|k| k.0).collect();
            return Err(input(
                file,
                &key,
                &format!("a habitat-lab key with a one-to-one modnav setting: {}", known.join(", ")),
                "a key without one",
            ));
        };
        let mut v = value;
        for part in to.rsplit('.') {
            let mut m = serde_json::Map::new();
            m.insert(part.to_string(), v);
            v = Value::Object(m);
        }
        let mut t = serde_json::Map::new();
        std::mem::swap(&mut t, over.as_object_mut().expect("an object"));
        let mut merged = Value::Object(t);
        deep_insert(&mut merged, v);
        *over = merged;
    }
    Ok(())
}

/// Inserts `v`'s leaves into `into`, creating objects on the way (later values win).
fn deep_insert(into: &mut Value, v: Value) {
    match (into, v) {
        (Value::Object(a), Value::Object(b)) => {
            for (k, v) in b {
                match a.get_mut(&k) {
                    Some(slot) if slot.is_object() && v.is_object() => deep_insert(slot, v),
                    _ => {
                        a.insert(k, v);
                    }
                }
            }
        }
        (slot, v) => *slot = v,
    }
}

/// Applies one `key=value` override (dotted key) to `tree`.
fn apply_set(tree: &mut Value, set: &str) -> Result<(), EvalError> {
    let flag = Path::new("--set");
    let (key, value) =
        set.split_once('=').ok_or_else(|| input(flag, set, "key=value (e.g. explore.images=5)", "no `=`"))?;
    let mut over = parse_value(value.trim());
    for part in key.trim().rsplit('.') {
        let mut m = serde_json::Map::new();
        m.insert(part.to_string(), over);
        over = Value::Object(m);
    }
    habitat_keys(&mut over, flag)?;
    merge(tree, &over, "", flag)
}

/// The option tree: defaults, then `file` (TOML; `None`: defaults only), then `sets` in order.
fn tree(file: Option<&Path>, sets: &[String]) -> Result<Value, EvalError> {
    let mut tree = defaults();
    if let Some(f) = file {
        let text = std::fs::read_to_string(f).map_err(|e| EvalError::Io { path: f.into(), source: e })?;
        let t: toml::Table = toml::from_str(&text).map_err(|e| {
            let line = e.span().map(|s| text[..s.start.min(text.len())].lines().count()).unwrap_or(0);
            input(f, &format!("line {line}"), "a run configuration in TOML (docs/simulation.md)", e.message())
        })?;
        let mut over = serde_json::to_value(&t).map_err(|e| input(f, "", "TOML values", e))?;
        habitat_keys(&mut over, f)?;
        merge(&mut tree, &over, "", f)?;
    }
    for s in sets {
        apply_set(&mut tree, s)?;
    }
    Ok(tree)
}

/// The options of an option tree (errors name `file`, or `--set` without one).
fn options(tree: Value, file: Option<&Path>) -> Result<RunOptions, EvalError> {
    let source = file.unwrap_or(Path::new("--set"));
    serde_json::from_value(tree).map_err(|e| input(source, "", "valid run options (docs/simulation.md)", e))
}

/// Reads `file` (TOML; `None`: defaults only), applies `sets` in order and returns the options.
pub fn load(file: Option<&Path>, sets: &[String]) -> Result<RunOptions, EvalError> {
    options(tree(file, sets)?, file)
}

/// One point of a sweep: its folder name and options.
#[derive(Debug, Clone)]
pub struct SweepPoint {
    /// `key=value`, the folder under the base `out`.
    pub name: String,
    /// The point's options (`out` = base out / name).
    pub options: RunOptions,
}

/// `--sweep key=v1,v2,...`: one set of options per value, each with its own `out` folder.
pub fn sweep(file: Option<&Path>, sets: &[String], spec: &str) -> Result<Vec<SweepPoint>, EvalError> {
    let flag = Path::new("--sweep");
    let (key, values) =
        spec.split_once('=').ok_or_else(|| input(flag, spec, "key=v1,v2,... (e.g. explore.images=1,3,5)", "no `=`"))?;
    let values: Vec<&str> = values.split(',').map(str::trim).filter(|v| !v.is_empty()).collect();
    if values.is_empty() {
        return Err(input(flag, key, "at least one value", "none"));
    }
    let base_tree = tree(file, sets)?;
    let base_out = options(base_tree.clone(), file)?.out;
    values
        .iter()
        .map(|v| {
            let set = format!("{}={v}", key.trim());
            let mut point = base_tree.clone();
            apply_set(&mut point, &set)?;
            let mut options = options(point, file)?;
            let name: String =
                set.chars().map(|c| if c.is_ascii_alphanumeric() || "=._-".contains(c) { c } else { '_' }).collect();
            options.out = base_out.join(&name);
            Ok(SweepPoint { name, options })
        })
        .collect()
}

/// The resolved options as TOML (written as `run.toml` beside the results), when they have a TOML form.
pub fn to_toml(opts: &RunOptions) -> Option<String> {
    toml::to_string(opts).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(text: &str) -> (tempfile::TempDir, PathBuf) {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("run.toml");
        std::fs::write(&p, text).unwrap();
        (d, p)
    }

    #[test]
    fn habitat_lab_keys_map_one_to_one() {
        let (_d, p) = write(
            "[habitat.environment]\nmax_episode_steps = 77\n[habitat.simulator.agents.main_agent.sim_sensors.rgb_sensor]\nwidth = 160\nheight = 120\nhfov = 90\n[agent]\nradius = 0.2\n",
        );
        let o = load(
            Some(&p),
            &[
                "habitat.task.measurements.success.success_distance=1.0".into(),
                "habitat.simulator.agents.main_agent.sim_sensors.depth_sensor.normalize_depth=false".into(),
            ],
        )
        .unwrap();
        assert_eq!((o.max_steps, o.agent.width, o.agent.image_height, o.agent.hfov_deg), (77, 160, 120, 90.0));
        assert_eq!((o.metrics.success_distance, o.agent.radius, o.external.normalize_depth), (1.0, 0.2, false));
        let e = load(None, &["habitat.simulator.habitat_sim_v0.gpu_device_id=0".into()]).unwrap_err().to_string();
        assert!(e.contains("habitat.simulator.habitat_sim_v0.gpu_device_id") && e.contains("one-to-one"), "{e}");
    }

    #[test]
    fn file_then_sets_override_defaults() {
        let (_d, p) = write(
            "dataset = \"d/val.json.gz\"\nscenes = \"s\"\nout = \"o\"\npolicy = \"imprint\"\nworkers = 2\nvideo = \"failures\"\n\
             [explore]\nimages = 5\n[agent]\nwidth = 96\n",
        );
        let o = load(Some(&p), &["explore.cell_m=0.5".into(), "policy=random".into(), "shard=[1, 4]".into()]).unwrap();
        assert_eq!(o.dataset, PathBuf::from("d/val.json.gz"));
        assert_eq!((o.workers, o.explore.images, o.explore.cell_m), (2, 5, 0.5));
        assert_eq!(o.policy, crate::PolicyKind::Random);
        assert_eq!(o.shard, (1, 4));
        assert_eq!(o.agent.width, 96);
        assert_eq!(o.video, crate::media::VideoChoice::Failures);
        // Untouched fields keep their defaults.
        assert_eq!(o.agent.image_height, 480);
        assert_eq!(o.max_steps, 500);
    }

    #[test]
    fn unknown_keys_and_bad_values_name_the_file_and_key() {
        let (_d, p) = write("[explore]\nimagez = 5\n");
        let e = load(Some(&p), &[]).unwrap_err().to_string();
        assert!(e.contains("run.toml") && e.contains("explore.imagez") && e.contains("images"), "{e}");
        let e = load(None, &["agent.widht=3".into()]).unwrap_err().to_string();
        assert!(e.contains("agent.widht"), "{e}");
        let e = load(None, &["workers=many".into()]).unwrap_err().to_string();
        assert!(e.contains("--set") && e.contains("invalid type"), "{e}");
    }

    #[test]
    fn sweep_makes_one_run_folder_per_value() {
        let (_d, p) = write("out = \"runs/abl\"\npolicy = \"imprint\"\n");
        let pts = sweep(Some(&p), &[], "explore.images=1,3,15").unwrap();
        assert_eq!(pts.iter().map(|p| p.options.explore.images).collect::<Vec<_>>(), vec![1, 3, 15]);
        assert_eq!(pts[1].options.out, PathBuf::from("runs/abl/explore.images=3"));
        let red = sweep(Some(&p), &[], "explore.reduction=mean,harmonic").unwrap();
        assert_eq!(red[1].options.explore.reduction, modnav_map::Reduction::Harmonic);
        let own = load(Some(&p), &["explore.place_score=own_cell".into()]).unwrap();
        assert_eq!(own.explore.place_score, modnav_map::PlaceScore::OwnCell);
    }

    #[test]
    fn resolved_options_round_trip_through_toml() {
        let mut o = RunOptions::new("d".into(), "s".into(), "o".into());
        o.limit = Some(3);
        o.explore.threshold = Some(0.5);
        let text = to_toml(&o).expect("a TOML form");
        let (_d, p) = write(&text);
        let back = load(Some(&p), &[]).unwrap();
        assert_eq!(serde_json::to_value(&back).unwrap(), serde_json::to_value(&o).unwrap());
    }
}

//! habitat-lab's ObjectNav-v1 dataset format (`habitat/datasets/object_nav/object_nav_dataset.py`).
//!
//! A dataset is a split file `{split}.json.gz` (category maps, usually `"episodes": []`) plus, when
//! a `content/` folder sits beside it, one `content/<scene>.json.gz` per scene holding that scene's
//! `goals_by_category` and episodes. Goals are stored once per key
//! `basename(scene_id) + "_" + object_category` ([`goals_key`]); episodes carry `"goals": []`.
//!
//! **Lossless at the JSON value level**: numbers are kept as [`serde_json::Number`] (an integer `0`
//! stays `0`, `3.11338` stays `3.11338`) and every field this module does not interpret is kept in
//! the `extra` map of its object, `null`s included. The one normalisation: the optional typed
//! fields `scene_dataset_config`, `info`, `goals` and `iou` written as JSON `null` come back absent.
//! Key order inside objects is kept for known fields first, then the others in file order.
//!
//! **Episode ids**: habitat-lab's loader overwrites `episode_id` with the episode's index within its
//! file (`episode.episode_id = str(i)`); [`EpisodeRef::id`] is that re-indexed id, while
//! [`Episode::episode_id`] keeps what the file says so that writing gives the file back. Ids are
//! therefore unique per content file only; `(scene_id, id)` identifies an episode.

use crate::{DatasetError, Result};
use glam::{Quat, Vec3};
use indexmap::IndexMap;
use modnav_core::InputError;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Number, Value};
use std::collections::BTreeMap;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

/// A JSON number kept exactly as written.
pub type Num = Number;

/// A JSON number from an `f32`, rounded to 6 significant decimals as habitat's generators do.
pub fn num(v: f32) -> Num {
    let r = format!("{:.6}", v as f64).parse::<f64>().unwrap_or(0.0);
    Number::from_f64(r).unwrap_or_else(|| Number::from(0))
}

fn f(n: &Num) -> f32 {
    n.as_f64().unwrap_or(f64::NAN) as f32
}

/// A position `[x, y, z]` as a vector.
pub fn vec3(a: &[Num; 3]) -> Vec3 {
    Vec3::new(f(&a[0]), f(&a[1]), f(&a[2]))
}

/// A position as three JSON numbers.
pub fn nums3(v: Vec3) -> [Num; 3] {
    [num(v.x), num(v.y), num(v.z)]
}

/// A rotation as four JSON numbers in episode order `[x, y, z, w]`.
pub fn nums4(q: Quat) -> [Num; 4] {
    let c = modnav_core::quat_to_episode(q);
    [num(c[0]), num(c[1]), num(c[2]), num(c[3])]
}

/// The key of `goals_by_category`: `basename(scene_id) + "_" + category`.
pub fn goals_key(scene_id: &str, category: &str) -> String {
    let base = scene_id.rsplit(['/', '\\']).next().unwrap_or(scene_id);
    format!("{base}_{category}")
}

/// Where a `scene_id` lives under `scenes_dir`: habitat-lab strips a leading
/// `data/scene_datasets/` and joins the rest to the scenes directory.
pub fn resolve_scene_path(scenes_dir: &Path, scene_id: &str) -> PathBuf {
    let id = scene_id.strip_prefix("./").unwrap_or(scene_id);
    let id = id.strip_prefix("data/scene_datasets/").unwrap_or(id);
    if Path::new(id).is_absolute() {
        return PathBuf::from(id);
    }
    scenes_dir.join(id)
}

/// An agent state: position and rotation `[x, y, z, w]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AgentState {
    /// Position `[x, y, z]`, metres.
    pub position: [Num; 3],
    /// Rotation `[x, y, z, w]`.
    pub rotation: [Num; 4],
    /// Fields not interpreted here.
    #[serde(flatten)]
    pub extra: Map<String, Value>,
}

/// A view point: an agent state from which the goal object is visible, and a visibility score.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ViewPoint {
    /// Where the agent stands and how it faces.
    pub agent_state: AgentState,
    /// Visibility score (habitat's `iou`; may exceed 1 in real files).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub iou: Option<Num>,
    /// Fields not interpreted here.
    #[serde(flatten)]
    pub extra: Map<String, Value>,
}

impl ViewPoint {
    /// A view point at `position` facing with `rotation`, with score `iou`.
    pub fn new(position: Vec3, rotation: Quat, iou: f32) -> Self {
        Self {
            agent_state: AgentState { position: nums3(position), rotation: nums4(rotation), extra: Map::new() },
            iou: Some(num(iou)),
            extra: Map::new(),
        }
    }

    /// The position as a vector.
    pub fn position(&self) -> Vec3 {
        vec3(&self.agent_state.position)
    }
}

/// A goal object instance with its view points (habitat-lab's `ObjectGoal`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObjectGoal {
    /// Object position (HM3D: bounding-box centre).
    pub position: [Num; 3],
    /// Object id: an integer (HM3D semantic id, modnav instance id) or a string (OVON).
    pub object_id: Value,
    /// Category.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub object_category: Option<String>,
    /// View points.
    #[serde(default)]
    pub view_points: Vec<ViewPoint>,
    /// Fields not interpreted here (`radius`, `object_name`, `room_id`, …).
    #[serde(flatten)]
    pub extra: Map<String, Value>,
}

impl ObjectGoal {
    /// The object id as an integer: the number itself, or OVON's `"…_123"` suffix.
    pub fn object_id_int(&self) -> Option<i64> {
        match &self.object_id {
            Value::Number(n) => n.as_i64(),
            Value::String(s) => s.rsplit('_').next().and_then(|t| t.parse().ok()),
            _ => None,
        }
    }

    /// The position as a vector.
    pub fn position(&self) -> Vec3 {
        vec3(&self.position)
    }
}

/// `info` of an episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct EpisodeInfo {
    /// Geodesic start → nearest view point when the dataset was made (not used for metrics).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub geodesic_distance: Option<Num>,
    /// Euclidean distance to that view point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub euclidean_distance: Option<Num>,
    /// Object id of the goal closest to the start.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub closest_goal_object_id: Option<Value>,
    /// Fields not interpreted here.
    #[serde(flatten)]
    pub extra: Map<String, Value>,
}

/// One ObjectNav episode (habitat-lab's `ObjectGoalNavEpisode`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Episode {
    /// The id as written in the file (habitat-lab replaces it by the index, see [`EpisodeRef::id`]).
    pub episode_id: Value,
    /// Scene id, resolved against a scenes directory with [`resolve_scene_path`].
    pub scene_id: String,
    /// The scene dataset config.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scene_dataset_config: Option<String>,
    /// Start position `[x, y, z]`.
    pub start_position: [Num; 3],
    /// Start rotation `[x, y, z, w]`.
    pub start_rotation: [Num; 4],
    /// Episode info.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub info: Option<EpisodeInfo>,
    /// Per-episode goals (normally `[]`: goals live in `goals_by_category`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goals: Option<Vec<ObjectGoal>>,
    /// Target category.
    pub object_category: String,
    /// Fields not interpreted here (`additional_obj_config_paths`, `start_room`, `shortest_paths`, …).
    #[serde(flatten)]
    pub extra: Map<String, Value>,
}

impl Episode {
    /// The start position as a vector.
    pub fn start_position(&self) -> Vec3 {
        vec3(&self.start_position)
    }

    /// The start rotation, checked to be a finite unit quaternion (field named in the error).
    pub fn start_rotation(&self) -> Result<Quat, InputError> {
        let c = [
            f(&self.start_rotation[0]),
            f(&self.start_rotation[1]),
            f(&self.start_rotation[2]),
            f(&self.start_rotation[3]),
        ];
        modnav_core::quat_from_episode(c).map_err(|e| e.under("start_rotation"))
    }
}

/// One `json.gz` file: the split file or a content file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct DatasetFile {
    /// Episodes.
    #[serde(default)]
    pub episodes: Vec<Episode>,
    /// Goals by `basename(scene_id)_category`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goals_by_category: Option<IndexMap<String, Vec<ObjectGoal>>>,
    /// Category → task category id (the ObjectGoal sensor's value).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub category_to_task_category_id: Option<IndexMap<String, Value>>,
    /// Category → scene annotation category id.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub category_to_scene_annotation_category_id: Option<IndexMap<String, Value>>,
    /// Fields not interpreted here (`content_scenes_path`, `category_to_mp3d_category_id`, …).
    #[serde(flatten)]
    pub extra: Map<String, Value>,
}

impl DatasetFile {
    /// Parses a file's JSON text, naming the field of the first error.
    pub fn from_json(bytes: &[u8], file: &Path) -> Result<Self> {
        let de = &mut serde_json::Deserializer::from_slice(bytes);
        serde_path_to_error::deserialize(de).map_err(|e| {
            let field = e.path().to_string();
            let inner = e.into_inner();
            InputError::new(
                file,
                if field == "." { String::new() } else { field },
                "an ObjectNav-v1 dataset (habitat-lab json)",
            )
            .found(inner)
            .into()
        })
    }

    /// Reads a `.json.gz` (or plain `.json`) file.
    pub fn read(path: &Path) -> Result<Self> {
        let raw = std::fs::read(path).map_err(|source| DatasetError::Io { path: path.into(), source })?;
        let bytes = if raw.starts_with(&[0x1f, 0x8b]) {
            let mut out = Vec::new();
            flate2::read::GzDecoder::new(&raw[..])
                .read_to_end(&mut out)
                .map_err(|e| InputError::new(path, "", "a complete gzip stream").found(e))?;
            out
        } else {
            raw
        };
        Self::from_json(&bytes, path)
    }

    /// The file as gzip-compressed JSON (deterministic: no timestamp in the header).
    pub fn to_gz(&self) -> Vec<u8> {
        let json = serde_json::to_vec(self).expect("dataset files serialise");
        let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
        enc.write_all(&json).expect("in-memory gzip");
        enc.finish().expect("in-memory gzip")
    }

    /// The goals of `episode`: `goals_by_category[goals_key]`, else the episode's own `goals`.
    pub fn goals_for<'a>(&'a self, episode: &'a Episode) -> Option<&'a [ObjectGoal]> {
        let key = goals_key(&episode.scene_id, &episode.object_category);
        if let Some(g) = self.goals_by_category.as_ref().and_then(|m| m.get(&key)) {
            return Some(g);
        }
        episode.goals.as_deref().filter(|g| !g.is_empty())
    }
}

/// An episode of a loaded dataset with its resolved goals.
#[derive(Debug, Clone, Copy)]
pub struct EpisodeRef<'a> {
    /// Which file: 0 = split file, `i + 1` = `contents[i]`.
    pub file: usize,
    /// Index within that file; also habitat-lab's re-indexed `episode_id`.
    pub index: usize,
    /// The episode.
    pub episode: &'a Episode,
    /// Its goals (empty when none were found: a problem [`ObjectNavDataset::problems`] reports).
    pub goals: &'a [ObjectGoal],
}

impl EpisodeRef<'_> {
    /// habitat-lab's episode id: the index within its file, as a string.
    pub fn id(&self) -> String {
        self.index.to_string()
    }

    /// A key unique within the dataset: `<scene basename>:<id>`.
    pub fn key(&self) -> String {
        let base = self.episode.scene_id.rsplit(['/', '\\']).next().unwrap_or(&self.episode.scene_id);
        format!("{base}:{}", self.index)
    }

    /// Every view point position of every goal (the VIEW_POINTS targets of DistanceToGoal).
    pub fn view_point_positions(&self) -> Vec<Vec3> {
        self.goals.iter().flat_map(|g| g.view_points.iter().map(ViewPoint::position)).collect()
    }
}

/// Counts for `modnav episodes info`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DatasetInfo {
    /// Number of episodes.
    pub episodes: usize,
    /// Distinct scene ids, sorted.
    pub scenes: Vec<String>,
    /// Episodes per category.
    pub categories: BTreeMap<String, usize>,
    /// Goal instances stored in `goals_by_category` (or per episode when that map is absent).
    pub goals: usize,
    /// View points over those goals.
    pub view_points: usize,
}

/// A loaded ObjectNav dataset: the split file and its content files.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ObjectNavDataset {
    /// The split file's path (for messages).
    pub path: PathBuf,
    /// The split file.
    pub split: DatasetFile,
    /// Content files by file name (`<scene>.json.gz`), sorted by name as habitat-lab globs them.
    pub contents: Vec<(String, DatasetFile)>,
}

impl ObjectNavDataset {
    /// Loads a split file and every `content/*.json.gz` beside it. `path` may also be the split's
    /// folder, holding exactly one `*.json.gz`.
    pub fn load(path: &Path) -> Result<Self> {
        let split_path = if path.is_dir() {
            let mut found: Vec<PathBuf> = read_dir_sorted(path)?
                .into_iter()
                .filter(|p| p.to_string_lossy().ends_with(".json.gz") && p.is_file())
                .collect();
            if found.len() != 1 {
                return Err(InputError::new(path, "", "a split folder holding exactly one <split>.json.gz")
                    .found(format!("{} files", found.len()))
                    .into());
            }
            found.remove(0)
        } else {
            path.to_path_buf()
        };
        let split = DatasetFile::read(&split_path)?;
        let content_dir = split_path.parent().unwrap_or(Path::new(".")).join("content");
        let mut contents = Vec::new();
        if content_dir.is_dir() {
            for p in read_dir_sorted(&content_dir)? {
                let name = p.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
                if name.ends_with(".json.gz") || name.ends_with(".json") {
                    contents.push((name, DatasetFile::read(&p)?));
                }
            }
        }
        Ok(Self { path: split_path, split, contents })
    }

    /// Writes the dataset: `content/<name>` files first, the split file last, each atomically.
    pub fn save(&self, split_path: &Path) -> Result<()> {
        let dir = split_path.parent().unwrap_or(Path::new("."));
        for (name, file) in &self.contents {
            modnav_core::write_atomic(&dir.join("content").join(name), &file.to_gz())?;
        }
        Ok(modnav_core::write_atomic(split_path, &self.split.to_gz())?)
    }

    /// The file at index `file` (0 = split, `i + 1` = `contents[i]`).
    pub fn file(&self, file: usize) -> (&Path, &DatasetFile) {
        if file == 0 {
            (&self.path, &self.split)
        } else {
            (Path::new(&self.contents[file - 1].0), &self.contents[file - 1].1)
        }
    }

    /// The path of file `file`, for messages.
    pub fn file_path(&self, file: usize) -> PathBuf {
        if file == 0 {
            self.path.clone()
        } else {
            self.path.parent().unwrap_or(Path::new(".")).join("content").join(&self.contents[file - 1].0)
        }
    }

    /// Every episode in load order (split file, then content files by name) with its goals.
    pub fn episodes(&self) -> Vec<EpisodeRef<'_>> {
        let files = std::iter::once(&self.split).chain(self.contents.iter().map(|c| &c.1));
        files
            .enumerate()
            .flat_map(|(fi, file)| {
                file.episodes.iter().enumerate().map(move |(index, episode)| EpisodeRef {
                    file: fi,
                    index,
                    episode,
                    goals: file.goals_for(episode).unwrap_or(&[]),
                })
            })
            .collect()
    }

    /// Category → task category id: the split file's map, else the first content file's.
    pub fn category_to_task_category_id(&self) -> Option<&IndexMap<String, Value>> {
        std::iter::once(&self.split)
            .chain(self.contents.iter().map(|c| &c.1))
            .find_map(|f| f.category_to_task_category_id.as_ref())
    }

    /// Counts for `modnav episodes info`.
    pub fn info(&self) -> DatasetInfo {
        let eps = self.episodes();
        let mut categories = BTreeMap::new();
        let mut scenes: Vec<String> = eps.iter().map(|e| e.episode.scene_id.clone()).collect();
        scenes.sort();
        scenes.dedup();
        for e in &eps {
            *categories.entry(e.episode.object_category.clone()).or_insert(0) += 1;
        }
        let (mut goals, mut view_points) = (0, 0);
        for file in std::iter::once(&self.split).chain(self.contents.iter().map(|c| &c.1)) {
            let all: Vec<&ObjectGoal> = match &file.goals_by_category {
                Some(m) => m.values().flatten().collect(),
                None => file.episodes.iter().filter_map(|e| e.goals.as_ref()).flatten().collect(),
            };
            goals += all.len();
            view_points += all.iter().map(|g| g.view_points.len()).sum::<usize>();
        }
        DatasetInfo { episodes: eps.len(), scenes, categories, goals, view_points }
    }
}

fn read_dir_sorted(dir: &Path) -> Result<Vec<PathBuf>> {
    let rd = std::fs::read_dir(dir).map_err(|source| DatasetError::Io { path: dir.into(), source })?;
    let mut out: Vec<PathBuf> = rd.filter_map(|e| e.ok().map(|e| e.path())).collect();
    out.sort();
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn goals_key_uses_the_basename() {
        assert_eq!(goals_key("hm3d/minival/00800-TEE/TEE.basis.glb", "tv_monitor"), "TEE.basis.glb_tv_monitor");
        assert_eq!(goals_key("s.scene_instance.json", "chair"), "s.scene_instance.json_chair");
    }

    #[test]
    fn scene_paths_strip_habitats_prefix() {
        let d = Path::new("/scenes");
        assert_eq!(resolve_scene_path(d, "data/scene_datasets/hm3d/a.glb"), PathBuf::from("/scenes/hm3d/a.glb"));
        assert_eq!(resolve_scene_path(d, "a/b.glb"), PathBuf::from("/scenes/a/b.glb"));
    }

    #[test]
    fn numbers_round_to_six_decimals() {
        assert_eq!(num(0.1234567).to_string(), "0.123457");
        assert_eq!(num(2.0).as_f64(), Some(2.0));
    }

    #[test]
    fn nulls_and_integers_survive() {
        let text = br#"{"episodes":[{"episode_id":"3","scene_id":"a/s.glb","start_position":[0,1.5,-2],
            "start_rotation":[0,0.7071,0,0.7071],"goals":[],"start_room":null,"shortest_paths":null,
            "object_category":"chair"}]}"#;
        let f = DatasetFile::from_json(text, Path::new("t.json")).unwrap();
        let back = serde_json::to_value(&f).unwrap();
        let orig: Value = serde_json::from_slice(text).unwrap();
        assert_eq!(back, orig);
        assert_eq!(f.episodes[0].start_position(), Vec3::new(0.0, 1.5, -2.0));
    }

    #[test]
    fn errors_name_the_field() {
        let text = br#"{"episodes":[{"episode_id":"3","scene_id":"s","start_position":[0,1],"start_rotation":[0,0,0,1],"object_category":"c"}]}"#;
        let e = DatasetFile::from_json(text, Path::new("t.json")).unwrap_err().to_string();
        assert!(e.contains("t.json") && e.contains("episodes[0].start_position"), "{e}");
        let text = br#"{"episodes":[{"episode_id":"3","scene_id":"s","start_position":[0,1,2],"start_rotation":[0,0,0,2],"object_category":"c"}]}"#;
        let f = DatasetFile::from_json(text, Path::new("t.json")).unwrap();
        let e = f.episodes[0].start_rotation().unwrap_err().to_string();
        assert!(e.contains("start_rotation") && e.contains("unit quaternion"), "{e}");
    }
}

//! Checks of an ObjectNav dataset: structural problems found from the files alone, and the navmesh
//! checks of `modnav episodes validate` (every start navigable, every goal with view points, every
//! view point navigable).

use crate::objectnav::{goals_key, resolve_scene_path, ObjectNavDataset};
use modnav_nav::{NavSettings, Navigator};
use serde::Serialize;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// One thing wrong with a dataset: which file, which episode (or goal key), which field, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Problem {
    /// The file holding the problem.
    pub file: PathBuf,
    /// The episode (habitat-lab's re-indexed id) or `goals_by_category` key concerned.
    pub episode: String,
    /// The field, e.g. `start_position` or `goals_by_category[key][2].view_points[5]`.
    pub field: String,
    /// What is wrong.
    pub reason: String,
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: episode {}: field `{}`: {}", self.file.display(), self.episode, self.field, self.reason)
    }
}

/// The result of [`validate`].
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct ValidationReport {
    /// Episodes checked.
    pub episodes: usize,
    /// View points checked.
    pub view_points: usize,
    /// Everything found wrong.
    pub problems: Vec<Problem>,
}

impl ValidationReport {
    /// Whether nothing is wrong.
    pub fn is_valid(&self) -> bool {
        self.problems.is_empty()
    }
}

impl ObjectNavDataset {
    /// Problems visible without the scenes: category maps with different keys (habitat-lab asserts
    /// they match), episodes whose category has no goals or no task id, malformed rotations,
    /// non-finite numbers, goals without view points.
    pub fn problems(&self) -> Vec<Problem> {
        let mut out = Vec::new();
        let files = std::iter::once(&self.split).chain(self.contents.iter().map(|c| &c.1));
        for (fi, file) in files.enumerate() {
            let path = self.file_path(fi);
            if let (Some(a), Some(b)) =
                (&file.category_to_task_category_id, &file.category_to_scene_annotation_category_id)
            {
                let (ka, kb): (BTreeSet<_>, BTreeSet<_>) = (a.keys().collect(), b.keys().collect());
                if ka != kb {
                    out.push(Problem {
                        file: path.clone(),
                        episode: String::new(),
                        field: "category_to_scene_annotation_category_id".into(),
                        reason: "must have the same keys as category_to_task_category_id".into(),
                    });
                }
            }
            if let Some(goals) = &file.goals_by_category {
                for (key, list) in goals {
                    for (gi, g) in list.iter().enumerate() {
                        if g.view_points.is_empty() {
                            out.push(Problem {
                                file: path.clone(),
                                episode: key.clone(),
                                field: format!("goals_by_category[{key}][{gi}].view_points"),
                                reason: "a goal needs at least one view point".into(),
                            });
                        }
                    }
                }
            }
        }
        let task_ids = self.category_to_task_category_id();
        for e in self.episodes() {
            let path = self.file_path(e.file);
            let mut push = |field: &str, reason: String| {
                out.push(Problem { file: path.clone(), episode: e.id(), field: field.into(), reason })
            };
            if e.goals.is_empty() {
                push(
                    "object_category",
                    format!(
                        "no goals for key `{}` in goals_by_category",
                        goals_key(&e.episode.scene_id, &e.episode.object_category)
                    ),
                );
            }
            if let Some(ids) = task_ids {
                if !ids.contains_key(&e.episode.object_category) {
                    push(
                        "object_category",
                        format!("`{}` is not in category_to_task_category_id", e.episode.object_category),
                    );
                }
            }
            if let Err(err) = e.episode.start_rotation() {
                push("start_rotation", format!("expected {}, found {}", err.expected, err.found));
            }
            if !e.episode.start_position().is_finite() {
                push("start_position", "expected three finite numbers".into());
            }
        }
        out
    }
}

/// Checks one scene's episodes against its navmesh: each start is navigable, each goal has view
/// points and each view point is navigable. `episodes` are indices into `dataset.episodes()`.
pub fn validate_scene(dataset: &ObjectNavDataset, episodes: &[usize], nav: &Navigator, report: &mut ValidationReport) {
    let all = dataset.episodes();
    let mut seen_keys = BTreeSet::new();
    for &i in episodes {
        let e = all[i];
        report.episodes += 1;
        let path = dataset.file_path(e.file);
        let p = e.episode.start_position();
        if !nav.is_navigable(p) {
            let why = match nav.snap_point(p) {
                Some(s) => format!("start {p:?} is not navigable (nearest navigable point {s:?})"),
                None => format!("start {p:?} is not navigable (no navigable point within 2 m)"),
            };
            report.problems.push(Problem {
                file: path.clone(),
                episode: e.id(),
                field: "start_position".into(),
                reason: why,
            });
        }
        let key = goals_key(&e.episode.scene_id, &e.episode.object_category);
        if !seen_keys.insert((e.file, key.clone())) {
            continue;
        }
        for (gi, g) in e.goals.iter().enumerate() {
            if g.view_points.is_empty() {
                report.problems.push(Problem {
                    file: path.clone(),
                    episode: key.clone(),
                    field: format!("goals_by_category[{key}][{gi}].view_points"),
                    reason: "no view points".into(),
                });
            }
            for (vi, v) in g.view_points.iter().enumerate() {
                report.view_points += 1;
                if !nav.is_navigable(v.position()) {
                    report.problems.push(Problem {
                        file: path.clone(),
                        episode: key.clone(),
                        field: format!("goals_by_category[{key}][{gi}].view_points[{vi}]"),
                        reason: format!("view point {:?} is not navigable", v.position()),
                    });
                }
            }
        }
    }
}

/// `modnav episodes validate`: structural problems, then every scene's episodes against a navmesh
/// built (or loaded from `cache`) with `settings`. A scene that cannot be found or loaded makes a
/// problem for each of its episodes.
pub fn validate(
    dataset: &ObjectNavDataset,
    scenes_dir: &Path,
    settings: &NavSettings,
    cache: &Path,
) -> ValidationReport {
    let mut report = ValidationReport { problems: dataset.problems(), ..Default::default() };
    let mut by_scene: BTreeMap<String, Vec<usize>> = BTreeMap::new();
    for (i, e) in dataset.episodes().iter().enumerate() {
        by_scene.entry(e.episode.scene_id.clone()).or_default().push(i);
    }
    let all = dataset.episodes();
    for (scene_id, eps) in by_scene {
        let path = resolve_scene_path(scenes_dir, &scene_id);
        let loaded = modnav_scene::load_scene(&path, None).map_err(|e| e.to_string()).and_then(|scene| {
            let soup = scene.collision_triangles(settings.include_static_objects);
            modnav_nav::io::load_or_build(&soup, settings, cache).map_err(|e| e.to_string())
        });
        match loaded {
            Ok((nav, _)) => validate_scene(dataset, &eps, &nav, &mut report),
            Err(why) => {
                for i in eps {
                    report.episodes += 1;
                    report.problems.push(Problem {
                        file: dataset.file_path(all[i].file),
                        episode: all[i].id(),
                        field: "scene_id".into(),
                        reason: format!("scene `{scene_id}` ({}) could not be loaded: {why}", path.display()),
                    });
                }
            }
        }
    }
    report
}

//! Dataset episodes as the simulator runs them: habitat-lab's ObjectNav episode (`modnav_dataset`)
//! to the simulator's [`EpisodeSpec`] (`modnav_sim`), the one place the two meet.

use modnav_core::InputError;
use modnav_dataset::EpisodeRef;
use modnav_sim::EpisodeSpec;

/// The simulator's [`EpisodeSpec`] of a dataset episode; the error names the episode and the field.
pub fn spec(e: &EpisodeRef<'_>) -> Result<EpisodeSpec, InputError> {
    let start_rotation = e.episode.start_rotation().map_err(|err| err.under(&format!("episode {}", e.id())))?;
    let start_position = e.episode.start_position();
    if !start_position.is_finite() {
        return Err(InputError::new("", format!("episode {}.start_position", e.id()), "three finite numbers"));
    }
    if e.goals.is_empty() {
        return Err(InputError::new(
            "",
            format!("episode {}.object_category", e.id()),
            format!(
                "goals under `{}` in goals_by_category",
                modnav_dataset::goals_key(&e.episode.scene_id, &e.episode.object_category)
            ),
        ));
    }
    Ok(EpisodeSpec {
        key: e.key(),
        episode_id: e.id(),
        scene_id: e.episode.scene_id.clone(),
        category: e.episode.object_category.clone(),
        category_id: None,
        start_position,
        start_rotation,
        view_points: e.view_point_positions(),
        goal_positions: e.goals.iter().map(|g| g.position()).collect(),
        goal_object_ids: e.goals.iter().filter_map(|g| g.object_id_int()).collect(),
    })
}

/// A run's episodes in dataset order: those of `opts.shard` (valid: [`RunOptions::validate`]), at
/// most `opts.limit`, each as its spec (with the goal category's task id) or as the error result it
/// is recorded with (naming the dataset file).
pub fn of_run(
    ds: &modnav_dataset::ObjectNavDataset,
    opts: &crate::RunOptions,
) -> Vec<Result<EpisodeSpec, crate::EpisodeResult>> {
    let (si, sn) = opts.shard;
    let mut specs = Vec::new();
    for (i, e) in ds.episodes().iter().enumerate() {
        if i % sn != si {
            continue;
        }
        let s = spec(e).map(|mut s| {
            s.category_id = category_id(ds, &s.category);
            s
        });
        specs.push(s.map_err(|err| {
            crate::EpisodeResult::error(
                e.key(),
                e.id(),
                e.episode.scene_id.clone(),
                e.episode.object_category.clone(),
                opts.policy.name(),
                format!("{}: {err}", ds.file_path(e.file).display()),
            )
        }));
    }
    if let Some(n) = opts.limit {
        specs.truncate(n);
    }
    specs
}

/// The task id of `category` in the dataset's `category_to_task_category_id` (habitat-lab's
/// `objectgoal`), when the dataset has the map and the entry is an integer.
pub fn category_id(ds: &modnav_dataset::ObjectNavDataset, category: &str) -> Option<i64> {
    ds.category_to_task_category_id()?.get(category)?.as_i64()
}

//! What the exploration policies show in episode pictures and videos: their own map, frontiers,
//! best places, target and the goal map's similarity.

use super::*;

/// Colours of the agent's own map in pictures and videos.
const OBSTACLE: [u8; 3] = [20, 20, 20];
const NOT_NAVIGABLE: [u8; 3] = [120, 120, 120];
const EXPLORED: [u8; 3] = [175, 210, 245];

impl ExplorePolicy {
    /// The goal map's similarity to the query in the world frame: IMPRINT's grid (and random's)
    /// per cell, the value map's values where it has confidence.
    fn similarity_view(&self) -> Option<Similarity<'_>> {
        let to_map = MapPose::points_from_world(&self.start);
        let q = self.query.as_ref()?;
        if let Some(g) = &self.grid {
            return Similarity::of_cells(g.scores(), g.config().cells, to_map, q.mode);
        }
        let v = self.value.as_ref()?;
        let (values, conf) = (v.values(), v.confidences());
        let range = values
            .data
            .iter()
            .zip(&conf.data)
            .filter(|(_, c)| **c > 0.0)
            .fold((f32::MAX, f32::MIN), |(a, b), (s, _)| (a.min(*s), b.max(*s)));
        let score = move |p: Vec3| {
            let m = to_map(p);
            let c = values.spec.cell_of(m.x, m.y)?;
            (conf.get(c)? > 0.0).then(|| values.get(c)).flatten()
        };
        (range.0 <= range.1).then(|| Similarity { score: Box::new(score), range, query: q.mode.label().to_string() })
    }

    /// [`Policy::map_view`]: the own map's layers, frontiers, best places, target and similarity.
    pub(super) fn view(&self, with_similarity: bool) -> Option<MapView<'_>> {
        let om = self.obstacle.as_ref()?;
        let (obs, nav, ex) = (om.obstacles(), om.navigable(), om.explored());
        let spec = obs.spec;
        let to_map = MapPose::points_from_world(&self.start);
        let cell = move |p: Vec3| {
            let m = to_map(p);
            spec.cell_of(m.x, m.y)
        };
        let layer = move |p: Vec3| {
            let c = cell(p)?;
            if obs.get(c) == Some(true) {
                Some(OBSTACLE)
            } else if nav.get(c) == Some(false) {
                Some(NOT_NAVIGABLE)
            } else if ex.get(c) == Some(true) {
                Some(EXPLORED)
            } else {
                None
            }
        };
        let world = |xy: (f32, f32)| MapPose::point_to_world(Vec3::new(xy.0, xy.1, 0.0), &self.start);
        let top: Vec<Vec3> = match (&self.grid, &self.value) {
            (Some(g), _) => g.top_k(3).into_iter().map(|t| world(t.1)).collect(),
            (None, Some(v)) => v.top_k(3).into_iter().map(|t| world(t.1)).collect(),
            _ => Vec::new(),
        };
        let similarity = if with_similarity { self.similarity_view() } else { None };
        Some(MapView {
            layer: Some(Box::new(layer)),
            legend: vec![
                ("obstacle (agent's map)", OBSTACLE),
                ("not navigable (agent's map)", NOT_NAVIGABLE),
                ("explored (agent's map)", EXPLORED),
            ],
            frontiers: self.frontiers.iter().map(|f| world(*f)).collect(),
            top,
            target: self.target.map(|t| (world(t), self.navigating)),
            similarity,
        })
    }
}

//! One exploration step's decision: explore or navigate, where to, and the follower's action.
//!
//! * Navigate when the best place (past the given-up ones) scores at least the threshold, when no
//!   frontier is left to explore, or after `force_after` steps when that is set.
//! * Navigating (committed: the place stays chosen until it is reached, given up or beaten by a
//!   place that passes the threshold while it scores under half of that one): STOP within
//!   `stop_radius` of the chosen place; otherwise go to the point nearest
//!   it that the agent can reach on its own map ([`super::plan::Window::project`]) and STOP on
//!   arrival there (as near as the map lets it get). A place with no such point, or whose plan
//!   fails, is given up and the next best place (or exploring) takes over in the same step.
//! * Exploring: the best frontier (IMPRINT's or the value map's score; `random`: a seeded choice
//!   kept until reached or gone). A reached frontier is given up and the agent turns to look; a
//!   failed plan gives it up and picks another (`failed_frontier = "next"`) or turns and forgets
//!   it (`"turn-left"`).
//! * Plans are renewed when the map changed, after a collision, every `replan_every` steps and
//!   when the target changes.

use super::*;

/// Targets tried in one step (each failed one is given up) before the agent turns instead.
const ATTEMPTS: usize = 6;

fn dist(a: (f32, f32), b: (f32, f32)) -> f32 {
    (a.0 - b.0).hypot(a.1 - b.1)
}

impl ExplorePolicy {
    /// The next action after the look-around.
    pub(super) fn decide(&mut self, obs: &Observation) -> Action {
        let agent = self.map_xy(obs.state.position);
        // Extracted again only when the map changed since the last decision (the same frontiers).
        let revision = self.obstacle.as_ref().map_or(0, |o| o.revision());
        if self.frontier_cache.as_ref().map(|c| c.0) != Some(revision) {
            self.frontier_cache = self.obstacle.as_ref().map(|o| (o.revision(), std::sync::Arc::new(o.frontiers())));
        }
        // Shared, not copied: the list is read while `self` is borrowed mutably below.
        let frontiers = self.frontier_cache.as_ref().map(|c| c.1.clone()).unwrap_or_default();
        self.frontiers.clear();
        self.frontiers.extend(frontiers.iter().map(|f| f.xy));
        let mode = mode_key(self.opts.query_mode);
        let threshold = self.opts.threshold.or(self.encoder.navigate_threshold(mode)).unwrap_or(IMPRINT_THRESHOLD);
        let forced = self.opts.force_after.is_some_and(|n| self.steps >= n);
        for _ in 0..ATTEMPTS {
            let open: Vec<(f32, f32)> =
                frontiers.iter().map(|f| f.xy).filter(|xy| !self.frontier_given_up(*xy)).collect();
            let go =
                self.best_place(agent, threshold).filter(|(_, s)| *s >= threshold || forced || frontiers.is_empty());
            match go {
                Some((xy, _)) if self.place != Some(xy) || !self.navigating => {
                    if !self.navigating {
                        self.diag.switches += 1;
                        self.diag.switch_step.get_or_insert(self.steps);
                    }
                    self.navigating = true;
                    self.place = Some(xy);
                    let w = MapPose::point_to_world(Vec3::new(xy.0, xy.1, 0.0), &self.start);
                    self.diag.place(w, &self.goal_positions);
                    self.diag.last_place_unreachable = false;
                    self.place_failures = 0;
                    self.target = None;
                    self.plan = None;
                }
                // Committed: a place once chosen stays the goal while nothing better passes the
                // threshold, even when its own score fades (the goal drops out of view up close,
                // and each frame without it is averaged into its cell); only giving it up ends it.
                Some(_) | None => {}
            }
            if let (true, Some(place)) = (self.navigating, self.place) {
                if dist(place, agent) <= self.opts.stop_radius {
                    self.diag.end = Some("reached-place".into());
                    return Action::Stop;
                }
                // Projected again whenever the plan is renewed: the map near the place fills in
                // as the agent approaches.
                if self.target.is_none() || self.plan_stale(revision) {
                    self.plan = None;
                    let reach = self.opts.target_reach_m;
                    let w = self.obstacle.as_ref().and_then(|om| plan::Window::new(om, agent, place, &self.bumps));
                    match w.and_then(|w| w.project(place, reach)) {
                        Some(t) if dist(t, agent) <= self.follower.goal_radius => {
                            // Already at the reachable point nearest the place.
                            self.diag.end = Some("reached-target".into());
                            return Action::Stop;
                        }
                        Some(t) => self.target = Some(t),
                        None => {
                            self.give_up(place);
                            continue;
                        }
                    }
                }
            } else {
                // Keep the current frontier while it exists and is not reached (random: always).
                let keep = self.target.filter(|t| open.iter().any(|f| dist(*f, *t) < 0.5) && dist(*t, agent) > 0.5);
                let choice = match keep {
                    Some(t) if self.kind == ExploreKind::Random => Some(t),
                    _ if open.is_empty() => None,
                    _ if self.kind == ExploreKind::Random => Some(open[self.rng.below(open.len())]),
                    _ => {
                        let scores = self.frontier_scores(&open);
                        open.iter()
                            .zip(scores)
                            .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0 .0.total_cmp(&a.0 .0)))
                            .map(|(xy, _)| *xy)
                    }
                };
                match choice {
                    None if frontiers.is_empty() => {
                        self.diag.end = Some("no-frontier-left".into());
                        return Action::Stop;
                    }
                    None => {
                        // Every frontier was given up: try them all again, first moving off the spot.
                        self.given_up_frontiers.clear();
                        self.target = None;
                        self.plan = None;
                        return self.recover(obs);
                    }
                    Some(xy) => {
                        if self.target != Some(xy) {
                            self.plan = None;
                        }
                        self.target = Some(xy);
                    }
                }
            }
            let target = self.target.unwrap_or(agent);
            if self.plan_stale(revision) {
                self.plan = self.plan_to(agent, target).map(|g| (g, self.steps));
                self.plan_revision = revision;
            }
            let next = match &self.plan {
                Some((space, _)) => self.follower.next_action(space, obs.state.position, obs.state.rotation),
                None => None,
            };
            match next {
                Some(Action::Stop) if self.navigating => {
                    // At the reachable point nearest the chosen place: as near as the map lets it get.
                    self.diag.end = Some("reached-target".into());
                    return Action::Stop;
                }
                None if self.navigating => {
                    // No way from here to the reachable point nearest the place (the agent, not
                    // the place, may be the problem): give the place up after three such tries.
                    self.place_failures += 1;
                    if self.place_failures >= 3 {
                        let place = self.place.unwrap_or(target);
                        self.give_up(place);
                    } else {
                        self.target = None;
                        self.plan = None;
                        return self.recover(obs);
                    }
                }
                Some(Action::Stop) => {
                    // A reached frontier that is still a frontier: give it up and look around.
                    self.give_up(target);
                    return Action::TurnLeft;
                }
                None => match self.opts.failed_frontier {
                    FailedFrontier::Next => self.give_up(target),
                    FailedFrontier::TurnLeft => {
                        self.target = None;
                        self.plan = None;
                        return Action::TurnLeft;
                    }
                },
                Some(a) => return a,
            }
        }
        self.recover(obs)
    }

    /// When no target could be planned to from here (the agent wedged in its map's dilated band
    /// beside something it could not see): the nearest heading, in turns from the current one,
    /// whose first 0.5 m hold no obstacle cell of the map (undilated) and which has not collided
    /// from this pose; forward when that is the current heading.
    fn recover(&self, obs: &Observation) -> Action {
        let (pos, yaw) = (obs.state.position, super::yaw_of(obs.state.rotation));
        let Some(om) = self.obstacle.as_ref() else { return Action::TurnLeft };
        let obstacles = om.obstacles();
        let clear = |h: f32| {
            let blocked = self.heading_blocked(pos, h);
            let dir = Vec3::new(-h.sin(), 0.0, -h.cos());
            let to = self.map_xy(pos + dir * self.follower.forward);
            let bumped = self.bumps.iter().any(|b| dist(*b, to) < 0.1);
            !blocked
                && !bumped
                && (1..=10).all(|k| {
                    let (x, y) = self.map_xy(pos + dir * (0.05 * k as f32));
                    obstacles.spec.cell_of(x, y).and_then(|c| obstacles.get(c)) != Some(true)
                })
        };
        if clear(yaw) {
            return Action::MoveForward;
        }
        let turn = self.follower.turn;
        for k in 1..=6 {
            if clear(yaw + k as f32 * turn) {
                return Action::TurnLeft;
            }
            if clear(yaw - k as f32 * turn) {
                return Action::TurnRight;
            }
        }
        Action::TurnLeft
    }

    /// Whether the plan is to be renewed: none, older than `replan_every` steps, or made before
    /// the map's `revision`.
    fn plan_stale(&self, revision: u64) -> bool {
        self.plan.as_ref().is_none_or(|(_, at)| self.steps >= at + self.opts.replan_every)
            || self.plan_revision != revision
    }

    /// Gives up a place or frontier (map frame) the agent's map has no way to.
    fn give_up(&mut self, xy: (f32, f32)) {
        self.diag.given_up += 1;
        if self.navigating && self.place == Some(xy) {
            self.given_up.push(xy);
            self.navigating = false;
            self.place = None;
            self.diag.last_place_unreachable = true;
        } else {
            self.given_up_frontiers.push(xy);
        }
        self.target = None;
        self.plan = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ground_truth::GroundTruthEncoder;
    use glam::Quat;
    use modnav_map::grid::{Centring, GridSpec};
    use modnav_sim::AgentState;

    /// Ground-truth `frontier` past its look-around, with `map` as its own map and a seen goal
    /// point at `goal` (map frame), at the world origin facing −Z (map +x).
    fn policy(map: ObstacleMap, goal: (f32, f32)) -> ExplorePolicy {
        let retrieve: Retriever = Arc::new(|_, _, _| Ok(Vec::new()));
        let mut p = ExplorePolicy::new(
            ExploreKind::Frontier,
            ExploreOptions::default(),
            Arc::new(GroundTruthEncoder),
            retrieve,
        )
        .with_ground_truth(true);
        p.obstacle = Some(map);
        p.goal_points.insert(((goal.0 / GOAL_POINT_CELL).floor() as i32, (goal.1 / GOAL_POINT_CELL).floor() as i32));
        p.follower.escape_on_error = true;
        p.steps = 20;
        p
    }

    fn map() -> ObstacleMap {
        let k = modnav_core::Intrinsics::from_hfov_deg(64, 48, 90.0).unwrap();
        let mut cfg = ObstacleMapConfig::vlfm_hm3d(SensorSpec { intrinsics: k, min_depth: 0.1, max_depth: 5.0 });
        cfg.grid = GridSpec::centred(0.05, 12.0, Centring::Corner);
        cfg.agent_radius = 0.23;
        ObstacleMap::new(cfg)
    }

    fn at(p: &ExplorePolicy, xy: (f32, f32), yaw_map: f32) -> Observation {
        let position = MapPose::point_to_world(Vec3::new(xy.0, xy.1, 0.0), &p.start);
        Observation {
            rgb: None,
            depth: None,
            semantic: None,
            gps: [0.0; 2],
            compass: 0.0,
            state: AgentState { position, rotation: Quat::from_rotation_y(yaw_map), tilt: 0.0 },
            camera: Pose::IDENTITY,
            collided: false,
        }
    }

    /// Drives `p` with perfect motion on its own map (what the follower assumes) until STOP or
    /// `steps`; returns the actions and the final map position.
    fn drive(p: &mut ExplorePolicy, steps: usize) -> (Vec<Action>, (f32, f32)) {
        let (mut xy, mut yaw) = ((0.0f32, 0.0f32), 0.0f32);
        let mut acts = Vec::new();
        for _ in 0..steps {
            let a = p.decide(&at(p, xy, yaw));
            acts.push(a);
            match a {
                Action::Stop => break,
                Action::MoveForward => xy = (xy.0 + 0.25 * yaw.cos(), xy.1 + 0.25 * yaw.sin()),
                Action::TurnLeft => yaw += 30f32.to_radians(),
                Action::TurnRight => yaw -= 30f32.to_radians(),
                _ => {}
            }
        }
        (acts, xy)
    }

    #[test]
    fn a_goal_inside_furniture_is_approached_from_its_reachable_side_and_never_stopped_short() {
        // A 1.2 m block (a bed) centred 3 m ahead, the goal on it: no path into it, so the agent
        // goes towards the nearest point it can reach (outside the block's dilated edge) and stops
        // within 1 m of the goal, on free cells of its map, not at the start.
        let mut m = map();
        for i in 0..=24 {
            for j in 0..=24 {
                m.mark_obstacle(2.4 + i as f32 * 0.05, -0.6 + j as f32 * 0.05);
            }
        }
        let mut p = policy(m, (3.0, 0.0));
        let (acts, end) = drive(&mut p, 60);
        assert_eq!(acts.last(), Some(&Action::Stop), "{acts:?}");
        assert!(acts.iter().filter(|a| **a == Action::MoveForward).count() >= 4, "it moved: {acts:?}");
        let d = (end.0 - 3.0).hypot(end.1);
        assert!(d <= 1.0 + 1e-3, "stopped {d:.2} m from the goal at {end:?}");
        let om = p.obstacle.as_ref().unwrap();
        let c = om.navigable().spec.cell_of(end.0, end.1).unwrap();
        assert_eq!(om.navigable().get(c), Some(true), "outside the block's clearance: {end:?}");
        assert_eq!(p.diag.switch_step, Some(20));
        assert_eq!(p.diag.end.as_deref(), Some("reached-place"));
    }

    #[test]
    fn an_unreachable_goal_is_given_up_instead_of_stopping() {
        // The goal 4 m ahead behind a closed ring (radius 1.5 m) around the agent: it cannot be
        // reached, nor anything within `target_reach_m` (2 m) of it, so the policy gives it up (no STOP where it stands) and, nothing being left to
        // explore in this empty map, ends saying so.
        let mut m = map();
        for k in 0..1440 {
            let a = k as f32 * std::f32::consts::TAU / 1440.0;
            m.mark_obstacle(1.5 * a.cos(), 1.5 * a.sin());
        }
        let mut p = policy(m, (4.0, 0.0));
        let a = p.decide(&at(&p, (0.0, 0.0), 0.0));
        assert!(p.diag.given_up >= 1, "{:?}", p.diag);
        assert!(p.diag.last_place_unreachable);
        assert!(!p.navigating);
        // No frontier (nothing explored), no place left: the only STOP, and it says why.
        assert_eq!(a, Action::Stop);
        assert_eq!(p.diag.end.as_deref(), Some("no-frontier-left"));
    }

    #[test]
    fn within_the_stop_radius_it_stops_at_once() {
        let mut p = policy(map(), (0.8, 0.3));
        assert_eq!(p.decide(&at(&p, (0.0, 0.0), 0.0)), Action::Stop);
        assert_eq!(p.diag.end.as_deref(), Some("reached-place"));
    }

    #[test]
    fn without_evidence_it_does_not_navigate_and_force_after_is_off_by_default() {
        // No goal point, no frontier: nothing to do but report it; with a best place below the
        // threshold it would keep exploring (force_after is None by default, as in the thesis).
        let mut p = policy(map(), (0.0, 0.0));
        p.goal_points.clear();
        assert_eq!(ExploreOptions::default().force_after, None);
        assert_eq!(p.decide(&at(&p, (0.0, 0.0), 0.0)), Action::Stop);
        assert_eq!(p.diag.switch_step, None);
        assert_eq!(p.diag.end.as_deref(), Some("no-frontier-left"));
    }
}

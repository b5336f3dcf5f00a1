//! habitat-sim's `GreedyGeodesicFollower` (the engine of habitat-lab's `ShortestPathFollower`).
//!
//! Each call: if the geodesic distance to the goal is below `goal_radius`, STOP; otherwise evaluate
//! the motion primitives `[L]×n + [F]` and `[R]×n + [F]` for `n = 0, 1, …` while `n·turn < π`, by
//! simulating the turns and one forward step from the current pose, and score each
//! `(geo_before − geo_after) / forward − 0.0125·n − 0.25·collided − 0.05·(clearance < 0.2 m)`,
//! starting from a best score of −0.25 (a primitive must beat a collision) and stopping the search
//! once the best exceeds 0.99. The first action of the best primitive is returned. Thrashing fix:
//! when the last 16 actions alternate left/right, the whole best primitive is committed to.
//!
//! The planning space is a trait: [`NavSpace`] plans on the true navmesh (the **oracle**),
//! [`GridSpace`] on an occupancy grid the caller provides (a policy's own map).

use crate::agent::Action;
use glam::{Affine2, Quat, Vec2, Vec3};
use modnav_nav::Navigator;
use std::collections::VecDeque;

/// Where the follower plans: distances to the goal, the collision rule and obstacle clearance.
pub trait PlanSpace {
    /// Geodesic distance from `p` to the goal (infinity when unreachable).
    fn distance(&self, p: Vec3) -> f32;
    /// Where a straight move `from → to` ends (no sliding).
    fn try_step(&self, from: Vec3, to: Vec3) -> Vec3;
    /// Distance from `p` to the nearest obstacle, searched up to `max` metres.
    fn clearance(&self, p: Vec3, max: f32) -> f32;
}

/// The true navmesh, to the nearest of `goals` (the oracle).
pub struct NavSpace<'a> {
    /// The navmesh.
    pub nav: &'a Navigator,
    /// Goal points (view points or a single point).
    pub goals: &'a [Vec3],
    /// Whether moves slide along walls.
    pub sliding: bool,
}

impl PlanSpace for NavSpace<'_> {
    fn distance(&self, p: Vec3) -> f32 {
        self.nav.geodesic_distance_to_any(p, self.goals)
    }
    fn try_step(&self, from: Vec3, to: Vec3) -> Vec3 {
        self.nav.try_step(from, to, self.sliding)
    }
    fn clearance(&self, p: Vec3, max: f32) -> f32 {
        self.nav.distance_to_closest_obstacle(p, max)
    }
}

/// An occupancy grid in the XZ plane with a geodesic distance field to the goal (8-connected
/// Dijkstra with octile costs, seeded at the goal cells), its clearance field, and a marching
/// collision check. `world_to_grid` maps world `(x, z)` to continuous `(column, row)` coordinates,
/// so a policy's own map (any origin, resolution or rotation) can be used as it is.
pub struct GridSpace {
    free: Vec<bool>,
    width: usize,
    height: usize,
    cell: f32,
    world_to_grid: Affine2,
    dist: Vec<f32>,
    clear: Vec<f32>,
}

impl GridSpace {
    /// A grid of `width × height` cells of `cell` metres (`free[row * width + col]`), planning to `goals`.
    pub fn new(
        free: Vec<bool>,
        width: usize,
        height: usize,
        cell: f32,
        world_to_grid: Affine2,
        goals: &[Vec3],
    ) -> Self {
        assert_eq!(free.len(), width * height, "free must hold width × height cells");
        let mut g = Self { free, width, height, cell, world_to_grid, dist: Vec::new(), clear: Vec::new() };
        let seeds: Vec<usize> = goals.iter().filter_map(|p| g.index(*p)).collect();
        g.dist = g.dijkstra(&seeds, true);
        let obstacles: Vec<usize> = (0..g.free.len()).filter(|&i| !g.free[i]).collect();
        g.clear = g.dijkstra(&obstacles, false);
        g
    }

    fn grid(&self, p: Vec3) -> Vec2 {
        self.world_to_grid.transform_point2(Vec2::new(p.x, p.z))
    }

    fn index(&self, p: Vec3) -> Option<usize> {
        let g = self.grid(p);
        let (c, r) = (g.x.floor(), g.y.floor());
        (c >= 0.0 && r >= 0.0 && (c as usize) < self.width && (r as usize) < self.height)
            .then(|| r as usize * self.width + c as usize)
    }

    /// Whether the cell under `p` is free.
    pub fn is_free(&self, p: Vec3) -> bool {
        self.index(p).is_some_and(|i| self.free[i])
    }

    fn dijkstra(&self, seeds: &[usize], through_free_only: bool) -> Vec<f32> {
        use std::cmp::Reverse;
        let mut d = vec![f32::INFINITY; self.free.len()];
        let mut heap = std::collections::BinaryHeap::new();
        for &s in seeds {
            d[s] = 0.0;
            heap.push(Reverse((0u32, s)));
        }
        let (w, h) = (self.width as i64, self.height as i64);
        while let Some(Reverse((dk, i))) = heap.pop() {
            let di = f32::from_bits(dk);
            if di > d[i] {
                continue;
            }
            let (c, r) = ((i % self.width) as i64, (i / self.width) as i64);
            for (dc, dr) in [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)] {
                let (nc, nr) = (c + dc, r + dr);
                if nc < 0 || nr < 0 || nc >= w || nr >= h {
                    continue;
                }
                let j = (nr * w + nc) as usize;
                if through_free_only && !self.free[j] {
                    continue;
                }
                // No corner cutting between two blocked cells.
                if through_free_only && dc != 0 && dr != 0 {
                    let (a, b) = ((r * w + nc) as usize, (nr * w + c) as usize);
                    if !self.free[a] || !self.free[b] {
                        continue;
                    }
                }
                let step = if dc != 0 && dr != 0 { std::f32::consts::SQRT_2 } else { 1.0 } * self.cell;
                let nd = di + step;
                if nd < d[j] {
                    d[j] = nd;
                    heap.push(Reverse((nd.to_bits(), j)));
                }
            }
        }
        d
    }
}

impl PlanSpace for GridSpace {
    fn distance(&self, p: Vec3) -> f32 {
        // Bilinear between the four nearest cell centres when all are reachable, else the cell's value.
        let Some(i) = self.index(p) else { return f32::INFINITY };
        let g = self.grid(p) - Vec2::splat(0.5);
        let (c0, r0) = (g.x.floor(), g.y.floor());
        let (tx, ty) = (g.x - c0, g.y - r0);
        let at = |c: f32, r: f32| -> Option<f32> {
            (c >= 0.0 && r >= 0.0 && (c as usize) < self.width && (r as usize) < self.height)
                .then(|| self.dist[r as usize * self.width + c as usize])
                .filter(|d| d.is_finite())
        };
        match (at(c0, r0), at(c0 + 1.0, r0), at(c0, r0 + 1.0), at(c0 + 1.0, r0 + 1.0)) {
            (Some(a), Some(b), Some(c), Some(d)) => {
                (a * (1.0 - tx) + b * tx) * (1.0 - ty) + (c * (1.0 - tx) + d * tx) * ty
            }
            _ => self.dist[i],
        }
    }
    fn try_step(&self, from: Vec3, to: Vec3) -> Vec3 {
        let n = (((to - from).length() / (0.25 * self.cell)).ceil() as usize).max(1);
        let mut last = from;
        for k in 1..=n {
            let q = from + (to - from) * (k as f32 / n as f32);
            if !self.is_free(q) {
                return last;
            }
            last = q;
        }
        to
    }
    fn clearance(&self, p: Vec3, max: f32) -> f32 {
        self.index(p).map_or(0.0, |i| self.clear[i].min(max))
    }
}

/// The greedy geodesic follower.
#[derive(Debug, Clone)]
pub struct GreedyFollower {
    /// STOP when the geodesic distance is below this, metres.
    pub goal_radius: f32,
    /// `move_forward` distance, metres.
    pub forward: f32,
    /// Turn angle, radians.
    pub turn: f32,
    /// Cost of a colliding forward step.
    pub collision_cost: f32,
    /// Clearance under which a step is penalised, metres.
    pub close_distance: f32,
    /// Penalty of a step ending closer than `close_distance`.
    pub close_cost: f32,
    /// Whether the thrashing fix is on.
    pub fix_thrashing: bool,
    /// Alternating turns that count as thrashing.
    pub thrashing_threshold: usize,
    /// When no primitive beats the collision floor (habitat's ERROR, which habitat-lab's
    /// `ShortestPathFollower` turns into STOP), take the best primitive anyway. Off by default
    /// (habitat's behaviour); the `physical` oracle turns it on to escape wall-hugging dead ends.
    pub escape_on_error: bool,
    /// habitat-sim's exact `GreedyFollower` (see [`GreedyFollower::habitat`]).
    pub habitat: bool,
    history: VecDeque<Action>,
    committed: VecDeque<Action>,
}

impl GreedyFollower {
    /// A follower with habitat-sim's default costs.
    pub fn new(goal_radius: f32, forward: f32, turn_deg: f32) -> Self {
        Self {
            goal_radius,
            forward,
            turn: turn_deg.to_radians(),
            collision_cost: 0.25,
            close_distance: 0.2,
            close_cost: 0.05,
            fix_thrashing: true,
            thrashing_threshold: 16,
            escape_on_error: false,
            habitat: false,
            history: VecDeque::new(),
            committed: VecDeque::new(),
        }
    }

    /// habitat-sim's `GreedyFollower` as it is, quirks included: the turn loop runs while the
    /// **f32-accumulated** angle is below π (six 30° turns sum to just under π, so n = 0..6 and a
    /// full half turn is tried), each dummy turns once more per iteration (rotations composed, not
    /// recomputed), an unreachable step scores −∞, a committed thrash primitive is popped **before**
    /// the goal test, and an ERROR is returned as `None` (habitat-lab's `ShortestPathFollower`
    /// answers STOP).
    pub fn habitat(goal_radius: f32, forward: f32, turn_deg: f32) -> Self {
        Self { turn: (turn_deg as f64).to_radians() as f32, habitat: true, ..Self::new(goal_radius, forward, turn_deg) }
    }

    /// Forgets the action history (call at each episode start).
    pub fn reset(&mut self) {
        self.history.clear();
        self.committed.clear();
    }

    fn thrashing(&self) -> bool {
        let n = self.thrashing_threshold;
        if self.history.len() < n {
            return false;
        }
        let last: Vec<Action> = self.history.iter().rev().take(n).copied().collect();
        last.iter().all(|a| matches!(a, Action::TurnLeft | Action::TurnRight)) && last.windows(2).all(|w| w[0] != w[1])
    }

    fn push(&mut self, a: Action) -> Action {
        self.history.push_back(a);
        if self.history.len() > self.thrashing_threshold {
            self.history.pop_front();
        }
        a
    }

    /// The best primitive from `(position, rotation)`, or `None` when none makes progress.
    pub fn best_primitive(&self, space: &dyn PlanSpace, position: Vec3, rotation: Quat) -> Option<Vec<Action>> {
        self.search(space, position, rotation, -self.collision_cost)
    }

    /// habitat-sim's `nextBestPrimAlong` after its two tests (unreachable, goal reached).
    fn search_habitat(
        &self,
        space: &dyn PlanSpace,
        position: Vec3,
        rotation: Quat,
        before: f32,
    ) -> Option<Vec<Action>> {
        let mut best = -self.collision_cost;
        let mut best_prim = None;
        let (mut left, mut right) = ((position, rotation), (position, rotation));
        let turn = |(p, q): (Vec3, Quat), sign: f32| -> (Vec3, Quat) {
            let q = (q * Quat::from_rotation_y(sign * self.turn)).normalize();
            // Turns go through the step filter too (habitat snaps the height).
            (space.try_step(p, p), q)
        };
        let (mut angle, mut n) = (0.0f32, 0usize);
        while angle < std::f32::consts::PI {
            for ((p, q), action) in [(left, Action::TurnLeft), (right, Action::TurnRight)] {
                let to = p + q * Vec3::new(0.0, 0.0, -self.forward);
                let end = space.try_step(p, to);
                let collided = (end - p).length_squared() + 1e-5 < (to - p).length_squared();
                let mut reward = (before - space.distance(end)) / self.forward - 0.0125 * n as f32;
                if collided {
                    reward -= self.collision_cost;
                }
                if space.clearance(end, 1.1 * self.close_distance) < self.close_distance {
                    reward -= self.close_cost;
                }
                if reward > best {
                    best = reward;
                    let mut prim = vec![action; n];
                    prim.push(Action::MoveForward);
                    best_prim = Some(prim);
                }
            }
            if best > 0.99 {
                break;
            }
            left = turn(left, 1.0);
            right = turn(right, -1.0);
            angle += self.turn;
            n += 1;
        }
        best_prim
    }

    fn search(&self, space: &dyn PlanSpace, position: Vec3, rotation: Quat, floor: f32) -> Option<Vec<Action>> {
        if self.habitat {
            return self.search_habitat(space, position, rotation, space.distance(position));
        }
        let before = space.distance(position);
        let mut best = floor;
        let mut best_prim = None;
        let mut n = 0usize;
        while (n as f32) * self.turn < std::f32::consts::PI {
            for (turn_action, sign) in [(Action::TurnLeft, 1.0f32), (Action::TurnRight, -1.0)] {
                if n == 0 && sign < 0.0 {
                    continue; // [F] alone is the same primitive both ways.
                }
                let rot = rotation * Quat::from_rotation_y(sign * self.turn * n as f32);
                let to = position + rot * Vec3::new(0.0, 0.0, -self.forward);
                let end = space.try_step(position, to);
                let collided = (end - position).length_squared() + 1e-5 < (to - position).length_squared();
                let after = space.distance(end);
                let mut reward =
                    if before.is_finite() && after.is_finite() { (before - after) / self.forward } else { -1.0 };
                reward -= 0.0125 * n as f32;
                if collided {
                    reward -= self.collision_cost;
                }
                if space.clearance(end, 1.1 * self.close_distance) < self.close_distance {
                    reward -= self.close_cost;
                }
                if reward > best {
                    best = reward;
                    let mut prim = vec![turn_action; n];
                    prim.push(Action::MoveForward);
                    best_prim = Some(prim);
                }
            }
            if best > 0.99 {
                break;
            }
            n += 1;
        }
        best_prim
    }

    /// The next action towards the goal of `space`; `None` on error (goal unreachable, or no
    /// primitive makes progress), which habitat-lab's `ShortestPathFollower` turns into STOP.
    pub fn next_action(&mut self, space: &dyn PlanSpace, position: Vec3, rotation: Quat) -> Option<Action> {
        if self.habitat {
            return self.next_action_habitat(space, position, rotation);
        }
        let d = space.distance(position);
        if !d.is_finite() {
            return None;
        }
        if d < self.goal_radius {
            self.committed.clear();
            return Some(self.push(Action::Stop));
        }
        if let Some(a) = self.committed.pop_front() {
            return Some(self.push(a));
        }
        let prim = match self.best_primitive(space, position, rotation) {
            Some(p) => p,
            None if self.escape_on_error => self.search(space, position, rotation, f32::NEG_INFINITY)?,
            None => return None,
        };
        if self.fix_thrashing && self.thrashing() {
            self.committed = prim.iter().skip(1).copied().collect();
        }
        Some(self.push(prim[0]))
    }
}

impl GreedyFollower {
    /// habitat-sim's `nextActionAlong`: a committed thrash primitive is replayed first; then the
    /// unreachable (ERROR) and goal (STOP) tests; then the best primitive.
    fn next_action_habitat(&mut self, space: &dyn PlanSpace, position: Vec3, rotation: Quat) -> Option<Action> {
        if self.fix_thrashing {
            if let Some(a) = self.committed.pop_front() {
                return Some(self.push(a));
            }
        }
        let d = space.distance(position);
        if d == f32::INFINITY {
            return None;
        }
        if d < self.goal_radius {
            return Some(self.push(Action::Stop));
        }
        let prim = self.search_habitat(space, position, rotation, d)?;
        if self.fix_thrashing && self.thrashing() {
            self.committed = prim.iter().skip(1).copied().collect();
        }
        Some(self.push(prim[0]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An open 10 m × 10 m grid at 0.1 m with a wall from z = 4 to z = 6 at x = 5, except a gap.
    fn grid(goal: Vec3) -> GridSpace {
        let (w, h, c) = (100, 100, 0.1);
        let mut free = vec![true; w * h];
        for r in 0..h {
            for col in 0..w {
                let (x, z) = ((col as f32 + 0.5) * c, (r as f32 + 0.5) * c);
                if (4.9..5.1).contains(&x) && !(8.0..9.5).contains(&z) {
                    free[r * w + col] = false;
                }
            }
        }
        GridSpace::new(free, w, h, c, Affine2::from_scale(Vec2::splat(1.0 / c)), &[goal])
    }

    #[test]
    fn grid_distance_goes_around_the_wall() {
        let goal = Vec3::new(8.0, 0.0, 2.0);
        let g = grid(goal);
        let d = g.distance(Vec3::new(2.0, 0.0, 2.0));
        // Through the gap's corners (4.9, 8) and (5.1, 8): 2·√(2.9² + 6²) + 0.2; an 8-connected
        // field overestimates by at most 8.2 %, plus a cell of rounding.
        let hand = 2.0 * (2.9f32 * 2.9 + 36.0).sqrt() + 0.2;
        assert!(d > hand * 0.99 && d < hand * 1.082 + 0.1, "{d} vs {hand}");
        assert!(g.try_step(Vec3::new(4.5, 0.0, 2.0), Vec3::new(5.5, 0.0, 2.0)).x < 4.95);
    }

    #[test]
    fn follower_reaches_the_goal_on_the_grid() {
        let goal = Vec3::new(8.0, 0.0, 2.0);
        let g = grid(goal);
        let mut f = GreedyFollower::new(0.3, 0.25, 30.0);
        let (mut p, mut q) = (Vec3::new(2.0, 0.0, 2.0), Quat::IDENTITY);
        let mut steps = 0;
        loop {
            let a = f.next_action(&g, p, q).expect("reachable");
            steps += 1;
            match a {
                Action::Stop => break,
                Action::MoveForward => p = g.try_step(p, p + q * Vec3::new(0.0, 0.0, -0.25)),
                Action::TurnLeft => q *= Quat::from_rotation_y(30f32.to_radians()),
                Action::TurnRight => q *= Quat::from_rotation_y(-30f32.to_radians()),
                _ => unreachable!(),
            }
            assert!(steps < 500, "no progress at {p:?}");
        }
        assert!((p - goal).length() < 0.5, "{p:?}");
    }

    /// An open plane: the goal's straight-line distance (or infinity), free steps, clearance ∞;
    /// after `switch` distance queries the goal jumps to `later` (to see what is planned when).
    struct Plane {
        goal: Option<Vec3>,
        later: Option<Vec3>,
        switch: usize,
        calls: std::cell::Cell<usize>,
    }

    impl Plane {
        fn to(goal: Vec3) -> Self {
            Plane { goal: Some(goal), later: None, switch: usize::MAX, calls: Default::default() }
        }
    }

    impl PlanSpace for Plane {
        fn distance(&self, p: Vec3) -> f32 {
            self.calls.set(self.calls.get() + 1);
            let g = if self.calls.get() > self.switch { self.later } else { self.goal };
            g.map_or(f32::INFINITY, |g| (g - p).length())
        }
        fn try_step(&self, _from: Vec3, to: Vec3) -> Vec3 {
            to
        }
        fn clearance(&self, _p: Vec3, max: f32) -> f32 {
            max
        }
    }

    /// Runs the follower, applying its actions (habitat's 0.25 m forward, 30° turns), until STOP,
    /// an error or `limit` actions; returns the actions as letters (F, L, R, S; E for an error).
    fn drive(f: &mut GreedyFollower, space: &Plane, limit: usize) -> String {
        let (mut p, mut q, mut out) = (Vec3::ZERO, Quat::IDENTITY, String::new());
        for _ in 0..limit {
            match f.next_action(space, p, q) {
                None => return out + "E",
                Some(Action::Stop) => return out + "S",
                Some(Action::MoveForward) => {
                    out.push('F');
                    p += q * Vec3::new(0.0, 0.0, -0.25);
                }
                Some(Action::TurnLeft) => {
                    out.push('L');
                    q = (q * Quat::from_rotation_y(30f32.to_radians())).normalize();
                }
                Some(Action::TurnRight) => {
                    out.push('R');
                    q = (q * Quat::from_rotation_y(-30f32.to_radians())).normalize();
                }
                Some(a) => panic!("unexpected {a:?}"),
            }
        }
        out
    }

    #[test]
    fn habitat_follower_corridor_and_corner_by_hand() {
        // Goal 2 m straight ahead: F scores (2 − 1.75)/0.25 = 1.0 > 0.99 at n = 0 every time;
        // after 8 steps the distance is 0 < 0.2: STOP.
        let mut f = GreedyFollower::habitat(0.2, 0.25, 30.0);
        assert_eq!(drive(&mut f, &Plane::to(Vec3::new(0.0, 0.0, -2.0)), 50), "FFFFFFFFS");
        // Goal 2 m to the right: from heading 0 the best is R×3+F (1.0 − 0.0375 = 0.9625; R×2+F
        // 0.823, R×4+F 0.798); then R×2+F (0.975); then R+F (0.9875, not above 0.99, so the loop
        // goes on, nothing beats it); then F alone (1.0).
        let mut f = GreedyFollower::habitat(0.2, 0.25, 30.0);
        assert_eq!(drive(&mut f, &Plane::to(Vec3::new(2.0, 0.0, 0.0)), 50), "RRRFFFFFFFFS");
    }

    #[test]
    fn habitat_follower_tries_the_half_turn() {
        // Goal 1 m behind. Heading 0: F scores −1; only n = 6 (180°, reachable because six f32
        // 30° steps sum to just under π) scores 1 − 0.075 = 0.925, left and right alike: LEFT wins
        // the tie (strict >). Then the goal is 150° to the left: L×5+F … six left turns, F×4, STOP.
        let mut f = GreedyFollower::habitat(0.2, 0.25, 30.0);
        assert_eq!(drive(&mut f, &Plane::to(Vec3::new(0.0, 0.0, 1.0)), 60), "LLLLLLFFFFS");
        // modnav's own follower stops the loop at n·30° < 180° (n ≤ 5): its first plan is L×5+F.
        let own = GreedyFollower::new(0.2, 0.25, 30.0);
        let plan = own.best_primitive(&Plane::to(Vec3::new(0.0, 0.0, 1.0)), Vec3::ZERO, Quat::IDENTITY).unwrap();
        assert_eq!(plan, [vec![Action::TurnLeft; 5], vec![Action::MoveForward]].concat());
    }

    /// A goal 2 m from the origin that swings between 30° left (odd decisions) and 30° right of
    /// −Z (even ones); from decision `collapse + 1` on it sits on the agent.
    struct Swing {
        calls: std::cell::Cell<usize>,
        collapse: usize,
    }

    impl PlanSpace for Swing {
        fn distance(&self, p: Vec3) -> f32 {
            let c = self.calls.get();
            if c > self.collapse {
                return 0.0;
            }
            let yaw = if c % 2 == 1 { 30f32 } else { -30f32 }.to_radians();
            let goal = Vec3::new(-yaw.sin(), 0.0, -yaw.cos()) * 2.0;
            (goal - p).length()
        }
        fn try_step(&self, _from: Vec3, to: Vec3) -> Vec3 {
            to
        }
        fn clearance(&self, _p: Vec3, max: f32) -> f32 {
            max
        }
    }

    fn swing(f: &mut GreedyFollower, collapse: usize, limit: usize) -> String {
        let space = Swing { calls: Default::default(), collapse };
        let (mut p, mut q, mut out) = (Vec3::ZERO, Quat::IDENTITY, String::new());
        for _ in 0..limit {
            space.calls.set(space.calls.get() + 1);
            match f.next_action(&space, p, q) {
                Some(Action::Stop) => return out + "S",
                Some(Action::MoveForward) => {
                    out.push('F');
                    p += q * Vec3::new(0.0, 0.0, -0.25);
                }
                Some(Action::TurnLeft) => {
                    out.push('L');
                    q = (q * Quat::from_rotation_y(30f32.to_radians())).normalize();
                }
                Some(Action::TurnRight) => {
                    out.push('R');
                    q = (q * Quat::from_rotation_y(-30f32.to_radians())).normalize();
                }
                a => panic!("unexpected {a:?}"),
            }
        }
        out
    }

    #[test]
    fn habitat_follower_thrash_fix_commits_and_replays_before_the_goal_test() {
        // Heading 0, goal 30° left: L+F scores 1 − 0.0125 = 0.9875 (F alone 0.8485): LEFT. Heading
        // 30°, goal 30° right of −Z: R×2+F 0.975 beats R+F 0.836 and F 0.45: RIGHT. Sixteen
        // alternating turns; the 17th plan (L+F) is committed whole: L, then F replayed unplanned.
        let mut f = GreedyFollower::habitat(0.2, 0.25, 30.0);
        assert_eq!(swing(&mut f, usize::MAX, 18), format!("{}LF", "LR".repeat(8)));
        // The goal reaches the agent right after the commit: habitat-sim replays the committed F
        // before its goal test, then stops; modnav's own follower tests the goal first.
        let mut f = GreedyFollower::habitat(0.2, 0.25, 30.0);
        assert_eq!(swing(&mut f, 17, 30), format!("{}LFS", "LR".repeat(8)));
        let mut own = GreedyFollower::new(0.2, 0.25, 30.0);
        assert_eq!(swing(&mut own, 17, 30), format!("{}LS", "LR".repeat(8)));
    }

    #[test]
    fn habitat_follower_errors_on_an_unreachable_goal() {
        let mut f = GreedyFollower::habitat(0.2, 0.25, 30.0);
        let nowhere = Plane { goal: None, later: None, switch: usize::MAX, calls: Default::default() };
        assert_eq!(drive(&mut f, &nowhere, 5), "E");
    }
}

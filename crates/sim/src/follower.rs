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

/// The clearance [`GridSpace`] precomputes, metres: beyond it [`PlanSpace::clearance`] searches the
/// cells around the point instead (the follower asks up to 0.22 m).
pub const CLEARANCE_FIELD_M: f32 = 0.5;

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
        g.dist = g.dijkstra(&seeds, true, f32::INFINITY);
        g.clear = g.clearance_field();
        g
    }

    /// The octile distance from every cell to the nearest blocked cell, up to
    /// [`CLEARANCE_FIELD_M`] (infinity beyond): a Dijkstra seeded at the blocked cells that touch a
    /// free one (the first blocked cell on a free cell's shortest path to any blocked cell is one of
    /// them, so the values equal those of seeding every blocked cell), the others 0 directly.
    fn clearance_field(&self) -> Vec<f32> {
        let (w, h) = (self.width as i64, self.height as i64);
        let touches_free = |i: usize| {
            let (c, r) = ((i % self.width) as i64, (i / self.width) as i64);
            (-1..=1).any(|dr| {
                (-1..=1).any(|dc| {
                    let (nc, nr) = (c + dc, r + dr);
                    nc >= 0 && nr >= 0 && nc < w && nr < h && self.free[(nr * w + nc) as usize]
                })
            })
        };
        let border: Vec<usize> = (0..self.free.len()).filter(|&i| !self.free[i] && touches_free(i)).collect();
        let mut d = self.dijkstra(&border, false, CLEARANCE_FIELD_M + self.cell);
        for (x, f) in d.iter_mut().zip(&self.free) {
            if !f {
                *x = 0.0;
            }
        }
        d
    }

    /// The octile distance from the cell of `i` to the nearest blocked cell within `max` metres
    /// (`max` when none), by looking at every cell around it.
    fn clearance_around(&self, i: usize, max: f32) -> f32 {
        let k = (max / self.cell).ceil() as i64 + 1;
        let (w, h) = (self.width as i64, self.height as i64);
        let (c, r) = ((i % self.width) as i64, (i / self.width) as i64);
        let mut best = max;
        for nr in (r - k).max(0)..=(r + k).min(h - 1) {
            for nc in (c - k).max(0)..=(c + k).min(w - 1) {
                if !self.free[(nr * w + nc) as usize] {
                    let (a, b) = ((nc - c).unsigned_abs() as f32, (nr - r).unsigned_abs() as f32);
                    let octile = (a.max(b) - a.min(b) + std::f32::consts::SQRT_2 * a.min(b)) * self.cell;
                    best = best.min(octile);
                }
            }
        }
        best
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

    /// Multi-source Dijkstra with octile steps; cells farther than `limit` stay infinite.
    ///
    /// A bucket queue one cell wide stands in for the binary heap (every step is at least one
    /// cell, so a bucket's cells cannot improve each other; a cell improved after it was expanded,
    /// possible only through float rounding at a bucket's edge, is expanded again). The result is
    /// the minimum over paths of the float sum of their steps, as the heap's, bit for bit:
    /// `bucket_queue_equals_binary_heap_dijkstra`.
    fn dijkstra(&self, seeds: &[usize], through_free_only: bool, limit: f32) -> Vec<f32> {
        let mut d = vec![f32::INFINITY; self.free.len()];
        // Entries: key bits, cell index, column, row (no division per expansion).
        let mut buckets: Vec<Vec<(u32, u32, u32, u32)>> = vec![Vec::new()];
        let bucket = |v: f32| (v / self.cell) as usize;
        let w = self.width;
        for &s in seeds {
            d[s] = 0.0;
            buckets[0].push((0f32.to_bits(), s as u32, (s % w) as u32, (s / w) as u32));
        }
        let (wi, hi) = (self.width as i64, self.height as i64);
        let (straight, diagonal) = (self.cell, std::f32::consts::SQRT_2 * self.cell);
        let mut b = 0;
        while b < buckets.len() {
            while let Some((dk, i, c, r)) = buckets[b].pop() {
                let (di, i) = (f32::from_bits(dk), i as usize);
                if di > d[i] {
                    continue;
                }
                let (c, r) = (c as i64, r as i64);
                for (dc, dr) in [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)] {
                    let (nc, nr) = (c + dc, r + dr);
                    if nc < 0 || nr < 0 || nc >= wi || nr >= hi {
                        continue;
                    }
                    let j = (nr * wi + nc) as usize;
                    if through_free_only && !self.free[j] {
                        continue;
                    }
                    // No corner cutting between two blocked cells.
                    if through_free_only && dc != 0 && dr != 0 {
                        let (a, bb) = ((r * wi + nc) as usize, (nr * wi + c) as usize);
                        if !self.free[a] || !self.free[bb] {
                            continue;
                        }
                    }
                    let nd = di + if dc != 0 && dr != 0 { diagonal } else { straight };
                    if nd < d[j] && nd <= limit {
                        d[j] = nd;
                        // Never below the current bucket: nd ≥ di and the bucket is monotone in it.
                        let k = bucket(nd).max(b);
                        if k >= buckets.len() {
                            buckets.resize_with(k + 1, Vec::new);
                        }
                        buckets[k].push((nd.to_bits(), j as u32, nc as u32, nr as u32));
                    }
                }
            }
            b += 1;
        }
        d
    }

    /// The binary-heap Dijkstra [`GridSpace::dijkstra`] replaced: the oracle of its test.
    #[cfg(test)]
    fn dijkstra_heap(&self, seeds: &[usize], through_free_only: bool, limit: f32) -> Vec<f32> {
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
                if through_free_only && dc != 0 && dr != 0 {
                    let (a, b) = ((r * w + nc) as usize, (nr * w + c) as usize);
                    if !self.free[a] || !self.free[b] {
                        continue;
                    }
                }
                let step = if dc != 0 && dr != 0 { std::f32::consts::SQRT_2 } else { 1.0 } * self.cell;
                let nd = di + step;
                if nd < d[j] && nd <= limit {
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
        let Some(i) = self.index(p) else { return 0.0 };
        if self.clear[i].is_finite() || max <= CLEARANCE_FIELD_M {
            self.clear[i].min(max)
        } else {
            self.clearance_around(i, max)
        }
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
                let reward = (before - space.distance(end)) / self.forward - 0.0125 * n as f32;
                let reward = self.penalised(space, reward, p, to, end);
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

    /// `reward` less the collision cost when the step `from → to` ended short of `to` at `end`
    /// (habitat's `|end − from|² + 1e-5 < |to − from|²`), and less the close cost when `end` is
    /// nearer an obstacle than `close_distance`.
    fn penalised(&self, space: &dyn PlanSpace, mut reward: f32, from: Vec3, to: Vec3, end: Vec3) -> f32 {
        if (end - from).length_squared() + 1e-5 < (to - from).length_squared() {
            reward -= self.collision_cost;
        }
        if space.clearance(end, 1.1 * self.close_distance) < self.close_distance {
            reward -= self.close_cost;
        }
        reward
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
                let after = space.distance(end);
                let mut reward =
                    if before.is_finite() && after.is_finite() { (before - after) / self.forward } else { -1.0 };
                reward -= 0.0125 * n as f32;
                let reward = self.penalised(space, reward, position, to, end);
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
mod tests;

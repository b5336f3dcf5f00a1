//! Tests of the greedy follower: hand-derived action sequences on grids and navmeshes.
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

/// The bounded clearance field (seeded at the blocked cells next to free ones, cut off past
/// `CLEARANCE_FIELD_M`) gives exactly the values of the full field seeded at every blocked cell,
/// and the search beyond it agrees with the full field too.
#[test]
fn bounded_clearance_equals_the_full_field() {
    let (w, h, c) = (60usize, 45usize, 0.05f32);
    let mut rng = modnav_core::Rng::new(9);
    // Random blocks and walls (many unknown/blocked cells, as a policy's own map has).
    let mut free = vec![true; w * h];
    for _ in 0..8 {
        let (x, y, bw, bh) = (rng.below(w), rng.below(h), 1 + rng.below(8), 1 + rng.below(8));
        for r in y..(y + bh).min(h) {
            for col in x..(x + bw).min(w) {
                free[r * w + col] = false;
            }
        }
    }
    let g =
        GridSpace::new(free.clone(), w, h, c, Affine2::from_scale(Vec2::splat(1.0 / c)), &[Vec3::new(0.3, 0.0, 0.3)]);
    let blocked: Vec<usize> = (0..w * h).filter(|&i| !free[i]).collect();
    let full = g.dijkstra(&blocked, false, f32::INFINITY);
    let mut checked = 0;
    for r in 0..h {
        for col in 0..w {
            let p = Vec3::new((col as f32 + 0.5) * c, 0.0, (r as f32 + 0.5) * c);
            let i = r * w + col;
            for max in [0.22f32, 0.5] {
                assert_eq!(g.clearance(p, max).to_bits(), full[i].min(max).to_bits(), "cell {col},{r} max {max}");
            }
            let far = g.clearance(p, 2.0);
            assert!((far - full[i].min(2.0)).abs() < 1e-5, "cell {col},{r}: {far} vs {}", full[i]);
            checked += (full[i] > CLEARANCE_FIELD_M && full[i] < 2.0) as usize;
        }
    }
    assert!(checked > 20, "the grid must have cells beyond the field: {checked}");
}

/// The bucket-queue Dijkstra gives, bit for bit, the binary heap's distances: goal fields through
/// free cells only and clearance fields through everything with a cut-off, on random maps with
/// cell sizes whose multiples round (0.05, 0.1, 0.07).
#[test]
fn bucket_queue_equals_binary_heap_dijkstra() {
    let mut rng = modnav_core::Rng::new(31);
    let mut compared = 0usize;
    for trial in 0..24 {
        let (w, h) = (20 + rng.below(120), 20 + rng.below(90));
        let c = [0.05f32, 0.1, 0.07][trial % 3];
        let mut free = vec![true; w * h];
        for _ in 0..(5 + rng.below(30)) {
            let (x, y, bw, bh) = (rng.below(w), rng.below(h), 1 + rng.below(12), 1 + rng.below(12));
            for r in y..(y + bh).min(h) {
                for col in x..(x + bw).min(w) {
                    free[r * w + col] = false;
                }
            }
        }
        let g = GridSpace::new(free.clone(), w, h, c, Affine2::from_scale(Vec2::splat(1.0 / c)), &[]);
        let seeds: Vec<usize> = (0..1 + rng.below(3)).map(|_| rng.below(w * h)).filter(|&i| free[i]).collect();
        let blocked: Vec<usize> = (0..w * h).filter(|&i| !free[i]).collect();
        for (s, through, limit) in [(&seeds, true, f32::INFINITY), (&blocked, false, 0.55), (&seeds, true, 1.3)] {
            let (a, b) = (g.dijkstra(s, through, limit), g.dijkstra_heap(s, through, limit));
            for (i, (x, y)) in a.iter().zip(&b).enumerate() {
                assert_eq!(x.to_bits(), y.to_bits(), "trial {trial} cell {i}: {x} vs {y}");
            }
            compared += a.iter().filter(|v| v.is_finite() && **v > 0.0).count();
        }
    }
    assert!(compared > 50_000, "too few finite distances compared: {compared}");
}

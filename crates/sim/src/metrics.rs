//! What a trial achieved: checkpoints visited, robots that cleared all obstacles,
//! when each first happened, and the fitness of Equation 2. Metrics only read the
//! world; they never change it.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::arena::Arena;

/// The roll past which a Snakebot module counts as fallen onto its side, radians
/// (60 degrees: the gait pitches modules, it never rolls them).
pub const TOPPLED_ROLL: f64 = std::f64::consts::FRAC_PI_3;

/// Running tallies of one trial.
#[derive(Clone, Debug)]
pub struct Metrics {
    checkpoints: Vec<(f64, f64)>,
    radius_sq: f64,
    /// The checkpoints lie on a square grid: per grid point, its index, so a robot
    /// checks only the points near it.
    grid: Vec<Option<usize>>,
    grid_nx: usize,
    grid_ny: usize,
    /// 1 / the grid's spacing: a product's rounding, like a quotient's, is far
    /// inside the hair by which the bins in reach are widened, and costs less.
    per_spacing: f64,
    /// The checkpoint radius, metres: a robot checks the grid points within it
    /// along each axis.
    radius: f64,
    cleared_x: Option<f64>,
    length: f64,
    width: f64,
    /// When each checkpoint was first visited.
    pub visited_at: Vec<Option<f64>>,
    /// When each robot first cleared all obstacles.
    pub cleared_at: Vec<Option<f64>>,
    /// The easternmost x any robot's centre has reached.
    pub max_x: f64,
    /// Per robot, the easternmost x its centre has reached.
    pub reached_x: Vec<f64>,
    /// Per robot, whether it has ever been found outside the arena.
    pub escaped: Vec<bool>,
    /// Snakebots that started moving: heads that entered state 1.
    pub snakebots_formed: usize,
    /// The most Snakebots seen moving at one time, each counted by the head that
    /// started it (so the parts of a chain that breaks up on the move are not).
    pub max_snakebots_at_once: usize,
    /// Modules of the largest moving Snakebot seen.
    pub max_snakebot_size: usize,
    /// When the first Snakebot started moving.
    pub first_snakebot_at: Option<f64>,
    /// When the first dock request went out: where reconfiguration starts.
    pub first_request_at: Option<f64>,
    /// Robots that cleared all obstacles while docked: a chain got through the
    /// high walls, which only single robots should pass.
    pub cleared_in_chain: usize,
    /// The largest yaw any dock has shown, radians: the paper's yaw actuators are
    /// locked (§3.2), so this measures how far the lock gives.
    pub max_dock_yaw: f64,
    /// Per robot, whether it has ever lain on its side while moving in a
    /// Snakebot.
    pub toppled: Vec<bool>,
    moving: Vec<bool>,
    /// Per robot, whether it heads a moving Snakebot that it started.
    leading: Vec<bool>,
    /// Seconds spent in each state 0..=4, summed over robots.
    pub state_time_s: [f64; 5],
    /// Changes of state, counted by (from, to).
    pub transitions: BTreeMap<(u8, u8), usize>,
    states: Vec<Option<u8>>,
}

impl Metrics {
    /// Empty tallies for `robots` robots in `arena`.
    pub fn new(arena: &Arena, checkpoint_radius: f64, robots: usize) -> Self {
        let spacing = arena.checkpoint_spacing;
        let cell = |v: f64| (v / spacing).floor() as usize;
        let (grid_nx, grid_ny) = (cell(arena.length) + 1, cell(arena.width) + 1);
        let mut grid = vec![None; grid_nx * grid_ny];
        for (k, &(x, y)) in arena.checkpoints.iter().enumerate() {
            grid[cell(y) * grid_nx + cell(x)] = Some(k);
        }
        let radius_sq = checkpoint_radius * checkpoint_radius;
        Self {
            checkpoints: arena.checkpoints.clone(),
            radius_sq,
            grid,
            grid_nx,
            grid_ny,
            per_spacing: 1.0 / spacing,
            radius: checkpoint_radius,
            cleared_x: arena.cleared_x,
            length: arena.length,
            width: arena.width,
            visited_at: vec![None; arena.checkpoints.len()],
            cleared_at: vec![None; robots],
            max_x: f64::NEG_INFINITY,
            reached_x: vec![f64::NEG_INFINITY; robots],
            escaped: vec![false; robots],
            snakebots_formed: 0,
            max_snakebots_at_once: 0,
            max_snakebot_size: 0,
            first_snakebot_at: None,
            first_request_at: None,
            cleared_in_chain: 0,
            max_dock_yaw: 0.0,
            toppled: vec![false; robots],
            moving: vec![false; robots],
            leading: vec![false; robots],
            state_time_s: [0.0; 5],
            transitions: BTreeMap::new(),
            states: vec![None; robots],
        }
    }

    /// Counts robot `robot` being in `state` for `dt` seconds, and its change of
    /// state if it has one.
    pub fn observe_state(&mut self, robot: usize, state: u8, dt: f64) {
        self.state_time_s[state as usize] += dt;
        if let Some(before) = self.states[robot].filter(|&b| b != state) {
            *self.transitions.entry((before, state)).or_insert(0) += 1;
        }
        self.states[robot] = Some(state);
    }

    /// Looks at the chains at `time`: per robot, whether it moves as part of a
    /// Snakebot (state 1) and whose rear its front connector holds.
    pub fn observe_chains(
        &mut self,
        time: f64,
        robots: impl Iterator<Item = (bool, Option<usize>)>,
    ) {
        let (moving, docked_to): (Vec<bool>, Vec<Option<usize>>) = robots.unzip();
        for (i, &m) in moving.iter().enumerate() {
            // A head is a moving module that holds nobody's rear.
            let head = m && docked_to[i].is_none();
            if head && !self.moving[i] {
                self.snakebots_formed += 1;
                self.first_snakebot_at.get_or_insert(time);
                self.leading[i] = true;
            }
            self.leading[i] &= head;
        }
        let leading = self.leading.iter().filter(|&&l| l).count();
        self.max_snakebots_at_once = self.max_snakebots_at_once.max(leading);
        // Each moving head's chain: follow the docks back from every module.
        for i in 0..moving.len() {
            if !moving[i] || docked_to[i].is_some() {
                continue;
            }
            let size = (0..moving.len())
                .filter(|&j| {
                    let mut k = j;
                    for _ in 0..moving.len() {
                        match docked_to[k] {
                            Some(next) => k = next,
                            None => break,
                        }
                    }
                    k == i && moving[j]
                })
                .count();
            self.max_snakebot_size = self.max_snakebot_size.max(size);
        }
        self.moving = moving;
    }

    /// Notes a dock request sent at `time`.
    pub fn observe_request(&mut self, time: f64) {
        self.first_request_at.get_or_insert(time);
    }

    /// Notes robot `robot`'s roll (radians) while it moves in a Snakebot: past
    /// [`TOPPLED_ROLL`] it has fallen onto its side.
    pub fn observe_snakebot_roll(&mut self, robot: usize, roll: f64) {
        if roll.abs() > TOPPLED_ROLL {
            self.toppled[robot] = true;
        }
    }

    /// Notes the yaw of one dock, radians.
    pub fn observe_dock_yaw(&mut self, yaw: f64) {
        self.max_dock_yaw = self.max_dock_yaw.max(yaw.abs());
    }

    /// Looks at robot `robot`'s centre at `time`; `docked` says whether either of
    /// its connectors holds or is held.
    pub fn observe(&mut self, time: f64, robot: usize, [x, y, z]: [f64; 3], docked: bool) {
        self.max_x = self.max_x.max(x);
        self.reached_x[robot] = self.reached_x[robot].max(x);
        // A centre more than a shell's width outside the floor or below it has left
        // the arena: through a wall, or through the floor.
        let margin = 0.05;
        if !(x > -margin
            && x < self.length + margin
            && y > -margin
            && y < self.width + margin
            && z > -margin)
        {
            self.escaped[robot] = true;
        }
        if self.cleared_x.is_some_and(|cx| x > cx) && self.cleared_at[robot].is_none() {
            self.cleared_at[robot] = Some(time);
            if docked {
                self.cleared_in_chain += 1;
            }
        }
        // Only checkpoints within a radius of the centre along each axis can be in
        // reach: usually the bins of two columns and two rows. The range is widened a
        // hair so that rounding can only add a bin, never drop one.
        // Truncation floors what is not negative, without a call to `floor`.
        let bins = |v: f64, n: usize| {
            let lo = ((v - self.radius) * self.per_spacing - 1e-9).max(0.0) as usize;
            let hi = (v + self.radius) * self.per_spacing + 1e-9;
            // A centre west or south of the grid has no bin in reach.
            if hi < 0.0 {
                return 0..0;
            }
            lo..(hi as usize).min(n - 1) + 1
        };
        for j in bins(y, self.grid_ny) {
            for i in bins(x, self.grid_nx) {
                let Some(k) = self.grid[j * self.grid_nx + i] else {
                    continue;
                };
                let c = self.checkpoints[k];
                if self.visited_at[k].is_none()
                    && (c.0 - x).powi(2) + (c.1 - y).powi(2) <= self.radius_sq
                {
                    self.visited_at[k] = Some(time);
                }
            }
        }
    }

    /// Checkpoints visited so far.
    pub fn checkpoints_visited(&self) -> usize {
        self.visited_at.iter().filter(|v| v.is_some()).count()
    }

    /// Checkpoints visited whose x lies in [x0, x1).
    pub fn checkpoints_visited_between(&self, x0: f64, x1: f64) -> usize {
        self.checkpoints
            .iter()
            .zip(&self.visited_at)
            .filter(|(c, v)| v.is_some() && c.0 >= x0 && c.0 < x1)
            .count()
    }

    /// Robots that have cleared all obstacles.
    pub fn robots_cleared(&self) -> usize {
        self.cleared_at.iter().filter(|v| v.is_some()).count()
    }

    /// When the first robot cleared all obstacles.
    pub fn first_cleared(&self) -> Option<f64> {
        self.cleared_at.iter().flatten().copied().reduce(f64::min)
    }

    /// Equation 2: 10 x robots that cleared all obstacles + checkpoints visited.
    pub fn fitness(&self) -> f64 {
        10.0 * self.robots_cleared() as f64 + self.checkpoints_visited() as f64
    }
}

/// The deterministic outcome of one trial: equal for equal binary, scenario and seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// The scenario's name.
    pub scenario: String,
    /// The trial's seed.
    pub seed: u64,
    /// The controller that drove the robots.
    pub controller: String,
    /// Simulated seconds run.
    pub simulated_s: f64,
    /// Number of robots.
    pub robots: usize,
    /// Checkpoints visited.
    pub checkpoints_visited: usize,
    /// Checkpoints in the arena.
    pub checkpoints_total: usize,
    /// Robots that cleared all obstacles.
    pub robots_cleared: usize,
    /// When the first one did, seconds.
    pub first_cleared_s: Option<f64>,
    /// Equation 2.
    pub fitness: f64,
    /// The easternmost x a robot's centre reached, metres.
    pub max_x: f64,
    /// Robots found outside the arena at any time (a physics failure; 0 expected).
    pub robots_escaped: usize,
    /// Snakebots that started moving.
    pub snakebots_formed: usize,
    /// The most Snakebots moving at one time, each counted by the head that
    /// started it (§5: the evolved rules mostly formed two or three).
    pub max_snakebots_at_once: usize,
    /// Modules of the largest moving Snakebot.
    pub max_snakebot_size: usize,
    /// When the first Snakebot started moving, seconds.
    pub first_snakebot_s: Option<f64>,
    /// Reconfiguration time: from the first dock request to the first moving
    /// Snakebot, seconds.
    pub reconfiguration_s: Option<f64>,
    /// Robots that crossed the last high wall while docked (0 expected: the high
    /// walls are meant to stop Snakebots).
    pub robots_cleared_in_chain: usize,
    /// The largest relative yaw between two docked modules at any step, degrees
    /// (the yaw actuators are locked, so small).
    pub max_dock_yaw_deg: f64,
    /// Robots that fell onto their side while moving in a Snakebot (the paper:
    /// "the Snakebots are prone to falling over").
    pub modules_toppled: usize,
    /// Docks made: a front connector catching a rear one.
    pub docking_events: usize,
    /// Seconds spent in each state 0..=4, summed over robots.
    pub state_time_s: [f64; 5],
    /// Changes of state, keyed "from->to".
    pub transitions: BTreeMap<String, usize>,
    /// Checkpoints visited between the two low walls (the stretch §5 says stays
    /// unexplored with NHEADMODULES = 2), if there are two.
    pub between_walls_visited: Option<usize>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;
    use rand::{Rng, SeedableRng};

    #[test]
    fn snakebots_are_counted_as_they_start_and_as_many_as_move_at_once() {
        let arena = Arena::new(&Scenario::corridor());
        let look = |m: &mut Metrics, t, moving: [bool; 4], docked_to: [Option<usize>; 4]| {
            m.observe_chains(t, moving.into_iter().zip(docked_to));
            (
                m.snakebots_formed,
                m.max_snakebots_at_once,
                m.max_snakebot_size,
            )
        };
        // Two chains, robot 1 holding robot 0 and robot 3 holding robot 2: one
        // moves, then both, then only the second.
        let mut m = Metrics::new(&arena, 0.1, 4);
        let two = [None, Some(0), None, Some(2)];
        assert_eq!(
            look(&mut m, 1.0, [true, true, false, false], two),
            (1, 1, 2)
        );
        assert_eq!(look(&mut m, 2.0, [true; 4], two), (2, 2, 2));
        assert_eq!(
            look(&mut m, 3.0, [false, false, true, true], two),
            (2, 2, 2)
        );
        assert_eq!(m.first_snakebot_at, Some(1.0));
        // One chain of three breaking up on the move: the middle module leaves, and
        // the tail, still moving, heads what is left, but started no Snakebot.
        let mut m = Metrics::new(&arena, 0.1, 4);
        let three = [None, Some(0), Some(1), None];
        assert_eq!(
            look(&mut m, 1.0, [true, true, true, false], three),
            (1, 1, 3)
        );
        let broken = [None, None, None, None];
        assert_eq!(
            look(&mut m, 2.0, [true, false, true, false], broken),
            (1, 1, 3)
        );
    }

    #[test]
    fn a_robot_visits_exactly_the_checkpoints_within_the_radius() {
        let arena = Arena::new(&Scenario::corridor());
        let s = arena.checkpoint_spacing;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        // Radii below, at and above half the spacing; points anywhere on and just off
        // the floor, many of them on the grid's cell edges and corners.
        for radius in [0.4 * s, 0.5 * s, 1.3 * s] {
            let mut m = Metrics::new(&arena, radius, 1);
            let mut expected = vec![false; arena.checkpoints.len()];
            for n in 0..4000 {
                let (mut x, mut y) = (
                    rng.random_range(-0.3..arena.length + 0.3),
                    rng.random_range(-0.3..arena.width + 0.3),
                );
                if n % 2 == 0 {
                    x = (x / (s / 2.0)).round() * (s / 2.0);
                    y = (y / (s / 2.0)).round() * (s / 2.0);
                }
                m.observe(n as f64, 0, [x, y, 0.035], false);
                for (k, c) in arena.checkpoints.iter().enumerate() {
                    expected[k] |= (c.0 - x).powi(2) + (c.1 - y).powi(2) <= radius * radius;
                }
            }
            let visited: Vec<bool> = m.visited_at.iter().map(Option::is_some).collect();
            assert_eq!(visited, expected, "radius {radius}");
            assert!(visited.iter().any(|&v| v));
        }
    }
}

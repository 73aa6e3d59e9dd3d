//! Pheromone-based swarming (§3.1): a three-layer subsumption stack. The highest
//! layer that has something to say drives the wheels:
//!
//! 1. **wall avoidance**: an IR ray sees something close, so turn away from it;
//! 2. **pheromone following**: a neighbouring cell holds clearly less pheromone
//!    than the robot's own, so steer toward the least-marked one ("node counting":
//!    go where the swarm has been least);
//! 3. **random walk**: otherwise wander, changing the turn rate at random times.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{Actuation, Brain, Perception, State, ir_closeness, wrap_angle};
use crate::scenario::Scenario;

/// Which layer of the stack drove the last step, for tests and inspection.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layer {
    /// Turning away from an obstacle.
    AvoidWall,
    /// Steering toward the lowest pheromone.
    FollowPheromone,
    /// Wandering.
    RandomWalk,
}

/// The swarm brain's fixed parameters, taken from a scenario.
#[derive(Clone, Debug)]
pub struct SwarmParams {
    /// IR ray directions, radians, left positive.
    pub ir_angles: Vec<f64>,
    /// Cruising rim speed, m/s.
    pub speed: f64,
    /// IR distance that triggers avoidance, metres.
    pub avoid_distance: f64,
    /// Seconds the avoidance turn goes on after the obstacle has gone.
    pub avoid_hold: f64,
    /// Least relative drop from the own cell to a neighbour worth following.
    pub follow_contrast: f64,
    /// Steering gain per radian of bearing.
    pub follow_gain: f64,
    /// Mean seconds between random-walk turn changes.
    pub walk_turn_interval: f64,
    /// Largest random-walk turn, as a fraction of speed.
    pub walk_turn_max: f64,
}

impl SwarmParams {
    /// The parameters a scenario sets.
    pub fn from_scenario(s: &Scenario) -> Self {
        Self {
            ir_angles: s.ir_angles(),
            speed: s.swarm.cruise * s.robot.max_speed,
            avoid_distance: s.swarm.avoid_distance,
            avoid_hold: s.swarm.avoid_hold,
            follow_contrast: s.swarm.follow_contrast,
            follow_gain: s.swarm.follow_gain,
            walk_turn_interval: s.swarm.walk_turn_interval,
            walk_turn_max: s.swarm.walk_turn_max,
        }
    }
}

/// The swarming controller of one robot.
#[derive(Clone, Debug)]
pub struct SwarmBrain {
    params: SwarmParams,
    rng: ChaCha8Rng,
    /// Turning direction (+1 left, -1 right) and until when, while avoiding.
    avoid: Option<(f64, f64)>,
    walk_turn: f64,
    next_walk_change: f64,
    layer: Layer,
}

impl SwarmBrain {
    /// A brain with its own random stream.
    pub fn new(params: SwarmParams, seed: u64) -> Self {
        Self {
            params,
            rng: ChaCha8Rng::seed_from_u64(seed),
            avoid: None,
            walk_turn: 0.0,
            next_walk_change: 0.0,
            layer: Layer::RandomWalk,
        }
    }

    /// The layer that drove the last step.
    pub fn layer(&self) -> Layer {
        self.layer
    }

    /// Wheel speeds for moving at `speed` while turning at `turn` (a fraction of
    /// speed, positive left), each wheel clamped to [-speed, speed].
    fn drive(&self, forward: f64, turn: f64) -> Actuation {
        let v = self.params.speed;
        let clamp = |w: f64| w.clamp(-v, v);
        Actuation {
            left: clamp(forward - turn * v),
            right: clamp(forward + turn * v),
            ..Default::default()
        }
    }

    fn avoid_wall(&mut self, p: &Perception) -> Option<Actuation> {
        let (left, right) = ir_closeness(
            p.ir.rays(),
            &self.params.ir_angles,
            self.params.avoid_distance,
        );
        if left > 0.0 || right > 0.0 {
            let dir = if left > right {
                -1.0
            } else if right > left {
                1.0
            } else {
                // Dead ahead: keep the turn already under way, or pick a side.
                self.avoid
                    .map(|(dir, _)| dir)
                    .unwrap_or(if self.rng.random::<bool>() { 1.0 } else { -1.0 })
            };
            self.avoid = Some((dir, p.time + self.params.avoid_hold));
        }
        match self.avoid {
            Some((dir, until)) if p.time <= until => Some(self.drive(0.0, dir)),
            _ => {
                self.avoid = None;
                None
            }
        }
    }

    fn follow_pheromone(&self, p: &Perception) -> Option<Actuation> {
        let s = &p.pheromone;
        let mut best: Option<(f32, f64)> = None;
        for (k, v) in s.neighbours.iter().enumerate() {
            let Some(v) = *v else { continue };
            let bearing = wrap_angle(k as f64 * std::f64::consts::FRAC_PI_4 - p.heading);
            // Among equal minima prefer the one most nearly ahead: no needless turns.
            let better = match best {
                None => true,
                Some((bv, bb)) => v < bv || (v == bv && bearing.abs() < bb.abs()),
            };
            if better {
                best = Some((v, bearing));
            }
        }
        let (lowest, bearing) = best?;
        let drop = (s.centre - lowest) as f64;
        if s.centre <= 0.0 || drop < self.params.follow_contrast * s.centre as f64 {
            return None;
        }
        let turn = (self.params.follow_gain * bearing).clamp(-1.0, 1.0);
        let forward = self.params.speed * bearing.cos().max(0.0);
        Some(self.drive(forward, turn))
    }

    fn random_walk(&mut self, p: &Perception) -> Actuation {
        if p.time >= self.next_walk_change {
            let max = self.params.walk_turn_max;
            self.walk_turn = self.rng.random_range(-max..=max);
            // Exponential waiting times: the walk has no memory of when it last turned.
            let u: f64 = self.rng.random_range(f64::EPSILON..1.0);
            self.next_walk_change = p.time - u.ln() * self.params.walk_turn_interval;
        }
        self.drive(self.params.speed, self.walk_turn)
    }
}

impl Brain for SwarmBrain {
    fn step(&mut self, p: &Perception) -> Actuation {
        if let Some(a) = self.avoid_wall(p) {
            self.layer = Layer::AvoidWall;
            return a;
        }
        if let Some(a) = self.follow_pheromone(p) {
            self.layer = Layer::FollowPheromone;
            return a;
        }
        self.layer = Layer::RandomWalk;
        self.random_walk(p)
    }

    fn state(&self) -> State {
        State::Swarming
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pheromone::Sample;
    use crate::robot::Ir;

    fn brain() -> SwarmBrain {
        SwarmBrain::new(SwarmParams::from_scenario(&Scenario::corridor()), 7)
    }

    fn perception<'a>(ir: &'a [Option<f64>], heading: f64, pheromone: Sample) -> Perception<'a> {
        Perception {
            me: 0,
            time: 1.0,
            ir: Ir::seen(ir),
            heading,
            pheromone,
            odometry: [0.0; 2],
            front_docked: false,
            rear_docked: false,
            inbox: &[],
        }
    }

    const CLEAR: [Option<f64>; 4] = [None; 4];

    #[test]
    fn an_obstacle_on_the_left_turns_the_robot_right_on_the_spot() {
        let mut b = brain();
        // Rays are ordered left to right in the corridor spec (40, 13, -13, -40 degrees).
        let a = b.step(&perception(
            &[Some(0.01), None, None, None],
            0.0,
            Sample::default(),
        ));
        assert_eq!(b.layer(), Layer::AvoidWall);
        assert!(a.left > 0.0 && a.right < 0.0, "{a:?}");
        assert!((a.left + a.right).abs() < 1e-12, "turns on the spot");
    }

    #[test]
    fn avoidance_subsumes_a_pheromone_gradient_and_holds_briefly() {
        let mut b = brain();
        let mut s = Sample {
            centre: 100.0,
            neighbours: [Some(100.0); 8],
        };
        s.neighbours[0] = Some(0.0);
        let a = b.step(&perception(&[None, None, Some(0.02), None], 0.0, s));
        assert_eq!(b.layer(), Layer::AvoidWall);
        assert!(
            a.left < 0.0 && a.right > 0.0,
            "an obstacle on the right turns left: {a:?}"
        );
        // Still turning a moment after the ray clears (avoid_hold is 0.4 s).
        let mut p = perception(&CLEAR, 0.0, s);
        p.time = 1.2;
        b.step(&p);
        assert_eq!(b.layer(), Layer::AvoidWall);
        p.time = 2.0;
        b.step(&p);
        assert_eq!(b.layer(), Layer::FollowPheromone);
    }

    #[test]
    fn following_steers_toward_the_least_marked_neighbour() {
        let mut b = brain();
        let mut s = Sample {
            centre: 500.0,
            neighbours: [Some(480.0); 8],
        };
        s.neighbours[2] = Some(100.0); // north
        // Facing east, north is to the left: the right wheel runs faster.
        let a = b.step(&perception(&CLEAR, 0.0, s));
        assert_eq!(b.layer(), Layer::FollowPheromone);
        assert!(a.right > a.left, "{a:?}");
        // Facing north, it goes straight.
        let a = b.step(&perception(&CLEAR, std::f64::consts::FRAC_PI_2, s));
        assert!((a.right - a.left).abs() < 1e-9 && a.left > 0.0, "{a:?}");
    }

    #[test]
    fn a_flat_field_leaves_the_robot_to_the_random_walk() {
        let mut b = brain();
        let flat = Sample {
            centre: 600.0,
            neighbours: [Some(599.0); 8],
        };
        let mut turns = std::collections::BTreeSet::new();
        for step in 0..2000 {
            let mut p = perception(&CLEAR, 0.0, flat);
            p.time = step as f64 * 0.032;
            let a = b.step(&p);
            assert_eq!(b.layer(), Layer::RandomWalk);
            assert!(
                a.left >= 0.0 && a.right >= 0.0,
                "the walk always moves forward"
            );
            turns.insert(((a.right - a.left) * 1e6) as i64);
        }
        assert!(turns.len() > 5, "the walk changes its turn: {turns:?}");
    }

    #[test]
    fn two_brains_with_one_seed_act_alike() {
        let (mut a, mut b) = (brain(), brain());
        for step in 0..500 {
            let ir = [
                None,
                if step % 50 < 3 { Some(0.03) } else { None },
                None,
                None,
            ];
            let mut p = perception(&ir, step as f64 * 0.01, Sample::default());
            p.time = step as f64 * 0.032;
            assert_eq!(a.step(&p), b.step(&p));
        }
    }
}

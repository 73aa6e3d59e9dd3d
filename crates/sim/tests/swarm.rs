//! The swarm in physics, over several seeds: it explores the west end of the
//! corridor and cannot leave it (in both engines), single robots wind through the
//! high walls' offset gaps, and a seed replays bit for bit.

use std::sync::Arc;

use snakeswarm_sim::scenario::{ControllerKind, EngineKind};
use snakeswarm_sim::{Scenario, World};

const SEEDS: [u64; 5] = [1, 2, 3, 4, 5];

mod common;

fn trials(seconds: f64, seeds: &[u64]) -> Vec<World> {
    trials_on(EngineKind::ThreeD, seconds, seeds)
}

fn trials_on(engine: EngineKind, seconds: f64, seeds: &[u64]) -> Vec<World> {
    let mut scenario = Scenario::corridor();
    scenario.engine = engine;
    common::trials(&Arc::new(scenario), ControllerKind::Swarm, seeds, seconds)
}

#[test]
fn the_swarm_explores_the_west_end_and_stays_behind_the_low_wall_in_both_engines() {
    let worlds = [EngineKind::ThreeD, EngineKind::Flat]
        .into_iter()
        .flat_map(|engine| trials_on(engine, 300.0, &SEEDS));
    for world in worlds {
        let seed = format!("{} seed {}", world.scenario().engine, world.seed());
        let outcome = world.outcome();
        let wall = world.arena().low_walls_x[0];
        assert!(
            outcome.max_x < wall,
            "seed {seed}: a robot reached x = {} past the low wall at {wall}",
            outcome.max_x
        );
        assert_eq!(
            outcome.robots_escaped, 0,
            "seed {seed}: robots left the arena"
        );
        assert_eq!(outcome.robots_cleared, 0);
        let west = world
            .arena()
            .checkpoints
            .iter()
            .filter(|c| c.0 < wall)
            .count();
        let visited = world.metrics().checkpoints_visited_between(0.0, wall);
        assert!(
            visited as f64 >= 0.8 * west as f64,
            "seed {seed}: only {visited} of {west} checkpoints west of the low wall visited"
        );
        for r in world.robots() {
            assert!(
                r.pose.tilt < 0.5,
                "seed {seed}: a robot fell over (tilt {})",
                r.pose.tilt
            );
        }
    }
}

#[test]
fn one_seed_replays_bit_for_bit() {
    let runs = trials(60.0, &[9, 9]);
    assert_eq!(runs[0].outcome(), runs[1].outcome());
    let poses = |w: &World| w.robots().iter().map(|r| r.pose).collect::<Vec<_>>();
    assert_eq!(poses(&runs[0]), poses(&runs[1]));
    assert_eq!(runs[0].pheromone().values(), runs[1].pheromone().values());
    let other = trials(60.0, &[10]);
    assert_ne!(
        poses(&runs[0]),
        poses(&other[0]),
        "another seed gives another trial"
    );
}

#[test]
fn single_robots_wind_through_the_high_walls_offset_gaps() {
    // The built-in `gaps` scenario: the swarm starts between the last low wall and
    // the first high wall. Robots get through within ~40 s when measured; 150 s
    // leaves room while still proving the gaps are passable.
    let seeds = [1, 2, 3, 4, 5, 6];
    let worlds = common::trials(
        &Arc::new(Scenario::gaps()),
        ControllerKind::Swarm,
        &seeds,
        150.0,
    );
    let through: Vec<_> = worlds
        .iter()
        .map(|w| (w.seed(), w.outcome().robots_cleared))
        .collect();
    let passed = through.iter().filter(|(_, n)| *n > 0).count();
    assert!(
        passed >= 5,
        "(seed, robots through) = {through:?}: the gaps should let single robots pass"
    );
    for w in &worlds {
        assert_eq!(w.outcome().robots_escaped, 0, "seed {}", w.seed());
    }
}

//! The whole mission in physics under the hormone: with Algorithm 1 and one head,
//! a Snakebot forms and robots clear every obstacle in most seeds; with three
//! heads the chains are too short to climb (§5), so robots clear far more rarely.

use std::sync::Arc;

use snakeswarm_sim::scenario::ControllerKind;
use snakeswarm_sim::{Outcome, Scenario, World};

mod common;

/// Seeds 1..=5 of the corridor under Algorithm 1 with `heads` heads.
fn trials(heads: usize) -> Vec<Outcome> {
    let mut s = Scenario::corridor();
    s.hormone.head_modules = heads;
    let worlds = common::trials(
        &Arc::new(s),
        ControllerKind::Hormone,
        &[1, 2, 3, 4, 5],
        1000.0,
    );
    worlds.iter().map(World::outcome).collect()
}

#[test]
fn one_head_forms_a_snakebot_and_clears_three_heads_do_not() {
    let one = trials(1);
    let summary = |o: &[Outcome]| -> Vec<_> {
        o.iter()
            .map(|o| (o.seed, o.max_snakebot_size, o.robots_cleared))
            .collect()
    };
    let formed_and_cleared = one
        .iter()
        .filter(|o| o.snakebots_formed > 0 && o.robots_cleared > 0)
        .count();
    assert!(
        formed_and_cleared >= 3,
        "1 head: (seed, Snakebot, cleared) = {:?}",
        summary(&one)
    );
    for o in &one {
        assert_eq!(
            o.robots_escaped, 0,
            "seed {}: a robot left the arena",
            o.seed
        );
    }
    // The paper: with 3 heads no Snakebot able to cross forms. Here Algorithm 1's
    // moduleImpact branch sometimes dissolves the smaller chains into the largest,
    // which then grows big enough (1 seed in 10 when measured; see docs/hormone.md).
    let three = trials(3);
    let cleared = |o: &[Outcome]| o.iter().filter(|o| o.robots_cleared > 0).count();
    assert!(
        cleared(&three) <= 1 && cleared(&three) < cleared(&one),
        "3 heads: {:?}, 1 head: {:?}",
        summary(&three),
        summary(&one)
    );
}

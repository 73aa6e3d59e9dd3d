//! The whole mission in physics under the hormone: with Algorithm 1 and one head,
//! a Snakebot of the whole swarm forms within minutes, carries the robots over
//! both low walls, and breaks up at the high walls, through whose gaps single
//! robots then clear (§5). With any number of heads, no chain passes the high
//! walls, the yaw lock holds and moving Snakebots rarely fall onto their side.

use std::sync::Arc;

use snakeswarm_sim::robot::{GenomeRule, Rule};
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

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// What holds whatever NHEADMODULES is: the physics stays sound and the high
/// walls stop chains.
fn assert_sound(trials: &[Outcome], heads: usize) {
    for o in trials {
        assert_sound_trial(o, heads);
    }
    // A moving Snakebot rolls a module over in about one trial in sixty (3 of the 180
    // in docs/hormone.md's table, 1 of 100 with 1 head on seeds 101 to 200), an open
    // fidelity question; two in five would mean something got worse.
    let toppled: Vec<u64> = trials
        .iter()
        .filter(|o| o.modules_toppled > 0)
        .map(|o| o.seed)
        .collect();
    assert!(
        toppled.len() <= 1,
        "{heads} heads: moving Snakebots fell over on seeds {toppled:?}"
    );
}

fn assert_sound_trial(o: &Outcome, heads: usize) {
    let who = format!("{heads} heads, seed {}", o.seed);
    assert_eq!(o.robots_escaped, 0, "{who}: a robot left the arena");
    assert_eq!(
        o.robots_cleared_in_chain, 0,
        "{who}: robots cleared the high walls inside a chain"
    );
    assert!(
        o.max_dock_yaw_deg <= 5.0,
        "{who}: a dock turned {:.1} degrees",
        o.max_dock_yaw_deg
    );
}

#[test]
fn one_head_forms_a_snakebot_in_minutes_and_clears_and_no_chain_passes_the_high_walls() {
    let one = trials(1);
    let summary = |o: &[Outcome]| -> Vec<_> {
        o.iter()
            .map(|o| {
                (
                    o.seed,
                    o.first_snakebot_s,
                    o.max_snakebot_size,
                    o.first_cleared_s,
                )
            })
            .collect()
    };
    assert_sound(&one, 1);
    let cleared = one.iter().filter(|o| o.robots_cleared > 0).count();
    assert!(cleared >= 4, "1 head: {:?}", summary(&one));
    // The paper's first Snakebot moves at 4 min 20 s (Figure 5c); measured here
    // over seeds 1..=5: 254 to 295 s. Before reconfiguration was sped up: 443 s.
    let first_snakebot = median(
        one.iter()
            .map(|o| o.first_snakebot_s.unwrap_or(f64::INFINITY))
            .collect(),
    );
    assert!(
        first_snakebot <= 300.0,
        "1 head: median first moving Snakebot {first_snakebot} s: {:?}",
        summary(&one)
    );
    assert!(
        one.iter().filter(|o| o.max_snakebot_size >= 13).count() >= 4,
        "1 head: the Snakebot should take in nearly the whole swarm: {:?}",
        summary(&one)
    );
    // The paper: with 3 heads no Snakebot able to cross forms. Here Algorithm 1's
    // moduleImpact branch dissolves the smaller chains into the largest, which
    // then carries the swarm over (docs/hormone.md); what must hold still holds.
    assert_sound(&trials(3), 3);
}

/// The hole the lintels over the gaps close (docs/hormone.md, "The high walls stop
/// chains"): the evolved rule shipped as genomes/table3-flat-run04.xml builds a
/// 6-module Snakebot, short enough to swing round in the 25 cm between two high
/// walls. With the gaps open to the top it wound through all three on seed
/// 1000018 and came out at 662 s, six robots inside it.
#[test]
fn an_evolved_six_module_snakebot_does_not_wind_through_the_gaps() {
    let genome = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../genomes/table3-flat-run04.xml"
    );
    let rule = Arc::new(GenomeRule::from_file(std::path::Path::new(genome)).unwrap());
    let scenario = Arc::new(Scenario::corridor());
    let worlds = common::worlds(&[1000017, 1000018], 700.0, |seed| {
        World::with_rule(scenario.clone(), seed, Rule::Custom(rule.clone()))
    });
    let outcomes: Vec<Outcome> = worlds.iter().map(World::outcome).collect();
    for o in &outcomes {
        assert_eq!(
            o.robots_cleared_in_chain, 0,
            "seed {}: robots cleared the high walls inside a chain of {}",
            o.seed, o.max_snakebot_size
        );
    }
    // The Snakebot the test is about did form and reach the walls.
    assert!(
        outcomes
            .iter()
            .any(|o| o.max_snakebot_size >= 6 && o.max_x > 6.4),
        "{:?}",
        outcomes
            .iter()
            .map(|o| (o.seed, o.max_snakebot_size, o.max_x))
            .collect::<Vec<_>>()
    );
}

//! Property tests (loops over many seeds) for initialisation and the operators.

mod common;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use snakeswarm_gp::init::{Method, ramped_half_and_half, random_tree};
use snakeswarm_gp::operators::{
    MutationWeights, OperatorConfig, constant_mutation, crossover, mutate, point_mutation,
    subtree_mutation, tournament,
};
use snakeswarm_gp::problems::{BenchmarkProblem, Multiplexer6, SantaFeAnt};
use snakeswarm_gp::{Genome, Limits, Node, PrimitiveSet};

fn sets() -> Vec<PrimitiveSet> {
    vec![
        common::robot_set(),
        common::mixed_set(),
        SantaFeAnt::new().primitives().clone(),
        Multiplexer6::new().primitives().clone(),
    ]
}

fn assert_valid(g: &Genome, set: &PrimitiveSet, limits: &Limits, trees: usize) {
    assert_eq!(g.trees.len(), trees);
    g.validate(set, limits).expect("valid genome");
    for t in &g.trees {
        // Re-checking the raw array catches shape bugs validate might share.
        snakeswarm_gp::Tree::from_nodes(t.nodes().to_vec()).expect("complete prefix tree");
    }
}

#[test]
fn initialisation_covers_depth_range_and_respects_limits() {
    for set in sets() {
        let limits = Limits::default();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let pop = ramped_half_and_half(&set, &mut rng, 200, 2, 2, 6, &limits);
        assert_eq!(pop.len(), 200);
        let mut seen = [false; 7];
        for g in &pop {
            assert_valid(g, &set, &limits, 2);
            for t in &g.trees {
                assert!(t.depth() <= 6);
                seen[t.depth()] = true;
            }
        }
        // Full trees hit every depth exactly unless the node limit forced a
        // lower one (only the arity-3 ant set at depth 6 can).
        for (d, s) in seen.iter().enumerate().skip(2).take(4) {
            assert!(*s, "depth {d} never produced");
        }
        let distinct: std::collections::HashSet<_> = pop.iter().collect();
        assert!(distinct.len() > 150, "only {} distinct", distinct.len());
    }
    // With a roomy node limit the full depth 6 is reached too.
    let set = common::robot_set();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let pop = ramped_half_and_half(&set, &mut rng, 100, 1, 2, 6, &Limits::default());
    let depths: std::collections::BTreeSet<usize> =
        pop.iter().map(|g| g.trees[0].depth()).collect();
    assert_eq!(depths, (2..=6).collect());
}

#[test]
fn full_trees_have_exact_depth() {
    let set = common::mixed_set();
    for seed in 0..200 {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let d = (seed % 6) as usize;
        let t = random_tree(&set, &mut rng, 0, d, Method::Full);
        assert_eq!(t.depth(), d);
        let g = random_tree(&set, &mut rng, d / 2, d, Method::Grow);
        assert!(g.depth() <= d && g.depth() >= d / 2);
    }
}

fn tight() -> OperatorConfig {
    OperatorConfig {
        limits: Limits {
            max_depth: 8,
            max_nodes: 60,
        },
        ..OperatorConfig::default()
    }
}

#[test]
fn crossover_and_mutation_always_give_valid_trees_within_limits() {
    for (si, set) in sets().into_iter().enumerate() {
        for config in [OperatorConfig::default(), tight()] {
            let limits = config.limits;
            let mut rng = ChaCha8Rng::seed_from_u64(si as u64);
            let mut pop =
                ramped_half_and_half(&set, &mut rng, 40, 3, 2, 6.min(limits.max_depth), &limits);
            // Evolve the pool by operators alone for many rounds so that
            // trees grow against the limits.
            for round in 0..60u64 {
                let mut rng = ChaCha8Rng::seed_from_u64(round * 1000 + si as u64);
                let mut next = Vec::with_capacity(pop.len());
                for i in 0..pop.len() / 2 {
                    let (a, b) = (&pop[i], &pop[pop.len() - 1 - i]);
                    let (c, d) = crossover(a, b, &config, &mut rng);
                    assert_valid(&c, &set, &limits, 3);
                    assert_valid(&d, &set, &limits, 3);
                    let m1 = subtree_mutation(&c, &set, &config, &mut rng);
                    let m2 = point_mutation(&d, &set, &mut rng);
                    let m3 = constant_mutation(&m1, &set, &config, &mut rng);
                    let m4 = mutate(&m2, &set, &config, &MutationWeights::default(), &mut rng);
                    for m in [&m1, &m2, &m3, &m4] {
                        assert_valid(m, &set, &limits, 3);
                    }
                    next.push(m3);
                    next.push(m4);
                }
                pop = next;
            }
        }
    }
}

#[test]
fn crossover_works_within_the_same_tree_position() {
    let set = common::robot_set();
    let config = OperatorConfig::default();
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let pop = ramped_half_and_half(&set, &mut rng, 20, 3, 2, 4, &config.limits);
    for s in 0..300 {
        let mut rng = ChaCha8Rng::seed_from_u64(s);
        let (a, b) = (&pop[s as usize % 20], &pop[(s as usize + 7) % 20]);
        let (c, d) = crossover(a, b, &config, &mut rng);
        // Exactly one tree position may differ from each parent, the same one.
        let ca: Vec<usize> = (0..3).filter(|&t| c.trees[t] != a.trees[t]).collect();
        let db: Vec<usize> = (0..3).filter(|&t| d.trees[t] != b.trees[t]).collect();
        assert!(ca.len() <= 1 && db.len() <= 1);
        if let (Some(x), Some(y)) = (ca.first(), db.first()) {
            assert_eq!(x, y);
        }
    }
}

#[test]
fn crossover_prefers_internal_points() {
    // With a 0.9 internal probability, a child of two large trees mostly
    // differs from its parent by more than a single leaf swap.
    let set = common::robot_set();
    let config = OperatorConfig::default();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let a = Genome::new(vec![random_tree(&set, &mut rng, 0, 5, Method::Full)]);
    let b = Genome::new(vec![random_tree(&set, &mut rng, 0, 5, Method::Full)]);
    let mut big = 0;
    for s in 0..500 {
        let mut rng = ChaCha8Rng::seed_from_u64(s);
        let (c, _) = crossover(&a, &b, &config, &mut rng);
        let differs = c.trees[0]
            .nodes()
            .iter()
            .zip(a.trees[0].nodes())
            .filter(|(x, y)| x != y)
            .count();
        if differs > 1 || c.size() != a.size() {
            big += 1;
        }
    }
    assert!(
        big > 350,
        "{big} of 500 crossovers swapped more than a leaf"
    );
}

#[test]
fn oversize_children_fall_back_to_the_parent() {
    let set = common::robot_set();
    let config = OperatorConfig {
        limits: Limits {
            max_depth: 3,
            max_nodes: 15,
        },
        retries: 0,
        internal_node_prob: 1.0,
        ..OperatorConfig::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let a = Genome::new(vec![random_tree(&set, &mut rng, 0, 3, Method::Full)]);
    let b = Genome::new(vec![random_tree(&set, &mut rng, 0, 5, Method::Full)]);
    let mut copies = 0;
    for s in 0..200 {
        let mut rng = ChaCha8Rng::seed_from_u64(s);
        let (c, d) = crossover(&a, &b, &config, &mut rng);
        assert!(c.trees[0].within(&config.limits));
        // b itself breaks these limits: its child is either pruned into them
        // by the swap or, failing that, an unchanged copy of b.
        assert!(d == b || d.trees[0].within(&config.limits));
        if c == a {
            copies += 1;
        }
    }
    assert!(copies > 0 && copies < 200, "{copies} fallbacks of 200");
}

#[test]
fn constant_mutation_stays_in_range() {
    let set = common::robot_set();
    let config = OperatorConfig::default();
    let t = common::sexpr(&set, "(add float:0.99 (mul int:100 int:0))");
    let mut g = Genome::new(vec![t]);
    for s in 0..500 {
        let mut rng = ChaCha8Rng::seed_from_u64(s);
        g = constant_mutation(&g, &set, &config, &mut rng);
        for n in g.trees[0].nodes() {
            if let Node::Const { erc, value } = *n {
                assert!(set.ercs()[erc as usize].contains(value), "{value}");
            }
        }
    }
}

#[test]
fn tournament_picks_the_fitter() {
    let fit = [0.0, 5.0, 1.0, 3.0];
    let mut wins = [0usize; 4];
    for s in 0..2000 {
        let mut rng = ChaCha8Rng::seed_from_u64(s);
        wins[tournament(&fit, 2, &mut rng)] += 1;
    }
    // P(win) for binary tournament with replacement: (2r-1)/n^2 by rank r.
    assert!(wins[1] > wins[3] && wins[3] > wins[2] && wins[2] > wins[0]);
}

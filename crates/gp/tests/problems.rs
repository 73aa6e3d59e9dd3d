//! The benchmark problems: definitions checked against known programs, and
//! test-sized runs.

mod common;

use snakeswarm_gp::problems::ant::{PELLETS, TRAIL, trail_grid};
use snakeswarm_gp::problems::{
    BenchmarkProblem, EvenParity4, Multiplexer6, Problem, Quartic, SantaFeAnt, run_benchmark,
};
use snakeswarm_gp::{Fitness, Genome, Limits, read_genome};

#[test]
fn santa_fe_trail_has_89_pellets_on_32_by_32() {
    assert_eq!(TRAIL.len(), 32);
    assert!(TRAIL.iter().all(|r| r.len() == 32));
    let grid = trail_grid();
    assert_eq!(grid.iter().flatten().filter(|&&f| f).count(), 89);
    assert_eq!(PELLETS, 89);
    assert!(TRAIL[0].starts_with('S') && !grid[0][0]);
    // Known landmarks of the trail: the first run east, the first gap.
    assert!(grid[0][1] && grid[0][2] && grid[0][3] && !grid[0][4]);
    assert!(grid[5][6] && !grid[5][7] && grid[5][8]);
}

fn tree_of(problem: &dyn BenchmarkProblem, s: &str) -> Genome {
    Genome::new(vec![common::sexpr(problem.primitives(), s)])
}

#[test]
fn ant_semantics() {
    let ant = SantaFeAnt::new();
    // Only moving east eats the three pellets of row 0 and then circles.
    assert_eq!(ant.evaluate(&tree_of(&ant, "move"), 0).fitness, 3.0);
    // Turning on the spot eats nothing and ends (no infinite loop).
    assert_eq!(ant.evaluate(&tree_of(&ant, "left"), 0).fitness, 0.0);
    // A program that never acts must terminate too.
    assert_eq!(
        ant.evaluate(&tree_of(&ant, "(ifFoodAhead move move)"), 0)
            .fitness,
        3.0
    );
    // A classic trail follower gets a substantial part of the trail.
    let follower = tree_of(
        &ant,
        "(ifFoodAhead move (prog3 left (prog2 (ifFoodAhead move right) (prog2 right (prog2 left right))) (prog2 (ifFoodAhead move left) move)))",
    );
    let eaten = ant.evaluate(&follower, 0).fitness;
    assert!(eaten > 30.0, "follower ate {eaten}");
    assert!(eaten <= 89.0);
    let needed = (400..2000)
        .find(|&n| SantaFeAnt::with_steps(n).evaluate(&follower, 0).fitness == 89.0)
        .unwrap();
    // Koza's published trail follower is known to need more than the 400
    // steps to clear the trail (a little over 500 by common accounts).
    assert!((401..600).contains(&needed), "all 89 after {needed} steps");
    assert_eq!(eaten, 80.0);
}

#[test]
fn multiplexer_known_solution_scores_64() {
    let m = Multiplexer6::new();
    let sol = tree_of(&m, "(if a1 (if a0 d3 d2) (if a0 d1 d0))");
    assert_eq!(m.evaluate(&sol, 0).fitness, 64.0);
    assert!(m.is_success(&m.evaluate(&sol, 0)));
    // A constant answer is right exactly half the time.
    assert_eq!(
        m.evaluate(&tree_of(&m, "(and d0 (not d0))"), 0).fitness,
        32.0
    );
    assert_eq!(m.evaluate(&tree_of(&m, "d0"), 0).fitness, 40.0);
}

#[test]
fn parity_known_solution_scores_16_and_reads_from_xml() {
    let p = EvenParity4::new();
    // xnor(x, y) = or(and(x, y), nor(x, y)); even parity = xnor(xnor(d0,d1), xnor(d2,d3)).
    let xnor = |a: &str, b: &str| format!("(or (and {a} {b}) (nor {a} {b}))");
    let s = xnor(&xnor("d0", "d1"), &xnor("d2", "d3"));
    let g = tree_of(&p, &s);
    assert_eq!(p.evaluate(&g, 0).fitness, 16.0);
    // The same through the XML format.
    let xml = snakeswarm_gp::write_genome(&g, p.primitives(), &["main".into()]);
    let back = read_genome(&xml, p.primitives(), &["main".into()], &Limits::default()).unwrap();
    assert_eq!(p.evaluate(&back, 0).fitness, 16.0);
    assert_eq!(p.evaluate(&tree_of(&p, "d0"), 0).fitness, 8.0);
}

#[test]
fn quartic_exact_solution_hits_all_points() {
    let q = Quartic::new();
    // x(1 + x(1 + x(1 + x))), with 1 = x/x (protected: 0/0 is 1).
    let one = "(div x x)";
    let s = format!("(mul x (add {one} (mul x (add {one} (mul x (add {one} x))))))");
    let e = q.evaluate(&tree_of(&q, &s), 0);
    assert_eq!(e.extra("hits"), Some(20.0));
    assert!(e.fitness > -1e-9);
    assert!(q.is_success(&e));
    assert!(!q.is_success(&q.evaluate(&tree_of(&q, "x"), 0)));
}

#[test]
fn problem_names_parse_and_display() {
    for p in Problem::ALL {
        assert_eq!(p.to_string().parse::<Problem>().unwrap(), p);
    }
    assert!("tsp".parse::<Problem>().is_err());
    assert_eq!("mux6".parse::<Problem>().unwrap(), Problem::Mux6);
}

#[test]
fn benchmark_report_has_the_agreed_keys_and_is_thread_independent() {
    let a = run_benchmark(Problem::Mux6, 3, 1, 60, 6, 1).unwrap();
    let b = run_benchmark(Problem::Mux6, 3, 1, 60, 6, 2).unwrap();
    assert_eq!(a.runs, 3);
    assert_eq!(a.successes, b.successes);
    assert_eq!(a.median_best, b.median_best);
    let bests = |r: &snakeswarm_gp::problems::BenchmarkReport| {
        r.per_run.iter().map(|x| x.best).collect::<Vec<_>>()
    };
    assert_eq!(bests(&a), bests(&b));
    let v = serde_json::to_value(&a).unwrap();
    for k in ["problem", "runs", "successes", "median_best", "mean_wall_s"] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert_eq!(v["problem"], "mux6");
}

#[test]
fn every_problem_runs_test_sized() {
    for p in Problem::ALL {
        let r = run_benchmark(p, 2, 7, 50, 5, 0).unwrap();
        assert_eq!(r.runs, 2);
        assert!(r.median_best.is_finite());
        assert!(!r.to_string().is_empty());
    }
}

//! The generational loop: determinism, checkpoint and resume, elitism,
//! termination, repeats and the cache.

mod common;

use std::fs;
use std::path::{Path, PathBuf};

use snakeswarm_gp::problems::{BenchmarkProblem, Quartic};
use snakeswarm_gp::{
    Config, Control, Evaluation, Evaluator, Genome, LogRow, Outcome, ParallelEvaluator, Run,
    SerialEvaluator, StopReason,
};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("snakeswarm-gp-test-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    d
}

fn small(seed: u64) -> Config {
    Config {
        population: 40,
        elites: 2,
        generations: 8,
        seed,
        ..Config::default()
    }
}

fn quartic_set() -> snakeswarm_gp::PrimitiveSet {
    Quartic::new().primitives().clone()
}

fn run_all<E: Evaluator>(config: Config, dir: Option<&Path>, e: &E) -> Run {
    let mut run = Run::new(config, quartic_set(), dir).unwrap();
    let out = run
        .run_to_end(e, &|_| {}, &mut |_| Control::Continue)
        .unwrap();
    assert!(matches!(out, Outcome::Finished(_)));
    run
}

fn strip(rows: &[LogRow]) -> Vec<LogRow> {
    rows.iter().map(LogRow::without_wall_time).collect()
}

/// The CSV with its wall-clock column blanked.
fn csv_without_wall(path: &Path) -> String {
    let text = fs::read_to_string(path).unwrap();
    let col = text
        .lines()
        .next()
        .unwrap()
        .split(',')
        .position(|c| c == "wall_seconds")
        .unwrap();
    text.lines()
        .map(|l| {
            let mut f: Vec<&str> = l.split(',').collect();
            if f.len() > col && !l.starts_with("generation") {
                f[col] = "_";
            }
            f.join(",")
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The checkpoint as JSON with every wall-clock field removed.
fn checkpoint_without_wall(dir: &Path) -> serde_json::Value {
    fn scrub(v: &mut serde_json::Value) {
        match v {
            serde_json::Value::Object(m) => {
                m.remove("wall_seconds");
                m.values_mut().for_each(scrub);
            }
            serde_json::Value::Array(a) => a.iter_mut().for_each(scrub),
            _ => {}
        }
    }
    let mut v: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("checkpoint.json")).unwrap()).unwrap();
    scrub(&mut v);
    v
}

#[test]
fn same_seed_same_logbook_with_one_and_two_threads() {
    // Noisy fitness, repeats and no cache exercise every use of the seeds.
    let config = Config {
        repeats: 2,
        cache: false,
        ..small(3)
    };
    let serial = run_all(
        config.clone(),
        None,
        &SerialEvaluator::new(common::noisy_quartic),
    );
    let one = run_all(
        config.clone(),
        None,
        &ParallelEvaluator::new(common::noisy_quartic, 1).unwrap(),
    );
    let two = run_all(
        config.clone(),
        None,
        &ParallelEvaluator::new(common::noisy_quartic, 2).unwrap(),
    );
    assert_eq!(strip(serial.logbook()), strip(one.logbook()));
    assert_eq!(strip(one.logbook()), strip(two.logbook()));
    assert_eq!(one.population(), two.population());
    assert_eq!(one.evaluations(), two.evaluations());
    // And a different seed gives a different run.
    let other = run_all(small(4), None, &SerialEvaluator::new(common::noisy_quartic));
    assert_ne!(strip(other.logbook()), strip(one.logbook()));
}

#[test]
fn killed_and_resumed_run_equals_uninterrupted_run() {
    let config = Config {
        generations: 10,
        ..small(5)
    };
    let da = tmp("uninterrupted");
    let db = tmp("killed");
    let a = run_all(
        config.clone(),
        Some(&da),
        &SerialEvaluator::new(common::quartic_fitness),
    );

    for k in [1usize, 4] {
        let _ = fs::remove_dir_all(&db);
        {
            let mut b = Run::new(config.clone(), quartic_set(), Some(&db)).unwrap();
            let e = SerialEvaluator::new(common::quartic_fitness);
            for _ in 0..k {
                b.step_generation(&e, &|_| {}).unwrap();
            }
            // Dropped without ceremony: the process "dies" here.
        }
        // Leave what a crash mid-generation would: a log row written after
        // the last checkpoint and a half-written temporary checkpoint.
        let mut log = fs::read_to_string(db.join("logbook.csv")).unwrap();
        log.push_str("99,1.0,2.0,3");
        fs::write(db.join("logbook.csv"), log).unwrap();
        fs::write(db.join("checkpoint.json.tmp"), "{\"format\":1,\"conf").unwrap();

        let mut b = Run::resume(&db).unwrap();
        assert_eq!(b.generation(), k);
        // Resume on another thread count too: it must not matter.
        let e = ParallelEvaluator::new(common::quartic_fitness, 2).unwrap();
        b.run_to_end(&e, &|_| {}, &mut |_| Control::Continue)
            .unwrap();

        assert_eq!(strip(a.logbook()), strip(b.logbook()));
        assert_eq!(a.population(), b.population());
        assert_eq!(a.evaluations(), b.evaluations());
        assert_eq!(a.hall_of_fame(), b.hall_of_fame());
        assert_eq!(
            csv_without_wall(&da.join("logbook.csv")),
            csv_without_wall(&db.join("logbook.csv"))
        );
        assert_eq!(checkpoint_without_wall(&da), checkpoint_without_wall(&db));
        for g in 0..10 {
            let f = format!("best/gen-{g:05}.xml");
            assert_eq!(
                fs::read(da.join(&f)).unwrap(),
                fs::read(db.join(&f)).unwrap(),
                "{f}"
            );
        }
        assert_eq!(
            fs::read(da.join("best.xml")).unwrap(),
            fs::read(db.join("best.xml")).unwrap()
        );
    }
    let _ = fs::remove_dir_all(&da);
    let _ = fs::remove_dir_all(&db);
}

#[test]
fn interrupted_by_callback_then_resumed() {
    let config = small(6);
    let dir = tmp("callback");
    let mut run = Run::new(config.clone(), quartic_set(), Some(&dir)).unwrap();
    let e = SerialEvaluator::new(common::quartic_fitness);
    let out = run
        .run_to_end(&e, &|_| {}, &mut |row| {
            if row.generation == 2 {
                Control::Stop
            } else {
                Control::Continue
            }
        })
        .unwrap();
    assert_eq!(out, Outcome::Interrupted);
    assert_eq!(run.generation(), 3);
    drop(run);
    // A directory holding a run refuses a fresh start.
    assert!(Run::new(config.clone(), quartic_set(), Some(&dir)).is_err());
    let mut resumed = Run::resume(&dir).unwrap();
    resumed
        .run_to_end(&e, &|_| {}, &mut |_| Control::Continue)
        .unwrap();
    let straight = run_all(config, None, &e);
    assert_eq!(strip(straight.logbook()), strip(resumed.logbook()));
    // Finished runs refuse more steps.
    assert!(resumed.step_generation(&e, &|_| {}).is_err());
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn best_fitness_never_decreases() {
    for seed in 0..6 {
        for cache in [true, false] {
            let run = run_all(
                Config {
                    generations: 12,
                    cache,
                    ..small(seed)
                },
                None,
                &SerialEvaluator::new(common::quartic_fitness),
            );
            let bests: Vec<f64> = run.logbook().iter().map(|r| r.best).collect();
            assert!(
                bests.windows(2).all(|w| w[1] >= w[0]),
                "seed {seed}: {bests:?}"
            );
            // The hall of fame holds the best ever.
            let best_ever = bests.iter().cloned().fold(f64::MIN, f64::max);
            assert_eq!(run.best().unwrap().evaluation.fitness, best_ever);
            let hof: Vec<f64> = run
                .hall_of_fame()
                .entries()
                .iter()
                .map(|e| e.evaluation.fitness)
                .collect();
            assert!(hof.windows(2).all(|w| w[0] >= w[1]));
        }
    }
}

#[test]
fn quartic_is_solved_in_a_handful_of_seeded_runs() {
    let mut solved = 0;
    for seed in 0..5 {
        let mut run = Run::new(
            Config {
                population: 200,
                generations: 30,
                seed,
                ..Config::default()
            },
            quartic_set(),
            None,
        )
        .unwrap();
        let e = SerialEvaluator::new(common::quartic_fitness);
        while !run.is_finished() {
            run.step_generation(&e, &|_| {}).unwrap();
            if run.evaluations().iter().any(common::quartic_success) {
                solved += 1;
                break;
            }
        }
    }
    assert!(solved >= 1, "no run of 5 solved the quartic");
}

#[test]
fn termination_by_target_budget_and_wall_time() {
    let e = SerialEvaluator::new(common::quartic_fitness);
    let run = run_all(
        Config {
            target_fitness: Some(-1e9),
            ..small(1)
        },
        None,
        &e,
    );
    assert_eq!(run.stop_reason(), Some(StopReason::TargetFitness));
    assert_eq!(run.generation(), 1);

    let run = run_all(
        Config {
            max_evaluations: Some(100),
            cache: false,
            ..small(1)
        },
        None,
        &e,
    );
    assert_eq!(run.stop_reason(), Some(StopReason::EvaluationBudget));
    assert_eq!(run.total_evaluations(), 120);

    let run = run_all(
        Config {
            max_wall_seconds: Some(0.0),
            ..small(1)
        },
        None,
        &e,
    );
    assert_eq!(run.stop_reason(), Some(StopReason::WallTime));

    let run = run_all(small(1), None, &e);
    assert_eq!(run.stop_reason(), Some(StopReason::Generations));
    assert_eq!(run.logbook().len(), 8);
    assert_eq!(run.best_per_generation().len(), 8);
}

#[test]
fn extending_a_finished_run() {
    let e = SerialEvaluator::new(common::quartic_fitness);
    let mut run = run_all(small(2), None, &e);
    run.set_generations(10).unwrap();
    assert!(!run.is_finished());
    run.run_to_end(&e, &|_| {}, &mut |_| Control::Continue)
        .unwrap();
    let straight = run_all(
        Config {
            generations: 10,
            ..small(2)
        },
        None,
        &e,
    );
    assert_eq!(strip(run.logbook()), strip(straight.logbook()));
}

#[test]
fn repeats_average_over_distinct_seeds() {
    let seen = std::sync::Mutex::new(Vec::new());
    let fitness = |_: &Genome, seed: u64| {
        seen.lock().unwrap().push(seed);
        Evaluation::new((seed % 1000) as f64)
    };
    let mut run = Run::new(
        Config {
            population: 10,
            elites: 1,
            repeats: 3,
            cache: false,
            generations: 2,
            ..Config::default()
        },
        quartic_set(),
        None,
    )
    .unwrap();
    let e = SerialEvaluator::new(fitness);
    run.step_generation(&e, &|_| {}).unwrap();
    let seeds = seen.lock().unwrap().clone();
    assert_eq!(seeds.len(), 30);
    let distinct: std::collections::HashSet<_> = seeds.iter().collect();
    assert_eq!(distinct.len(), 30);
    for (i, ev) in run.evaluations().iter().enumerate() {
        let s = &seeds[3 * i..3 * i + 3];
        let mean = s.iter().map(|x| (x % 1000) as f64).sum::<f64>() / 3.0;
        assert_eq!(ev.fitness, mean);
        assert_eq!(s[1], snakeswarm_gp::seed::eval_seed(0, 0, i as u64, 1));
    }
}

#[test]
fn cache_skips_elites_and_copies_but_not_results() {
    let e = SerialEvaluator::new(common::quartic_fitness);
    let with = run_all(small(8), None, &e);
    let without = run_all(
        Config {
            cache: false,
            ..small(8)
        },
        None,
        &e,
    );
    let a: Vec<_> = with
        .logbook()
        .iter()
        .map(|r| (r.best, r.mean, r.median, r.distinct))
        .collect();
    let b: Vec<_> = without
        .logbook()
        .iter()
        .map(|r| (r.best, r.mean, r.median, r.distinct))
        .collect();
    assert_eq!(a, b);
    assert!(with.total_evaluations() < without.total_evaluations());
    assert_eq!(without.total_evaluations(), 40 * 8);
    // Elites at least are never re-evaluated.
    assert!(with.logbook()[1..].iter().all(|r| r.evaluations <= 38));
}

#[test]
fn every_evaluation_names_the_seeds_that_reproduce_it_even_when_carried_over() {
    // Seed-dependent fitness: a carried-over evaluation replays only under its own seeds.
    let fitness = |g: &Genome, seed: u64| Evaluation::new((g.size() as u64 + seed % 97) as f64);
    let e = SerialEvaluator::new(fitness);
    for (cache, repeats) in [(true, 1), (true, 2), (false, 2)] {
        let mut run = Run::new(
            Config {
                population: 12,
                elites: 2,
                generations: 4,
                repeats,
                cache,
                ..Config::default()
            },
            quartic_set(),
            None,
        )
        .unwrap();
        let mut carried = 0;
        while !run.is_finished() {
            run.step_generation(&e, &|_| {}).unwrap();
            let g = run.logbook().len() as u64 - 1;
            for (i, (genome, ev)) in run.population().iter().zip(run.evaluations()).enumerate() {
                assert_eq!(ev.seeds.len(), repeats);
                let replay: f64 = ev
                    .seeds
                    .iter()
                    .map(|&s| fitness(genome, s).fitness)
                    .sum::<f64>()
                    / repeats as f64;
                assert_eq!(
                    replay, ev.fitness,
                    "cache {cache}, generation {g}, individual {i}"
                );
                let fresh = snakeswarm_gp::seed::eval_seed(0, g, i as u64, 0);
                carried += usize::from(ev.seeds[0] != fresh);
            }
        }
        assert_eq!(
            carried > 0,
            cache,
            "only the cache carries evaluations over"
        );
    }
}

#[test]
fn progress_reports_every_evaluation() {
    let calls = std::sync::Mutex::new(Vec::new());
    let mut run = Run::new(
        Config {
            cache: false,
            ..small(1)
        },
        quartic_set(),
        None,
    )
    .unwrap();
    let e = ParallelEvaluator::new(common::quartic_fitness, 2).unwrap();
    run.step_generation(&e, &|p| calls.lock().unwrap().push(p))
        .unwrap();
    let calls = calls.into_inner().unwrap();
    assert_eq!(calls.len(), 41);
    assert!(calls.iter().all(|p| p.total == 40 && p.generation == 0));
    let mut done: Vec<usize> = calls.iter().map(|p| p.done).collect();
    done.sort();
    assert_eq!(done, (0..=40).collect::<Vec<_>>());
}

#[test]
fn records_are_written() {
    let dir = tmp("records");
    let run = run_all(
        small(9),
        Some(&dir),
        &SerialEvaluator::new(common::quartic_fitness),
    );
    let csv = fs::read_to_string(dir.join("logbook.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 9);
    assert!(lines[0].starts_with("generation,best,mean,median,worst,std,mean_size,max_size,mean_depth,max_depth,distinct,evaluations,total_evaluations,wall_seconds,best.hits"));
    // The best of each generation reads back as the recorded genome.
    for b in run.best_per_generation() {
        let xml =
            fs::read_to_string(dir.join(format!("best/gen-{:05}.xml", b.generation))).unwrap();
        let g = snakeswarm_gp::read_genome(
            &xml,
            run.primitives(),
            &run.config().tree_names,
            &run.config().operators.limits,
        )
        .unwrap();
        assert_eq!(g, b.genome);
    }
    let hof: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("hall_of_fame.json")).unwrap()).unwrap();
    assert_eq!(
        hof[0]["fitness"].as_f64().unwrap(),
        run.best().unwrap().evaluation.fitness
    );
    assert!(!dir.join("checkpoint.json.tmp").exists());
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn corrupt_checkpoints_are_errors_not_panics() {
    let dir = tmp("corrupt");
    fs::create_dir_all(&dir).unwrap();
    assert!(Run::resume(&dir).is_err());
    for text in ["", "{}", "{\"format\":2}", "{\"format\":1}", "[1,2,3]"] {
        fs::write(dir.join("checkpoint.json"), text).unwrap();
        let e = Run::resume(&dir).err().unwrap();
        assert!(!e.to_string().is_empty());
    }
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn bad_configs_are_refused() {
    for c in [
        Config {
            population: 0,
            ..Config::default()
        },
        Config {
            elites: 300,
            ..Config::default()
        },
        Config {
            crossover_rate: 1.5,
            ..Config::default()
        },
        Config {
            tree_names: vec![],
            ..Config::default()
        },
        Config {
            tree_names: vec!["a".into(), "a".into()],
            ..Config::default()
        },
        Config {
            init_min_depth: 7,
            ..Config::default()
        },
        Config {
            repeats: 0,
            ..Config::default()
        },
        Config {
            generations: 0,
            ..Config::default()
        },
    ] {
        assert!(Run::new(c, quartic_set(), None).is_err());
    }
}

#[test]
fn partial_configs_fill_in_table_3_defaults() {
    let c: Config = serde_json::from_str(
        r#"{"population": 50, "tree_names": ["increment"], "operators": {"limits": {"max_nodes": 99}}}"#,
    )
    .unwrap();
    assert_eq!(c.population, 50);
    assert_eq!(c.elites, 10);
    assert_eq!(c.operators.limits.max_nodes, 99);
    assert_eq!(c.operators.limits.max_depth, 17);
    assert_eq!(c.operators.internal_node_prob, 0.9);
    assert!(serde_json::from_str::<Config>(r#"{"populaton": 5}"#).is_err());
    let d = Config::default();
    assert_eq!(
        (
            d.population,
            d.elites,
            d.tournament_size,
            d.crossover_rate,
            d.mutation_rate,
            d.generations
        ),
        (200, 10, 2, 0.9, 0.02, 40)
    );
    assert_eq!(
        (
            d.init_min_depth,
            d.init_max_depth,
            d.operators.limits.max_depth
        ),
        (2, 6, 17)
    );
}

#[test]
fn non_finite_fitness_is_sanitised_and_checkpoints_still_resume() {
    let dir = tmp("nan");
    let bad = |g: &Genome, _: u64| {
        if g.size().is_multiple_of(2) {
            Evaluation::new(f64::NAN).with("x", f64::INFINITY)
        } else {
            Evaluation::new(f64::NEG_INFINITY)
        }
    };
    let mut run = Run::new(small(1), quartic_set(), Some(&dir)).unwrap();
    let e = SerialEvaluator::new(bad);
    for _ in 0..3 {
        run.step_generation(&e, &|_| {}).unwrap();
    }
    assert!(run.evaluations().iter().all(|e| e.fitness.is_finite()));
    drop(run);
    let mut run = Run::resume(&dir).unwrap();
    run.run_to_end(&e, &|_| {}, &mut |_| Control::Continue)
        .unwrap();
    assert!(
        run.logbook()
            .iter()
            .all(|r| r.mean.is_finite() && r.std.is_finite())
    );
    let _ = fs::remove_dir_all(&dir);
}

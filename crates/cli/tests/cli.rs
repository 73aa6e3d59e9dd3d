//! The command line as a user meets it: outputs, files, and refusals of bad input.

use std::path::PathBuf;
use std::process::{Command, Output};
use std::sync::Arc;

use snakeswarm_sim::robot::{GenomeRule, Rule};
use snakeswarm_sim::{Scenario, World};

fn snakeswarm(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_snakeswarm"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("snakeswarm-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn run_json_prints_one_summary_object_and_out_writes_files() {
    let dir = temp_dir("run");
    let out = dir.to_str().unwrap();
    let o = snakeswarm(&[
        "run",
        "--seconds",
        "3",
        "--seed",
        "4",
        "--json",
        "--out",
        out,
        "--snapshots",
        "0,2",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8(o.stdout).unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(stdout.trim()).expect("stdout is one JSON object");
    for key in [
        "scenario",
        "seed",
        "simulated_s",
        "robots",
        "checkpoints_visited",
        "checkpoints_total",
        "robots_cleared",
        "first_cleared_s",
        "fitness",
        "max_x",
        "wall_s",
        "realtime_factor",
        "reconfiguration_s",
        "robots_cleared_in_chain",
        "max_dock_yaw_deg",
        "modules_toppled",
    ] {
        assert!(
            summary.get(key).is_some(),
            "summary lacks `{key}`: {stdout}"
        );
    }
    assert_eq!(summary["seed"], 4);
    assert_eq!(summary["robots"], 15);
    assert!(summary["first_cleared_s"].is_null());
    assert_eq!(summary["robots_cleared_in_chain"], 0);
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        written["checkpoints_visited"],
        summary["checkpoints_visited"]
    );
    let timeline = std::fs::read_to_string(dir.join("timeline.csv")).unwrap();
    let mut lines = timeline.lines();
    let header = lines.next().unwrap();
    for column in [
        "time_s",
        "robot",
        "state",
        "impatience",
        "lowestPH",
        "requests",
        "largestModuleSize",
        "moduleImpact",
    ] {
        assert!(
            header.split(',').any(|c| c == column),
            "timeline lacks `{column}`: {header}"
        );
    }
    // A row per robot at t = 0 and at each whole simulated second.
    assert_eq!(lines.count(), 15 * 4);
    let pngs: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".png"))
        .collect();
    assert_eq!(pngs.len(), 2, "{pngs:?}");
    assert!(
        !std::fs::read_dir(&dir).unwrap().any(|e| e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .ends_with(".tmp"))
    );
}

#[test]
fn bad_input_is_refused_with_a_clear_message_and_a_failing_exit() {
    let dir = temp_dir("bad");
    let bad = dir.join("bad.toml");
    let text = snakeswarm(&["scenario", "show"]).stdout;
    let text = String::from_utf8(text)
        .unwrap()
        .replacen("substeps = 2", "substeps = 0", 1);
    let unknown_table = dir.join("unknown_table.toml");
    let with_table = text.replacen("substeps = 0", "substeps = 2", 1).replacen(
        "engine = \"3d\"",
        "engine = \"3d\"\nflat_calibration = \"nope.toml\"",
        1,
    );
    std::fs::write(&unknown_table, with_table).unwrap();
    std::fs::write(&bad, text).unwrap();
    let cases: [(Vec<&str>, &[&str]); 7] = [
        (
            vec!["run", "--scenario", bad.to_str().unwrap()],
            &["bad.toml", "physics.substeps", "at least 1"],
        ),
        (
            vec!["run", "--scenario", "/no/such/file.toml"],
            &["/no/such/file.toml"],
        ),
        (vec!["run", "--seconds=-5"], &["--seconds", "positive"]),
        (vec!["run", "--controller", "telepathy"], &["telepathy"]),
        (vec!["run", "--engine", "warp"], &["warp", "3d, flat"]),
        (
            vec!["run", "--scenario", unknown_table.to_str().unwrap()],
            &["nope.toml", "flat_calibration"],
        ),
        (
            vec!["run", "--snapshots", "5", "--seconds", "10"],
            &["--out"],
        ),
    ];
    for (args, words) in cases {
        let o = snakeswarm(&args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
        for w in words {
            assert!(stderr.contains(w), "{args:?}: `{w}` not in: {stderr}");
        }
    }
}

#[test]
fn a_genome_file_drives_the_hormone_and_a_bad_one_is_refused() {
    let genome = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../genomes/hand_written.xml"
    );
    let o = snakeswarm(&["run", "--controller", genome, "--seconds", "2", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(summary["controller"], "hormone");

    // §5's re-runs: the genome and Algorithm 1 on the same fresh seeds.
    let o = snakeswarm(&[
        "evaluate",
        genome,
        "--seeds",
        "3",
        "--seconds",
        "20",
        "--algorithm1",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for figures in [&report, &report["algorithm1"]] {
        let mut fitnesses: Vec<f64> = figures["fitnesses"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f.as_f64().unwrap())
            .collect();
        assert_eq!(fitnesses.len(), 3, "{report}");
        assert!(
            fitnesses.iter().all(|&f| f > 0.0),
            "explored nothing: {report}"
        );
        fitnesses.sort_by(f64::total_cmp);
        assert_eq!(figures["median_fitness"], fitnesses[1], "{report}");
        // The high walls stand 6.5 m east of the start: no robot gets there in 20 s.
        assert_eq!(figures["seeds_cleared"], 0, "{report}");
    }

    let dir = temp_dir("genome");
    let text = std::fs::read_to_string(genome).unwrap();
    let state4 = text.find("  <tree name=\"state4\">").unwrap();
    let four_trees = format!(
        "{}{}",
        &text[..state4],
        &text[text.rfind("</genome>").unwrap()..]
    )
    .replace("trees=\"5\"", "trees=\"4\"");
    let bad_genomes = [
        ("four_trees.xml", four_trees, "state4"),
        (
            "unknown_terminal.xml",
            text.replacen("\"lowestPH\"", "\"temperature\"", 1),
            "temperature",
        ),
        (
            "wrong_arity.xml",
            text.replacen("<const type=\"int\">100</const>", "", 1),
            "children",
        ),
    ];
    for (name, xml, reason) in bad_genomes {
        let bad = dir.join(name);
        std::fs::write(&bad, xml).unwrap();
        for command in [
            vec!["run", "--controller", bad.to_str().unwrap()],
            vec!["evaluate", bad.to_str().unwrap()],
            vec!["genome", bad.to_str().unwrap()],
        ] {
            let o = snakeswarm(&command);
            let stderr = String::from_utf8_lossy(&o.stderr);
            assert!(!o.status.success(), "{command:?} accepted it");
            assert!(
                stderr.contains(name) && stderr.contains(reason) && !stderr.contains("panicked"),
                "{command:?}: {stderr}"
            );
        }
    }

    // `genome` prints each state's rule as a formula.
    let o = snakeswarm(&["genome", genome]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let printed = String::from_utf8_lossy(&o.stdout);
    assert!(printed.contains("moduleImpact * 5"), "{printed}");
}

/// The logbook's rows without the wall-clock column, the only one that may differ.
fn logbook_rows(dir: &std::path::Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(dir.join("logbook.csv")).unwrap();
    let mut rows = text
        .lines()
        .map(|l| l.split(',').map(String::from).collect::<Vec<_>>());
    let header = rows.next().unwrap();
    let wall = header.iter().position(|c| c == "wall_seconds").unwrap();
    rows.map(|mut r| {
        r.remove(wall);
        r
    })
    .collect()
}

#[test]
fn test_sized_evolution_is_the_same_on_one_thread_and_on_two_killed_and_resumed() {
    // The test size: 16 individuals, 3 generations, 200 s trials.
    let args = |out: &PathBuf, threads: &'static str| -> Vec<String> {
        [
            "evolve",
            "--out",
            out.to_str().unwrap(),
            "--population",
            "16",
            "--generations",
            "3",
            "--trial-seconds",
            "200",
            "--threads",
            threads,
            "--seed",
            "5",
        ]
        .map(String::from)
        .to_vec()
    };
    let dir = temp_dir("evolve");
    let (whole, killed) = (dir.join("whole"), dir.join("killed"));
    let o = Command::new(env!("CARGO_BIN_EXE_snakeswarm"))
        .args(args(&whole, "1"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let one = logbook_rows(&whole);
    assert_eq!(one.len(), 3);

    // The two-thread run is killed twice: before its first checkpoint (its
    // resume starts over from run.json) and once a generation is checkpointed.
    let kill_when = |command: Vec<String>, file: &str| {
        let mut child = Command::new(env!("CARGO_BIN_EXE_snakeswarm"))
            .args(command)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        while !killed.join(file).exists() {
            assert!(
                child.try_wait().unwrap().is_none(),
                "the run ended before {file} appeared"
            );
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        child.kill().unwrap();
        child.wait().unwrap();
    };
    let resume: Vec<String> = [
        "evolve",
        "--resume",
        killed.to_str().unwrap(),
        "--threads",
        "2",
    ]
    .map(String::from)
    .to_vec();
    kill_when(args(&killed, "2"), "run.json");
    kill_when(resume.clone(), "checkpoint.json");
    assert!(logbook_rows(&killed).len() < 3, "killed mid-run");
    let again = snakeswarm(
        &args(&killed, "2")
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    assert!(
        !again.status.success(),
        "a second evolve into a non-empty folder must refuse"
    );
    assert!(String::from_utf8_lossy(&again.stderr).contains("--resume"));
    let o = snakeswarm(&resume.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        one,
        logbook_rows(&killed),
        "killed and resumed on two threads = uninterrupted on one"
    );
    assert!(whole.join("best.xml").is_file() && whole.join("run.json").is_file());
    let best: Vec<f64> = one.iter().map(|r| r[1].parse().unwrap()).collect();
    assert!(
        best.windows(2).all(|w| w[1] >= w[0]),
        "elitism keeps the best: {best:?}"
    );
    let dir = whole;

    // A saved genome replays to exactly the fitness the logbook recorded for it.
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    let last = run["results"]["best_per_generation"]
        .as_array()
        .unwrap()
        .last()
        .unwrap()
        .clone();
    let rule = GenomeRule::from_file(&dir.join(last["genome"].as_str().unwrap())).unwrap();
    let scenario = Arc::new(Scenario::from_file(&dir.join("scenario.toml")).unwrap());
    let seed = last["seeds"][0].as_u64().unwrap();
    let mut world = World::with_rule(scenario, seed, Rule::Custom(Arc::new(rule)));
    world.run_until(200.0, |_| {});
    let recorded = last["fitness"].as_f64().unwrap();
    assert_eq!(world.outcome().fitness, recorded);
    assert_eq!(
        recorded, best[2],
        "the logbook's best of the last generation"
    );

    // Figure 6 from the logbook.
    let o = snakeswarm(&["plot", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let png = std::fs::read(dir.join("convergence.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG"));
    let svg = std::fs::read_to_string(dir.join("convergence.svg")).unwrap();
    assert!(svg.contains("<polyline"));
}

#[test]
fn an_evolution_experiment_reports_its_runs_and_picks_up_where_it_stopped() {
    let dir = temp_dir("experiment");
    let experiment_on = |threads: &str, runs: &str, more: &[&str]| {
        let mut args = vec![
            "experiment",
            "evolve",
            "--out",
            dir.to_str().unwrap(),
            "--runs",
            runs,
            "--population",
            "4",
            "--generations",
            "2",
            "--elite",
            "1",
            "--trial-seconds",
            "20",
            "--rerun-seeds",
            "2",
            "--threads",
            threads,
            "--json",
        ];
        args.extend_from_slice(more);
        let o = snakeswarm(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let experiment = |threads: &str, runs: &str| experiment_on(threads, runs, &[]);
    // One run first, as if the experiment had been stopped after it; the second
    // call finishes the other run and must report what one call would have.
    experiment("1", "1");
    let report = experiment("2", "2");
    assert_eq!(report["runs"], 2);
    let evolved = report["evolved"].as_array().unwrap();
    assert_ne!(
        evolved[0]["seed"], evolved[1]["seed"],
        "the runs are independent"
    );
    for r in evolved {
        let fitness = r["best_fitness"].as_f64().unwrap();
        assert!(fitness > 0.0, "explored nothing: {r}");
        // The hall of fame's pick is one of its (at most 10) genomes, judged on
        // the same 2 fresh seeds as the best.
        assert!(r["pick_rank"].as_u64().unwrap() < 10, "{r}");
        assert!(
            r["pick_selection_seeds_cleared"].as_u64().unwrap() <= 2,
            "{r}"
        );
        assert!(r["pick_rerun_seeds_cleared"].as_u64().unwrap() <= 2, "{r}");
        // Each genome's re-runs report how many Snakebots it builds and whether
        // any robot got through the high walls inside one (none can in 20 s).
        for who in ["rerun", "pick_rerun"] {
            assert_eq!(r[format!("{who}_robots_cleared_in_chain")], 0, "{r}");
            for figure in ["snakebots_formed", "snakebots_at_once"] {
                let v = &r[format!("{who}_median_{figure}")];
                assert!(v.as_f64().is_some_and(|v| v >= 0.0), "{figure}: {r}");
            }
        }
    }
    assert_eq!(report["algorithm1"]["robots_cleared_in_chain"], 0);
    assert!(report["picks_robust"].as_u64().unwrap() <= 2);
    // Every judging trial is kept as it ends, and a later call takes it from there
    // rather than run it again: Algorithm 1's kept trials, doctored, show through.
    let mut doctored = 0;
    for entry in std::fs::read_dir(dir.join("judged")).unwrap() {
        let path = entry.unwrap().path();
        if path
            .file_name()
            .unwrap()
            .to_string_lossy()
            .starts_with("algorithm1-")
        {
            let mut kept: serde_json::Value =
                serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
            kept["result"]["fitness"] = 12345.0.into();
            std::fs::write(&path, serde_json::to_vec(&kept).unwrap()).unwrap();
            doctored += 1;
        }
    }
    assert_eq!(doctored, 2, "one kept trial of Algorithm 1 per fresh seed");
    assert_eq!(
        experiment("2", "2")["algorithm1"]["median_fitness"],
        12345.0
    );
    // The finished runs confirmed on the other engine: the same evolutions, each
    // reported with its own seed even when the folders are swapped, as when a run
    // evolved elsewhere is put in an experiment to be judged.
    let (run0, run1, swap) = (dir.join("run-00"), dir.join("run-01"), dir.join("swap"));
    std::fs::rename(&run0, &swap).unwrap();
    std::fs::rename(&run1, &run0).unwrap();
    std::fs::rename(&swap, &run1).unwrap();
    let confirmed = experiment_on("2", "2", &["--rerun-engine", "flat"]);
    assert_eq!(
        (
            report["rerun_engine"].as_str(),
            confirmed["rerun_engine"].as_str()
        ),
        (Some("3d"), Some("flat"))
    );
    for (a, b) in evolved
        .iter()
        .rev()
        .zip(confirmed["evolved"].as_array().unwrap())
    {
        assert_eq!(
            (&a["seed"], &a["best_fitness"]),
            (&b["seed"], &b["best_fitness"])
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(
        report,
        experiment("1", "2"),
        "same report, from scratch, on one thread"
    );
}

#[test]
fn experiment_heads_runs_the_seeds_from_first_seed_and_reports_the_fidelity_figures() {
    let replays = temp_dir("heads-replays");
    let o = snakeswarm(&[
        "experiment",
        "heads",
        "--record-dir",
        replays.to_str().unwrap(),
        "--heads",
        "1",
        "--seeds",
        "2",
        "--first-seed",
        "7",
        "--seconds",
        "4",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(report["first_seed"], 7);
    let row = &report["rows"][0];
    for key in [
        "median_reconfiguration_s",
        "robots_cleared_in_chain",
        "max_dock_yaw_deg",
        "seeds_toppled",
    ] {
        assert!(row.get(key).is_some(), "the row lacks `{key}`: {row}");
    }
    // The row's median fitness is that of seeds 7 and 8, run one by one.
    let fitness = |seed: &str| {
        let o = snakeswarm(&["run", "--seconds", "4", "--seed", seed, "--json"]);
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v["fitness"].as_f64().unwrap()
    };
    let expected = (fitness("7") + fitness("8")) / 2.0;
    assert_eq!(row["median_fitness"].as_f64().unwrap(), expected);
    // And each trial's summary is listed, in seed order.
    for (k, seed) in ["7", "8"].iter().enumerate() {
        let trial = &row["trials"][k];
        assert_eq!(trial["seed"].to_string(), *seed);
        assert_eq!(trial["fitness"].as_f64(), Some(fitness(seed)));
    }
    // One replay per trial, each holding its trial's outcome.
    for seed in [7, 8] {
        let path = replays.join(format!("heads-1-seed-{seed}.ssr"));
        let replay = snakeswarm_sim::record::replay::Replay::read(&path).unwrap();
        assert_eq!(replay.header.seed, seed);
        assert_eq!(
            replay.header.outcome["fitness"].as_f64(),
            Some(fitness(&seed.to_string()))
        );
    }
}

#[test]
fn calibrate_flat_writes_a_table_that_a_flat_run_uses() {
    let dir = temp_dir("flat");
    let table = dir.join("table.toml");
    let o = snakeswarm(&[
        "calibrate",
        "flat",
        "--lengths",
        "9",
        "--heights",
        "4",
        "--seeds",
        "1",
        "--seconds",
        "40",
        "--out",
        table.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let written = std::fs::read_to_string(&table).unwrap();
    assert!(
        written.contains("speed") && written.contains("[[climb]]"),
        "{written}"
    );
    // A scenario beside the table that names it and runs on the flat engine.
    let shown = String::from_utf8(snakeswarm(&["scenario", "show"]).stdout).unwrap();
    let scenario = dir.join("flat.toml");
    std::fs::write(
        &scenario,
        shown.replacen(
            "engine = \"3d\"",
            "engine = \"flat\"\nflat_calibration = \"table.toml\"",
            1,
        ),
    )
    .unwrap();
    let o = snakeswarm(&[
        "run",
        "--scenario",
        scenario.to_str().unwrap(),
        "--seconds",
        "60",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(
        summary["checkpoints_visited"].as_u64().unwrap() > 10,
        "{summary}"
    );
}

#[test]
fn the_sanity_sweep_finds_nothing_wrong_in_the_first_200_seconds_of_five_seeds() {
    let o = snakeswarm(&["check", "--seeds", "5", "--seconds", "200", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(report["seeds"], 5);
    assert_eq!(report["trials"].as_array().unwrap().len(), 5);
    for key in [
        "nan_poses",
        "wall_penetrations",
        "escaped",
        "yaw_violations",
        "panics",
    ] {
        assert_eq!(report[key], 0, "{key}: {}", report["trials"]);
    }
    // Docks have formed by 200 s, so the yaw was really measured.
    assert!(report["max_dock_yaw_deg"].as_f64().unwrap() > 0.0);
}

#[test]
fn the_fuzzer_gets_through_the_shipped_examples_without_a_panic() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let findings = temp_dir("fuzz");
    let file = |p: &str| format!("{root}/{p}");
    let o = snakeswarm(&[
        "fuzz",
        "--cases",
        "3000",
        "--findings",
        findings.to_str().unwrap(),
        &file("genomes/hand_written.xml"),
        &file("crates/cli/tests/data/evolve/checkpoint.json"),
        &file("crates/cli/tests/data/evolve/run.json"),
        &file("crates/cli/tests/data/replay.ssr"),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(stdout.lines().last(), Some("fuzz: 3000 cases, 0 panics"));
    // Every reader was reached, and some mutants got past it.
    for reader in [
        "scenario",
        "flat table",
        "genome",
        "checkpoint",
        "run file",
        "replay",
    ] {
        assert!(stdout.contains(&format!("{reader} ")), "{reader}: {stdout}");
    }
    assert!(!stdout.contains("(0 accepted)"), "{stdout}");
}

#[test]
fn a_sweep_over_head_modules_reports_what_experiment_heads_reports() {
    let common = [
        "--seeds",
        "2",
        "--first-seed",
        "7",
        "--seconds",
        "4",
        "--json",
    ];
    let sweep = snakeswarm(
        &[
            &["sweep", "--set", "hormone.head_modules=1,2"][..],
            &common[..],
        ]
        .concat(),
    );
    assert!(
        sweep.status.success(),
        "{}",
        String::from_utf8_lossy(&sweep.stderr)
    );
    let heads = snakeswarm(&[&["experiment", "heads", "--heads", "1,2"][..], &common[..]].concat());
    let sweep: serde_json::Value = serde_json::from_slice(&sweep.stdout).unwrap();
    let heads: serde_json::Value = serde_json::from_slice(&heads.stdout).unwrap();
    for (k, h) in ["1", "2"].iter().enumerate() {
        let mut s = sweep["rows"][k].clone();
        assert_eq!(s["set"]["hormone.head_modules"], *h);
        s.as_object_mut().unwrap().remove("set");
        let mut e = heads["rows"][k].clone();
        e.as_object_mut().unwrap().remove("heads");
        assert_eq!(s, e, "head_modules = {h}");
    }
    let typo = snakeswarm(&["sweep", "--set", "hormone.head_modulez=1", "--seconds", "4"]);
    let err = String::from_utf8_lossy(&typo.stderr);
    assert!(!typo.status.success());
    assert!(
        err.contains("hormone.head_modulez") && err.contains("no such key"),
        "{err}"
    );
}

#[test]
fn many_trial_commands_keep_each_trial_and_take_it_again_only_when_it_matches() {
    let dir = temp_dir("kept");
    let kept = dir.to_str().unwrap();
    let files = || std::fs::read_dir(&dir).unwrap().count();
    // A command on the flat engine keeping its trials in `dir`: its stdout and stderr.
    let keeping = |args: &[&str], seconds: &str| {
        let common = [
            "--engine",
            "flat",
            "--seconds",
            seconds,
            "--out",
            kept,
            "--json",
        ];
        let o = snakeswarm(&[args, &common[..]].concat());
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
        (String::from_utf8(o.stdout).unwrap(), stderr)
    };
    let heads = |seconds: &str| {
        let args = ["experiment", "heads", "--heads", "1,2", "--seeds", "2"];
        serde_json::from_str::<serde_json::Value>(&keeping(&args, seconds).0).unwrap()
    };
    let first = heads("20");
    assert_eq!(files(), 4, "one file a trial");
    assert_eq!(
        heads("20"),
        first,
        "taken again, the trials report the same"
    );
    // What is taken comes from the files: a changed one shows.
    let path = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            name.starts_with("heads-2-seed-1-")
        })
        .unwrap();
    let mut trial: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    trial["result"]["fitness"] = 9999.0.into();
    std::fs::write(&path, trial.to_string()).unwrap();
    assert_eq!(heads("20")["rows"][1]["trials"][0]["fitness"], 9999.0);
    // Another trial length is another trial; a file that does not read is run again.
    let longer = heads("21");
    assert_eq!(files(), 8);
    assert_ne!(
        longer["rows"][0]["trials"][0],
        first["rows"][0]["trials"][0]
    );
    std::fs::write(&path, "{").unwrap();
    assert_eq!(heads("20"), first);
    // The sanity sweep and `sweep` keep theirs beside them.
    let check = ["check", "--seeds", "2"];
    assert_eq!(keeping(&check, "20").0, keeping(&check, "20").0);
    let sweep = ["sweep", "--set", "hormone.head_modules=1,3", "--seeds", "1"];
    let (a, _) = keeping(&sweep, "20");
    let (b, said) = keeping(&sweep, "20");
    assert_eq!(a, b);
    assert!(said.contains("2 of 2 trials taken from"), "{said}");
    assert_eq!(files(), 8 + 2 + 2);
}

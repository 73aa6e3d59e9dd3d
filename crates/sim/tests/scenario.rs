//! Scenario files: the default loads, and every class of bad input is refused with
//! an error that names the file, the key and the reason.

use snakeswarm_sim::{Scenario, ScenarioError};

const FILE: &str = "my-experiment.toml";

/// The corridor's TOML with `from` replaced by `to` (which must occur).
fn edited(from: &str, to: &str) -> String {
    let text = Scenario::corridor().to_toml();
    assert!(text.contains(from), "the corridor has no `{from}`");
    text.replacen(from, to, 1)
}

fn refused(text: &str) -> ScenarioError {
    Scenario::from_toml_str(text, FILE).expect_err("the scenario must be refused")
}

#[test]
fn the_default_loads_validates_and_round_trips() {
    let s = Scenario::corridor();
    s.validate().unwrap();
    assert_eq!(s.start.robots, 15);
    assert_eq!(s.physics.control_step, 0.032);
    let again = Scenario::from_toml_str(&s.to_toml(), "shown").unwrap();
    assert_eq!(
        again, s,
        "`scenario show` output loads back to the same scenario"
    );
    assert_eq!(Scenario::load("corridor").unwrap(), s);
}

#[test]
fn impossible_values_name_their_key_path() {
    let cases = [
        (
            ("length = 24.0", "length = -24.0"),
            "arena.length",
            "positive",
        ),
        (
            ("x = 6.45", "x = 30.0"),
            "arena.walls[2].x",
            "outside the arena",
        ),
        (
            ("robots = 15", "robots = 500"),
            "start.robots",
            "do not fit",
        ),
        (
            ("substeps = 2", "substeps = 0"),
            "physics.substeps",
            "at least 1",
        ),
        (
            ("diameter = 0.07", "diameter = 0.0"),
            "robot.diameter",
            "positive",
        ),
        (
            ("gaps = [[0.0, 0.2]]", "gaps = [[0.5, 0.2]]"),
            "arena.walls[2].gaps[0]",
            "low < high",
        ),
        (
            ("gap_height = 0.1", "gap_height = 0.05"),
            "arena.walls[3].gap_height",
            "between a robot's height",
        ),
        (("loss = 0.0", "loss = 1.5"), "radio.loss", "at most 1"),
        (
            ("contact_turn_scale = 0.9", "contact_turn_scale = 0.0"),
            "physics.contact_turn_scale",
            "positive",
        ),
        (
            ("flat_noise = 0.0", "flat_noise = 1.0"),
            "physics.flat_noise",
            "below 1",
        ),
        (
            ("odometry_scale = 1.0061", "odometry_scale = 0.0"),
            "robot.odometry_scale",
            "between 0.5 and 2",
        ),
        (
            ("evaporation_keep = 0.9995", "evaporation_keep = 1.2"),
            "pheromone.evaporation_keep",
            "at most 1",
        ),
        // Possible, but no trial could be run with them.
        (
            ("control_step = 0.032", "control_step = 1e-9"),
            "physics.control_step",
            "outside 0.1 ms to 0.5 s",
        ),
        (
            ("trial_seconds = 1000.0", "trial_seconds = 1e9"),
            "trial_seconds",
            "at most 100 million",
        ),
        (
            ("cell = 0.07", "cell = 0.0001"),
            "pheromone.cell",
            "50 million",
        ),
    ];
    for ((from, to), path, why) in cases {
        let err = refused(&edited(from, to));
        let msg = err.to_string();
        match &err {
            ScenarioError::Invalid { file, path: p, .. } => {
                assert_eq!(file, FILE);
                assert_eq!(p, path, "{msg}");
            }
            other => panic!("`{to}` gave {other:?}"),
        }
        assert!(
            msg.contains(FILE) && msg.contains(path) && msg.contains(why),
            "{msg}"
        );
    }
}

#[test]
fn malformed_files_are_parse_errors_naming_the_problem() {
    let unknown = refused(&edited("[robot]", "[robot]\nwheels = 3"));
    assert!(matches!(unknown, ScenarioError::Parse { .. }));
    let msg = unknown.to_string();
    assert!(msg.contains(FILE) && msg.contains("wheels"), "{msg}");

    let wrong_type = refused(&edited("robots = 15", "robots = \"fifteen\"")).to_string();
    assert!(
        wrong_type.contains(FILE) && wrong_type.contains("robots"),
        "{wrong_type}"
    );

    let missing = refused(&edited("seed = 1\n", "")).to_string();
    assert!(missing.contains("seed"), "{missing}");

    let syntax = refused("name = \"broken\nseed = 1").to_string();
    assert!(syntax.contains(FILE) && syntax.contains("line"), "{syntax}");

    let unknown_controller = refused(&edited(
        "controller = \"hormone\"",
        "controller = \"telepathy\"",
    ))
    .to_string();
    assert!(
        unknown_controller.contains("telepathy"),
        "{unknown_controller}"
    );
}

#[test]
fn a_missing_file_is_an_io_error_naming_it() {
    let err = Scenario::load("/nonexistent/dir/scenario.toml").unwrap_err();
    assert!(matches!(err, ScenarioError::Io { .. }));
    assert!(err.to_string().contains("/nonexistent/dir/scenario.toml"));
}

#[test]
fn a_scenario_that_extends_another_gives_only_what_it_changes() {
    let dir = std::env::temp_dir().join(format!("snakeswarm-extends-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    };
    // From a built-in: tables merge key by key, the rest is the corridor's.
    let two = write(
        "two.toml",
        "extends = \"corridor\"\nname = \"two heads\"\n[hormone]\nhead_modules = 2\n",
    );
    let s = Scenario::from_file(&two).unwrap();
    let mut expected = Scenario::corridor();
    expected.name = "two heads".into();
    expected.hormone.head_modules = 2;
    assert_eq!(s, expected);

    // From a file beside it, which extends a built-in in turn; a list replaces.
    let one_wall = write(
        "one-wall.toml",
        "extends = \"two.toml\"\n[[arena.walls]]\nkind = \"low\"\nx = 4.0\nthickness = 0.05\nheight = 0.04\n",
    );
    let s = Scenario::from_file(&one_wall).unwrap();
    assert_eq!(s.hormone.head_modules, 2);
    assert_eq!(s.arena.walls.len(), 1);
    assert_eq!(s.arena.walls[0].x, 4.0);

    // Unknown keys stay errors, and so do values the merge makes impossible.
    let typo = write(
        "typo.toml",
        "extends = \"corridor\"\n[hormone]\nhead_modulez = 2\n",
    );
    let msg = Scenario::from_file(&typo).unwrap_err().to_string();
    assert!(
        msg.contains("typo.toml") && msg.contains("head_modulez"),
        "{msg}"
    );
    let bad = write("bad.toml", "extends = \"corridor\"\n[start]\nrobots = 0\n");
    let msg = Scenario::from_file(&bad).unwrap_err().to_string();
    assert!(
        msg.contains("bad.toml") && msg.contains("start.robots"),
        "{msg}"
    );

    // A missing base and a circle are named.
    let missing = write("missing.toml", "extends = \"nowhere.toml\"\n");
    let msg = Scenario::from_file(&missing).unwrap_err().to_string();
    assert!(
        msg.contains("nowhere.toml") && msg.contains("missing.toml"),
        "{msg}"
    );
    let circle = write("circle.toml", "extends = \"circle.toml\"\n");
    let msg = Scenario::from_file(&circle).unwrap_err().to_string();
    assert!(
        msg.contains("`extends`") && msg.contains("extend itself"),
        "{msg}"
    );
}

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
            ("substeps = 1", "substeps = 0"),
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
        (("loss = 0.0", "loss = 1.5"), "radio.loss", "at most 1"),
        (
            ("evaporation_keep = 0.9995", "evaporation_keep = 1.2"),
            "pheromone.evaporation_keep",
            "at most 1",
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

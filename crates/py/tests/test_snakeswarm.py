"""The Python package against the command line and against itself."""

import csv
import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import snakeswarm
from algorithm1 import algorithm1
from conftest import deterministic


def test_run_gives_what_the_command_line_gives(cli):
    for seed, engine in [(3, "3d"), (4, "flat")]:
        printed = subprocess.run(
            [cli, "run", "--seed", str(seed), "--seconds", "60", "--engine", engine, "--json"],
            check=True,
            capture_output=True,
            text=True,
        ).stdout
        from_python = snakeswarm.run("corridor", seed=seed, seconds=60, engine=engine)
        assert deterministic(from_python) == deterministic(json.loads(printed))
        assert from_python.keys() == json.loads(printed).keys()


def test_python_algorithm1_is_the_built_in_one():
    # Flat trials long enough for chains to form, move and break up, so that
    # every branch of the rule has run, and a short 3D one.
    corridor = snakeswarm.Scenario.load("corridor")
    seen = set()
    for heads, engine, seconds, seed in [(2, "flat", 450, 1), (1, "flat", 450, 2), (1, "3d", 80, 1)]:
        scenario = corridor.with_overrides({"hormone.head_modules": heads})
        built_in = snakeswarm.run(scenario, seed, "hormone", seconds, engine)
        python = snakeswarm.run(scenario, seed, algorithm1(head_modules=heads), seconds, engine)
        assert deterministic(python) == deterministic(built_in), (heads, engine, seed)
        seen.update(built_in["transitions"])
    # A Snakebot moved (4->1) and broke up (1->0), so the comparison says something.
    assert {"2->4", "4->1", "1->0", "3->0"} <= seen


def test_evaluate_many_is_the_same_with_1_and_2_threads():
    seeds = [1, 2, 3]
    for controller in ("hormone", algorithm1()):
        one = snakeswarm.evaluate_many("corridor", seeds, controller, 1, 120.0, "flat")
        two = snakeswarm.evaluate_many("corridor", seeds, controller, 2, 120.0, "flat")
        assert list(map(deterministic, one)) == list(map(deterministic, two))
        assert [s["seed"] for s in one] == seeds
    alone = snakeswarm.run("corridor", 3, "hormone", 120.0, "flat")
    assert deterministic(one[2]) == deterministic(alone)


def test_a_bad_override_raises_value_error_naming_the_key():
    corridor = snakeswarm.Scenario.load("corridor")
    for overrides, words in [
        ({"hormone.no_such_key": 1}, ["hormone.no_such_key", "no such key"]),
        ({"physics.control_step": 1e-9}, ["physics.control_step"]),
        ({"hormone.head_modules": "two"}, ["head_modules"]),
    ]:
        with pytest.raises(ValueError) as e:
            corridor.with_overrides(overrides)
        for word in words:
            assert word in str(e.value)
    with pytest.raises(TypeError, match="arena.length"):
        corridor.with_overrides({"arena.length": object()})
    # A good override takes, and the original stays as it was.
    two = corridor.with_overrides({"hormone.head_modules": 2})
    assert "head_modules = 2" in two.to_toml()
    assert "head_modules = 1" in corridor.to_toml()


def test_bad_arguments_raise_python_exceptions():
    with pytest.raises(ValueError, match="nope.toml"):
        snakeswarm.Scenario.load("nope.toml")
    with pytest.raises(ValueError, match="unknown controller"):
        snakeswarm.run("corridor", controller="nope", seconds=1)
    with pytest.raises(ValueError, match="seconds"):
        snakeswarm.run("corridor", seconds=-1)
    with pytest.raises(ValueError, match="engine"):
        snakeswarm.run("corridor", seconds=1, engine="2d")


def test_an_exception_in_the_rule_comes_up_from_run():
    def broken(p, state):
        if p.lowest_ph > 0:
            raise ZeroDivisionError("from the rule")
        return 0.0

    with pytest.raises(ZeroDivisionError, match="from the rule"):
        snakeswarm.run("corridor", seconds=100, controller=broken, engine="flat")
    with pytest.raises(TypeError, match="must return a float"):
        snakeswarm.run("corridor", seconds=100, controller=lambda p, s: "x", engine="flat")
    with pytest.raises(ZeroDivisionError):
        snakeswarm.evaluate_many("corridor", [1, 2], broken, 2, 100.0, "flat")


def test_the_timeline_is_timeline_csv_as_arrays(cli, tmp_path):
    seconds = 20
    subprocess.run(
        [cli, "run", "--seed", "5", "--seconds", str(seconds), "--engine", "flat", "--out", str(tmp_path)],
        check=True,
        capture_output=True,
    )
    with open(tmp_path / "timeline.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    summary, timeline = snakeswarm.run("corridor", 5, seconds=seconds, engine="flat", timeline=True)
    assert list(timeline) == list(rows[0])
    assert all(len(column) == 15 * (seconds + 1) == len(rows) for column in timeline.values())
    assert timeline["time_s"].dtype == np.float64 and timeline["state"].dtype == np.int64
    for name, column in timeline.items():
        if name == "activity":
            assert list(column) == [r[name] for r in rows]
        else:
            # The file rounds to 2 to 4 decimals.
            np.testing.assert_allclose(column, [float(r[name]) for r in rows], atol=0.006)
    assert summary["seed"] == 5


def test_ctrl_c_stops_a_long_trial():
    # The child says when it is about to start the trial, so that the signal
    # reaches it inside run() however slowly it started. It puts back Python's
    # own Ctrl-C handler, which a shell leaves out for a command it starts in
    # the background (SIGINT ignored), as CI scripts run under nohup do.
    child = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import signal, snakeswarm; signal.signal(signal.SIGINT, signal.default_int_handler); "
            "print('running', flush=True); snakeswarm.run('corridor', seconds=100000)",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert child.stdout.readline().strip() == "running"
        time.sleep(1.0)
        child.send_signal(signal.SIGINT)
        _, err = child.communicate(timeout=60)
    finally:
        child.kill()
    assert child.returncode != 0
    assert "KeyboardInterrupt" in err

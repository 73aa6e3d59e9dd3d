"""Shared pieces of the Python package's tests: the command-line binary they
compare against, and the Algorithm 1 of examples/python."""

import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT / "examples" / "python"))


@pytest.fixture(scope="session")
def cli():
    """The `snakeswarm` binary: $SNAKESWARM_BIN, or the workspace's debug build,
    built if it is not there yet."""
    path = os.environ.get("SNAKESWARM_BIN")
    if path:
        return path
    built = ROOT / "target" / "debug" / "snakeswarm"
    if not built.exists():
        subprocess.run(["cargo", "build", "-q", "-p", "snakeswarm"], cwd=ROOT, check=True)
    return str(built)


def deterministic(summary):
    """A summary without its wall-clock fields, which differ from run to run."""
    return {k: v for k, v in summary.items() if k not in ("wall_s", "realtime_factor")}

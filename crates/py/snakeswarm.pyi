"""The snakeswarm simulator: a swarm of small robots that explores, docks into a
Snakebot to climb, and splits up again, each switching behaviour by its
impatience hormone (Kuyucu, Tanev and Shimohara, Robotics 2013)."""

import os
from typing import Any, Callable, Literal, Mapping, Sequence, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str

class Scenario:
    """A scenario: the arena, the robots, the physics, the controller and every
    parameter of a trial. Immutable: `with_overrides` makes a new one."""

    @staticmethod
    def load(name_or_path: Union[str, os.PathLike[str]]) -> Scenario:
        """A built-in scenario by name ("corridor", "gaps", ...) or a TOML file.
        Raises ValueError naming the file, the key and the reason."""
    @staticmethod
    def from_toml(text: str) -> Scenario:
        """A scenario from TOML text, as a scenario file holds it."""
    def to_toml(self) -> str:
        """The whole scenario as TOML, every value resolved."""
    def with_overrides(self, overrides: Mapping[str, Any]) -> Scenario:
        """A new scenario with the values at dotted keys replaced, e.g.
        {"hormone.head_modules": 2, "arena.walls[0].height": 0.03}. Every key must
        exist; the result is validated as a scenario file is. Raises ValueError
        naming the key and the reason, TypeError for a value TOML cannot hold."""
    @property
    def name(self) -> str: ...
    @property
    def seed(self) -> int:
        """The seed a trial uses when none is given."""
    @property
    def trial_seconds(self) -> float:
        """The length of a trial, simulated seconds."""
    @property
    def engine(self) -> Literal["3d", "flat"]: ...

class Perception:
    """What a robot perceives at a hormone update (the paper's Table 2), and its
    impatience, as an increment rule written in Python sees them."""

    @property
    def lowest_ph(self) -> float:
        """lowestPH: the lowest pheromone concentration sensed."""
    @property
    def requests(self) -> float:
        """requests: docking requests heard since the robot last changed state."""
    @property
    def largest_module_size(self) -> float:
        """largestModuleSize: the largest Snakebot the robot knows of (0 if none)."""
    @property
    def module_impact(self) -> float:
        """moduleImpact: largestModuleSize minus the size of the robot's own Snakebot."""
    @property
    def random(self) -> float:
        """A fresh uniform number in [0, 1) from the robot's own random stream."""
    @property
    def impatience(self) -> float:
        """The robot's impatience, already decayed this step."""

Rule = Callable[[Perception, int], float]
"""An increment rule: rule(p, state) -> what to add to the impatience, where
state is 0 to 4 (0 swarming, 1 Snakebot, 2 ready to join, 3 initiating, 4 docked)."""

ScenarioLike = Union[Scenario, str, os.PathLike[str]]
Controller = Union[str, os.PathLike[str], Rule]
"""A controller name ("hormone", "swarm", "assemble"), a genome .xml file whose
evolved rule replaces Algorithm 1, or a Python increment rule."""

Summary = dict[str, Any]
"""The summary `snakeswarm run --json` prints."""

Timeline = dict[str, npt.NDArray[Any]]
"""One numpy array per column of timeline.csv: time_s, robot, state, impatience,
x, y, z, lowestPH, requests, largestModuleSize, moduleImpact, activity."""

@overload
def run(
    scenario: ScenarioLike,
    seed: int | None = None,
    controller: Controller | None = None,
    seconds: float | None = None,
    engine: Literal["3d", "flat"] | None = None,
    timeline: Literal[False] = False,
) -> Summary:
    """Runs one trial (what is left out is the scenario's: its seed, controller,
    length and engine) and returns its summary, the dict `snakeswarm run --json`
    prints; with timeline=True, also the timeline as numpy arrays. Ctrl-C stops it
    within a simulated second."""
@overload
def run(
    scenario: ScenarioLike,
    seed: int | None = None,
    controller: Controller | None = None,
    seconds: float | None = None,
    engine: Literal["3d", "flat"] | None = None,
    *,
    timeline: Literal[True],
) -> tuple[Summary, Timeline]: ...
def evaluate_many(
    scenario: ScenarioLike,
    seeds: Sequence[int],
    controller: Controller | None = None,
    threads: int = 0,
    seconds: float | None = None,
    engine: Literal["3d", "flat"] | None = None,
) -> list[Summary]:
    """Runs a trial on each seed, in parallel on `threads` threads (0: one per
    core) with the GIL released, and returns the summaries in the order of
    `seeds`, each what `snakeswarm run --json` gives for its seed whatever the
    thread count."""

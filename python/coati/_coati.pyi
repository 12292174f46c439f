"""Type stubs of coati's native module.

The keyword options of ``plan``, ``sim`` and ``robust`` are listed with the command line's
defaults so that an editor completes them; ``coati.defaults("plan" | "sim" | "noise")``
gives the same defaults from the Rust definitions (a test checks that they agree).
"""

import os
from typing import Any, Literal, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, os.PathLike[str]]
_Kind = Literal["robot_robot", "robot_static", "robot_dynamic", "robot_wall"]

__version__: str

class InputError(ValueError):
    """Bad input: a file coati cannot read as what it should be, an option value it cannot
    take, or a plan that does not fit its scenario. The message names the file, the entry
    and what to change, as the command line's does."""

class PlanError(RuntimeError):
    """A planner found no plan (no path, a size limit, the time limit); the message says
    which option to change."""

class Scenario:
    """A scenario: the world, the robots, the obstacles (format v1)."""

    @property
    def name(self) -> str:
        """The scenario's name."""
    @property
    def robots(self) -> list[str]:
        """The robots' ids, in scenario order (the order of every per-robot array)."""
    @property
    def d_safe(self) -> float:
        """The clearance every robot must keep beyond touching (``[safety] d_safe``), map units."""
    @property
    def is_grid(self) -> bool:
        """Whether the scenario is on a MovingAI grid map."""
    def to_toml(self) -> str:
        """The scenario as TOML (format v1), its map named relative to the current directory."""
    def write(self, path: _Path) -> None:
        """Writes the scenario to ``path``, a grid scenario's map named relative to the
        file's directory; read back before it is written, whole or not at all."""

class Plan:
    """A plan: one path per robot, optionally timed (``coati-plan/1``)."""

    @property
    def planner(self) -> Optional[str]:
        """The planner that made the plan (``None`` for a plan of another tool)."""
    @property
    def seed(self) -> Optional[int]:
        """The planner's seed, when it has one."""
    @property
    def total_length(self) -> float:
        """The total planned length, map units."""
    def to_json(self) -> str:
        """The plan's bytes: ``coati-plan/1`` JSON, or the solver file's text as read."""
    def write(self, path: _Path) -> None:
        """Writes the plan's bytes to ``path`` (whole or not at all), as ``coati plan -o``."""

class Trace:
    """Every step of a run as NumPy arrays, robots in scenario order, step 0 the initial
    state (the rows of ``coati sim --trace``; a clearance to nothing of a kind is ``inf``)."""

    robots: list[str]
    step: npt.NDArray[np.uint64]
    """(steps,)"""
    positions: npt.NDArray[np.float64]
    """(steps, robots, 2), map units."""
    velocities: npt.NDArray[np.float64]
    """(steps, robots, 2), map units per step."""
    references: npt.NDArray[np.float64]
    """(steps, robots, 2): where each robot's reference trajectory is."""
    arrived: npt.NDArray[np.bool_]
    """(steps, robots)"""
    clearances: dict[_Kind, npt.NDArray[np.float64]]
    """kind -> (steps, robots): surface distance to the nearest thing of that kind."""
    dynamic: npt.NDArray[np.float64]
    """(steps, dynamic obstacles, 2): the dynamic obstacles' centres."""

class Report:
    """The validation report of one run (``coati-report/1``), as ``coati sim --report``
    writes it. Violations are data in it, never exceptions."""

    trace: Optional[Trace]
    """Every step, with ``sim(..., trace=True)``."""
    @property
    def clean(self) -> bool:
        """No contact, every margin kept, every robot arrived."""
    @property
    def trace_digest(self) -> str:
        """The simulator's digest of every step: equal digests, equal runs."""
    @property
    def steps_simulated(self) -> int: ...
    @property
    def makespan(self) -> Optional[int]:
        """The step the last robot arrived at; ``None`` when one never did."""
    def to_json(self) -> str:
        """Byte for byte what ``coati sim --report`` writes for the same inputs (but
        ``timing_ms``, the wall-clock times)."""
    def to_dict(self) -> dict[str, Any]: ...
    def without_timing(self) -> Report:
        """The same report with ``timing_ms`` zeroed (without its trace)."""

class RobustReport:
    """The report of a batch of noisy trials (``coati-robust/1``), as ``coati robust
    --report`` writes it."""

    @property
    def contact_share(self) -> float:
        """The share of trials with a contact of any kind."""
    @property
    def passed(self) -> bool:
        """Whether that share is at most ``max_risk``."""
    def to_json(self) -> str: ...
    def to_dict(self) -> dict[str, Any]: ...

def defaults(what: Literal["plan", "sim", "noise"]) -> dict[str, Any]:
    """The default of every option of the planners, the simulator or the noise."""

def load_scenario(path: _Path) -> Scenario:
    """Reads and checks a scenario file (TOML, format v1) and a grid scenario's map.
    Raises ``InputError`` with the command line's message."""

def import_movingai(
    map: _Path,
    scen: _Path,
    agents: Optional[int] = None,
    radius: float = 0.3,
    cell: float = 1.0,
    max_speed: float = 1.5,
    max_accel: float = 2.0,
    d_safe: float = 0.1,
    name: Optional[str] = None,
) -> Scenario:
    """A grid scenario from a MovingAI ``.map`` and ``.scen``: the first ``agents`` agents
    (all when ``None``), as ``coati import movingai`` makes it."""

def import_lorr(
    problem: _Path,
    agents: Optional[int] = None,
    goals: Union[Literal["first-task"], Tuple[Literal["from-output"], _Path], None] = None,
    radius: float = 0.3,
    cell: float = 1.0,
    max_speed: float = 1.5,
    max_accel: float = 2.0,
    d_safe: float = 0.1,
    name: Optional[str] = None,
) -> Scenario:
    """A grid scenario from a League of Robot Runners problem (its JSON file), as ``coati
    import lorr`` makes it: the first ``agents`` robots, each goal from its first task
    (``None`` or ``"first-task"``) or where its path ends in an output of the problem
    (``("from-output", OUTPUT)``); the scenario keeps the problem's timing and delays."""

def read_plan(
    path: _Path,
    scenario: Scenario,
    format: Optional[Literal["coati", "lacam", "eecbs"]] = None,
    step_time: float = 1.0,
) -> Plan:
    """Reads a plan file of any format ``coati sim`` reads (told apart by its content
    unless ``format`` names it); a solver's plan takes ``step_time`` steps per solver step."""

def plan(
    scenario: Scenario,
    planner: Literal["coa", "astar", "thetastar", "prioritized", "pibt", "lacam"] = "prioritized",
    seed: int = 1,
    *,
    objective: Literal["sound", "paper"] = "sound",
    waypoints: int = 10,
    iterations: int = 1000,
    population: int = 30,
    init: Literal["line", "uniform"] = "line",
    line_noise: float = 0.05,
    randomness: Optional[Literal["per-dimension", "per-coati"]] = None,
    warm_start: int = 0,
    margin: Optional[float] = None,
    max_wait: float = 2000.0,
    retries: int = 10,
    distance_weight: float = 30.0,
    max_expansions: int = 400000,
    grid_resolution: float = 1.0,
    max_cells: int = 16000000,
    max_memory: int = 4096,
    step_time: float = 1.0,
    pibt_steps: Optional[int] = None,
    lacam_iterations: Optional[int] = None,
    lacam_refine: Optional[int] = None,
    physical: bool = False,
    time_limit: float = 3600.0,
) -> Plan:
    """Plans ``scenario`` as ``coati plan`` does. Raises ``PlanError`` when the planner
    finds no plan, ``KeyboardInterrupt`` on Ctrl-C."""

def sim(
    scenario: Scenario,
    plan: Plan,
    trace: bool = False,
    rrd: Optional[_Path] = None,
    trial: Optional[int] = None,
    seed: int = 1,
    *,
    substeps: int = 10,
    max_steps: Optional[int] = None,
    arrival_tolerance: float = 0.5,
    policy: Literal["time", "adg"] = "time",
    place_margin: float = 0.25,
    place_cell: Optional[float] = None,
    delay: Optional[str] = None,
    actuation_noise: float = 0.0,
    obstacle_jitter: Optional[Union[str, float]] = None,
    start_noise: float = 0.0,
    delay_from: Optional[str] = None,
) -> Report:
    """Executes ``plan`` in physics and validates it, as ``coati sim`` does; with a noise
    model on (or ``trial``) the run is trial ``trial`` of ``coati robust`` with ``seed``.
    ``trace=True`` keeps every step as NumPy arrays; ``rrd`` writes a Rerun recording."""

def robust(
    scenario: Scenario,
    plan: Plan,
    trials: int = 1000,
    seed: int = 1,
    policy: Literal["time", "adg"] = "time",
    delay: Optional[str] = None,
    max_risk: float = 0.0,
    *,
    substeps: int = 10,
    max_steps: Optional[int] = None,
    arrival_tolerance: float = 0.5,
    place_margin: float = 0.25,
    place_cell: Optional[float] = None,
    actuation_noise: float = 0.0,
    obstacle_jitter: Optional[Union[str, float]] = None,
    start_noise: float = 0.0,
    delay_from: Optional[str] = None,
) -> RobustReport:
    """Executes ``plan`` ``trials`` times, each trial with its own noise from (``seed``,
    index), as ``coati robust`` does: how likely is a contact?"""

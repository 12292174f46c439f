"""``sim(..., trace=True)``: NumPy arrays equal to the ``--trace`` file's steps."""

import json

import numpy as np
import pytest

import coati
from conftest import BASELINES, MAPF, SCENARIOS

KINDS = ["robot_robot", "robot_static", "robot_dynamic", "robot_wall"]


def _from_json(trace: dict):
    steps = trace["steps"]
    pos = np.array([[r["position"] for r in s["robots"]] for s in steps], dtype=float)
    vel = np.array([[r["velocity"] for r in s["robots"]] for s in steps], dtype=float)
    ref = np.array([[r["reference"] for r in s["robots"]] for s in steps], dtype=float)
    arrived = np.array([[r["arrived"] for r in s["robots"]] for s in steps], dtype=bool)
    clear = {
        k: np.array([[np.inf if r["clearance"][k] is None else r["clearance"][k] for r in s["robots"]] for s in steps])
        for k in KINDS
    }
    return [s["step"] for s in steps], pos, vel, ref, arrived, clear


@pytest.mark.parametrize(
    "scenario,plan,read",
    [
        ("seed12.toml", BASELINES / "seed12-coa-s1.plan.json", {}),
        ("akay2023-s1.toml", BASELINES / "akay2023-s1-prioritized-s1.plan.json", {}),
        ("mapf-follow.toml", MAPF / "follow.lacam.txt", {"step_time": 3}),
    ],
)
def test_numpy_trace_equals_the_json_trace(cli, tmp_path, scenario, plan, read):
    s = coati.load_scenario(SCENARIOS / scenario)
    report = coati.sim(s, coati.read_plan(plan, s, **read), trace=True)
    flags = ["--step-time", str(read["step_time"])] if read else []
    out = tmp_path / "trace.json"
    cli("sim", SCENARIOS / scenario, "--plan", plan, *flags, "--no-rrd", "--trace", out)
    steps, pos, vel, ref, arrived, clear = _from_json(json.loads(out.read_text()))
    t = report.trace
    n, r = len(steps), len(s.robots)
    assert t.positions.shape == (n, r, 2) and t.velocities.shape == (n, r, 2) and t.references.shape == (n, r, 2)
    assert t.positions.dtype == np.float64 and t.arrived.dtype == np.bool_
    assert t.robots == s.robots
    assert t.step.tolist() == steps
    # Exact: the file's numbers read back bit for bit (serde_json's float_roundtrip).
    assert np.array_equal(t.positions, pos)
    assert np.array_equal(t.velocities, vel)
    assert np.array_equal(t.references, ref)
    assert np.array_equal(t.arrived, arrived)
    assert sorted(t.clearances) == sorted(KINDS)
    for k in KINDS:
        assert t.clearances[k].shape == (n, r)
        assert np.array_equal(t.clearances[k], clear[k]), k


def test_no_trace_unless_asked():
    s = coati.load_scenario(SCENARIOS / "minimal.toml")
    p = coati.plan(s)
    assert coati.sim(s, p).trace is None
    report = coati.sim(s, p, trace=True)
    # Step 0, the initial state, then every simulated step.
    assert report.trace.positions.shape == (report.steps_simulated + 1, 2, 2)
    assert report.trace.step.tolist() == list(range(report.steps_simulated + 1))
    assert report.trace.positions[0].tolist() == [[3.0, 10.0], [27.0, 10.0]]


def test_dynamic_obstacles_in_the_trace(cli, tmp_path):
    s = coati.load_scenario(SCENARIOS / "seed12.toml")
    plan = BASELINES / "seed12-astar-s1.plan.json"
    t = coati.sim(s, coati.read_plan(plan, s), trace=True).trace
    out = tmp_path / "trace.json"
    cli("sim", SCENARIOS / "seed12.toml", "--plan", plan, "--no-rrd", "--trace", out)
    steps = json.loads(out.read_text())["steps"]
    dyn = np.array([s["dynamic"] for s in steps], dtype=float).reshape(len(steps), -1, 2)
    assert t.dynamic.shape == dyn.shape and np.array_equal(t.dynamic, dyn)

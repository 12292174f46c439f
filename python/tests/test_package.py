"""The package's surface: stubs that agree with the Rust defaults, docstrings, a lock file that
agrees with the workspace's, recordings."""

import ast
import re
from pathlib import Path

import coati
from conftest import BASELINES, ROOT, SCENARIOS

STUBS = Path(coati.__file__).with_name("_coati.pyi")


def _stub_function(name):
    tree = ast.parse(STUBS.read_text())
    return next(n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == name)


def _keyword_defaults(fn):
    return {a.arg: ast.literal_eval(d) for a, d in zip(fn.args.kwonlyargs, fn.args.kw_defaults)}


def test_stub_defaults_are_the_rust_defaults():
    plan = _keyword_defaults(_stub_function("plan"))
    assert plan == coati.defaults("plan")
    sim_defaults = {**coati.defaults("sim"), **coati.defaults("noise")}
    assert _keyword_defaults(_stub_function("sim")) == sim_defaults
    robust = _stub_function("robust")
    listed = {**_keyword_defaults(robust), **{a.arg: ast.literal_eval(d) for a, d in zip(robust.args.args[-3:], robust.args.defaults[-3:])}}
    assert listed == {k: v for k, v in sim_defaults.items()} | {"max_risk": 0.0}


def test_stub_signatures_name_every_function_and_class():
    tree = ast.parse(STUBS.read_text())
    stubbed = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    assert stubbed == {n for n in coati.__all__ if n != "__version__"}


def test_every_function_and_class_has_a_docstring():
    for name in coati.__all__:
        if name == "__version__":
            continue
        doc = getattr(coati, name).__doc__
        assert doc and len(doc) > 30, name


def test_lock_file_has_the_workspace_versions():
    def versions(path):
        text = path.read_text()
        return {(m[0], m[1]) for m in re.findall(r'\[\[package\]\]\nname = "([^"]+)"\nversion = "([^"]+)"', text)}

    root, python = versions(ROOT / "Cargo.lock"), versions(ROOT / "python" / "Cargo.lock")
    root_names = {n for n, _ in root}
    shared = {(n, v) for n, v in python if n in root_names}
    assert shared and shared <= root, sorted(shared - root)


def test_recording_is_written(tmp_path):
    s = coati.load_scenario(SCENARIOS / "seed12.toml")
    out = tmp_path / "run.rrd"
    report = coati.sim(s, coati.read_plan(BASELINES / "seed12-coa-s1.plan.json", s), rrd=out)
    data = out.read_bytes()
    assert data[:4] == b"RRF2" and len(data) > 10_000
    assert not report.clean


def test_the_docs_example_says_what_its_runs_give():
    # docs/python.md describes the three runs of its example with these numbers.
    mapf = ROOT / "scenarios" / "mapf"
    s = coati.import_movingai(mapf / "random-32-32-10.map", mapf / "random-32-32-10-random-1.scen", agents=20)
    got = {}
    for step_time in (1, 2, 3):
        r = coati.sim(s, coati.read_plan(mapf / "random-32-32-10-a20.lacam.txt", s, step_time=step_time)).to_dict()
        got[step_time] = (r["contacts"], r["min_clearance"]["robot_robot"], r["min_clearance"]["robot_static"], r["verdict"])
    assert got[1][0] == {"robot_robot": 1, "robot_static": 48, "robot_dynamic": 0, "robot_wall": 2}
    assert round(got[1][2], 3) == -0.021 and not got[1][3]["collision_free"]
    assert sum(got[2][0].values()) == 0 and round(got[2][1], 3) == 0.094
    assert got[2][3] == {"collision_free": True, "margins_ok": False, "all_arrived": True}
    assert sum(got[3][0].values()) == 0 and (round(got[3][1], 3), round(got[3][2], 3)) == (0.105, 0.176)
    assert got[3][3] == {"collision_free": True, "margins_ok": True, "all_arrived": True}
    # The imported scenario is the bundled one the LaCAM file was made for.
    assert s.to_toml() == coati.load_scenario(ROOT / "scenarios" / "random-32-32-10-a20.toml").to_toml()

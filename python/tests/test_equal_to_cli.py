"""The package's results are the command line's, byte for byte, on the bundled runs."""

import pytest

import coati
from conftest import BASELINES, MAPF, SCENARIOS, zero_timing

# (scenario, plan file, read_plan's keywords, sim's keywords, the command line's flags)
RUNS = [
    ("seed12.toml", BASELINES / "seed12-coa-s1.plan.json", {}, {}, []),
    ("seed12.toml", BASELINES / "seed12-astar-s1.plan.json", {}, {}, []),
    ("seed12.toml", BASELINES / "seed12-prioritized-s1.plan.json", {}, {"policy": "adg"}, ["--policy", "adg"]),
    (
        "seed12.toml",
        BASELINES / "seed12-prioritized-s1.plan.json",
        {},
        {"delay": "0.2:1-8", "actuation_noise": 0.02, "trial": 3, "seed": 7},
        ["--delay", "0.2:1-8", "--actuation-noise", "0.02", "--trial", "3", "--seed", "7"],
    ),
    ("circle8.toml", BASELINES / "circle8-thetastar-s1.plan.json", {}, {"substeps": 5}, ["--substeps", "5"]),
    ("random-32-32-10-a20.toml", BASELINES / "random-32-32-10-a20-pibt-s1.plan.json", {}, {}, []),
    ("random-32-32-10-a20.toml", MAPF / "random-32-32-10-a20.lacam.txt", {"step_time": 2.0}, {}, ["--step-time", "2"]),
    ("mapf-follow.toml", MAPF / "follow.eecbs.txt", {"format": "eecbs"}, {}, ["--plan-format", "eecbs"]),
]


@pytest.mark.parametrize("scenario,plan,read,opts,flags", RUNS, ids=[f"{r[0]}:{r[1].name}:{r[4]}" for r in RUNS])
def test_report_is_the_cli_report(cli, tmp_path, scenario, plan, read, opts, flags):
    s = coati.load_scenario(SCENARIOS / scenario)
    report = coati.sim(s, coati.read_plan(plan, s, **read), **opts)
    out = tmp_path / "r.json"
    cli("sim", SCENARIOS / scenario, "--plan", plan, *flags, "--no-rrd", "--report", out)
    assert report.without_timing().to_json() == zero_timing(out.read_text())


@pytest.mark.parametrize(
    "name",
    ["seed12-coa-s1", "seed12-astar-s1", "seed12-prioritized-s1", "circle8-thetastar-s1", "random-32-32-10-a20-pibt-s1"],
)
def test_report_of_a_committed_plan_is_its_committed_baseline(name):
    # The suite's baselines are reports of ideal runs at the defaults, timing zeroed: no
    # binary is needed to check the package against them.
    scenario = SCENARIOS / (name.rsplit("-", 2)[0] + ".toml")
    s = coati.load_scenario(scenario)
    report = coati.sim(s, coati.read_plan(BASELINES / f"{name}.plan.json", s))
    assert report.without_timing().to_json() == (BASELINES / f"{name}.report.json").read_text()


@pytest.mark.parametrize(
    "scenario,planner,seed,opts,flags",
    [
        ("seed12.toml", "prioritized", 1, {}, []),
        ("seed12.toml", "coa", 3, {"iterations": 60, "population": 12}, ["--iterations", "60", "--population", "12"]),
        ("seed12.toml", "astar", 1, {}, []),
        ("random-32-32-10-a20.toml", "pibt", 1, {}, []),
        ("random-32-32-10-a20.toml", "lacam", 1, {"lacam_refine": 50}, ["--lacam-refine", "50"]),
        (
            "random-32-32-10-a20-r45.toml",
            "lacam",
            2,
            {"lacam_refine": 50, "step_time": 2.0, "physical": True},
            ["--lacam-refine", "50", "--step-time", "2", "--physical"],
        ),
    ],
)
def test_plan_is_the_cli_plan(cli, tmp_path, scenario, planner, seed, opts, flags):
    s = coati.load_scenario(SCENARIOS / scenario)
    p = coati.plan(s, planner=planner, seed=seed, **opts)
    out = tmp_path / "p.json"
    cli("plan", SCENARIOS / scenario, "--planner", planner, "--seed", seed, *flags, "-o", out)
    assert p.to_json() == out.read_text()
    assert (p.planner, p.seed) == (planner, seed)


def test_plan_is_the_committed_plan():
    s = coati.load_scenario(SCENARIOS / "seed12.toml")
    p = coati.plan(s)  # prioritized, seed 1: the defaults
    assert p.to_json() == (BASELINES / "seed12-prioritized-s1.plan.json").read_text()


def test_robust_report_is_the_cli_report(cli, tmp_path):
    s = coati.load_scenario(SCENARIOS / "seed12.toml")
    plan = BASELINES / "seed12-prioritized-s1.plan.json"
    r = coati.robust(s, coati.read_plan(plan, s), trials=24, seed=5, delay="0.3:1-10", max_risk=0.5)
    out = tmp_path / "robust.json"
    cli("robust", SCENARIOS / "seed12.toml", "--plan", plan, "--trials", 24, "--seed", 5, "--delay", "0.3:1-10",
        "--max-risk", 0.5, "--report", out)
    assert r.to_json() == out.read_text()
    assert r.to_dict()["trials"] == 24


def test_imported_scenario_is_the_cli_scenario(cli, tmp_path):
    mine, theirs = tmp_path / "py.toml", tmp_path / "cli.toml"
    map_, scen = MAPF / "random-32-32-10.map", MAPF / "random-32-32-10-random-1.scen"
    s = coati.import_movingai(map_, scen, agents=12, radius=0.25)
    s.write(mine)
    cli("import", "movingai", map_, scen, "--agents", 12, "--radius", 0.25, "-o", theirs)
    assert mine.read_text() == theirs.read_text()
    again = coati.load_scenario(mine)
    assert again.robots == [f"A{k}" for k in range(12)] and again.name == "random-32-32-10-random-1-a12"


def test_imported_lorr_scenario_is_the_cli_scenario(cli, tmp_path):
    lorr = SCENARIOS / "lorr"
    problem, output = lorr / "maze-example_40.json", lorr / "maze-example_40.output.json"
    mine, theirs = tmp_path / "py.toml", tmp_path / "cli.toml"
    with pytest.warns(UserWarning, match="segment snapshots"):
        s = coati.import_lorr(problem, goals=("from-output", output), name="maze")
    s.write(mine)
    cli("import", "lorr", problem, "--goals", "from-output", output, "--name", "maze", "-o", theirs)
    assert mine.read_text() == theirs.read_text()
    first = coati.import_lorr(problem, agents=5, radius=0.25)
    assert first.robots == [f"A{k}" for k in range(5)] and first.name == "maze-example_40-a5"
    with pytest.raises(coati.InputError, match=r"^goals: use \"first-task\""):
        coati.import_lorr(problem, goals="last-task")


def test_robust_under_a_lorr_problems_delays_is_the_cli_report(cli, tmp_path):
    lorr = SCENARIOS / "lorr"
    s = coati.load_scenario(lorr / "maze.toml")
    output, problem = lorr / "maze-example_40.output.json", lorr / "maze-example_40.json"
    r = coati.robust(s, coati.read_plan(output, s), trials=20, seed=3, max_risk=1.0, delay_from=str(problem))
    out = tmp_path / "robust.json"
    cli("robust", lorr / "maze.toml", "--plan", output, "--trials", 20, "--seed", 3, "--delay-from", problem,
        "--max-risk", 1.0, "--report", out)
    assert r.to_json() == out.read_text()
    assert r.to_dict()["noise"]["delay_from"] == str(problem)

"""Bad input raises ``coati.InputError`` (a ``ValueError``) with the command line's message;
a violation is data in the report, never an exception."""

import pytest

import coati
from conftest import BASELINES, MAPF, SCENARIOS, cli_error


def test_input_error_is_a_value_error():
    assert issubclass(coati.InputError, ValueError)
    assert issubclass(coati.PlanError, RuntimeError)


def _broken_scenario(tmp_path):
    text = (SCENARIOS / "minimal.toml").read_text()
    bad = tmp_path / "bad.toml"
    # A robot with a negative radius: the reader names the file, the line, the entry.
    bad.write_text(text.replace("radius = ", "radius = -", 1))
    return bad


def test_bad_scenario_has_the_cli_message(cli, tmp_path):
    bad = _broken_scenario(tmp_path)
    assert bad.read_text() != (SCENARIOS / "minimal.toml").read_text()
    with pytest.raises(coati.InputError) as e:
        coati.load_scenario(bad)
    expected = cli_error(cli("plan", bad, "--planner", "astar", check=False))
    assert str(e.value) == expected
    assert str(bad) in expected


def test_missing_file_has_the_cli_message(cli, tmp_path):
    missing = tmp_path / "nothing.toml"
    with pytest.raises(coati.InputError) as e:
        coati.load_scenario(missing)
    assert str(e.value) == cli_error(cli("plan", missing, "--planner", "astar", check=False))


def test_plan_that_does_not_fit_has_the_cli_message(cli):
    circle8 = coati.load_scenario(SCENARIOS / "circle8.toml")
    plan = BASELINES / "seed12-coa-s1.plan.json"
    with pytest.raises(coati.InputError) as e:
        coati.read_plan(plan, circle8)
    assert str(e.value) == cli_error(cli("sim", SCENARIOS / "circle8.toml", "--plan", plan, "--no-rrd", check=False))


def test_solver_file_of_other_agents_has_the_cli_message(cli):
    s = coati.load_scenario(SCENARIOS / "random-32-32-10-a20.toml")
    plan = MAPF / "follow.lacam.txt"
    with pytest.raises(coati.InputError) as e:
        coati.read_plan(plan, s)
    expected = cli_error(cli("sim", SCENARIOS / "random-32-32-10-a20.toml", "--plan", plan, "--no-rrd", check=False))
    assert str(e.value) == expected


def test_option_errors_name_the_keyword_where_the_cli_names_the_flag(cli):
    s = coati.load_scenario(SCENARIOS / "seed12.toml")
    plan = BASELINES / "seed12-coa-s1.plan.json"
    p = coati.read_plan(plan, s)
    for keyword, value, flag in [("substeps", 0, "--substeps"), ("actuation_noise", -1.0, "--actuation-noise")]:
        with pytest.raises(coati.InputError) as e:
            coati.sim(s, p, **{keyword: value})
        expected = cli_error(cli("sim", SCENARIOS / "seed12.toml", "--plan", plan, flag, value, "--no-rrd", check=False))
        assert expected.startswith(flag + ": ")
        assert str(e.value) == keyword + expected[len(flag) :]


def test_robust_and_import_errors_name_the_keyword(cli):
    s = coati.load_scenario(SCENARIOS / "seed12.toml")
    p = coati.read_plan(BASELINES / "seed12-coa-s1.plan.json", s)
    with pytest.raises(coati.InputError) as e:
        coati.robust(s, p, trials=0)
    assert str(e.value) == "trials: must be at least 1, got 0"
    with pytest.raises(coati.InputError) as e:
        coati.robust(s, p, trials=2, max_risk=1.5)
    assert str(e.value) == "max_risk: must be a share of trials between 0 and 1, got 1.5"
    map_, scen = MAPF / "random-32-32-10.map", MAPF / "random-32-32-10-random-1.scen"
    with pytest.raises(coati.InputError) as e:
        coati.import_movingai(map_, scen, agents=5000)
    expected = cli_error(cli("import", "movingai", map_, scen, "--agents", 5000, check=False))
    assert str(e.value) == "agents" + expected[len("--agents") :]
    with pytest.raises(coati.InputError) as e:
        coati.import_movingai(map_, scen, agents=0)
    expected = cli_error(cli("import", "movingai", map_, scen, "--agents", 0, check=False))
    assert str(e.value) == "agents" + expected[len("--agents") :]
    with pytest.raises(coati.InputError) as e:
        coati.import_movingai(map_, scen, radius=0.6)
    expected = cli_error(cli("import", "movingai", map_, scen, "--radius", 0.6, check=False))
    assert str(e.value) == "radius" + expected[len("--radius") :]


def test_unknown_keyword_and_planner_are_input_errors():
    s = coati.load_scenario(SCENARIOS / "seed12.toml")
    with pytest.raises(coati.InputError, match=r'^substep: sim\(\) takes no option "substep"; its options are actuation_noise, '):
        coati.sim(s, coati.plan(s), substep=3)
    with pytest.raises(coati.InputError, match=r'^planner: is "dijkstra"; give one of'):
        coati.plan(s, planner="dijkstra")
    with pytest.raises(coati.InputError, match=r"^step_time: is 0"):
        coati.read_plan(BASELINES / "seed12-coa-s1.plan.json", s, step_time=0)


def test_a_violation_is_data():
    s = coati.load_scenario(SCENARIOS / "seed12.toml")
    report = coati.sim(s, coati.read_plan(BASELINES / "seed12-astar-s1.plan.json", s))
    assert report.clean is False
    d = report.to_dict()
    assert d["verdict"]["collision_free"] is False
    assert d["contacts"]["robot_robot"] > 0


def test_whole_number_arguments_refuse_negative_and_fractional_values():
    s = coati.load_scenario(SCENARIOS / "seed12.toml")
    p = coati.read_plan(BASELINES / "seed12-coa-s1.plan.json", s)
    map_, scen = MAPF / "random-32-32-10.map", MAPF / "random-32-32-10-random-1.scen"
    for call, message in [
        (lambda: coati.plan(s, seed=-1), "seed: must be a whole number of 0 or more, got -1"),
        (lambda: coati.sim(s, p, trial=2.5), "trial: must be a whole number of 0 or more, got 2.5"),
        (lambda: coati.sim(s, p, seed=True), "seed: must be a whole number of 0 or more, got True"),
        (lambda: coati.robust(s, p, trials=-5), "trials: must be a whole number of 0 or more, got -5"),
        (lambda: coati.import_movingai(map_, scen, agents=-3), "agents: must be a whole number of 0 or more, got -3"),
    ]:
        with pytest.raises(coati.InputError) as e:
            call()
        assert str(e.value) == message
    # The largest seed the command line takes works here too.
    assert coati.sim(s, p, trial=0, seed=2**64 - 1, delay="0.1:1-3").to_dict()["execution"]["trial"]["seed"] == 2**64 - 1

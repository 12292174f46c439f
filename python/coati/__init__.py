"""coati from Python: physics-in-the-loop validation of multi-robot path plans.

The same crates as the ``coati`` command line: a report made here is the report
``coati sim --report`` writes for the same inputs. Options have the command line's names
(``--line-noise`` is ``line_noise=``) and defaults (``coati.defaults("sim")``).

>>> import coati
>>> s = coati.load_scenario("scenarios/seed12.toml")
>>> p = coati.plan(s, planner="prioritized", seed=1)
>>> r = coati.sim(s, p, trace=True)
>>> r.clean, r.trace.clearances["robot_robot"].min()
"""

from ._coati import (
    InputError,
    Plan,
    PlanError,
    Report,
    RobustReport,
    Scenario,
    Trace,
    __version__,
    defaults,
    import_lorr,
    import_movingai,
    load_scenario,
    plan,
    read_plan,
    robust,
    sim,
)

__all__ = [
    "InputError",
    "Plan",
    "PlanError",
    "Report",
    "RobustReport",
    "Scenario",
    "Trace",
    "__version__",
    "defaults",
    "import_lorr",
    "import_movingai",
    "load_scenario",
    "plan",
    "read_plan",
    "robust",
    "sim",
]

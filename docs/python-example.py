# The example of docs/python.md ("From Python"), run from the repository's root:
# `python docs/python-example.py` writes docs/python-clearance.png.
import matplotlib.pyplot as plt

import coati

mapf = "scenarios/mapf/"
scenario = coati.import_movingai(mapf + "random-32-32-10.map", mapf + "random-32-32-10-random-1.scen", agents=20)

fig, axes = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
for step_time in (1, 2, 3):
    # LaCAM's result file for these 20 agents; each solver step takes `step_time` steps.
    plan = coati.read_plan(mapf + "random-32-32-10-a20.lacam.txt", scenario, step_time=step_time)
    report = coati.sim(scenario, plan, trace=True)
    t, contacts = report.trace, report.to_dict()["contacts"]
    for ax, kind in zip(axes, ["robot_robot", "robot_static"]):
        lowest = t.clearances[kind].min(axis=1)  # the lowest robot's clearance at each step
        ax.plot(t.step / step_time, lowest, linewidth=1, label=f"step time {step_time}: {contacts[kind]} contacts")

for ax, what in zip(axes, ["to another robot", "to a blocked cell"]):
    ax.axhline(scenario.d_safe, color="grey", linestyle="--", linewidth=0.8, label=f"d_safe = {scenario.d_safe:g}")
    ax.axhline(0, color="black", linewidth=0.8)
    ax.set_ylabel(f"lowest clearance\n{what} (cells)")
    ax.legend(fontsize=8, loc="lower right")
axes[0].set_title(f"{scenario.name}: LaCAM's plan in physics")
axes[1].set_xlabel("solver time step")
fig.tight_layout()
fig.savefig("docs/python-clearance.png", dpi=100)

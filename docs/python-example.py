# The example of docs/python.md ("From Python"), run from the repository's root:
# `python docs/python-example.py` writes docs/python-clearance.png.
import matplotlib.pyplot as plt
import numpy as np

import coati

mapf = "scenarios/mapf/"
scenario = coati.import_movingai(mapf + "random-32-32-10.map", mapf + "random-32-32-10-random-1.scen", agents=20)

fig, ax = plt.subplots(figsize=(8, 4))
for step_time in (1, 2, 3):
    # LaCAM's result file for these 20 agents; each solver step takes `step_time` steps.
    plan = coati.read_plan(mapf + "random-32-32-10-a20.lacam.txt", scenario, step_time=step_time)
    report = coati.sim(scenario, plan, trace=True)
    t = report.trace
    # The lowest clearance of any robot to another robot or a blocked cell, at each step.
    lowest = np.minimum(t.clearances["robot_robot"], t.clearances["robot_static"]).min(axis=1)
    contacts = report.to_dict()["contacts"]
    label = f"step time {step_time}: {contacts['robot_robot']} robot, {contacts['robot_static']} static contacts"
    ax.plot(t.step / step_time, lowest, label=label, linewidth=1)

ax.axhline(scenario.d_safe, color="grey", linestyle="--", linewidth=0.8, label=f"d_safe = {scenario.d_safe:g}")
ax.axhline(0, color="black", linewidth=0.8)
ax.set_xlabel("solver time step")
ax.set_ylabel("lowest clearance (cells)")
ax.set_title(f"{scenario.name}: LaCAM's plan in physics")
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig("docs/python-clearance.png", dpi=110)

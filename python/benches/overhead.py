"""What a Python call costs over the same run from the command line.

    python python/benches/overhead.py COATI_BINARY SCENARIO PLAN [REPEATS]

Each repeat runs, in turn, `coati sim SCENARIO --plan PLAN --no-rrd --report FILE` (a
process: reading, simulating, validating, writing the report) and, in this process,
`load_scenario`, `read_plan`, `sim` and `to_json` written to a file: the same work. It
prints the medians of the CPU time (user + system, of every thread) and of the wall time of
each, and of the simulation time each report records (`timing_ms.sim`, wall). On a machine
shared with other work the CPU times are the comparison to read: wall times there move by
tens of percent from one run to the next. Not a test: times depend on the machine.
"""

import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import coati


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def main():
    binary, scenario, plan = sys.argv[1:4]
    repeats = int(sys.argv[4]) if len(sys.argv) > 4 else 5
    out = Path(tempfile.mkdtemp())
    rows = {k: [] for k in ["cli_cpu", "cli_wall", "cli_sim", "py_cpu", "py_wall", "call_cpu", "call_wall", "py_sim"]}
    for k in range(repeats):
        report = out / f"cli{k}.json"
        cpu, start = children_cpu(), time.perf_counter()
        subprocess.run([binary, "sim", scenario, "--plan", plan, "--no-rrd", "--report", str(report)],
                       check=False, capture_output=True)
        rows["cli_wall"].append(time.perf_counter() - start)
        rows["cli_cpu"].append(children_cpu() - cpu)
        rows["cli_sim"].append(json.loads(report.read_text())["timing_ms"]["sim"] / 1e3)

        cpu, start = time.process_time(), time.perf_counter()
        s = coati.load_scenario(scenario)
        p = coati.read_plan(plan, s)
        call_cpu, called = time.process_time(), time.perf_counter()
        r = coati.sim(s, p)
        rows["call_wall"].append(time.perf_counter() - called)
        rows["call_cpu"].append(time.process_time() - call_cpu)
        (out / f"py{k}.json").write_text(r.to_json())
        rows["py_wall"].append(time.perf_counter() - start)
        rows["py_cpu"].append(time.process_time() - cpu)
        rows["py_sim"].append(r.to_dict()["timing_ms"]["sim"] / 1e3)
    m = {k: statistics.median(v) for k, v in rows.items()}
    robots = len(coati.load_scenario(scenario).robots)
    print(f"{Path(scenario).name}: {robots} robots, {repeats} repeats, medians (CPU / wall)")
    print(f"  command line, whole process        {m['cli_cpu']:8.3f} s / {m['cli_wall']:8.3f} s  (simulation {m['cli_sim']:.3f} s)")
    print(f"  Python, load + read + sim + write  {m['py_cpu']:8.3f} s / {m['py_wall']:8.3f} s  (simulation {m['py_sim']:.3f} s)")
    print(f"  Python, the sim() call alone       {m['call_cpu']:8.3f} s / {m['call_wall']:8.3f} s")
    print(f"  Python over the command line, CPU: {100 * (m['py_cpu'] / m['cli_cpu'] - 1):+.1f}%; "
          f"wall: {100 * (m['py_wall'] / m['cli_wall'] - 1):+.1f}%")


if __name__ == "__main__":
    main()

"""What the tests share: the repository's files, and the ``coati`` binary to compare with.

The binary is ``$COATI_BIN`` when it is set (CI sets it; a path that does not exist fails the
tests that need it), else ``target/release/coati`` of the repository (``$CARGO_TARGET_DIR``
when set); without one, the tests that compare with the command line are skipped, and say so.
"""

import os
import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"
BASELINES = SCENARIOS / "baselines"
MAPF = SCENARIOS / "mapf"

# The wall-clock times of a report, the one part two runs of the same inputs do not share.
_TIMING = re.compile(r'"timing_ms": \{\n    "plan": [0-9.e+-]+,\n    "sim": [0-9.e+-]+\n  \}')


def zero_timing(text: str) -> str:
    """A report's JSON with ``timing_ms`` zeroed, as ``Report.without_timing()`` writes it."""
    out, n = _TIMING.subn('"timing_ms": {\n    "plan": 0.0,\n    "sim": 0.0\n  }', text)
    assert n == 1, "a report has one timing_ms"
    return out


def _binary():
    given = os.environ.get("COATI_BIN")
    if given:
        return Path(given)
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    found = target / "release" / "coati"
    return found if found.exists() else None


@pytest.fixture(scope="session")
def cli():
    """Runs ``coati ARGS...`` in the repository's root; returns the finished process."""
    binary = _binary()
    if binary is None:
        pytest.skip("no coati binary: build it with `cargo build --release` or set COATI_BIN")
    assert binary.exists(), f"COATI_BIN={binary} does not exist"

    def run(*args, check=True):
        p = subprocess.run([str(binary), *map(str, args)], cwd=ROOT, capture_output=True, text=True)
        if check and p.returncode not in (0, 1):
            raise AssertionError(f"coati {' '.join(map(str, args))} exited {p.returncode}:\n{p.stderr}")
        return p

    return run


def cli_error(process) -> str:
    """The message of a command that refused its input: exit code 2 and ``error: MESSAGE``."""
    assert process.returncode == 2, process.stderr
    lines = [line for line in process.stderr.splitlines() if line.startswith("error: ")]
    assert len(lines) == 1, process.stderr
    return process.stderr[process.stderr.index("error: ") + len("error: ") :].rstrip("\n")

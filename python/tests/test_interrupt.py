"""Ctrl-C stops a long run within about a second; the GIL is free while Rust runs."""

import os
import signal
import threading
import time

import pytest

import coati
from conftest import BASELINES, SCENARIOS


def _inputs():
    s = coati.load_scenario(SCENARIOS / "seed12.toml")
    return s, coati.read_plan(BASELINES / "seed12-prioritized-s1.plan.json", s)


@pytest.mark.skipif(not hasattr(signal, "SIGINT") or os.name != "posix", reason="needs POSIX signals")
def test_sigint_raises_keyboard_interrupt_within_a_second():
    s, p = _inputs()
    sent = []

    def interrupt():
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(0.5, interrupt)
    timer.start()
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        # Hours of work at a few trials a second per core: it only ends by the signal.
        coati.robust(s, p, trials=1_000_000, delay="0.1:1-5")
    stopped = time.monotonic()
    timer.join()
    assert sent, "the signal was sent"
    assert stopped - sent[0] < 1.0, f"KeyboardInterrupt {stopped - sent[0]:.2f} s after SIGINT"
    assert stopped - start < 5.0
    # The package works again afterwards.
    assert coati.sim(s, p).clean


def test_the_gil_is_released_while_rust_runs():
    s, p = _inputs()
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    start = time.monotonic()
    report = coati.robust(s, p, trials=16, delay="0.1:1-5")
    end = time.monotonic()
    done.set()
    counter.join()
    during = [t for t in ticks if start < t < end]
    # With the GIL held the counter would not tick at all until the call returned.
    assert end - start > 0.1
    assert len(during) > 20, f"{len(during)} ticks in {end - start:.2f} s"
    assert report.to_dict()["trials"] == 16


def test_threads_run_sims_in_parallel_with_the_same_results():
    s, p = _inputs()
    alone = coati.sim(s, p, delay="0.2:1-5", trial=1).without_timing().to_json()
    results = [None] * 4

    def run(k):
        results[k] = coati.sim(s, p, delay="0.2:1-5", trial=1).without_timing().to_json()

    threads = [threading.Thread(target=run, args=(k,)) for k in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results == [alone] * 4

"""Observers: the in-memory recorder holds, bit for bit, what the CSV recorder writes and
`read_results` reads back (single- and multi-rate), and an extra observer is told the run's
start, every base step and its end."""

from __future__ import annotations

import numpy as np
from elevator_helpers import SPECS

from cosim.master.results import read_results
from cosim.master.run import simulate, simulate_in_memory
from cosim.rides.recording import read_ride, ride_of


class Counter:
    def __init__(self, plan, execution):
        self.n_ticks, self.ticks, self.events = plan.n_ticks, [], []

    def started(self):
        self.events.append("started")

    def step_complete(self, k):
        self.ticks.append(k)

    def finished(self, status, **extra):
        self.events.append(status)


def _same(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and bool(np.all((a == b) | (np.isnan(a) & np.isnan(b))))


def test_memory_results_equal_the_csv_read_back(tmp_path):
    sets = {"car.noise_psd": 1e-4}  # a noisy ride: every bit of the floats matters
    counters = []

    def counter(plan, ex):
        counters.append(Counter(plan, ex))
        return counters[-1]

    run = simulate(SPECS / "elevator1.yaml", tmp_path / "r.csv", overrides=sets,
                   stop_time=2.0, seed=3, observers=[counter])
    mem, _ = simulate_in_memory(SPECS / "elevator1.yaml", overrides=sets, stop_time=2.0,
                                seed=3)
    disk = read_results(run.csv)
    assert _same(mem.time, disk.time) and mem.columns.keys() == disk.columns.keys()
    assert all(_same(mem[c], disk[c]) for c in disk.columns), \
        [c for c in disk.columns if not _same(mem[c], disk[c])]
    assert any(np.isnan(disk[c]).any() for c in disk.columns)  # a coarser column: gaps
    assert mem.meta["status"] == "completed"
    a, b = ride_of(mem), read_ride(run.csv)
    assert all(_same(a[k], b[k]) for k in b.channels)
    c = counters[0]
    assert c.events == ["started", "completed"] and c.ticks == list(range(1, c.n_ticks + 1))

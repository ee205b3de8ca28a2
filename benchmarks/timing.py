"""Shared timing of the law benchmarks: interleaved rounds, medians, a ratio table.

Each law is run once first (compile and touch caches), then all laws are run
in interleaved rounds, so machine load hits all alike, and the median wall and
CPU time per run are compared to the first law's. Used by
``bench_hysteresis.py``, ``bench_controlled.py``, ``bench_kernel.py``,
``bench_emission.py`` and ``bench_modes.py``.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import quartercar as qc
from quartercar.paper_defaults import paper_c_c2


def parser(doc: str, repeat: int = 30) -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=doc)
    ap.add_argument("--repeat", type=int, default=repeat, help="rounds (%(default)s)")
    return ap


def median_time(fn, n: int) -> float:
    """Median wall time of ``n`` calls of ``fn()``, s."""
    ts = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts))


def paper_laws() -> dict:
    """The paper's four laws (Table 2 and the identified c_c2), by the names the benchmarks print."""
    return {
        "linear": qc.dampers.Linear.paper(),
        "piecewise": qc.dampers.Piecewise.paper(paper_c_c2("proportional")),
        "piecewise-continuous": qc.dampers.Piecewise.paper(paper_c_c2("continuous"), form="continuous"),
        "polynomial": qc.dampers.Polynomial.paper(),
    }


def interleaved(run, named: dict, repeat: int) -> tuple[dict, dict]:
    """Median wall and CPU seconds of ``run(law)`` per name, over ``repeat`` interleaved rounds."""
    for law in named.values():  # warm-up: compile and touch caches
        run(law)
    wall = {k: [] for k in named}
    cpu = {k: [] for k in named}
    for _ in range(repeat):
        for k, law in named.items():
            t0, c0 = time.perf_counter(), time.process_time()
            run(law)
            wall[k].append(time.perf_counter() - t0)
            cpu[k].append(time.process_time() - c0)
    return {k: float(np.median(v)) for k, v in wall.items()}, {k: float(np.median(v)) for k, v in cpu.items()}


def law_table(named: dict, repeat: int, t_end: float = 10.0, switches: bool = False) -> None:
    """Print the ratio table of paper-bump runs (Eq. 11, ``t_end`` s, 1 ms grid, default tolerances)."""
    car, road = qc.QuarterCar.paper(), qc.roads.paper_bump()
    load = os.getloadavg()
    wall, cpu = interleaved(lambda law: qc.simulate(car, law, road, t_end), named, repeat)
    base = next(iter(named))
    print(f"load average before: {load[0]:.2f} (1 min), after: {os.getloadavg()[0]:.2f}; {repeat} rounds")
    head = f"{'law':34s} {'wall ms':>8s} {'ratio':>6s} {'cpu ms':>8s} {'ratio':>6s} {'steps':>6s}"
    print(head + (f" {'switches':>8s}" if switches else ""))
    for k, law in named.items():
        res = qc.simulate(car, law, road, t_end)
        line = (f"{k:34s} {wall[k] * 1e3:8.3f} {wall[k] / wall[base]:6.2f} {cpu[k] * 1e3:8.3f} "
                f"{cpu[k] / cpu[base]:6.2f} {res.stats['accepted_steps'] + res.stats['rejected_steps']:6d}")
        print(line + (f" {res.stats['segment_switches']:8d}" if switches else ""))

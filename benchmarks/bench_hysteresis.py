"""Cost of hysteresis laws in the compiled kernel, relative to the memoryless polynomial law.

One 10 s paper-bump run (Eq. 11) on a 1 ms output grid per law, default solver
tolerances, in one process: every law is warmed up (compiled) first, then the
laws are run in interleaved rounds (so machine load hits all alike) and the
median wall time and median CPU time per run are compared to the polynomial
law of Eq. 5. Target: ratio <= 2. Run: ``PYTHONPATH=src python benchmarks/bench_hysteresis.py``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import quartercar as qc
from quartercar import dampers
from quartercar.dampers import identify
from quartercar.scenario import builtin, load


def laws() -> dict:
    sc = load(builtin("paper"))
    loops = identify.read_loops(qc.__path__[0] + "/data/synthetic_loops_bouc_wen.csv")
    return {
        "polynomial (Eq. 5, baseline)": dampers.Polynomial.paper(),
        "maxwell (paper, calibrated k_h)": sc.dampers["hysteresis"],
        "maxwell (k_h = 1e5 N/m)": dampers.Maxwell.paper(1.0e5),
        "bouc-wen (Eq. 5 + alpha z)": dampers.BoucWen(dampers.Polynomial.paper(), 5.0e4, 300.0, 100.0),
        "hysteresis-table (25 x 41)": identify.table_from_loops(loops, 25, 41).law,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=30, help="rounds (%(default)s)")
    a = ap.parse_args()
    car, road = qc.QuarterCar.paper(), qc.roads.paper_bump()
    named = laws()
    for law in named.values():  # warm-up: compile and touch caches
        qc.simulate(car, law, road, 10.0)
    wall = {k: [] for k in named}
    cpu = {k: [] for k in named}
    for _ in range(a.repeat):
        for k, law in named.items():
            t0, c0 = time.perf_counter(), time.process_time()
            res = qc.simulate(car, law, road, 10.0)
            wall[k].append(time.perf_counter() - t0)
            cpu[k].append(time.process_time() - c0)
    base = next(iter(named))
    bw, bc = np.median(wall[base]), np.median(cpu[base])
    print(f"{'law':34s} {'wall ms':>8s} {'ratio':>6s} {'cpu ms':>8s} {'ratio':>6s} {'steps':>6s}")
    for k, law in named.items():
        res = qc.simulate(car, law, road, 10.0)
        w, c = np.median(wall[k]), np.median(cpu[k])
        print(f"{k:34s} {w * 1e3:8.3f} {w / bw:6.2f} {c * 1e3:8.3f} {c / bc:6.2f} "
              f"{res.stats['accepted_steps'] + res.stats['rejected_steps']:6d}")


if __name__ == "__main__":
    main()

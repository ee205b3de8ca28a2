"""The batch kernel's two modes, per variant: metrics only (``store=False``) against storing.

For each damper law of the paper, and the Maxwell and Bouc-Wen laws, a batch of
16 identical variants of the 10 s paper-bump run at the default tolerances,
through ``run_packed`` as ``simulate_batch`` calls it, on one thread
(``numba.set_num_threads(1)``, so the figure is the work per variant):

* ``metrics``: ``store=False``, the metrics only. Laws whose storing run defers
  its rows (a memoryless one-segment law that steps: the polynomial law) are
  stored in chunks and folded; the others fold in the kernel, point by point
  or, on an exact linear stretch, in closed form;
* ``storing``: ``store=True``, the histories kept and the metrics folded from them.

Rounds interleave the two modes; the figures are medians over rounds of the
median of 5 calls, in ms a variant, and their ratio. The issue's rule: the
metrics-only mode is never the slower. Run: ``python benchmarks/bench_modes.py``.
"""

from __future__ import annotations

import argparse
import os

import numba
import numpy as np

import quartercar as qc
from quartercar.batch import pack, run_packed
from timing import median_time, paper_laws  # benchmarks/timing.py, next to this script

N_VARIANTS = 16


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="rounds (%(default)s)")
    args = ap.parse_args()
    numba.set_num_threads(1)
    car, road = qc.QuarterCar.paper(), qc.roads.paper_bump()
    laws = dict(paper_laws())
    laws["maxwell"] = qc.dampers.Maxwell.paper(k_h=2e5)
    laws["bouc-wen"] = qc.dampers.BoucWen(qc.dampers.Polynomial.paper(), 5.0e4, 300.0, 100.0)
    calls = {}
    for name, law in laws.items():
        packed = pack(car, [law] * N_VARIANTS, road)
        calls[name] = (lambda p=packed: run_packed(p, 10.0), lambda p=packed: run_packed(p, 10.0, store=True))
        for fn in calls[name]:
            fn()  # compile or load
    times = {name: ([], []) for name in calls}
    load0 = os.getloadavg()[0]
    for _ in range(args.repeat):
        for name, (metrics, storing) in calls.items():
            times[name][0].append(median_time(metrics, 5) / N_VARIANTS)
            times[name][1].append(median_time(storing, 5) / N_VARIANTS)
    print(f"load average (1 min) before the timing: {load0:.2f}")
    print(f"{'law':22s} {'metrics ms':>10s} {'storing ms':>10s} {'ratio':>6s}")
    for name, (m, s) in times.items():
        m, s = float(np.median(m)), float(np.median(s))
        print(f"{name:22s} {m * 1e3:10.3f} {s * 1e3:10.3f} {m / s:6.2f}", flush=True)
    print(f"load average (1 min) after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()

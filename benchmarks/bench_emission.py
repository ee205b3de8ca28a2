"""Where a run's time goes: stepping, emitting the output grid, and ``metrics()`` afterwards.

For each damper law of the paper, one 10 s paper-bump run at the default
tolerances, timed three ways in interleaved rounds (medians, so a drift of the
machine's speed hits all alike):

* ``grid``: ``simulate()`` with the 1 ms output grid (10,001 points of the 14 rows);
* ``final``: the same run with ``output="final"`` (the same steps, one output
  point), so ``grid - final`` is the cost of the grid, printed per point;
* ``metrics``: ``res.metrics()`` on a fresh grid run's result, right after the run
  (its first call, what a script pays), and its share of the run;
* ``kept``: the grid run again, 20 in a row with every result kept (a list of
  results), per run: each result's 1.1 MB are then fresh memory, paged in by the
  operating system, where the rows above reuse the memory of the result before.

The exact paths (linear and piecewise laws on this road take no step, see
``bench_kernel.py``) sample their closed form on the output grid, so their
``final`` run samples a coarser lattice: there ``grid - final`` is the cost of the
grid including the lattice it needs. ``steps only`` rows run those laws with
``exact_linear=False`` (every law stepped). Run: ``python benchmarks/bench_emission.py``.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

import quartercar as qc
from timing import median_time, paper_laws  # benchmarks/timing.py, next to this script

STEPS_ONLY = qc.SolverOptions(exact_linear=False)


def fresh_metrics_time(run, n: int) -> float:
    """Median time of ``metrics()`` on each of ``n`` fresh results of ``run``, right after its run."""
    ts = []
    for _ in range(n):
        res = run()
        t0 = time.perf_counter()
        res.metrics()
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts))


def kept_time(fn, n: int = 20) -> float:
    """Time per call of ``n`` calls whose results are all kept alive."""
    kept = []
    t0 = time.perf_counter()
    for _ in range(n):
        kept.append(fn())
    return (time.perf_counter() - t0) / n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=9, help="rounds (%(default)s)")
    args = ap.parse_args()
    car, road = qc.QuarterCar.paper(), qc.roads.paper_bump()
    laws = paper_laws()
    cases = [(name, "default", law, None) for name, law in laws.items()]
    cases += [(name, "steps only", laws[name], STEPS_ONLY) for name in ("linear", "piecewise")]
    runs = {}
    for name, label, law, opts in cases:
        res = qc.simulate(car, law, road, solver=opts)
        res.metrics()
        qc.simulate(car, law, road, solver=opts, output="final")
        runs[(name, label)] = (
            lambda law=law, opts=opts: qc.simulate(car, law, road, solver=opts),
            lambda law=law, opts=opts: qc.simulate(car, law, road, solver=opts, output="final"),
            res.stats["accepted_steps"] + res.stats["rejected_steps"],
            res.data.shape[1],
        )
    times = {key: ([], [], [], []) for key in runs}
    load0 = os.getloadavg()[0]
    for _ in range(args.repeat):
        for key, (grid, final, _, _) in runs.items():
            times[key][0].append(median_time(grid, 10))
            times[key][1].append(median_time(final, 10))
            times[key][2].append(fresh_metrics_time(grid, 10))
    for _ in range(args.repeat):  # apart: the kept results' memory would change the rounds above
        for key, (grid, *_) in runs.items():
            times[key][3].append(kept_time(grid))
    print(f"load average (1 min) before the timing: {load0:.2f}")
    print(f"{'law':22s} {'solver':>10s} {'steps':>6s} {'grid ms':>8s} {'final ms':>9s} {'ns/point':>9s} "
          f"{'metrics ms':>10s} {'metrics/run':>11s} {'kept ms':>8s}")
    for (name, label), (_, _, steps, n_pts) in runs.items():
        g, f, m, k = (float(np.median(v)) for v in times[(name, label)])
        print(f"{name:22s} {label:>10s} {steps:6d} {g * 1e3:8.3f} {f * 1e3:9.3f} {(g - f) / n_pts * 1e9:9.1f} "
              f"{m * 1e3:10.3f} {m / g:11.0%} {k * 1e3:8.3f}", flush=True)
    print(f"load average (1 min) after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()

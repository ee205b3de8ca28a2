"""Sweep cost against single runs, in one process: the 100,000-variant example
(``examples/sweep_linear.toml``) and smaller N from the same spec.

For each N (``--sizes``): wall time of :func:`run_sweep` end to end (design,
packing, kernel, chunk files, final Parquet file) and the cost per variant;
the packing time alone, direct (columns overwritten) against building one car
and one damper object per variant; the baseline is the per-run wall time of
single :func:`quartercar.simulate` calls (``--single`` runs) measured in the
same process, so the batch speed-up is a ratio on the same machine at the same
time. Then ``--check`` random rows of the largest N are compared with single
runs (largest relative difference over all metric columns), and the peak
resident memory of the process is printed. The issue's target is the
100,000-variant sweep in <= 20 s on 2 cores under 1 GiB.

Run: ``PYTHONPATH=src python benchmarks/bench_sweep.py [--sizes 1000,10000,100000]``.
Whole-command figures: ``/usr/bin/time -v quartercar sweep examples/sweep_linear.toml --out r.parquet``.
"""

from __future__ import annotations

import argparse
import resource
import tempfile
import time
from pathlib import Path

import numpy as np

import quartercar as qc
from quartercar.batch import METRIC_COLUMNS, pack, run_packed
from quartercar.studies import sweep as sw

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "sweep_linear.toml"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="1000,10000,100000")
    ap.add_argument("--single", type=int, default=200, help="single simulate() runs for the baseline")
    ap.add_argument("--check", type=int, default=30, help="random rows of the largest N checked against simulate()")
    args = ap.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    import numba

    print(f"numba threads: {numba.get_num_threads()}")
    spec = sw.load_spec(EXAMPLE, samples=10)
    t0 = time.perf_counter()
    sw.run_sweep(spec, Path(tempfile.mkdtemp()) / "warm.csv", progress=False)  # compile or cache load
    print(f"warm-up (kernel compile or cache load): {time.perf_counter() - t0:.2f} s")

    d = spec.design()
    cars = [sw.design_objects(spec.base, d, i)[0] for i in range(10)]
    laws = [sw.design_objects(spec.base, d, i)[1] for i in range(10)]
    tb = []
    for j in range(args.single):
        t0 = time.perf_counter()
        qc.simulate(cars[j % 10], laws[j % 10], spec.base.road, spec.base.t_end)
        tb.append(time.perf_counter() - t0)
    single = float(np.median(tb))
    # where a run's time goes: stepping alone (coarse output grid) against the 1 ms grid
    small = sw.pack_design(spec.base, sw.load_spec(EXAMPLE, samples=500).design())
    split = {}
    for dt in (1e-3, 1e-1):
        c0 = time.process_time()
        run_packed(small, spec.base.t_end, dt_out=dt)
        split[dt] = (time.process_time() - c0) / 500
    print(f"kernel CPU per variant: {split[1e-3] * 1e3:.3f} ms with the 1 ms output grid, {split[1e-1] * 1e3:.3f} ms "
          f"with a 0.1 s grid (same steps): output emission is {1 - split[1e-1] / split[1e-3]:.0%} of a run")
    print(f"baseline: single simulate() median {single * 1e3:.3f} ms per run ({args.single} runs, one core)")

    print(f"{'N':>8s} {'wall s':>8s} {'ms/variant':>11s} {'x single':>9s} {'CPU s':>8s} {'CPU ms/var':>10s} "
          f"{'pack direct s':>14s} {'pack objects s':>15s}")
    frame = None
    for n in sizes:
        s = sw.load_spec(EXAMPLE, samples=n)
        design = s.design()
        t0 = time.perf_counter()
        packed = sw.pack_design(s.base, design)
        t_direct = time.perf_counter() - t0
        m = min(n, 20000)  # objects for 20k variants at most, scaled up
        t0 = time.perf_counter()
        objs = [(qc.QuarterCar(476.0, 50.0, design["k_s"][i], 220000.0), qc.dampers.Linear(design["c_s"][i]))
                for i in range(m)]
        ref = pack([c for c, _ in objs], [law for _, law in objs], s.base.road)
        t_obj = (time.perf_counter() - t0) * n / m
        assert np.array_equal(ref.law, packed.law[:m]) and np.array_equal(ref.car, packed.car[:m])
        out = Path(tempfile.mkdtemp()) / "sweep.parquet"
        t0, c0 = time.perf_counter(), time.process_time()
        frame = sw.run_sweep(s, out, progress=False)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        print(f"{n:8d} {wall:8.2f} {wall / n * 1e3:11.4f} {single / (wall / n):9.2f} {cpu:8.2f} {cpu / n * 1e3:10.4f} "
              f"{t_direct:14.3f} {t_obj:15.2f}{'*' if m < n else ''}")
    rng = np.random.default_rng(0)
    rows = rng.choice(len(frame), size=min(args.check, len(frame)), replace=False)
    design = sw.load_spec(EXAMPLE, samples=sizes[-1]).design()
    worst = 0.0
    for i in rows:
        car, law = sw.design_objects(spec.base, design, int(i))
        met = qc.simulate(car, law, spec.base.road, spec.base.t_end).metrics()
        for c in METRIC_COLUMNS:
            worst = max(worst, abs(frame.loc[i, c] - met[c]) / max(abs(met[c]), 1e-300))
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print("(* objects packing timed on 20000 variants and scaled)")
    print(f"agreement with single simulate() runs, {rows.size} random rows of N = {sizes[-1]}: "
          f"max relative difference {worst:.2e} (target 1e-9)")
    print(f"peak resident memory of this process: {peak:.0f} MiB (target < 1024 MiB)")
    cpu_var = cpu / sizes[-1]
    print(f"CPU per variant at N = {sizes[-1]}: {cpu_var * 1e3:.3f} ms; on 2 idle cores the {sizes[-1]}-variant sweep "
          f"needs about {cpu_var * sizes[-1] / 2:.0f} s; 20 s needs <= {40.0 / sizes[-1] * 1e3:.2f} ms CPU per variant")


if __name__ == "__main__":
    main()

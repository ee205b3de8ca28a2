"""Where the kernels' compile time goes: per precompile step, the CPU seconds of Numba's
front end (its compiler passes: typing, inlining, lowering to LLVM IR) and of LLVM
(optimisation and machine code, measured as the time LLVM's lock is held), from an
empty cache.

    PYTHONPATH=src python benchmarks/compile_profile.py [--top N] [--passes]

Each run uses a fresh, empty NUMBA_CACHE_DIR, so every figure is a compile, never a
cache load. The steps are those of ``quartercar.precompile``, in its order; a callee
compiled by an earlier step is reused (and counted there).
"""

import argparse
import collections
import os
import sys
import tempfile
import time

os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="qc-compile-profile-")

import numpy as np  # noqa: E402
from numba.core import event as ev  # noqa: E402


class _CpuListener(ev.Listener):
    """Records (process CPU time, start?, event) of every event."""

    def __init__(self):
        self.buffer = []

    def on_start(self, event):
        self.buffer.append((time.process_time(), True, event))

    def on_end(self, event):
        self.buffer.append((time.process_time(), False, event))


def _analyse(buf):
    """Exclusive front-end CPU per (function, pass) and total LLVM-lock CPU."""
    llvm = 0.0
    llvm_start = None
    stack = []  # [name, start, child time, llvm time inside]
    passes = collections.Counter()
    funcs = collections.Counter()
    for ts, start, e in buf:
        if e.kind == "numba:llvm_lock":
            if start:
                llvm_start = ts
            elif llvm_start is not None:
                d = ts - llvm_start
                llvm += d
                if stack:
                    stack[-1][3] += d
                llvm_start = None
            continue
        if start:
            stack.append([e.data, ts, 0.0, 0.0])
        else:
            data, t0, child, inner_llvm = stack.pop()
            total = ts - t0
            excl = total - child - inner_llvm  # front end only, not its callees nor LLVM
            pname = data["name"].split(" [")[0]
            passes[pname] += excl
            funcs[data["qualname"]] += excl
            if stack:
                stack[-1][2] += total
    return llvm, passes, funcs


def steps():
    import quartercar as qc
    from quartercar import batch, dampers, dyno, roads

    car = qc.QuarterCar.paper()
    road = roads.paper_bump()
    law = dampers.Linear(1000.0)
    hyst = dampers.Maxwell([0.0, 1000.0], 1e5)
    mem = [law, dampers.Polynomial([0.0, 1000.0])]
    yield "integrate 1-D, both modes (simulate linear)", lambda: qc.simulate(car, law, road, t_end=0.5)
    yield "integrate 2-D, both modes (simulate Maxwell)", lambda: qc.simulate(car, hyst, road, t_end=0.5)
    yield "road_eval_many", lambda: road.displacement(np.linspace(0.0, 1.0, 5))
    yield "state matrices", lambda: car.state_matrices(1000.0)
    yield "drive 1-D", lambda: dyno.sine_test(law, 0.01, 1.0, samples_per_cycle=200)
    yield "drive 2-D", lambda: dyno.sine_test(hyst, 0.01, 1.0, samples_per_cycle=200)
    yield "batch 1-D (links integrate 1-D)", lambda: batch.run_packed(batch.pack(car, mem, road), 0.5)
    yield "batch 2-D (links integrate 2-D)", lambda: batch.run_packed(batch.pack(car, [hyst, hyst], road), 0.5)
    yield "batch 1-D store (nothing new)", lambda: batch.run_packed(batch.pack(car, mem, road), 0.5, store=True,
                                                                    metrics=False)
    yield "batch 2-D store (nothing new)", lambda: batch.run_packed(batch.pack(car, [hyst, hyst], road), 0.5,
                                                                    store=True, metrics=False)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--top", type=int, default=0, help="also list the N functions with the most front-end time")
    ap.add_argument("--passes", action="store_true", help="also list the front-end time per compiler pass")
    ap.add_argument("--only", default="", help="run only the steps whose name contains this text")
    args = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}; cache {os.environ['NUMBA_CACHE_DIR']}")
    t_imp = time.process_time()
    import quartercar  # noqa: F401
    print(f"{'import':48s} {time.process_time() - t_imp:7.1f} s CPU")
    print(f"{'step':48s} {'CPU':>7s} {'front':>7s} {'LLVM':>7s} {'wall':>7s}")
    tot = collections.Counter()
    all_passes, all_funcs = collections.Counter(), collections.Counter()
    for name, fn in steps():
        if args.only and args.only not in name:
            continue
        lis = _CpuListener()
        c0, w0 = time.process_time(), time.perf_counter()
        with ev.install_listener("numba:run_pass", lis), ev.install_listener("numba:llvm_lock", lis):
            fn()
        cpu, wall = time.process_time() - c0, time.perf_counter() - w0
        llvm, passes, funcs = _analyse(lis.buffer)
        front = sum(passes.values())
        all_passes.update(passes)
        all_funcs.update(funcs)
        tot.update(cpu=cpu, front=front, llvm=llvm, wall=wall)
        print(f"{name:48s} {cpu:7.1f} {front:7.1f} {llvm:7.1f} {wall:7.1f}", flush=True)
    print(f"{'total':48s} {tot['cpu']:7.1f} {tot['front']:7.1f} {tot['llvm']:7.1f} {tot['wall']:7.1f}")
    print(f"load average {os.getloadavg()[0]:.2f}")
    if args.passes:
        print("\nfront-end CPU per pass (s)")
        for p, s in all_passes.most_common(15):
            print(f"  {p:40s} {s:7.1f}")
    if args.top:
        print("\nfront-end CPU per function (s, exclusive)")
        for f, s in all_funcs.most_common(args.top):
            print(f"  {f:40s} {s:7.1f}")


if __name__ == "__main__":
    sys.exit(main())

"""Compile the Numba kernels ahead of time, into their on-disk cache.

``pip install`` runs this once, while it builds the package (``setup.py``), so
the compiled code ships inside the installed package and a user's first
:func:`~quartercar.simulate` loads it in about half a second instead of
compiling it. Run it yourself after an editable install, or on a machine with
another CPU type (Numba keys its cache on the CPU and its features and then
compiles afresh)::

    python -m quartercar.precompile

Each entry point takes its mode (storing or metrics only) as a run-time flag,
and the single-run and the batch entry points call the same compiled
integrator, so each entry point has one compiled signature per parameter layout
(memoryless laws: 1-D; laws with a state or a table: 2-D, see
:mod:`.kernels.laws`). The two layouts compile in two processes at once.
``tests/test_precompile.py`` checks that the paper study, sweeps, frequency
responses and the damper rig then compile nothing.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

import numpy as np

#: the parameter layouts (:mod:`.kernels.laws`), compiled by one process each
PARTS = ("memoryless", "stateful")


def _entry_points():
    from .kernels import dyno as kdyno
    from .kernels import integrator as ki
    from .kernels import roads as kroads

    return ki.integrate_one, ki.integrate_batch, kroads.road_eval_many, kdyno.drive  # integrate: their callee


def precompile(part: str = "all", progress=None) -> dict[str, int]:
    """Compile (or load) every kernel entry point the public API uses.

    Parameters
    ----------
    part : {"all", "memoryless", "stateful"}
        The laws of one parameter layout, or both.
    progress : callable, optional
        Called with a short label before each group of entry points is compiled.

    Returns
    -------
    dict
        Number of compiled signatures per entry point.
    """
    from . import QuarterCar, batch, dampers, dyno, roads, simulate

    if part not in PARTS + ("all",):
        raise ValueError(f"The parameter 'part' must be one of all, {', '.join(PARTS)} (got {part!r}).")
    say = progress or (lambda label: None)
    car = QuarterCar.paper()
    road = roads.paper_bump()
    laws = {"memoryless": dampers.Linear(1000.0), "stateful": dampers.Maxwell([0.0, 1000.0], 1e5)}
    for name in PARTS if part == "all" else (part,):
        law = laws[name]
        say(f"the integrator, {name} laws (simulate)")
        simulate(car, law, road, t_end=0.5)
        say(f"the batch kernel, {name} laws (simulate_batch, sweeps)")
        # through run_packed, as simulate_batch does (which would also need pandas in the
        # build environment for its frame of metrics), both modes
        batch.run_packed(batch.pack(car, [law, law], road), 0.5, store=True)
        say(f"the damper rig, {name} laws")
        dyno.sine_test(law, 0.01, 1.0, samples_per_cycle=200)  # the virtual damper rig, identification
    road.displacement(np.linspace(0.0, 1.0, 5))
    car.state_matrices(1000.0)  # the linear model's matrices (the kernels' Eq. 6-7)
    return {d.__name__: len(d.signatures) for d in _entry_points()}


def main(argv: list[str] | None = None) -> int:
    """``python -m quartercar.precompile [--jobs N]`` (default: 2 processes if there
    are 2 cores or more); a line per step on stderr."""
    argv = sys.argv[1:] if argv is None else argv
    t0 = time.perf_counter()

    def say(label):
        print(f"quartercar: compiling {label} ({time.perf_counter() - t0:.0f} s)", file=sys.stderr, flush=True)

    jobs = min(2, os.cpu_count() or 1)
    if argv[:1] == ["--jobs"] and len(argv) == 2 and argv[1].isdigit():
        jobs = int(argv[1])
    elif argv[:1] == ["--part"] and len(argv) == 2:
        precompile(argv[1], say)
        return 0
    elif argv:
        print("usage: python -m quartercar.precompile [--jobs N]", file=sys.stderr)
        return 2
    if jobs > 1:
        procs = [subprocess.Popen([sys.executable, "-m", "quartercar.precompile", "--part", p]) for p in PARTS]
        for proc in procs:
            proc.wait()  # a failed part is compiled by the last pass (or raises there)
    n = precompile("all", None if jobs > 1 else say)
    print(f"quartercar: kernels compiled in {time.perf_counter() - t0:.0f} s ({n})", file=sys.stderr, flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

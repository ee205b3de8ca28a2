"""Compile the Numba kernels ahead of time, into their on-disk cache.

``pip install`` runs this once, while it builds the package (``setup.py``), so
the compiled code ships inside the installed package and a user's first
:func:`~quartercar.simulate` loads it in about half a second instead of
compiling it (about 30 s for a memoryless law, 50 s for the first law with a state,
on the 2-core machine of the README's figures). Run it yourself after an editable install, or on a
machine with another CPU type (Numba keys its cache on the CPU and its features
and then compiles afresh)::

    python -m quartercar.precompile

Each call below reaches one compiled entry point with the argument types the
public API gives it; ``tests/test_precompile.py`` checks that the paper study,
sweeps, frequency responses and the damper rig then compile nothing.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

import numpy as np

# One compiled integrator per parameter layout (the storing and the metrics-only
# modes share it), and the 2-D layout's, with the stateful laws, takes the longest:
# two processes at once compile one layout each, the 1-D one with the rest; a last
# pass in one process then loads both (and compiles what failed).
PARTS = ("memoryless", "stateful")


def precompile(part: str = "all") -> dict[str, int]:
    """Compile (or load) every kernel entry point the public API uses.

    Parameters
    ----------
    part : {"all", "memoryless", "stateful"}
        ``"memoryless"``: the kernels of the 1-D parameter layout (memoryless laws:
        :func:`~quartercar.simulate`, batches), roads, the linear model's matrices
        and the damper rig; ``"stateful"``: those of the 2-D layout (laws with a
        state or a table); ``"all"``: both.

    Returns
    -------
    dict
        Number of compiled signatures per entry point.
    """
    from . import QuarterCar, batch, dampers, dyno, roads, simulate
    from .kernels import dyno as kdyno
    from .kernels import folding as kfolding
    from .kernels import integrator as ki
    from .kernels import roads as kroads

    if part not in PARTS + ("all",):
        raise ValueError(f"The parameter 'part' must be one of all, {', '.join(PARTS)} (got {part!r}).")
    car = QuarterCar.paper()
    road = roads.paper_bump()
    law = dampers.Linear(1000.0)
    hyst = dampers.Maxwell([0.0, 1000.0], 1e5)  # laws with a state or a table: 2-D parameter layout
    layouts = []
    if part in ("all", "memoryless"):
        layouts.append((law, [law, dampers.Polynomial([0.0, 1000.0])]))
        road.displacement(np.linspace(0.0, 1.0, 5))  # Road.displacement / velocity
        car.state_matrices(1000.0)  # the linear model's matrices (the kernels' Eq. 6-7)
        # the virtual damper rig and the identification of hysteretic laws (small: with this part)
        dyno.sine_test(law, 0.01, 1.0, samples_per_cycle=200)
        dyno.sine_test(hyst, 0.01, 1.0, samples_per_cycle=200)
        # metrics() of a stored result and the fold of a storing batch's histories (one signature
        # each for both layouts: with this part, off the long pole)
        simulate(car, law, road, t_end=0.5).metrics()
        batch.run_packed(batch.pack(car, [law], road), 0.5, store=True)
    if part in ("all", "stateful"):
        layouts.append((hyst, [hyst, hyst]))
    for single, laws in layouts:
        simulate(car, single, road, t_end=0.5)  # simulate(): the integrator, storing
        # simulate_batch / sweeps, through run_packed as simulate_batch calls it (which would
        # also need pandas in the build environment for its frame of metrics): the same
        # integrator inside the batch loop, in both modes
        packed = batch.pack(car, laws, road)
        batch.run_packed(packed, 0.5)
        batch.run_packed(packed, 0.5, store=True, metrics=False)
    return {d.__name__: len(d.signatures) for d in (ki.integrate, ki.integrate_batch, kroads.road_eval_many,
                                                    kdyno.drive, kfolding.fold_histories, kfolding.fold_result)}


def main(argv: list[str] | None = None) -> int:
    """``python -m quartercar.precompile [--jobs N]`` (default: 2 processes if
    there are 2 cores or more)."""
    argv = sys.argv[1:] if argv is None else argv
    jobs = min(2, os.cpu_count() or 1)
    if argv[:1] == ["--jobs"] and len(argv) == 2 and argv[1].isdigit():
        jobs = int(argv[1])
    elif argv[:1] == ["--part"] and len(argv) == 2:
        precompile(argv[1])
        return 0
    elif argv:
        print("usage: python -m quartercar.precompile [--jobs N]", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    if jobs > 1:
        procs = [subprocess.Popen([sys.executable, "-m", "quartercar.precompile", "--part", p]) for p in PARTS]
        for proc in procs:
            proc.wait()  # a failed part is compiled by the last pass (or raises there)
    n = precompile()
    print(f"quartercar: kernels compiled in {time.perf_counter() - t0:.1f} s ({n})", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

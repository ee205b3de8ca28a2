"""The kernels compiled at install time (quartercar.precompile) cover the public API,
and an installed package ships them."""

import json
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import pytest

import quartercar

_REPORT = """
import json
from quartercar.kernels import dyno as kd, folding as kf, integrator as ki, roads as kr
print(json.dumps({d.__name__: sorted(map(str, d.signatures))
                  for d in (ki.integrate, ki.integrate_batch, kr.road_eval_many, kd.drive, kf.fold_histories,
                            kf.fold_result)}))
"""

# every law kind, every road kind, both initial states, gravity, the fixed-step
# and the exact options, batches in all three modes, the stepped sine, the rig,
# the paper study and a sweep: what users call
_WORKLOAD = """
import numpy as np
import quartercar as qc
from quartercar import dampers as D, roads as R, scenario, frequency, dyno
from quartercar.studies import paper

car = qc.QuarterCar.paper()
laws = [D.Linear(1500.0), D.Piecewise.paper(c_c2=1000.0), D.Piecewise.paper(c_c2=1000.0, form="continuous"),
        D.Polynomial.paper(), D.Lookup([-1.0, 0.0, 1.0], [-800.0, 0.0, 1500.0]),
        D.Maxwell.paper(k_h=2e5), D.BoucWen([0.0, 1200.0], 50.0, 0.5, 0.5),
        D.HysteresisTable([-0.05, 0.05], [-1.0, 1.0], [[-900.0, 900.0], [-1000.0, 1000.0]])]
roads = [R.paper_bump(), R.adams_step_bump(), R.step(0.1, 0.02), R.sine(0.01, 2.0),
         R.sampled([0.0, 0.5, 1.0], [0.0, 0.01, 0.0])]
opts = [qc.SolverOptions(), qc.SolverOptions(fixed_step=1e-4), qc.SolverOptions(exact_linear=False)]
for law in laws:
    for road in roads:
        qc.simulate(car, law, road, t_end=0.3)
    for o in opts:
        qc.simulate(car, law, roads[0], t_end=0.3, solver=o, initial="equilibrium", gravity=True).metrics(window=(0.0, 0.2))
qc.simulate_batch(car, laws, roads[0], t_end=0.3)
qc.simulate_batch(car, laws, roads[1], t_end=0.3, store=True, store_from=0.1)
qc.simulate_batch(car, laws[:2], roads[0], t_end=0.3, store=True, metrics=False)
qc.simulate_batch(car, laws[0], roads, t_end=0.3, on_error="nan")
qc.simulate_batch(car, laws[:2], roads[0], t_end=1.2, dt_out=2e-3, metrics=["a_w", "rms_body_acc"])
qc.simulate(car, laws[0], roads[0], t_end=0.3, t_eval=[0.0, 0.1, 0.25]).metrics()
frequency.stepped_sine(car, laws[3], [1.0, 2.0], samples_per_period=32, measure_periods=2, min_settle_periods=2)
for law in laws:
    dyno.sine_test(law, 0.02, 1.5, samples_per_cycle=100)
    roads[0].displacement(np.linspace(0.0, 1.0, 11))
paper.run_study(scenario.load(scenario.builtin("paper")), identify=False)
"""


def _signatures(code: str) -> dict[str, set[str]]:
    done = subprocess.run([sys.executable, "-c", code + _REPORT], capture_output=True, text=True, timeout=1800)
    assert done.returncode == 0, done.stderr[-2000:]
    return {k: set(v) for k, v in json.loads(done.stdout.strip().splitlines()[-1]).items()}


def test_precompile_covers_the_public_api():
    """Every signature the public API reaches is one precompile() compiles, so an
    installed package compiles nothing on first use."""
    made = _signatures("from quartercar.precompile import precompile\nprecompile()\n")
    used = _signatures(_WORKLOAD)
    for name, sigs in used.items():
        assert sigs, f"the workload did not reach {name}"
        assert sigs <= made[name], f"{name}: not precompiled: {sorted(sigs - made[name])}"


def _installed_files() -> list | None:
    try:
        dist = metadata.distribution("quartercar")
    except metadata.PackageNotFoundError:
        return None
    files = dist.files or []
    init = [f for f in files if str(f).replace("\\", "/") == "quartercar/__init__.py"]
    if not init or Path(dist.locate_file(init[0])).resolve() != Path(quartercar.__file__).resolve():
        return None  # running from a source tree or an editable install
    return files


def test_installed_package_ships_the_compiled_kernels():
    files = _installed_files()
    if files is None:
        pytest.skip("quartercar is imported from a source tree, not from an installed wheel")
    names = {Path(str(f)).name for f in files if "kernels/__pycache__" in str(f).replace("\\", "/")}
    # compiled signatures (one data file each) that the build must have shipped: the
    # integrator in both parameter layouts (each serves both modes, single runs and
    # batches); the batch kernel in both layouts; the road; the rig in both layouts
    for entry, n_sigs in (("integrator.integrate-", 2), ("integrator.integrate_batch-", 2),
                          ("roads.road_eval_many-", 1), ("dyno.drive-", 2)):
        data = [n for n in names if n.startswith(entry) and n.endswith(".nbc")]
        assert len(data) >= n_sigs, f"the wheel has {len(data)} compiled signatures of {entry} (expected {n_sigs})"
        assert any(n.startswith(entry) and n.endswith(".nbi") for n in names)
    assert "kernel-sources.sha256" in names

"""Damper optimisation against a brute-force grid search; Pareto front against
pairwise dominance; the optimise CLI and its plot."""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import PKG_PATH, drawn_png, interrupt_chunks

import quartercar as qc
from quartercar.errors import InputError
from quartercar.studies import optimise as opt
from quartercar.studies import sweep as sw

ROOT = Path(__file__).resolve().parents[1]


def test_pareto_front_matches_pairwise_dominance():
    rng = np.random.default_rng(3)
    x = np.round(rng.uniform(0, 1, 400), 2)  # rounding makes ties
    y = np.round(rng.uniform(0, 1, 400), 2)
    x[5], y[5] = np.nan, 0.0
    front = opt.pareto_front(x, y)
    ok = np.isfinite(x) & np.isfinite(y)
    expected = []
    for i in np.nonzero(ok)[0]:
        dominated = np.any(ok & (x <= x[i]) & (y <= y[i]) & ((x < x[i]) | (y < y[i])))
        first_copy = not np.any(ok[:i] & (x[:i] == x[i]) & (y[:i] == y[i]))
        if not dominated and first_copy:
            expected.append(i)
    assert sorted(front.tolist()) == expected
    assert np.all(np.diff(x[front]) > 0) and np.all(np.diff(y[front]) < 0)


def test_batch_evaluator_agrees_with_simulate_and_caches():
    base = sw.Base.paper("linear")
    ev = opt.BatchEvaluator(base, ["c_s", "k_s"])
    x = np.array([[1500.0, 20000.0], [4000.0, 30000.0], [1500.0, 20000.0]])
    m = ev(x)
    assert ev.evaluations == 2 and ev.calls == 1
    np.testing.assert_array_equal(m[0], m[2])
    r = qc.simulate(qc.QuarterCar(476.0, 50.0, 30000.0, 220000.0), qc.dampers.Linear(4000.0), base.road).metrics()
    j = opt.METRIC_COLUMNS.index("rms_body_acc")
    assert m[1, j] == pytest.approx(r["rms_body_acc"], rel=1e-9)
    ev(x[:2])
    assert ev.evaluations == 2 and ev.calls == 1


def test_constrained_optimum_matches_grid_search():
    """Linear damper: less damping lowers the RMS body acceleration but raises the
    suspension deflection, so the deflection limit is active; DE must find the
    best feasible c_s of a fine grid (independent brute force)."""
    base = sw.Base.paper("linear")
    limit = 0.085  # m; the paper's c_s = 3500 gives 0.0759 m
    grid = np.linspace(500.0, 6000.0, 221)
    ev = opt.BatchEvaluator(base, ["c_s"])
    m = ev(grid[:, None])
    jo, jl = opt.METRIC_COLUMNS.index("rms_body_acc"), opt.METRIC_COLUMNS.index("peak_abs_susp_defl")
    feas = m[:, jl] <= limit
    assert feas.any() and not feas.all()  # the limit bites
    best = np.argmin(np.where(feas, m[:, jo], np.inf))
    res = opt.optimise(base, {"c_s": (500.0, 6000.0)}, "rms_body_acc", {"peak_abs_susp_defl": limit},
                       seed=1, popsize=12, maxiter=40, tol=1e-6)
    assert res.feasible and res.metrics["peak_abs_susp_defl"] <= limit
    assert res.value <= m[best, jo] * (1 + 1e-9)
    assert abs(res.x[0] - grid[best]) <= grid[1] - grid[0]
    assert res.metrics["peak_abs_susp_defl"] == pytest.approx(limit, rel=2e-3)  # on the constraint
    assert res.batch_calls <= 41  # one batch per generation (+ the initial population)
    assert res.evaluations <= 12 * 41


def test_unconstrained_polynomial_coefficient():
    base = sw.Base.paper("polynomial")
    res = opt.optimise(base, {"a1": (200.0, 3000.0)}, "peak_body_acc", seed=0, popsize=8, maxiter=40, tol=1e-9)
    grid = np.linspace(200.0, 3000.0, 57)
    m = opt.BatchEvaluator(base, ["a1"])(grid[:, None])[:, opt.METRIC_COLUMNS.index("peak_body_acc")]
    assert res.value <= m.min() * (1 + 1e-9)


def test_bad_optimise_inputs():
    base = sw.Base.paper("linear")
    with pytest.raises(InputError, match="'objective' must be a metric column"):
        opt.optimise(base, {"c_s": (500.0, 6000.0)}, "comfort")
    with pytest.raises(InputError, match="'parameters.c_s.max' must be greater"):
        opt.optimise(base, {"c_s": (6000.0, 500.0)})
    with pytest.raises(InputError, match="'parameters.c_r1' is unknown"):
        opt.optimise(base, {"c_r1": (1.0, 2.0)})


def test_optimise_cli_writes_optimum_pareto_and_plot(tmp_path):
    spec = tmp_path / "o.toml"
    spec.write_text((ROOT / "examples" / "optimise_piecewise.toml").read_text()
                    .replace("maxiter = 40", "maxiter = 4").replace("samples = 2000", "samples = 60")
                    .replace("popsize = 10", "popsize = 3"))
    env = {"PYTHONPATH": PKG_PATH, "PATH": "/usr/bin:/bin"}
    r = subprocess.run([sys.executable, "-m", "quartercar", "optimise", str(spec), "--out", str(tmp_path / "o"),
                        "--no-progress"], capture_output=True, text=True, env=env, timeout=300)
    doc = tomllib.loads((tmp_path / "o" / "optimum.toml").read_text())
    assert r.returncode == (0 if doc["result"]["feasible"] else 1), r.stderr
    assert f"feasible: {doc['result']['feasible']}" in r.stdout
    law = qc.dampers.from_dict(doc["damper"])
    assert isinstance(law, qc.dampers.Piecewise)
    m = qc.simulate(qc.QuarterCar(**doc["car"]), law, qc.roads.paper_bump()).metrics()
    assert doc["result"]["value"] == pytest.approx(m["rms_body_acc"], rel=1e-12)
    assert doc["result"]["feasible"] == (m["peak_abs_susp_defl"] <= 0.08 and m["peak_abs_tyre_force"] <= 5158.0)
    f = pd.read_csv(tmp_path / "o" / "pareto.csv")
    assert len(f) == 60 and list(f.columns[:5]) == ["c_r1", "c_r2", "c_c1", "c_c2", "pareto"]
    front = np.nonzero(f["pareto"].to_numpy())[0]
    np.testing.assert_array_equal(np.sort(front), np.sort(opt.pareto_front(f["rms_body_acc"], f["peak_abs_susp_defl"])))
    drawn_png(tmp_path / "o" / "pareto.png", aspect=(1.1, 1.8))


def test_optimise_spec_errors(tmp_path):
    text = (ROOT / "examples" / "optimise_piecewise.toml").read_text()
    for bad, msg in ((text.replace('objective = "rms_body_acc"', 'objective = "comfort"'), "optimise.objective"),
                     (text.replace("peak_abs_susp_defl = 0.08 ", "susp = 0.08 "), "optimise.limits.susp"),
                     (text.replace("[parameters.c_c2]", "[parameters.c_c9]"), "parameters.c_c9"),
                     (text.replace("maxiter = 40", "maxiter = 0"), "optimise.maxiter")):
        p = tmp_path / "bad.toml"
        p.write_text(bad)
        with pytest.raises(InputError, match=msg.replace(".", r"\.")):
            opt.load_optimise_spec(p)


# --------------------------------------------------------------------------- failed evaluations
def test_a_failed_evaluation_is_nan_and_counted():
    """c_s = 1e20 on the exact linear path ends with status 0 but NaN RMS and a
    1e114 m/s^2 peak: every metric of that vector is NaN, so it is infeasible."""
    ev = opt.BatchEvaluator(sw.Base.paper("linear"), ["c_s"])
    m = ev(np.array([[3500.0], [1e20]]))
    assert np.isfinite(m[0]).all() and np.isnan(m[1]).all()
    assert ev.failed == 1 and ev.evaluations == 2


def test_optimisation_where_every_variant_fails_is_an_error_not_an_optimum(tmp_path):
    """k_t = 1e45..1e50 N/m: every run of the exact linear path gives NaN metrics."""
    base = sw.Base.paper("linear")
    with pytest.raises(qc.SimulationError, match="no variant that runs: all 12 evaluated variants failed"):
        opt.optimise(base, {"k_t": (1e45, 1e50)}, "peak_body_acc", seed=0, popsize=6, maxiter=1)
    spec = tmp_path / "o.toml"
    spec.write_text('[base]\nscenario = "paper"\ndamper = "linear"\n[parameters.k_t]\nmin = 1e45\nmax = 1e50\n'
                    "[optimise]\npopsize = 4\nmaxiter = 1\n")
    env = {"PYTHONPATH": PKG_PATH, "PATH": "/usr/bin:/bin"}
    r = subprocess.run([sys.executable, "-m", "quartercar", "optimise", str(spec), "--out", str(tmp_path / "o"),
                        "--no-progress"], capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 1 and len(r.stderr.strip().splitlines()) == 1 and "no variant that runs" in r.stderr
    assert not (tmp_path / "o" / "optimum.toml").exists() and "feasible: True" not in r.stdout


def test_partly_failing_bounds_find_the_finite_optimum():
    """Bounds reaching c_s = 1e20: the failed part of the range is infeasible, the
    optimum lies where runs succeed and agrees with a single run."""
    base = sw.Base.paper("linear")
    res = opt.optimise(base, {"c_s": (500.0, 1e20)}, "rms_body_acc", seed=1, popsize=8, maxiter=5)
    assert res.feasible and np.isfinite(res.value)
    m = qc.simulate(qc.QuarterCar.paper(), qc.dampers.Linear(res.x[0]), base.road).metrics()
    assert res.value == pytest.approx(m["rms_body_acc"], rel=1e-12)


def test_non_finite_check_run_is_not_feasible(monkeypatch):
    class Nan:
        def metrics(self, window=None):
            return {c: float("nan") for c in opt.METRIC_COLUMNS}

    monkeypatch.setattr(opt, "simulate", lambda *a, **k: Nan())
    res = opt.optimise(sw.Base.paper("linear"), {"c_s": (500.0, 6000.0)}, seed=0, popsize=4, maxiter=1)
    assert not res.feasible and "non-finite" in res.message


def test_an_interrupted_optimisation_leaves_no_partial_set(tmp_path, monkeypatch):
    """The optimum is found, then the Pareto sweep is interrupted: nothing appears in
    --out; a rerun resumes the sweep from its chunks and moves the whole set into place."""
    spec = tmp_path / "o.toml"
    spec.write_text((ROOT / "examples" / "optimise_piecewise.toml").read_text()
                    .replace("maxiter = 40", "maxiter = 2").replace("samples = 2000", "samples = 30")
                    .replace("popsize = 10", "popsize = 2") + "chunk_size = 10\n")
    s = opt.load_optimise_spec(spec)
    assert s.pareto is not None and s.pareto.chunk_size == 10
    out = tmp_path / "o"
    _, real = interrupt_chunks(monkeypatch, 2)
    with pytest.raises(KeyboardInterrupt):
        opt.run_optimise_spec(s, out, progress=False)
    assert sorted(p.name for p in out.iterdir()) == [".partial"]  # no optimum.toml without its Pareto files
    monkeypatch.setattr(sw, "run_chunk", real)
    res, frame, _ = opt.run_optimise_spec(s, out, progress=False)
    assert sorted(p.name for p in out.iterdir()) == ["optimum.toml", "pareto.csv", "pareto.png"]
    assert len(pd.read_csv(out / "pareto.csv")) == 30 == len(frame)
    assert tomllib.loads((out / "optimum.toml").read_text())["result"]["value"] == res.value


def test_optimise_out_that_is_an_input_or_a_file_is_refused(tmp_path):
    env = {"PYTHONPATH": PKG_PATH, "PATH": "/usr/bin:/bin"}
    d = tmp_path / "o"
    d.mkdir()
    spec = d / "optimum.toml"  # the spec sits where the optimum would be written
    text = (ROOT / "examples" / "optimise_linear_sine.toml").read_text()
    spec.write_text(text)
    r = subprocess.run([sys.executable, "-m", "quartercar", "optimise", str(spec), "--out", str(d)],
                       capture_output=True, text=True, env=env, timeout=300)
    assert r.returncode == 2 and "would overwrite the input" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert spec.read_text() == text
    f = tmp_path / "file"
    f.write_text("mine")
    with pytest.raises(InputError, match="'--out' must be a folder"):
        opt.run_optimise_spec(opt.load_optimise_spec(ROOT / "examples" / "optimise_linear_sine.toml"), f)
    assert f.read_text() == "mine"


def test_a_fifo_spec_is_refused_without_waiting_for_a_writer(tmp_path):
    """The spec is read with the bounded reader: a FIFO with no writer is refused at once."""
    import os
    import threading

    from quartercar.errors import InputError

    p = tmp_path / "o.toml"
    os.mkfifo(p)
    got = []

    def load():
        try:
            opt.load_optimise_spec(p)
        except InputError as e:
            got.append(str(e))

    t = threading.Thread(target=load, daemon=True)
    t.start()
    t.join(20)
    assert not t.is_alive() and len(got) == 1 and f"The spec file '{p}' is not a regular file" in got[0]

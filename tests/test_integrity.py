"""Issue 21/15/16 for the run entry points: no wrong number reported as success, bounded
grids, Ctrl-C, chattering on a band edge, declared result fields."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import quartercar as qc
from quartercar.errors import InputError, SimulationError
from quartercar.kernels import integrator as ki
from quartercar.simulate import MAX_GRID_POINTS, MAX_OUTPUT_BYTES, SimulationResult
from conftest import PKG_PATH

PAPER = qc.QuarterCar.paper()


# --------------------------------------------------------------- wrong numbers as success
DIVERGING = {
    "k_t=1e50": dict(car=qc.QuarterCar(476.0, 50.0, 26400.0, 1e50)),
    "k_s=1e50": dict(car=qc.QuarterCar(476.0, 50.0, 1e50, 220000.0)),
    "gravity=1e306": dict(kw=dict(gravity=1e306)),
    "gravity=1e306 equilibrium": dict(kw=dict(gravity=1e306, initial="equilibrium")),
    "y0=1e308": dict(kw=dict(y0=[1e308, 0.0, 0.0, 0.0])),
}


@pytest.mark.parametrize("exact", [True, False])
@pytest.mark.parametrize("case", sorted(DIVERGING))
def test_diverging_inputs_raise_on_every_path(case, exact):
    spec = DIVERGING[case]
    with pytest.raises(SimulationError, match="diverged|non-finite|too stiff"):
        qc.simulate(spec.get("car", PAPER), qc.dampers.Linear(1500.0), qc.roads.paper_bump(), 2.0,
                    solver=qc.SolverOptions(exact_linear=exact), **spec.get("kw", {}))


def test_huge_linear_damping_is_a_locked_damper_or_an_error():
    """``Linear(1e20)`` locks the damper: body and wheel move as one mass on the tyre
    (closed form below); the run must either give that or fail, never NaN or more."""
    try:
        res = qc.simulate(PAPER, qc.dampers.Linear(1e20), qc.roads.paper_bump(), 3.0)
    except SimulationError:
        return
    m = PAPER.m_s + PAPER.m_u
    sol = solve_ivp(lambda t, y: [y[1], PAPER.k_t * (float(qc.roads.paper_bump().displacement(t)[0]) - y[0]) / m],
                    (0.0, 3.0), [0.0, 0.0], t_eval=res.t, rtol=1e-11, atol=1e-13, max_step=1e-3)
    assert np.all(np.isfinite(res.data))
    assert np.max(np.abs(res.body_disp - sol.y[0])) < 1e-6 * np.max(np.abs(sol.y[0]))


def test_growing_state_is_refused_long_before_overflow():
    """Negative damping grows the state without bound: the run fails when it leaves the
    physical range (10 km), not at 1e204 m or at overflow."""
    law = qc.dampers.Polynomial([0.0, -3000.0])
    with pytest.raises(SimulationError, match="diverged") as e:
        qc.simulate(PAPER, law, qc.roads.paper_bump(), 200.0, dt_out=0.01)
    assert "limit 10000 m" in str(e.value) or "limit 10000 m/s" in str(e.value)


def test_batch_row_fails_with_status_and_reason():
    cars = [PAPER, qc.QuarterCar(476.0, 50.0, 26400.0, 1e50), PAPER]
    res = qc.simulate_batch(cars, qc.dampers.Linear(1500.0), qc.roads.paper_bump(), 2.0, on_error="nan")
    status = res.info[:, ki.INFO_STATUS]
    assert status[0] == 0 and status[2] == 0 and status[1] != 0
    reasons = res.reasons()
    assert reasons[0] == "" and "diverged" in reasons[1]
    assert res.metrics.iloc[1].isna().all() and res.metrics.iloc[0].notna().all()
    with pytest.raises(SimulationError, match="Variant 1 .*diverged"):
        qc.simulate_batch(cars, qc.dampers.Linear(1500.0), qc.roads.paper_bump(), 2.0)


@pytest.mark.parametrize("make", [
    lambda: qc.QuarterCar(m_s=True, m_u=50, k_s=26400, k_t=220000),
    lambda: qc.QuarterCar(476, 50, 26400, 220000, c_t=False),
    lambda: qc.dampers.Linear(True),
    lambda: qc.SolverOptions(rtol=True),
    lambda: qc.SolverOptions(max_steps=True),
    lambda: qc.SolverOptions(exact_linear="no"),
    lambda: qc.simulate(PAPER, qc.dampers.Linear(1500.0), qc.roads.paper_bump(), True),
])
def test_booleans_are_not_numbers(make):
    with pytest.raises(InputError, match="The parameter '"):
        make()


# --------------------------------------------------------------- chattering on a band edge
def _piecewise_rhs(car, law, road, g):
    """Eq. 6-7 with gravity and the piecewise law written out (bands of ``law``)."""
    ms, mu, ks, kt, ct = car.as_array()
    c_r, c_c = law.rebound, law.compression
    b_r, b_c = law.rebound_breakpoints[0], law.compression_breakpoints[0]

    def force(v):
        if v >= 0.0:
            return (c_r[0] if v < b_r else c_r[1]) * v
        return (c_c[0] if v > -b_c else c_c[1]) * v

    def f(t, y):
        xs, vs, xu, vu = y
        xr = float(road.displacement(t)[0])
        fd = force(vs - vu)
        ft = kt * (xr - xu)
        return [vs, (-ks * (xs - xu) - fd) / ms - g, vu, (ks * (xs - xu) + ft + fd) / mu - g]

    return f


def test_band_edge_at_rest_slides_instead_of_chattering():
    """At rest under gravity the damper sits on its band edge v = 0: the run slides along it in a
    few dozen switches, where chattering would locate millions of crossings."""
    law = qc.dampers.Piecewise((5789.0, 1875.0), (4164.0, 643.0))
    road = qc.roads.paper_bump()
    t0 = time.perf_counter()
    res = qc.simulate(PAPER, law, road, 10.0, initial="equilibrium", gravity=True)
    assert time.perf_counter() - t0 < 5.0
    assert res.stats["segment_switches"] < 1000
    g = qc.vehicle.STANDARD_GRAVITY
    y0 = [res.body_disp[0], 0.0, res.wheel_disp[0], 0.0]
    rhs = _piecewise_rhs(PAPER, law, road, g)
    # reference: solve_ivp interval by interval between the road's breakpoints
    edges = np.unique(np.concatenate([[0.0], road.breakpoints(), [10.0]]))
    edges = edges[edges <= 10.0]
    ys = []
    y = np.array(y0)
    for a, b in zip(edges[:-1], edges[1:]):
        te = res.t[(res.t >= a) & ((res.t < b) | (b == 10.0))]
        sol = solve_ivp(rhs, (a, b), y, method="DOP853", t_eval=te, rtol=1e-12, atol=1e-14, max_step=2e-3)
        ys.append(sol.y)
        y = sol.y[:, -1] if te.size and te[-1] == b else solve_ivp(rhs, (a, b), y, method="DOP853", rtol=1e-12,
                                                                   atol=1e-14, max_step=2e-3).y[:, -1]
    ref = np.concatenate(ys, axis=1)
    scale = np.max(np.abs(ref[0] - ref[0, 0]))
    err = np.max(np.abs(res.body_disp - ref[0]))
    assert err < 1e-7 * scale, err / scale  # 3.0e-8 reached


def test_crossings_per_second_are_capped():
    """A 60 kHz road makes the damper velocity cross its band edge 120,000 times a
    second, more than the cap: a clear error, not a run of hours."""
    road = qc.roads.sine(1e-3, 60000.0)
    with pytest.raises(SimulationError, match="switched band .* chatters"):
        qc.simulate(PAPER, qc.dampers.Piecewise.paper(643.0), road, 1.0, dt_out=1e-3)


# --------------------------------------------------------------- grid limits, max_steps
@pytest.mark.parametrize("t_end, dt_out, match", [
    (1e6, 1e-3, "points exceeds the limit"),
    (10.0, 1e-9, "points exceeds the limit"),
    (1e300, 1e-3, "points exceeds the limit"),
    (3e4, 1e-3, r"would need 3\.36 GB of memory"),  # 3e7 points x 14 columns x 8 bytes
])
def test_grid_beyond_the_limits_is_refused_up_front(t_end, dt_out, match):
    t0 = time.perf_counter()
    with pytest.raises(InputError, match=match):
        qc.simulate(PAPER, qc.dampers.Linear(1500.0), qc.roads.paper_bump(), t_end, dt_out=dt_out)
    assert time.perf_counter() - t0 < 0.5


def test_batch_grid_limits():
    n_store = MAX_OUTPUT_BYTES // (len(qc.RESULT_NAMES) * 8 * 10001) + 1  # one more 10 s history than the limit holds
    with pytest.raises(InputError, match="stored histories would need"):
        qc.simulate_batch(PAPER, [qc.dampers.Linear(1500.0)] * n_store, qc.roads.paper_bump(), 10.0, store=True)
    with pytest.raises(InputError, match="points exceeds the limit"):
        qc.simulate_batch(PAPER, qc.dampers.Linear(1500.0), qc.roads.paper_bump(), MAX_GRID_POINTS * 1e-3 * 1.01)


def test_cli_refuses_a_huge_grid_without_output(tmp_path):
    from quartercar.cli import main

    out = tmp_path / "run.csv"
    assert main(["simulate", "--t-end", "3e4", "--out", str(out)]) == 2
    assert not out.exists()


def test_max_steps_option():
    with pytest.raises(SimulationError, match="Too many steps"):
        qc.simulate(PAPER, qc.dampers.Polynomial([0.0, 1500.0, 0.0, 3000.0]), qc.roads.paper_bump(), 2.0,
                    solver=qc.SolverOptions(max_steps=50))
    res = qc.simulate(PAPER, qc.dampers.Polynomial([0.0, 1500.0, 0.0, 3000.0]), qc.roads.paper_bump(), 2.0,
                      solver=qc.SolverOptions(max_steps=10**6))
    assert res.stats["accepted_steps"] > 50


# --------------------------------------------------------------- Ctrl-C
def test_sigint_stops_a_long_simulate_with_exit_130_and_no_output(tmp_path):
    qc.simulate(PAPER, qc.dampers.Polynomial([0.0, 1500.0]), qc.roads.sine(0.01, 10.0), 1.0)  # warm cache
    sc = tmp_path / "long.toml"
    sc.write_text('[road]\ntype = "sine"\namplitude = 0.01\nfrequency = 10.0\n'
                  '[simulation]\nt_end = 1e6\ndt_out = 100.0\n'
                  '[damper]\ntype = "polynomial"\ncoefficients = [0.0, 1500.0, 0.0, 3000.0]\n')
    out = tmp_path / "run.csv"
    env = dict(os.environ, PYTHONPATH=PKG_PATH)
    # the child gets SIGINT's default disposition, as in test_sweep: a parent process that ignores
    # SIGINT passes SIG_IGN on, and Python then installs no KeyboardInterrupt handler
    proc = subprocess.Popen([sys.executable, "-m", "quartercar", "simulate", "--scenario", str(sc), "--out",
                             str(out)], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    import queue
    import threading

    lines = queue.Queue()  # stderr's lines as they come (a reader thread: no buffered line is missed)
    threading.Thread(target=lambda: [lines.put(ln) for ln in iter(proc.stderr.readline, "")], daemon=True).start()

    def next_line(timeout):
        try:
            return lines.get(timeout=timeout)
        except queue.Empty:
            return None

    ready = next_line(120.0)  # the progress report: the kernel is running (2 s after it started)
    assert ready is not None and ready.startswith("simulate: t = "), (ready, proc.poll())
    assert float(ready.split()[3]) > 0.0, ready  # the time the kernel wrote while it runs
    t0 = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    first = next_line(5.0)
    while first is not None and first.startswith("simulate: t = "):  # a report written before the signal
        first = next_line(5.0)
    assert first is not None, "no reaction to SIGINT within 5 s"
    stopped = time.perf_counter() - t0
    proc.wait(timeout=10)
    err = ready + first + "".join(iter(lambda: next_line(1.0) or "", ""))
    assert proc.returncode == 130, err
    assert stopped < 1.0, stopped  # the interpreter's shutdown afterwards is not the run's
    assert "interrupted" in first and "Traceback" not in err
    assert not out.exists() and not list(tmp_path.glob("*.part"))


# --------------------------------------------------------------- the result object
def test_result_quantities_are_declared_properties():
    res = qc.simulate(PAPER, qc.dampers.Linear(1500.0), qc.roads.paper_bump(), 1.0)
    for i, name in enumerate(qc.RESULT_NAMES):
        assert isinstance(SimulationResult.__dict__[name], property)
        assert name in dir(res)
        if name == "contact":  # a bool array from its 0/1 row
            assert res.contact.dtype == bool and np.array_equal(res.contact, res.data[i] != 0.0)
            continue
        assert getattr(res, name) is not None and np.shares_memory(getattr(res, name), res.data)
        assert np.array_equal(getattr(res, name), res.data[i])
    assert "__getattr__" not in SimulationResult.__dict__
    with pytest.raises(AttributeError):
        res.body_jerk  # noqa: B018


def test_final_state_only_equals_the_grid_run_at_t_end():
    for law in (qc.dampers.Linear(1500.0), qc.dampers.Polynomial([0.0, 1500.0, 0.0, 3000.0])):
        full = qc.simulate(PAPER, law, qc.roads.paper_bump(), 3.0)
        final = qc.simulate(PAPER, law, qc.roads.paper_bump(), 3.0, output="final")
        assert final.data.shape == (len(qc.RESULT_NAMES), 1) and final.t[0] == 3.0
        scale = np.max(np.abs(full.data), axis=1)
        assert np.all(np.abs(final.data[:, 0] - full.data[:, -1]) <= 1e-9 * scale + 1e-15)
    with pytest.raises(InputError, match="'dt_out' does not apply"):
        qc.simulate(PAPER, qc.dampers.Linear(1500.0), qc.roads.paper_bump(), 3.0, dt_out=0.01, output="final")
    with pytest.raises(InputError, match="'output' must be"):
        qc.simulate(PAPER, qc.dampers.Linear(1500.0), qc.roads.paper_bump(), 3.0, output="all")


def test_plot_labels_fit_their_axes(tmp_path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    res = qc.simulate(PAPER, qc.dampers.Linear(1500.0), qc.roads.paper_bump(), 2.0)
    axes = res.plot()
    fig = axes[0].figure
    fig.savefig(tmp_path / "plot.png")
    r = fig.canvas.get_renderer()
    boxes = [ax.yaxis.label.get_window_extent(r) for ax in axes]
    for ax, box in zip(axes, boxes):
        assert box.height <= ax.get_window_extent(r).height
    for a, b in zip(boxes[:-1], boxes[1:]):
        assert a.y0 >= b.y1  # no label runs into the one below
    plt.close(fig)


def test_metric_quantities_agree_with_the_kernel_without_importing_it():
    import ast

    from quartercar import metrics

    assert set(metrics.QUANTITIES) == set(ki.METRIC_NAMES)
    tree = ast.parse(Path(metrics.__file__).read_text())
    imported = [n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    assert not any(m and "kernels" in m for m in imported)
    src = Path(qc.batch.__file__).read_text()
    assert "_gravity" not in src


# --------------------------------------------------------------- Eq. 6-7 and the equilibrium, once
def test_state_matrices_are_eq_6_7():
    """The kernels' Eq. 6-7 (through vehicle.state_matrices) against the equations written here."""
    car = qc.QuarterCar(476.0, 50.0, 26400.0, 220000.0, c_t=150.0)
    c = 1800.0
    ms, mu, ks, kt, ct = car.as_array()
    a_ref = np.array([[0, 1, 0, 0], [-ks / ms, -c / ms, ks / ms, c / ms], [0, 0, 0, 1],
                      [ks / mu, c / mu, -(ks + kt) / mu, -(c + ct) / mu]])
    b_ref = np.array([[0, 0], [0, 0], [0, 0], [kt / mu, ct / mu]])
    a, b = car.state_matrices(c)
    assert np.allclose(a, a_ref, rtol=1e-15, atol=0) and np.allclose(b, b_ref, rtol=1e-15, atol=0)


def test_static_equilibrium_solves_the_static_equations():
    """x_s, x_u of the one equilibrium function against K x = F solved by NumPy."""
    from quartercar.simulate import initial_state, static_equilibrium

    car = qc.QuarterCar(476.0, 50.0, 26400.0, 220000.0)
    g, f0, x0 = 9.80665, 120.0, 0.013
    ms, mu, ks, kt, _ = car.as_array()
    xs, xu = np.linalg.solve([[ks, -ks], [-ks, ks + kt]], [-f0 - ms * g, f0 - mu * g + kt * x0])
    defl, xu_k = static_equilibrium(ms, mu, ks, kt, g, f0, x0)
    assert np.isclose(defl, xs - xu, rtol=1e-12) and np.isclose(xu_k, xu, rtol=1e-12)
    # vectorised, one variant per element, as a sweep packs them
    d2, u2 = static_equilibrium(np.array([ms, 2 * ms]), mu, ks, kt, g, f0, x0)
    assert d2[0] == defl and u2[0] == xu_k and d2[1] < defl
    road = qc.roads.sine(0.02, 1.0, phase=1.0)
    xr0 = float(road.displacement(0.0)[0])
    xs, xu = np.linalg.solve([[ks, -ks], [-ks, ks + kt]], [-f0 - ms * g, f0 - mu * g + kt * xr0])
    y = initial_state(car, qc.dampers.Lookup([-1.0, 0.0, 1.0], [-1000.0, f0, 1000.0]), road, "equilibrium", g)
    assert np.isclose(y[0], xs, rtol=1e-12) and np.isclose(y[2], xu, rtol=1e-12)


# --------------------------------------------------------------- progress of one long run
def test_run_progress_reports_the_simulated_time_outside_a_terminal():
    import io

    from quartercar.progress import TimeProgress

    now = [0.0]
    stream = io.StringIO()  # not a terminal: plain lines
    with TimeProgress(lambda: now[0], 40.0, "simulate", after=0.05, every=0.05, stream=stream):
        now[0] = 10.0
        time.sleep(0.3)
    first = stream.getvalue().splitlines()[0]
    assert first.startswith("simulate: t = 10 of 40 s (25.0 %, "), first
    quiet = io.StringIO()
    with TimeProgress(lambda: now[0], 40.0, "simulate", after=5.0, stream=quiet):  # a run shorter than `after`
        pass
    assert quiet.getvalue() == ""


def test_simulate_progress_is_quiet_for_a_short_run_and_checked(capfd):
    r = qc.simulate(PAPER, qc.dampers.Linear(1500.0), qc.roads.paper_bump(), 1.0, progress=True)
    assert r.t[-1] == 1.0 and capfd.readouterr().err == ""
    with pytest.raises(qc.InputError, match="'progress' must be True or False"):
        qc.simulate(PAPER, qc.dampers.Linear(1500.0), qc.roads.paper_bump(), 1.0, progress="yes")


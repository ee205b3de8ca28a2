"""Cross-check against the Exudyn multibody engine (issue: validate as the paper did with Adams).

CI installs the ``validate`` extra, so these tests run there; without Exudyn
they skip locally, unless ``CI`` is set, in which case a missing Exudyn fails.
"""

from __future__ import annotations

import math
import os
import sys

import numpy as np
import pandas as pd
import pytest
from scipy.integrate import solve_ivp

from quartercar import scenario
from quartercar.cli import main
from quartercar.studies import validate as v

if os.environ.get("CI"):
    import exudyn  # noqa: F401  (CI must have the extra: fail rather than skip)
else:
    pytest.importorskip("exudyn")

PAPER = scenario.load(scenario.builtin("paper"))
LAWS = ("linear", "piecewise", "polynomial")


@pytest.fixture(scope="module")
def full_paper():
    """Both engines on the whole paper case (10 s, Eq. 11 bump, Table 1 car)."""
    laws, skipped = v.split_laws(PAPER.dampers)
    assert set(LAWS) <= set(laws)
    comps = v.cross_check(PAPER.car, laws, PAPER.road, PAPER.t_end, dt_out=PAPER.dt_out, initial=PAPER.initial,
                          gravity=v.gravity_value(PAPER.gravity), solver=PAPER.solver)
    return {c.name: c for c in comps}


@pytest.mark.parametrize("name", LAWS)
def test_full_paper_case_agrees_within_half_a_percent(full_paper, name):
    c = full_paper[name]
    table = {r[0]: r for r in c.table}
    assert set(table) == set(v.METRICS)
    for metric, (_, model, ours, theirs, rel) in table.items():
        assert model == name
        assert math.isclose(rel, (theirs - ours) / abs(ours))
        assert abs(rel) < v.TOLERANCE, f"{name} {metric}: quartercar {ours:.6g}, Exudyn {theirs:.6g}"
    # the runs did something: the paper's orders of magnitude (Table 3)
    assert 4.0 < table["peak_body_acc"][2] < 12.0
    assert 0.04 < table["peak_body_disp"][2] < 0.1


@pytest.mark.parametrize("name", LAWS)
def test_exudyn_histories_obey_newton_and_the_law(full_paper, name):
    """Exudyn's node accelerations are m a = sum of its connector forces at the
    sampled state, its damper force is the law at its damper velocity, its base
    follows the road: the accelerations compared are consistent ones."""
    car, law = PAPER.car, PAPER.dampers[name]
    e = full_paper[name].exudyn
    spring = e.stats["spring_force"]
    np.testing.assert_allclose(spring, car.k_s * e.susp_defl, rtol=0, atol=1e-9 * car.k_s)
    np.testing.assert_allclose(e.damper_force, law.force(e.damper_vel), rtol=0, atol=1e-9)
    np.testing.assert_allclose(car.m_s * e.body_acc, -(spring + e.damper_force), rtol=0, atol=1e-6)
    np.testing.assert_allclose(car.m_u * e.wheel_acc, spring + e.damper_force + e.tyre_force, rtol=0, atol=1e-5)
    np.testing.assert_allclose(e.road, PAPER.road.displacement(e.t), rtol=0, atol=1e-12)
    assert e.stats["road_off_grid_calls"] < 1000


def test_whole_histories_agree(full_paper):
    """Beyond the metrics: the time histories coincide to a small fraction of their range."""
    for name, c in full_paper.items():
        for q in v.QUANTITIES:
            a, b = getattr(c.quartercar, q), getattr(c.exudyn, q)
            scale = np.max(np.abs(a))
            err = np.abs(b - a)
            # a force jump of the piecewise law (Eq. 1-2) crossed between the
            # engines' sample times moves single samples by up to jump/mass
            assert np.quantile(err, 0.999) < 2e-3 * scale, (name, q)
            assert np.sqrt(np.mean(err**2)) < 1e-3 * scale, (name, q)


def _eq11(t):
    """Eq. 11 written out again (independent of quartercar.roads): x_r and x_r'."""
    x = np.zeros_like(t)
    xd = np.zeros_like(t)
    for t0, t1, a in ((0.50, 0.75, 0.11), (3.00, 3.25, 0.055)):
        m = (t >= t0) & (t <= t1)
        x[m] = a * (1 - np.cos(8 * np.pi * t[m])) / 2
        xd[m] = a * 4 * np.pi * np.sin(8 * np.pi * t[m])
    return x, xd


def test_exudyn_linear_matches_scipy_state_space():
    """Third engine: Eq. 6-7 with the linear law through SciPy's DOP853,
    integrated piecewise between the bump's breakpoints."""
    car, t_end, dt = PAPER.car, 1.5, 1e-3
    e = v.simulate_exudyn(car, PAPER.dampers["linear"], PAPER.road, t_end, dt_out=dt)
    a_mat, b_mat = car.state_matrices(PAPER.dampers["linear"].c)

    def rhs(t, y):
        x, xd = _eq11(np.array([t]))
        return a_mat @ y + b_mat @ np.array([x[0], xd[0]])

    t_grid = np.arange(round(t_end / dt) + 1) * dt
    y = np.zeros(4)
    ys = []
    edges = [0.0, 0.5, 0.75, t_end]
    for k, (t0, t1) in enumerate(zip(edges[:-1], edges[1:])):
        sel = (t_grid >= t0) & ((t_grid < t1) if k < len(edges) - 2 else (t_grid <= t1))
        sol = solve_ivp(rhs, (t0, t1), y, method="DOP853", rtol=1e-11, atol=1e-13, t_eval=t_grid[sel],
                        dense_output=True)
        ys.append(sol.y)
        y = sol.sol(t1)
    ref = np.hstack(ys)
    np.testing.assert_allclose(e.body_disp, ref[0], rtol=0, atol=2e-4 * 0.0864)
    np.testing.assert_allclose(e.susp_defl, ref[0] - ref[2], rtol=0, atol=2e-4 * 0.0759)
    acc = np.array([rhs(t, ref[:, i]) for i, t in enumerate(t_grid)]).T
    np.testing.assert_allclose(e.body_acc, acc[1], rtol=0, atol=1e-3 * 10.56)
    np.testing.assert_allclose(e.wheel_acc, acc[3], rtol=0, atol=1e-3 * 32.8)


def test_cli_writes_table_plots_and_timing(tmp_path, capsys):
    out = tmp_path / "val"
    assert main(["validate", "--engine", "exudyn", "--out", str(out), "--t-end", "0.8"]) == 0
    table = pd.read_csv(out / "validation.csv")
    assert list(table.columns) == ["metric", "model", "quartercar", "exudyn", "rel_diff"]
    assert set(table.model) == set(LAWS) and len(table) == len(LAWS) * len(v.METRICS)
    assert set(table.metric) == set(v.METRICS)
    assert (table.rel_diff.abs() < v.TOLERANCE).all()
    np.testing.assert_allclose(table.rel_diff, (table.exudyn - table.quartercar) / table.quartercar.abs(),
                               rtol=1e-3, atol=1e-9)  # CSV holds 12 significant digits
    timing = pd.read_csv(out / "timing.csv")
    assert list(timing.model) == [*LAWS, "total"]
    assert (timing.quartercar_s > 0).all() and (timing.exudyn_s > 0).all()
    np.testing.assert_allclose(timing.ratio, timing.exudyn_s / timing.quartercar_s)
    for name in LAWS:
        png = out / f"overlay_{name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20_000
    text = capsys.readouterr().out
    assert "PASS" in text and "ratio Exudyn/quartercar" in text
    assert not list(out.glob("*.part"))


def test_missing_exudyn_is_one_line_and_exit_2(tmp_path, capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "exudyn", None)  # import exudyn now raises ImportError
    out = tmp_path / "val"
    assert main(["validate", "--engine", "exudyn", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert "pip install 'quartercar[validate]'" in err
    assert not out.exists()
    with pytest.raises(ModuleNotFoundError, match=r"quartercar\[validate\]"):
        v.simulate_exudyn(PAPER.car, PAPER.dampers["linear"], PAPER.road, 1.0)


@pytest.mark.parametrize("args", [["--exudyn-step=-1e-4"], ["--t-end", "0"], ["--t-end", "1e-4"]])
def test_bad_input_exit_2_no_output(tmp_path, capsys, args):
    out = tmp_path / "val"
    assert main(["validate", "--out", str(out), *args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err and args[0].split("=")[0] in err
    assert not out.exists()


def test_unknown_engine_is_refused(tmp_path):
    with pytest.raises(SystemExit) as e:
        main(["validate", "--engine", "adams", "--out", str(tmp_path / "val")])
    assert e.value.code == 2
    assert not (tmp_path / "val").exists()


def test_laws_with_internal_state_are_skipped_with_a_reason():
    class WithState(type(PAPER.dampers["linear"])):
        n_states = 2

    laws, skipped = v.split_laws({"linear": PAPER.dampers["linear"], "hysteresis": WithState(3500.0)})
    assert list(laws) == ["linear"]
    assert "internal state" in skipped["hysteresis"]
    with pytest.raises(Exception, match="memoryless"):
        v.simulate_exudyn(PAPER.car, WithState(3500.0), PAPER.road, 1.0)


def test_exudyn_step_divides_output_spacing():
    assert v.exudyn_step(1e-3) == pytest.approx(2.5e-4)
    assert v.exudyn_step(1e-3, 3e-4) == pytest.approx(2.5e-4)
    h = v.exudyn_step(2e-3, 7e-4)
    assert h <= 7e-4 and (2e-3 / h) == pytest.approx(round(2e-3 / h))


def test_gravity_equilibrium_start_and_tyre_damping_agree():
    """The options the paper does not use: gravity, static-equilibrium start
    (with the polynomial's force at rest a0 = 124.5 N) and tyre damping c_t."""
    from quartercar import QuarterCar

    car = QuarterCar(476.0, 50.0, 26400.0, 220000.0, c_t=300.0)
    law = PAPER.dampers["polynomial"]
    ours = v.simulate(car, law, PAPER.road, 1.2, initial="equilibrium", gravity=True)
    theirs = v.simulate_exudyn(car, law, PAPER.road, 1.2, initial="equilibrium", gravity=9.80665)
    # equilibrium start: at rest on its springs until the bump at 0.5 s
    assert np.max(np.abs(theirs.body_acc[theirs.t < 0.49])) < 1e-6
    assert theirs.body_disp[0] == pytest.approx(-(476 + 50) * 9.80665 / 220000 - (124.5 + 476 * 9.80665) / 26400)
    for metric, _, a, b, rel in v.compare_metrics("polynomial", ours, theirs):
        assert abs(rel) < v.TOLERANCE, (metric, a, b)


@pytest.mark.parametrize("name", ["linear", "polynomial"])
def test_remaining_difference_is_exudyns_second_order_error(name):
    """Halving Exudyn's step divides the disagreement by ~4 (generalized alpha
    with spectral radius 1 is second order): what is left is Exudyn's own
    discretisation error, not a modelling difference."""
    law = PAPER.dampers[name]
    ours = v.simulate(PAPER.car, law, PAPER.road, 1.0)
    errs = []
    for h in (1e-3, 5e-4):
        theirs = v.simulate_exudyn(PAPER.car, law, PAPER.road, 1.0, step=h)
        errs.append(np.max(np.abs(theirs.body_disp - ours.body_disp)))
    assert 3.0 < errs[0] / errs[1] < 5.0, errs

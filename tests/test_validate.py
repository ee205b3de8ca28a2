"""Cross-check against the Exudyn multibody engine (issue: validate as the paper did with Adams).

CI installs the ``validate`` extra, so these tests run there; without Exudyn
they skip locally, unless ``CI`` is set, in which case a missing Exudyn fails.
"""

from __future__ import annotations

import dataclasses
import math
import os
import sys
import textwrap

import numpy as np
import pandas as pd
import pytest
from scipy.integrate import solve_ivp

from conftest import exact_linear_bump
from numpy.polynomial import polynomial as P

from quartercar import dampers, scenario
from quartercar.cli import main
from quartercar.errors import InputError
from quartercar.studies import validate as v

if os.environ.get("CI"):
    import exudyn  # noqa: F401  (CI must have the extra: fail rather than skip)
else:
    pytest.importorskip("exudyn")

PAPER = scenario.load(scenario.builtin("paper"))
PAPER_LAWS = ("linear", "piecewise", "polynomial", "hysteresis")
#: a Bouc-Wen law on Eq. 5's backbone (as in test_hysteresis), not in the paper scenario
BOUC_WEN = dampers.BoucWen(dampers.Polynomial.paper(), alpha=5.0e4, beta=300.0, gamma=100.0, n=1.0)
LAWS = (*PAPER_LAWS, "bouc-wen")

# Largest |rel_diff| of the 8 metrics on the whole paper case that each law may
# reach: twice what the Exudyn model reaches at the default step (the smooth laws'
# difference is Exudyn's second-order error, the piecewise law's is larger because
# Exudyn does not locate its force jumps). The CLI's own pass mark stays 0.5 %.
METRIC_TOL = {"linear": 2.5e-5, "piecewise": 2.6e-4, "polynomial": 6e-5, "hysteresis": 6e-5, "bouc-wen": 5e-5}
# 99.9 % quantile and RMS of |Exudyn - quartercar| over the histories, relative to
# the largest |value|: twice what is reached (smooth laws share one bound each)
SMOOTH_HISTORY_TOL = {"body_acc": (4e-5, 5e-6), "body_disp": (8e-6, 1.5e-6),
                      "susp_defl": (1.5e-5, 2.2e-6), "wheel_acc": (1.4e-4, 2e-5)}
PIECEWISE_HISTORY_TOL = {"body_acc": (7e-4, 1.2e-3), "body_disp": (2.5e-4, 5e-5),
                         "susp_defl": (3e-4, 4e-5), "wheel_acc": (2.2e-3, 1.8e-3)}


def _paper_laws() -> dict:
    return {**PAPER.dampers, "bouc-wen": BOUC_WEN}


@pytest.fixture(scope="module")
def full_paper():
    """Both engines on the whole paper case (10 s, Eq. 11 bump, Table 1 car)."""
    laws, skipped = v.split_laws(_paper_laws())
    assert list(laws) == list(LAWS) and not skipped
    comps = v.cross_check(dataclasses.replace(PAPER, dampers=laws))
    return {c.name: c for c in comps}


@pytest.mark.parametrize("name", LAWS)
def test_full_paper_case_agrees_to_what_the_model_reaches(full_paper, name):
    c = full_paper[name]
    table = {r[0]: r for r in c.table}
    assert set(table) == set(v.METRICS)
    for metric, (_, model, ours, theirs, rel) in table.items():
        assert model == name
        assert math.isclose(rel, (theirs - ours) / abs(ours))
        assert abs(rel) < METRIC_TOL[name], f"{name} {metric}: quartercar {ours:.6g}, Exudyn {theirs:.6g}"
    assert c.max_rel_diff < METRIC_TOL[name] < v.TOLERANCE
    assert ("ODE1" in c.form) == (name in ("hysteresis", "bouc-wen"))


@pytest.mark.parametrize("name", PAPER_LAWS)
def test_the_runs_are_the_papers_case(full_paper, name):
    """The compared runs are the paper's: peaks near Table 3 (package copy of the
    published tables). Linear and polynomial are predictions; the piecewise law's
    c_c2 and the hysteresis law's k_h were fitted to these peaks (circular here)."""
    from quartercar.studies.paper import published_tables

    published = published_tables()["table3"][name]
    ours = {r[0]: r[2] for r in full_paper[name].table}
    for metric in ("peak_body_acc", "peak_body_disp", "peak_susp_defl"):
        assert ours[metric] == pytest.approx(published[metric], rel=0.04), metric


@pytest.mark.parametrize("name", LAWS)
def test_exudyn_histories_obey_newton_and_the_law(full_paper, name):
    """Exudyn's node accelerations are m a = sum of its connector forces at the
    sampled state, its damper force is the law at its damper velocity (and
    internal state), its base follows the road: the accelerations compared are
    consistent ones."""
    car, law = PAPER.car, _paper_laws()[name]
    e = full_paper[name].exudyn
    spring = e.stats["spring_force"]
    np.testing.assert_allclose(spring, car.k_s * e.susp_defl, rtol=0, atol=1e-9 * car.k_s)
    z = e.stats["state"]
    if name == "hysteresis":  # Maxwell: f = g(z), z the dashpot velocity
        expected = P.polyval(z, law.backbone)
    elif name == "bouc-wen":  # f = g(v) + alpha z
        expected = P.polyval(e.damper_vel, law.backbone) + law.alpha * z
    else:
        assert z is None
        expected = law.force(e.damper_vel)
    np.testing.assert_allclose(e.damper_force, expected, rtol=0, atol=1e-9)
    np.testing.assert_allclose(car.m_s * e.body_acc, -(spring + e.damper_force), rtol=0, atol=1e-6)
    np.testing.assert_allclose(car.m_u * e.wheel_acc, spring + e.damper_force + e.tyre_force, rtol=0, atol=1e-5)
    np.testing.assert_allclose(e.road, PAPER.road.displacement(e.t), rtol=0, atol=1e-12)
    assert e.stats["road_off_grid_calls"] < 1000


@pytest.mark.parametrize("name", LAWS)
def test_whole_histories_agree(full_paper, name):
    """Beyond the metrics: the time histories coincide to a small fraction of their range."""
    c = full_paper[name]
    # a force jump of the piecewise law (Eq. 1-2) crossed between the engines'
    # sample times moves single samples by up to jump/mass
    tol = PIECEWISE_HISTORY_TOL if name == "piecewise" else SMOOTH_HISTORY_TOL
    for q in v.QUANTITIES:
        a, b = getattr(c.quartercar, q), getattr(c.exudyn, q)
        scale = np.max(np.abs(a))
        err = np.abs(b - a)
        q999, rms = tol[q]
        assert np.quantile(err, 0.999) < q999 * scale, (name, q)
        assert np.sqrt(np.mean(err**2)) < rms * scale, (name, q)


def _eq11(t: float) -> tuple[float, float]:
    """Eq. 11 written out again (independent of quartercar.roads): x_r and x_r'."""
    for t0, t1, a in ((0.50, 0.75, 0.11), (3.00, 3.25, 0.055)):
        if t0 <= t <= t1:
            return a * (1 - np.cos(8 * np.pi * t)) / 2, a * 4 * np.pi * np.sin(8 * np.pi * t)
    return 0.0, 0.0


def _scipy_reference(force, rate, t_end: float, dt: float):
    """Third engine: Eq. 6-7 (Table 1 car, c_t = 0) with a damper ``force(v, z)``
    and state ``z' = rate(v, z)``, through SciPy's DOP853, restarted at the
    bump's breakpoints. Returns the grid, states [x_s, x_s', x_u, x_u', z] and
    their derivatives."""
    m_s, m_u, k_s, k_t = 476.0, 50.0, 26400.0, 220000.0  # Table 1

    def rhs(t, y):
        x_s, v_s, x_u, v_u, z = y
        x_r = _eq11(t)[0]
        f = force(v_s - v_u, z)
        return [v_s, (-k_s * (x_s - x_u) - f) / m_s, v_u, (k_s * (x_s - x_u) + f - k_t * (x_u - x_r)) / m_u,
                rate(v_s - v_u, z)]

    grid = np.arange(round(t_end / dt) + 1) * dt
    y, pieces = np.zeros(5), []
    edges = [0.0, 0.5, 0.75, t_end]
    for k, (t0, t1) in enumerate(zip(edges[:-1], edges[1:])):
        sel = (grid >= t0) & ((grid < t1) if k < len(edges) - 2 else (grid <= t1))
        sol = solve_ivp(rhs, (t0, t1), y, method="DOP853", rtol=1e-11, atol=1e-13, t_eval=grid[sel],
                        dense_output=True)
        pieces.append(sol.y)
        y = sol.sol(t1)
    ref = np.hstack(pieces)
    return grid, ref, np.array([rhs(t, ref[:, i]) for i, t in enumerate(grid)]).T


# the laws' equations as their sources write them: Eq. 5 (the paper's polynomial),
# Maxwell (dashpot in series with k_h, dampers.Maxwell Notes), Bouc-Wen (Wen 1976)
_EQ5 = [124.5, 956.7, 342.7, 23.14, -77.14]
_K_H = 298620.0  # the paper scenario's calibrated series stiffness, N/m
SCIPY_LAWS = {
    "linear": (lambda v, z: 3500.0 * v, lambda v, z: 0.0),
    "hysteresis": (lambda v, z: P.polyval(z, _EQ5), lambda v, z: _K_H * (v - z) / P.polyval(z, P.polyder(_EQ5))),
    "bouc-wen": (lambda v, z: P.polyval(v, _EQ5) + 5.0e4 * z, lambda v, z: v - 300.0 * abs(v) * z - 100.0 * v * abs(z)),
}
# max |Exudyn - SciPy| relative to the largest |SciPy value|, twice what is reached:
# body_disp, susp_defl, body_acc, wheel_acc, internal state
SCIPY_TOL = {"linear": (2.5e-6, 6e-6, 1.1e-5, 4e-5, None),
             "hysteresis": (5.5e-6, 1.3e-5, 4e-5, 1.5e-4, 6e-5),
             "bouc-wen": (7.5e-6, 1.5e-5, 4e-5, 1.5e-4, 4.2e-4)}


@pytest.mark.parametrize("name", SCIPY_LAWS)
def test_exudyn_matches_a_third_engine(name):
    """Exudyn against Eq. 6-7 and the law's equations integrated by SciPy, with
    every number written in this test (the scenario's laws are checked to be
    the same ones first)."""
    law = _paper_laws()[name]
    if name == "hysteresis":
        assert list(law.backbone) == _EQ5 and law.k_h == _K_H
    force, rate = SCIPY_LAWS[name]
    t_end, dt = 1.5, 1e-3
    e = v.simulate_exudyn(PAPER.car, law, PAPER.road, t_end, dt_out=dt)
    grid, ref, d_ref = _scipy_reference(force, rate, t_end, dt)
    np.testing.assert_allclose(e.t, grid, rtol=0, atol=1e-12)
    pairs = [(e.body_disp, ref[0]), (e.susp_defl, ref[0] - ref[2]), (e.body_acc, d_ref[1]), (e.wheel_acc, d_ref[3]),
             (e.stats["state"], ref[4])]
    for (ours, theirs), tol, what in zip(pairs, SCIPY_TOL[name], ("body_disp", "susp_defl", "body_acc",
                                                                  "wheel_acc", "state")):
        if tol is None:
            assert ours is None
            continue
        scale = np.max(np.abs(theirs))
        assert np.max(np.abs(ours - theirs)) < tol * scale, (name, what)


def test_linear_exudyn_matches_the_closed_form():
    """The linear law has a closed form over the cosine bumps (matrix exponential)."""
    car, t_end, dt = PAPER.car, 1.5, 1e-3
    e = v.simulate_exudyn(car, PAPER.dampers["linear"], PAPER.road, t_end, dt_out=dt)
    exact = exact_linear_bump(car, 3500.0, [(0.50, 0.75, 0.11), (3.00, 3.25, 0.055)], e.t)
    for ours, theirs, tol in ((e.body_disp, exact[0], 2.5e-6), (e.susp_defl, exact[0] - exact[2], 6e-6),
                              (e.body_vel, exact[1], 4e-6), (e.wheel_vel, exact[3], 1.4e-5)):
        assert np.max(np.abs(ours - theirs)) < tol * np.max(np.abs(theirs))


def test_cli_writes_table_plots_and_timing(tmp_path, capsys, figures):
    out = tmp_path / "val"
    assert main(["validate", "--engine", "exudyn", "--out", str(out), "--t-end", "0.8"]) == 0
    table = pd.read_csv(out / "validation.csv")
    assert list(table.columns) == ["metric", "model", "exudyn_form", "quartercar", "exudyn", "rel_diff"]
    assert list(table.model.unique()) == list(PAPER_LAWS) and len(table) == len(PAPER_LAWS) * len(v.METRICS)
    assert set(table.metric) == set(v.METRICS)
    forms = table.groupby("model").exudyn_form.unique()
    assert all(len(f) == 1 for f in forms)
    assert "ODE1 state" in forms["hysteresis"][0] and "ODE1" not in forms["linear"][0]
    for name, rows in table.groupby("model"):
        assert (rows.rel_diff.abs() < METRIC_TOL[name]).all(), name
    np.testing.assert_allclose(table.rel_diff, (table.exudyn - table.quartercar) / table.quartercar.abs(),
                               rtol=1e-3, atol=1e-9)  # CSV holds 12 significant digits
    timing = pd.read_csv(out / "timing.csv")
    assert list(timing.model) == [*PAPER_LAWS, "total"]
    assert (timing.quartercar_s > 0).all() and (timing.exudyn_s > 0).all()
    np.testing.assert_allclose(timing.ratio, timing.exudyn_s / timing.quartercar_s)
    for name in PAPER_LAWS:  # left: both engines' body acceleration, whose peaks are the table's; right: their gap
        history, gap = figures[f"overlay_{name}.png"].axes[:2]
        ours, theirs = (line.get_ydata() for line in history.lines[:2])
        np.testing.assert_array_equal(gap.lines[0].get_ydata(), theirs - ours)
        row = table[(table.model == name) & (table.metric == "peak_body_acc")].iloc[0]
        assert ours.max() == pytest.approx(row.quartercar, rel=1e-11) and theirs.max() == pytest.approx(row.exudyn,
                                                                                                        rel=1e-11)
    text = capsys.readouterr().out
    assert "ratio Exudyn/quartercar" in text and "skipped" not in text
    # per law: how Exudyn builds it and the largest difference, as in the CSV
    for name, rows in table.groupby("model"):
        worst = rows.loc[rows.rel_diff.abs().idxmax()]
        assert f"{name}" in text and f"Exudyn: {worst.exudyn_form}" in text
        assert f"max |rel_diff| = {100 * abs(worst.rel_diff):.4f} % ({worst.metric})" in text
    assert f"PASS: largest |rel_diff| {100 * table.rel_diff.abs().max():.4f} %" in text
    assert "4 cross-checked law(s): linear, piecewise, polynomial, hysteresis" in text
    assert not list(out.glob("*.part"))


def test_cli_cross_checks_bouc_wen_and_the_hysteresis_table(tmp_path, capsys):
    """A scenario with the other two stateful/2-D laws: each runs on both engines."""
    text = scenario.builtin("paper").read_text()
    head = text[:text.index("[dampers.linear]")]
    sc = tmp_path / "laws.toml"
    sc.write_text(head + textwrap.dedent("""
        [dampers.bw]
        type = "bouc-wen"
        backbone = [124.5, 956.7, 342.7, 23.14, -77.14]
        alpha = 5.0e4
        beta = 300.0
        gamma = 100.0

        [dampers.map]
        type = "hysteresis-table"
        displacement = [-0.1, 0.0, 0.1]
        velocity = [-1.5, 0.0, 1.5]
        force = [[-2000.0, -200.0, 1800.0], [-1800.0, 0.0, 2000.0], [-1600.0, 200.0, 2200.0]]
        """))
    out = tmp_path / "val"
    assert main(["validate", "--scenario", str(sc), "--out", str(out), "--t-end", "0.8"]) == 0
    table = pd.read_csv(out / "validation.csv")
    assert list(table.model.unique()) == ["bw", "map"]
    assert set(table[table.model == "bw"].exudyn_form) == {v.exudyn_law(BOUC_WEN).form}
    assert "F(x, v)" in table[table.model == "map"].exudyn_form.iloc[0]
    worst = table.groupby("model").rel_diff.apply(lambda x: x.abs().max())
    assert worst["bw"] < METRIC_TOL["bouc-wen"] and worst["map"] < 3.5e-5, worst
    assert "2 cross-checked law(s): bw, map" in capsys.readouterr().out


def test_a_failed_figure_leaves_no_partial_set(tmp_path, monkeypatch):
    """The overlays come after the tables: an interrupt there leaves --out as it was, not a table
    without its figures."""
    from quartercar.cli import validate as cli_validate

    def broken(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli_validate, "save_figure", broken)
    out = tmp_path / "val"
    assert main(["validate", "--out", str(out), "--t-end", "0.1"]) == 130
    assert list(tmp_path.iterdir()) == []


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


@pytest.mark.parametrize("args", [["--exudyn-step=-1e-4"], ["--t-end", "0"], ["--t-end", "1e-4"], ["--t-end", "inf"],
                                  ["--t-end", "1e6"], ["--t-end", "1e300"], ["--exudyn-step", "1e-9"]])
def test_bad_input_exit_2_no_output(tmp_path, capsys, args):
    out = tmp_path / "val"
    assert main(["validate", "--out", str(out), *args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err and args[0].split("=")[0] in err
    assert not out.exists()


@pytest.mark.parametrize("kind", ["empty", "file"])
def test_bad_out_is_refused_before_any_run(tmp_path, capsys, kind):
    target = tmp_path / "val.csv"
    target.write_text("keep me")
    out = "" if kind == "empty" else str(target)
    assert main(["validate", "--out", out, "--t-end", "0.05"]) == 2
    captured = capsys.readouterr()
    assert captured.err.count("\n") == 1 and "'--out' must" in captured.err and captured.out == ""
    assert target.read_text() == "keep me" and sorted(p.name for p in tmp_path.iterdir()) == ["val.csv"]


def test_oversized_runs_are_refused_up_front_with_their_size():
    # 1e6 s at 1 ms: 1e9 samples, 4e9 steps of 0.25 ms
    with pytest.raises(InputError, match=r"'t_end' = 1e\+06 s .* 4e\+09 Exudyn steps and 1e\+09 output samples"):
        v.simulate_exudyn(PAPER.car, PAPER.dampers["linear"], PAPER.road, 1e6)
    limit = (v.MAX_SAMPLES - 1) * 1e-3
    assert v.run_size(limit, 1e-3) == (pytest.approx(2.5e-4), v.MAX_SAMPLES, 4 * (v.MAX_SAMPLES - 1))
    with pytest.raises(InputError, match=f"up to {limit:.6g} s"):
        v.run_size(limit + 1e-3, 1e-3)


def test_unknown_engine_is_refused(tmp_path):
    with pytest.raises(SystemExit) as e:
        main(["validate", "--engine", "adams", "--out", str(tmp_path / "val")])
    assert e.value.code == 2
    assert not (tmp_path / "val").exists()


def test_a_law_without_an_exudyn_form_is_skipped_with_a_reason():
    class Unbuilt(dampers.Damper):
        n_states = 2

        def kernel_spec(self):
            raise NotImplementedError

    class LinearWithState(dampers.Linear):  # a state makes a memoryless f(v) wrong
        n_states = 1

    laws, skipped = v.split_laws({"linear": PAPER.dampers["linear"], "hysteresis": PAPER.dampers["hysteresis"],
                                  "other": Unbuilt(), "odd": LinearWithState(3500.0)})
    assert list(laws) == ["linear", "hysteresis"] and list(skipped) == ["other", "odd"]
    assert "Unbuilt with 2 internal state(s)" in skipped["other"] and "Maxwell and Bouc-Wen" in skipped["other"]
    with pytest.raises(InputError, match="no Exudyn model"):
        v.simulate_exudyn(PAPER.car, Unbuilt(), PAPER.road, 1.0)


def test_exudyn_step_divides_output_spacing():
    assert v.exudyn_step(1e-3) == pytest.approx(2.5e-4)
    assert v.exudyn_step(1e-3, 3e-4) == pytest.approx(2.5e-4)
    h = v.exudyn_step(2e-3, 7e-4)
    assert h <= 7e-4 and (2e-3 / h) == pytest.approx(round(2e-3 / h))


def test_gravity_equilibrium_start_and_tyre_damping_agree():
    """The options the paper does not use: gravity, static-equilibrium start
    (with the polynomial's force at rest a0 = 124.5 N, Eq. 5) and tyre damping c_t."""
    from quartercar import QuarterCar

    car = QuarterCar(476.0, 50.0, 26400.0, 220000.0, c_t=300.0)
    g = 9.80665  # standard gravity
    for name in ("polynomial", "hysteresis"):
        law = _paper_laws()[name]
        ours = v.simulate(car, law, PAPER.road, 1.2, initial="equilibrium", gravity=True)
        theirs = v.simulate_exudyn(car, law, PAPER.road, 1.2, initial="equilibrium", gravity=g)
        # equilibrium start: at rest on its springs until the bump at 0.5 s
        assert np.max(np.abs(theirs.body_acc[theirs.t < 0.49])) < 1e-6
        # Table 1 masses and stiffnesses, Eq. 5's a0 (also the Maxwell backbone's)
        assert theirs.body_disp[0] == pytest.approx(-(476 + 50) * g / 220000 - (124.5 + 476 * g) / 26400)
        for metric, _, a, b, rel in v.compare_metrics(name, ours, theirs):
            assert abs(rel) < METRIC_TOL[name], (name, metric, a, b)


# one parameter of each law changed: 1 % for the memoryless laws, 10 % for the
# hysteretic parts (the state is a small share of the force)
PERTURBED = {
    "linear": dampers.Linear(3500.0 * 1.01),
    "polynomial": dampers.Polynomial([124.5, 956.7 * 1.01, 342.7, 23.14, -77.14]),
    "hysteresis": dampers.Maxwell(_EQ5, _K_H * 0.9),
    "bouc-wen": dampers.BoucWen(_EQ5, 5.0e4 * 0.9, 300.0, 100.0),
}


@pytest.mark.parametrize("name", PERTURBED)
def test_remaining_difference_is_exudyns_second_order_error(name):
    """Halving Exudyn's step divides the disagreement by ~4 (generalized alpha
    with spectral radius 1 is second order, the ODE1 state too): what is left is
    Exudyn's own discretisation error, not a modelling difference. And a model
    that is off by one parameter is caught: its difference is many times the
    tolerance."""
    law = _paper_laws()[name]
    ours = v.simulate(PAPER.car, law, PAPER.road, 1.0)
    errs = []
    for h in (5e-4, 2.5e-4):
        theirs = v.simulate_exudyn(PAPER.car, law, PAPER.road, 1.0, step=h)
        errs.append(np.max(np.abs(theirs.body_disp - ours.body_disp)))
    assert 3.5 < errs[0] / errs[1] < 4.5, errs
    off = v.simulate_exudyn(PAPER.car, PERTURBED[name], PAPER.road, 1.0)
    assert np.max(np.abs(off.body_disp - ours.body_disp)) > 300 * errs[1]
    worst_off = max(abs(r[4]) for r in v.compare_metrics(name, ours, off))
    assert worst_off > 20 * METRIC_TOL[name]


def test_exudyn_gravity_true_is_standard_gravity():
    """``gravity=True`` means 9.80665 m/s^2 in both engines (as :func:`quartercar.simulate` reads it),
    not ``float(True)``: the equilibrium start of the Exudyn model then sits at the static
    deflections of Table 1's springs under standard gravity."""
    g = 9.80665
    law = PAPER.dampers["linear"]
    res = v.simulate_exudyn(PAPER.car, law, PAPER.road, 0.05, initial="equilibrium", gravity=True)
    assert res.body_disp[0] == pytest.approx(-(476 + 50) * g / 220000 - 476 * g / 26400, rel=1e-12)
    assert res.gravity == g


@pytest.mark.parametrize("which", ["car", "damper", "road"])
def test_exudyn_refuses_a_wrong_model_object_as_simulate_does(which):
    args = {"car": PAPER.car, "damper": PAPER.dampers["linear"], "road": PAPER.road}
    args[which] = "paper"
    with pytest.raises(InputError) as ours:
        v.simulate(args["car"], args["damper"], args["road"], 0.05)
    with pytest.raises(InputError) as theirs:
        v.simulate_exudyn(args["car"], args["damper"], args["road"], 0.05)
    assert str(theirs.value) == str(ours.value) and f"'{which}'" in str(ours.value)

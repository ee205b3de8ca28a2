"""Semi-active laws whose range is two measured F-v curves (issue 19), against references written here.

* Straight curves ``c_min v`` and ``c_max v`` reproduce the coefficient range (kinds 4-7).
* Genuinely nonlinear curves (the paper's continuous piecewise law, Eq. 1-2 with Table 1, as the
  soft curve, a stiffer table as the hard one) against scipy's solve_ivp (DOP853) with the law
  written again from its definition: continuous (median of the curves and the wanted force),
  lagged, and on-off as a hybrid system (one smooth piece per side of ``x_s' = 0``, switches
  found by solve_ivp's event finder, the Filippov sliding mode where both sides push onto it).
"""

from __future__ import annotations

import tomllib

import numpy as np
import pytest
from conftest import hybrid_reference

import quartercar as qc
from quartercar import dampers
from quartercar.errors import InputError

BUMP = (0.5, 0.75, 0.11)  # start, end (s), height (m): the paper's first bump
T_END = 2.5
TIGHT = qc.SolverOptions(rtol=1e-10, atol=1e-12)
FINE = qc.SolverOptions(rtol=1e-12, atol=1e-14)
C_MIN, C_MAX = 300.0, 4000.0
SOFT = dampers.Piecewise.paper(form="continuous")  # Eq. 1-2: 2775 / 1875 rebound, 1665 / 522 compression
HARD_V = [-1.5, -0.3, -0.1, 0.0, 0.1, 0.3, 1.5]
HARD_F = [-3300.0, -1500.0, -600.0, 0.0, 900.0, 2100.0, 5400.0]
# a soft curve far below the hard one, so that on-off skyhook also slides on x_s' = 0
LOW_V, LOW_F = [-1.0, -0.1, 0.0, 0.1, 1.0], [-250.0, -40.0, 0.0, 50.0, 350.0]


def _interp(v_pts, f_pts):
    """A table's force, linear between points and continued from the end cells (written here)."""
    v_pts, f_pts = np.asarray(v_pts, float), np.asarray(f_pts, float)

    def f(v):
        i = min(max(int(np.searchsorted(v_pts, v, side="right")) - 1, 0), v_pts.size - 2)
        return f_pts[i] + (f_pts[i + 1] - f_pts[i]) / (v_pts[i + 1] - v_pts[i]) * (v - v_pts[i])
    return f


def _paper_soft(v):
    """Eq. 1-2, continuous form, from Table 1 (c_c2 = 522 N s/m, as Piecewise.paper)."""
    c_r1, c_r2, c_c1, c_c2, b = 2775.0, 1875.0, 1665.0, SOFT.compression[1], 0.2
    if v >= 0:
        return c_r1 * v if v < b else c_r1 * b + c_r2 * (v - b)
    return c_c1 * v if v > -b else -c_c1 * b + c_c2 * (v + b)


F_HARD = _interp(HARD_V, HARD_F)
F_LOW = _interp(LOW_V, LOW_F)


SKY = (lambda y: y[1], "body", lambda y: y.__setitem__(1, 0.0))  # x_s' = 0; sliding holds x_s'' = 0


def _sim(car, law, t_end=T_END, solver=TIGHT):
    return qc.simulate(car, law, qc.roads.cosine_bumps([BUMP]), t_end, dt_out=1e-3, solver=solver)


def _states(r):
    return np.array([r.body_disp, r.body_vel, r.wheel_disp, r.wheel_vel])


def _rel_err(a, b):
    return float(np.max(np.abs(a - b) / np.max(np.abs(b), axis=1, keepdims=True)))


def reference(car, force, t_eval, y0, slide=None, rtol=1e-12):
    """:func:`conftest.hybrid_reference` over BUMP, with the on-off surface ``x_s' = 0`` where
    ``slide`` (the two sides' forces at ``y``) is given; returns the states and the switch kinds."""
    out, switches = hybrid_reference(car, force, BUMP, t_eval, y0, SKY if slide is not None else None, slide, rtol)
    return out, [kind for _, kind in switches]


def _median_law(wanted, tau=0.0):
    def force(side, y):
        v = y[1] - y[3]
        fs, fh = _paper_soft(v), F_HARD(v)
        if tau == 0.0:
            return float(np.median([fs, wanted(y), fh])), []
        r = (wanted(y) - fs) / (fh - fs) if fh != fs else 0.0
        lam = min(max(r, 0.0), 1.0)
        return fs + y[4] * (fh - fs), [(lam - y[4]) / tau]
    return force


def _onoff_law(side, y):
    v = y[1] - y[3]
    return (F_HARD(v) if side * v > 0 else F_LOW(v)), []


# -- straight curves: the coefficient range ---------------------------------------------------------------
LINES = {"soft": ([-1.0, 0.0, 1.0], [-C_MIN, 0.0, C_MIN]), "hard": ([-1.0, 0.0, 1.0], [-C_MAX, 0.0, C_MAX])}
PAIRS = [
    ("skyhook", dampers.Skyhook(2500.0, C_MIN, C_MAX), dampers.Skyhook(2500.0, **LINES)),
    ("hybrid", dampers.HybridHook(2500.0, 2000.0, 0.7, C_MIN, C_MAX), dampers.HybridHook(2500.0, 2000.0, 0.7, **LINES)),
    ("skyhook-on-off", dampers.Skyhook(None, C_MIN, C_MAX, mode="on-off"),
     dampers.Skyhook(None, mode="on-off", soft=dampers.Linear(C_MIN), hard=dampers.Linear(C_MAX))),
    ("groundhook-on-off", dampers.Groundhook(None, C_MIN, C_MAX, mode="on-off"),
     dampers.Groundhook(None, mode="on-off", **LINES)),
    ("add", dampers.ADD(C_MIN, C_MAX, tau_a=2e-3), dampers.ADD(tau_a=2e-3, **LINES)),
]


@pytest.mark.parametrize("name,coef,curves", PAIRS, ids=[p[0] for p in PAIRS])
def test_straight_curves_equal_the_coefficient_range(car, name, coef, curves):
    a, b = _sim(car, coef), _sim(car, curves)
    assert a.stats["segment_switches"] >= 3  # the run crosses the range's edges
    qa = np.array([a.body_acc, a.body_disp, a.wheel_disp, a.damper_force])
    qb = np.array([b.body_acc, b.body_disp, b.wheel_disp, b.damper_force])
    # on-off and ADD: the same forces to the last bit on the same surfaces, so the same run; continuous:
    # kind 4 locates its kinks, kind 10 (one segment) leaves them to the error control (2.3e-8 reached)
    assert _rel_err(qb, qa) < (5e-8 if coef.kernel_spec()[0] == 4 else 1e-15)


def test_straight_curves_with_valve_lag(car):
    """Lagged: the state is the valve position l (c = c_min + l (c_max - c_min)), not c; same solution."""
    a = _sim(car, dampers.Skyhook(2500.0, C_MIN, C_MAX, tau=0.02))
    b = _sim(car, dampers.Skyhook(2500.0, tau=0.02, **LINES))
    assert _rel_err(_states(b), _states(a)) < 1e-9


# -- nonlinear curves against solve_ivp --------------------------------------------------------------------
def _curves(**kw):
    return dict(soft=SOFT, hard=(HARD_V, HARD_F), **kw)


def test_soft_curve_is_the_paper_law():
    law = dampers.Skyhook(1.0, **_curves())
    v = np.linspace(-1.6, 1.6, 321)
    assert np.allclose(law.soft(v), [_paper_soft(x) for x in v], rtol=1e-13, atol=1e-10)
    assert np.allclose(law.hard(v), [F_HARD(x) for x in v], rtol=1e-13, atol=1e-10)


CONTINUOUS = [
    ("skyhook", dampers.Skyhook(2500.0, **_curves()), lambda y: 2500.0 * y[1], 0.0),
    ("hybrid", dampers.HybridHook(2500.0, 2000.0, 0.7, **_curves()),
     lambda y: 0.7 * 2500.0 * y[1] - 0.3 * 2000.0 * y[3], 0.0),
    ("skyhook-lag", dampers.Skyhook(2500.0, tau=0.02, **_curves()), lambda y: 2500.0 * y[1], 0.02),
]


@pytest.mark.parametrize("name,law,wanted,tau", CONTINUOUS, ids=[c[0] for c in CONTINUOUS])
def test_continuous_curves_against_solve_ivp(car, name, law, wanted, tau):
    # rtol 1e-12: kind 10's kinks are left to the error control, which costs the kernel accuracy at rtol
    # 1e-10 (skyhook 2e-8 there; at 1e-12 1.5e-10, the reference's own error)
    r = _sim(car, law, solver=FINE)
    ref, _ = reference(car, _median_law(wanted, tau), r.t, [0.0] * (5 if tau else 4))
    err = _rel_err(_states(r), ref[:4])
    assert err < 5e-10, err
    # the force lies between the curves and the damper never adds energy
    fs, fh = law.soft(r.damper_vel), law.hard(r.damper_vel)
    assert np.all((r.damper_force - np.minimum(fs, fh)) >= -1e-9) and np.all(np.maximum(fs, fh) - r.damper_force >= -1e-9)
    assert np.all(r.damper_force * r.damper_vel >= 0.0)
    # the three regimes are all visited
    on_soft = np.isclose(r.damper_force, fs, rtol=1e-12, atol=1e-9)
    on_hard = np.isclose(r.damper_force, fh, rtol=1e-12, atol=1e-9)
    assert on_soft.any() and on_hard.any() and (~on_soft & ~on_hard).any()


def test_onoff_skyhook_curves_against_solve_ivp(car):
    law = dampers.Skyhook(None, mode="on-off", soft=(LOW_V, LOW_F), hard=(HARD_V, HARD_F))
    r = _sim(car, law)

    def sides(y):
        v = y[1] - y[3]
        return F_LOW(v), F_HARD(v)
    ref, switches = reference(car, _onoff_law, r.t, [0.0] * 4, slide=sides, rtol=1e-10)
    assert switches.count("cross") >= 2 and "slide" in switches  # switching and sliding exercised
    err = _rel_err(_states(r), ref[:4])
    assert err < 5e-9, err
    assert np.all(r.damper_force * r.damper_vel >= 0.0)


@pytest.mark.parametrize("law", [
    dampers.Groundhook(2500.0, **_curves()),
    dampers.Groundhook(None, mode="on-off", tau=0.005, **_curves()),
    dampers.ADD(tau_a=2e-3, **_curves()),
], ids=["groundhook", "groundhook-on-off-lag", "add"])
def test_damper_power_never_negative(car, law):
    r = _sim(car, law, solver=qc.SolverOptions())
    assert np.all(r.damper_force * r.damper_vel >= 0.0)
    fs, fh = law.soft(r.damper_vel), law.hard(r.damper_vel)
    assert np.all(np.abs(r.damper_force) <= np.maximum(np.abs(fs), np.abs(fh)) * (1 + 1e-12) + 1e-9)


def test_long_tables_every_cell(car):
    """Tables of 257 points: the on-off law's force at every output sample is one of the two curves as
    NumPy's searchsorted finds their cells (Curve.__call__), or between them while sliding."""
    v = np.unique(np.concatenate([np.linspace(-1.6, 1.6, 248), [-1.5, -0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3, 1.5]]))
    law = dampers.Skyhook(None, mode="on-off", soft=(v, [_paper_soft(x) for x in v]), hard=(v, [F_HARD(x) for x in v]))
    assert law.soft.velocity.size == 257
    r = _sim(car, law, solver=qc.SolverOptions())
    fs, fh = law.soft(r.damper_vel), law.hard(r.damper_vel)
    scale = np.max(np.abs(fh))
    on_soft = np.abs(r.damper_force - fs) <= 1e-12 * scale
    on_hard = np.abs(r.damper_force - fh) <= 1e-12 * scale
    sliding = np.abs(r.body_vel) < 1e-9  # on x_s' = 0 the force lies between the curves
    assert np.all(on_soft | on_hard | sliding) and on_soft.sum() > 100 and on_hard.sum() > 100
    # the cells visited span the table, not only the few around v = 0
    cells = np.searchsorted(v, r.damper_vel, side="right") - 1
    assert np.unique(cells).size > 50


# -- construction ------------------------------------------------------------------------------------------
GOOD = (HARD_V, HARD_F)


@pytest.mark.parametrize("bad,msg", [
    (lambda: dampers.Skyhook(1e3, 300.0, soft=SOFT, hard=GOOD), "'c_min' does not apply with 'soft'"),
    (lambda: dampers.ADD(c_max=3e3, soft=SOFT, hard=GOOD), "'c_max' does not apply with 'soft'"),
    (lambda: dampers.Skyhook(1e3, soft=SOFT), "'hard' is required"),
    (lambda: dampers.Groundhook(1e3, hard=GOOD), "'soft' is required"),
    (lambda: dampers.Skyhook(1e3), "'c_min' is required"),
    (lambda: dampers.Skyhook(1e3, soft=([-1, 0, 0.5, 1], [-1, 0, 2, 1]), hard=GOOD), "'soft' must be non-decreasing"),
    (lambda: dampers.Skyhook(1e3, soft=([-1, 0, 1], [100, 0, -100]), hard=GOOD), r"'soft' must be dissipative"),
    (lambda: dampers.Skyhook(1e3, soft=([-1, 1], [-100, 300]), hard=GOOD), "'soft' must pass through the origin"),
    (lambda: dampers.Skyhook(1e3, soft=SOFT, hard=([0.1, 1], [10, 200])), "'hard' must pass through the origin"),
    (lambda: dampers.Skyhook(1e3, soft=GOOD, hard=SOFT), "'hard' must be at least as far from zero"),
    (lambda: dampers.Skyhook(1e3, soft=([-1, 0, 1], [-100, 0, 100]), hard=([-1, 0, 1], [-900, 0, 90])),
     "'hard' must be at least as far from zero"),
    (lambda: dampers.Skyhook(1e3, soft=([-1, 0, 1], [-100, 0, 100]), hard=([-1, 0, 1, 2], [-900, 0, 900, 950])),
     "'hard' must be at least as far from zero.*slope"),
    (lambda: dampers.Skyhook(1e3, soft=dampers.Piecewise.paper(), hard=GOOD), "'soft' must be a continuous curve"),
    (lambda: dampers.Skyhook(1e3, soft=dampers.Polynomial([0, 900, 0, 30]), hard=GOOD), "'soft' must be a piecewise-linear"),
    (lambda: dampers.Skyhook(1e3, soft=([0, 1, 1], [0, 1, 2]), hard=GOOD), "'soft.velocity' must be strictly"),
    (lambda: dampers.Skyhook(1e3, soft=([0, 1], [0, 1, 2]), hard=GOOD), "'soft' must have as many forces"),
    (lambda: dampers.Skyhook(1e3, soft=5.0, hard=GOOD), "'soft' must be a"),
])
def test_bad_input(bad, msg):
    with pytest.raises(InputError, match=msg) as e:
        bad()
    assert "\n" not in str(e.value)


def test_bad_curve_in_a_file():
    doc = {"type": "skyhook", "c_sky": 1.0, "soft": {"velocity": [0.0, 1.0]}, "hard": {"velocity": [0, 1], "force": [0, 1]}}
    with pytest.raises(InputError, match=r"damper.soft.force: is missing"):
        dampers.from_dict(doc, "damper")


LAWS = [c[1] for c in CONTINUOUS] + [dampers.Skyhook(None, mode="on-off", **_curves()), dampers.ADD(**_curves()),
                                     dampers.Groundhook(None, mode="on-off", tau=0.01, **_curves())]


@pytest.mark.parametrize("law", LAWS, ids=["skyhook", "hybrid", "skyhook-lag", "skyhook-on-off", "add", "gnd-lag"])
def test_round_trip(law):
    d = law.to_dict()
    back = dampers.from_dict(d)
    assert type(back) is type(law) and back.to_dict() == d
    k0, p0 = law.kernel_spec()
    k1, p1 = back.kernel_spec()
    assert k0 == k1 and np.array_equal(p0, p1)
    assert "c_min" not in law.tunable


def test_scenario_and_damper_file(car, tmp_path):
    from quartercar.inputs import load_damper_file
    from quartercar.studies.optimise import _toml_table

    law = dampers.Skyhook(2500.0, **_curves())
    text = _toml_table("damper", law.to_dict())  # the writer of optimise's damper files
    path = tmp_path / "cvd.toml"
    path.write_text(text)
    back, _ = load_damper_file(path)
    assert back.to_dict() == law.to_dict()
    scen = tmp_path / "cvd_scenario.toml"
    scen.write_text(f"""
[road]
type = "cosine-bumps"
bumps = [[{BUMP[0]}, {BUMP[1]}, {BUMP[2]}]]

[simulation]
t_end = 1.5

[dampers.cvd]
type = "skyhook"
c_sky = 2500.0
mode = "continuous"

[dampers.cvd.soft]
velocity = [-1.2, -0.2, 0.0, 0.2, 1.2]
force = [-855.0, -333.0, 0.0, 555.0, 2430.0]

[dampers.cvd.hard]
velocity = {HARD_V}
force = {HARD_F}
""")
    s = qc.scenario.load(scen)
    assert s.dampers["cvd"].to_dict() == law.to_dict()
    r, ref = s.run("cvd"), _sim(car, law, t_end=1.5, solver=qc.SolverOptions())
    assert np.array_equal(r.body_acc, ref.body_acc)
    assert tomllib.loads(text)["damper"]["soft"] == law.soft.to_dict()


def test_batch_of_curve_laws_equals_single_runs(car):
    """Tables of different sizes in one batch (rows padded) run as they do alone."""
    laws = [dampers.Skyhook(2500.0, **_curves()), dampers.Skyhook(None, mode="on-off", soft=(LOW_V, LOW_F),
                                                                  hard=(HARD_V, HARD_F)),
            dampers.ADD(soft=dampers.Linear(C_MIN), hard=(HARD_V, HARD_F)), dampers.Skyhook(2500.0, C_MIN, C_MAX)]
    road = qc.roads.cosine_bumps([BUMP])
    b = qc.simulate_batch(car, laws, road, 2.0, store=True)
    for i, law in enumerate(laws):
        assert np.array_equal(b.result(i).body_acc, qc.simulate(car, law, road, 2.0).body_acc)


def test_optimise_tunes_the_gain_of_a_curve_law(car):
    """optimise varies c_sky through the law's dict (curves kept); c_min does not apply."""
    from quartercar.studies import optimise, sweep

    road = qc.roads.cosine_bumps([BUMP])
    base = sweep.Base(car, dampers.Skyhook(2000.0, **_curves()), road, t_end=2.0)
    res = optimise.optimise(base, {"c_sky": (500.0, 8000.0)}, maxiter=1, popsize=3)
    assert res.damper.curves is not None and res.damper.c_sky == pytest.approx(res.x[0], rel=1e-15)
    assert res.damper.soft.to_dict() == base.damper.soft.to_dict()
    single = qc.simulate(car, res.damper, road, 2.0).metrics()
    assert res.value == pytest.approx(single["rms_body_acc"], rel=1e-12)
    with pytest.raises(InputError, match="c_min"):
        sweep.target(base.damper, "c_min")

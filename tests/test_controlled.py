"""Controlled dampers (issue 19) against references written here, independently of the kernel.

* The semi-active laws against scipy's solve_ivp (DOP853, rtol 1e-10) with the law
  written again from its definition; the on-off laws as a hybrid system: one
  smooth piece per side of the switching surface, switches located by
  solve_ivp's event finder, and the Filippov sliding mode on the surface
  (the force that holds the switching variable at zero) where both sides push
  onto it.
* The ideal skyhook against the closed-form frequency response of the linear
  2-DOF with the extra force ``c_sky x_s'`` (impedance solve).
"""

from __future__ import annotations

import numpy as np
import pytest
from conftest import cosine_bump_road, hybrid_reference
from scipy.integrate import solve_ivp

import quartercar as qc
from quartercar import dampers
from quartercar.errors import InputError

BUMP = (0.5, 0.75, 0.11)  # start, end (s), height (m): the paper's first bump
T_END = 2.5
TIGHT = qc.SolverOptions(rtol=1e-10, atol=1e-12)
C_MIN, C_MAX = 300.0, 4000.0



def _kernel(car, law, t_end=T_END, dt=1e-3, solver=TIGHT):
    return qc.simulate(car, law, qc.roads.cosine_bumps([BUMP]), t_end, dt_out=dt, solver=solver)


# -- the laws, from their definitions ---------------------------------------------------------------------
# force(side, y) -> (f, z'); ``side`` is the sign of the switching variable on the current piece
# (the on-off rules use it in place of the state's sign, which is on the surface at a switch).
def _clip_rule(wanted):
    """Continuous: where ``w v > 0`` the wanted force clipped to ``[c_min v, c_max v]``, elsewhere ``c_min v``."""
    def coef(y):
        v = y[1] - y[3]
        w = wanted(y)
        if w * v > 0:
            return min(max(w / v, C_MIN), C_MAX)
        return C_MIN
    return coef


def _onoff_rule(side, v):
    return C_MAX if side * v > 0 else C_MIN


def _law(coef, tau=0.0):
    """force(side, y) for a commanded coefficient ``coef(side, y)``, optionally lagged (state y[4])."""
    def force(side, y):
        v = y[1] - y[3]
        c_cmd = coef(side, y)
        if tau == 0.0:
            return c_cmd * v, []
        return y[4] * v, [(c_cmd - y[4]) / tau]
    return force


def _add_law(tau_a):
    def force(side, y):
        v = y[1] - y[3]
        return _onoff_rule(side, v) * v, [(y[1] - y[4]) / tau_a]
    return force


# surfaces: (s(y), which acceleration is zero when sliding, how to put y exactly on s = 0)
SKY = (lambda y: y[1], "body", lambda y: y.__setitem__(1, 0.0))
GND = (lambda y: -y[3], "wheel", lambda y: y.__setitem__(3, 0.0))
ADD_S = (lambda y: y[1] - y[4], "body", lambda y: y.__setitem__(4, y[1]))


def _lines(y):
    v = y[1] - y[3]
    return C_MIN * v, C_MAX * v


def reference(car, force, t_eval, y0, surface=None, rtol=1e-10):
    """:func:`conftest.hybrid_reference` over BUMP, the sliding force bounded by ``c_min v``, ``c_max v``."""
    return hybrid_reference(car, force, BUMP, t_eval, y0, surface, _lines, rtol)


def _states(r, n_z=0):
    return np.array([r.body_disp, r.body_vel, r.wheel_disp, r.wheel_vel])


def _rel_err(a, b):
    return float(np.max(np.abs(a - b) / np.max(np.abs(b), axis=1, keepdims=True)))


# -- semi-active laws against solve_ivp --------------------------------------------------------------------
CONTINUOUS = [
    ("skyhook", dampers.Skyhook(2500.0, C_MIN, C_MAX), lambda y: 2500.0 * y[1], 0.0),
    ("groundhook", dampers.Groundhook(2500.0, C_MIN, C_MAX), lambda y: -2500.0 * y[3], 0.0),
    ("hybrid", dampers.HybridHook(2500.0, 2000.0, 0.7, C_MIN, C_MAX),
     lambda y: 0.7 * 2500.0 * y[1] - 0.3 * 2000.0 * y[3], 0.0),
    ("skyhook-lag", dampers.Skyhook(2500.0, C_MIN, C_MAX, tau=0.02), lambda y: 2500.0 * y[1], 0.02),
]


@pytest.mark.parametrize("name,law,wanted,tau", CONTINUOUS, ids=[c[0] for c in CONTINUOUS])
def test_continuous_laws_against_solve_ivp(car, name, law, wanted, tau):
    r = _kernel(car, law)
    rule = _clip_rule(wanted)
    y0 = [0.0] * 4 + ([C_MIN] if tau else [])
    # rtol 1e-12: the kinks of the clipping (not located here) cost solve_ivp accuracy
    ref, _ = reference(car, _law(lambda side, y: rule(y), tau), r.t, y0, rtol=1e-12)
    err = _rel_err(_states(r), ref[:4])
    assert err < 3e-9, err
    # damper power: a semi-active damper never adds energy
    assert np.all(r.damper_force * r.damper_vel >= 0.0)


def _kink_reference(car, wanted, t_eval, rtol=1e-12):
    """States of the continuous clipped law with every kink located: one smooth piece per
    region (0: ``c_min v``, 1: the wanted force, 2: ``c_max v``), solve_ivp's event finder on
    the lines ``v = 0``, ``w = c_min v``, ``w = c_max v``, the region after an event read from
    the state just past it. Returns the states and the kinks crossed per line."""
    ms, mu, ks, kt, ct = car.as_array()

    def region(y):
        v = y[1] - y[3]
        w = wanted(y)
        return 0 if w * v < C_MIN * v * v else (2 if w * v >= C_MAX * v * v else 1)

    def rhs(t, y, k):
        xr, xrd = cosine_bump_road(BUMP, t)
        v = y[1] - y[3]
        f = (C_MIN * v, wanted(y), C_MAX * v)[k]
        tyre = kt * (xr - y[2]) + ct * (xrd - y[3])
        return [y[1], (-ks * (y[0] - y[2]) - f) / ms, y[3], (ks * (y[0] - y[2]) + tyre + f) / mu]

    lines = [lambda t, y, k: y[1] - y[3], lambda t, y, k: wanted(y) - C_MIN * (y[1] - y[3]),
             lambda t, y, k: wanted(y) - C_MAX * (y[1] - y[3])]
    for ev in lines:
        ev.terminal = True
    out = np.full((4, t_eval.size), np.nan)
    y = np.zeros(4)
    t, k, kinks = 0.0, 0, [0, 0, 0]
    for t_stop in (BUMP[0], BUMP[1], float(t_eval[-1])):
        while t < t_stop:
            # at rest (before the bump) all lines are 0: no events until the state has left them
            at_rest = not np.any(y)
            sol = solve_ivp(rhs, (t, min(t + 1e-9, t_stop) if at_rest and t >= BUMP[0] else t_stop), y,
                            method="DOP853", rtol=rtol, atol=rtol * 1e-3, dense_output=True,
                            events=None if at_rest else lines, args=(k,))
            t_new = float(sol.t[-1])
            sel = (t_eval >= t) & ((t_eval <= t_new) if t_new >= t_eval[-1] else (t_eval < t_new))
            if sel.any():
                out[:, sel] = sol.sol(t_eval[sel])
            if sol.status == 1:  # a kink: continue 1 ns past it (the force is continuous there)
                t_new += 1e-9
                kinks[next(i for i, te in enumerate(sol.t_events) if te.size)] += 1
            y = sol.sol(t_new)
            k_new = region(y)
            assert sol.status == 0 or k_new != k, "reference: an event without a change of region"
            k, t = k_new, t_new
    return out, kinks


@pytest.mark.parametrize("name,law,wanted,tau", CONTINUOUS[:3], ids=[c[0] for c in CONTINUOUS[:3]])
def test_clipped_kinks_against_located_reference(car, name, law, wanted, tau):
    """Each step of the continuous laws uses its segment's formula and ends on every kink
    (the segment edges, with ``v = 0`` between the outer segments): the states agree with a
    reference that locates each kink itself (2.4e-10, 8.8e-11, 1.7e-10 reached)."""
    r = _kernel(car, law)
    ref, kinks = _kink_reference(car, wanted, r.t)
    assert sum(kinks) >= 10 and min(kinks) >= 1, kinks  # the test exercises each kind of kink
    err = _rel_err(_states(r), ref)
    assert err < 5e-10, err
    assert np.all(r.damper_force * r.damper_vel >= 0.0)


def _clipped_mismatch(r, wanted):
    """|kernel force - median(c_min v, w, c_max v)| at the output velocities, and each output's region."""
    y = np.array([r.body_disp, r.body_vel, r.wheel_disp, r.wheel_vel])
    v, w = r.damper_vel, wanted(y)
    region = np.where(w * v < C_MIN * v * v, 0, np.where(w * v >= C_MAX * v * v, 2, 1))
    return np.abs(r.damper_force - np.median([C_MIN * v, w, C_MAX * v], axis=0)), region


def test_clipped_skyhook_switches_on_each_kink(car):
    """The force is the clipped law's at every output time, also within 1e-13 s of a kink: each
    located step ends just past its kink (the root finder resolves an edge function that
    rounds to 0 before the edge; 2.5e-11 of the largest force reached). The kinks: the output
    grid refined about each change of region, 50 times per round, 6 rounds (1 ms to 7e-14 s)."""
    law, wanted = CONTINUOUS[0][1], CONTINUOUS[0][2]
    r = _kernel(car, law)
    f_max = np.abs(r.damper_force).max()
    mm, region = _clipped_mismatch(r, wanted)
    worst = mm.max()
    i = np.nonzero(np.diff(region))[0]
    lo, hi = r.t[i], r.t[i + 1]
    assert lo.size >= 20
    for _ in range(6):
        s = qc.simulate(car, law, qc.roads.cosine_bumps([BUMP]), T_END, solver=TIGHT,
                        t_eval=np.unique(np.concatenate([np.linspace(a, b, 50) for a, b in zip(lo, hi)])))
        assert all(s.stats[q] == r.stats[q] for q in ("accepted_steps", "rejected_steps"))  # same steps
        mm, region = _clipped_mismatch(s, wanted)
        worst = max(worst, mm.max())
        for q, (a, b) in enumerate(zip(lo, hi)):
            k = np.nonzero((s.t >= a) & (s.t <= b))[0]
            j = k[np.nonzero(np.diff(region[k]))[0][0]]
            lo[q], hi[q] = s.t[j], s.t[j + 1]
    assert (hi - lo).max() < 1e-13
    assert worst <= 1e-9 * f_max, worst / f_max


def test_clipped_skyhook_few_rejected_steps(car):
    """Kinks cost few rejected steps: no step contains one."""
    # 10 s paper bump at the default tolerances: 188 rejected of 2684 attempts (the
    # polynomial law: 37 of 1567); with the median in every segment 440 of 3165
    res = qc.simulate(car, dampers.Skyhook(2500.0, C_MIN, C_MAX), qc.roads.paper_bump(), 10.0)
    assert res.stats["rejected_steps"] <= 230, res.stats


ONOFF = [
    ("skyhook", dampers.Skyhook(None, C_MIN, C_MAX, mode="on-off"), SKY, 0.0),
    ("groundhook", dampers.Groundhook(None, C_MIN, C_MAX, mode="on-off"), GND, 0.0),
    ("skyhook-lag", dampers.Skyhook(None, C_MIN, C_MAX, mode="on-off", tau=0.005), SKY, 0.005),
]


@pytest.mark.parametrize("name,law,surface,tau", ONOFF, ids=[c[0] for c in ONOFF])
def test_onoff_laws_against_solve_ivp(car, name, law, surface, tau):
    r = _kernel(car, law)
    y0 = [0.0] * 4 + ([C_MIN] if tau else [])
    ref, switches = reference(car, _law(lambda side, y: _onoff_rule(side, y[1] - y[3]), tau), r.t, y0, surface)
    assert len(switches) >= 3  # the test exercises switching
    if tau == 0.0:
        assert any(kind == "slide" for _, kind in switches)  # ... and sliding on the surface
    err = _rel_err(_states(r), ref[:4])
    assert err < 2e-8, err
    assert np.all(r.damper_force * r.damper_vel >= 0.0)


def test_add_against_solve_ivp(car):
    law = dampers.ADD(C_MIN, C_MAX, tau_a=2e-3)
    r = _kernel(car, law)
    ref, switches = reference(car, _add_law(2e-3), r.t, [0.0] * 5, ADD_S)
    assert len(switches) >= 3
    err = _rel_err(_states(r), ref[:4])
    assert err < 2e-7, err
    assert np.all(r.damper_force * r.damper_vel >= 0.0)


@pytest.mark.parametrize("law", [dampers.Skyhook(None, C_MIN, C_MAX, mode="on-off"),
                                 dampers.Groundhook(None, C_MIN, C_MAX, mode="on-off")], ids=["skyhook", "groundhook"])
def test_onoff_gravity_only_shifts_the_response(car, law):
    """The on-off laws read velocities only and the car is linear otherwise, so gravity from the
    static equilibrium shifts the displacements by the static deflection and changes nothing else.
    The car starts at rest on the switching surface, where rounding of the equilibrium leaves
    velocities of 1e-12 m/s whose sign changes are no sliding exit (the run used to stop with
    the step size below 1e-14 s at t = 0.45 s)."""
    solver = qc.SolverOptions(rtol=1e-10, atol=1e-13)
    road = qc.roads.paper_bump()
    with_g = qc.simulate(car, law, road, 10.0, gravity=True, initial="equilibrium", solver=solver)
    without = qc.simulate(car, law, road, 10.0, solver=solver)
    for q in ("body_disp", "body_vel", "wheel_disp", "wheel_vel"):
        a, b = getattr(with_g, q), getattr(without, q)
        if q.endswith("disp"):
            a = a - a[0]
        assert np.abs(a - b).max() <= 2e-8 * np.abs(b).max(), q  # 1.3e-9 skyhook, 7.6e-9 groundhook reached


def test_onoff_skyhook_switches_located(car):
    """At each transversal switch of the reference, the kernel's force is the old side's
    formula 1e-8 s before and the new side's 1e-8 s after (grid points there, mid-run)."""
    law = dampers.Skyhook(None, C_MIN, C_MAX, mode="on-off")
    t = np.linspace(0.0, T_END, 2501)
    _, switches = reference(car, _law(lambda side, y: _onoff_rule(side, y[1] - y[3])), t, [0.0] * 4, SKY)
    crossings = [ts for ts, kind in switches if kind == "cross"]
    assert len(crossings) >= 3
    for ts in crossings:
        sides = []
        for sign in (-1, 1):
            dt = (ts + sign * 1e-8) / 1000  # grid point 1000 on the instant
            r = _kernel(car, law, t_end=1010 * dt, dt=dt)
            v = r.damper_vel[1000]
            on = np.isclose(r.damper_force[1000], C_MAX * v, rtol=1e-12, atol=0.0)
            off = np.isclose(r.damper_force[1000], C_MIN * v, rtol=1e-12, atol=0.0)
            assert on != off
            sides.append(on)
        assert sides[0] != sides[1], ts  # the force switched between ts - 1e-8 and ts + 1e-8


def test_batch_equals_single_runs(car):
    laws = [c[1] for c in CONTINUOUS] + [c[1] for c in ONOFF] + [dampers.ADD(C_MIN, C_MAX)]
    road = qc.roads.cosine_bumps([BUMP])
    b = qc.simulate_batch(car, laws, road, 2.0, store=True)
    for i, law in enumerate(laws):
        r = qc.simulate(car, law, road, 2.0)
        assert np.array_equal(b.result(i).body_acc, r.body_acc)


# -- the ideal skyhook: closed form ------------------------------------------------------------------------
def _ideal_skyhook_frf(car, c_sky, c_p, f):
    """Body acceleration / road displacement of the 2-DOF with ``f = c_p v + c_sky x_s'``."""
    ms, mu, ks, kt, ct = car.as_array()
    out = []
    for w in 2 * np.pi * np.atleast_1d(f):
        s = 1j * w
        m = np.array([[ms * s**2 + (c_p + c_sky) * s + ks, -(c_p * s + ks)],
                      [-(c_p + c_sky) * s - ks, mu * s**2 + c_p * s + ks + kt + ct * s]])
        xs, _ = np.linalg.solve(m, np.array([0.0, kt + ct * s]))
        out.append(s**2 * xs)
    return np.array(out)


def test_ideal_skyhook_against_closed_form(car):
    law = dampers.IdealSkyhook(2500.0, 800.0)
    f = np.array([0.7, 1.2, 3.0, 9.0])
    h = _ideal_skyhook_frf(car, 2500.0, 800.0, f)
    sim = qc.frequency.stepped_sine(car, law, f, 0.005, settle=20.0, solver=TIGHT)
    got = sim.response["body_acc"]
    assert np.max(np.abs(got - h) / np.abs(h)) < 1e-9
    ana = qc.frequency.frf(car, law, "analytic", f_min=0.7, f_max=9.0, points=20)
    assert np.allclose(ana.response["body_acc"], _ideal_skyhook_frf(car, 2500.0, 800.0, ana.freq_hz), rtol=1e-12, atol=0.0)


# -- construction ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("bad,msg", [
    (lambda: dampers.Skyhook(1000.0, 500.0, 400.0), "c_max"),
    (lambda: dampers.Skyhook(1000.0, 100.0, 400.0, mode="bang"), "mode"),
    (lambda: dampers.Skyhook(1000.0, 100.0, 400.0, tau=-1.0), "tau"),
    (lambda: dampers.HybridHook(1.0, 1.0, 1.5, 0.0, 1.0), "alpha"),
    (lambda: dampers.ADD(0.0, 1.0, tau_a=0.0), "tau_a"),
    (lambda: dampers.ActiveForce([1.0, 2.0]), "gains"),
    (lambda: dampers.Skyhook(1000.0, 100.0, 400.0, mode="on-off"), "c_sky.*does not apply"),
    (lambda: dampers.Groundhook(None, 100.0, 400.0), "c_gnd.*required"),
])
def test_bad_input(bad, msg):
    with pytest.raises(InputError, match=msg):
        bad()


@pytest.mark.parametrize("law", [c[1] for c in CONTINUOUS] + [c[1] for c in ONOFF]
                         + [dampers.ADD(1.0, 2.0), dampers.IdealSkyhook(3.0, 1.0), dampers.ActiveForce([1, 2, 3, 4], 5)])
def test_round_trip(law):
    back = dampers.from_dict(law.to_dict())
    assert type(back) is type(law) and back.to_dict() == law.to_dict()
    k0, p0 = law.kernel_spec()
    k1, p1 = back.kernel_spec()
    assert k0 == k1 and np.array_equal(p0, p1)


# -- active: LQR design and the force limit ----------------------------------------------------------------
LQR_WEIGHTS = {"body_acc": 1.0, "susp_defl": 1e4, "tyre_defl": 1e5, "force": 1e-6}


def test_lqr_against_scipy_riccati(car):
    """The gains against scipy's Riccati solver with the cross term written here."""
    pytest.importorskip("control")
    from scipy.linalg import solve_continuous_are

    ms, mu, ks, kt, _ = car.as_array()
    a = np.array([[0, 1, 0, 0], [-ks / ms, 0, ks / ms, 0], [0, 0, 0, 1], [ks / mu, 0, -(ks + kt) / mu, 0]])
    b = np.array([[0], [-1 / ms], [0], [1 / mu]])
    # z = [x_s'', d, x_u] = C x + D f
    c = np.array([[-ks / ms, 0, ks / ms, 0], [1, 0, -1, 0], [0, 0, 1, 0]])
    d = np.array([[-1 / ms], [0], [0]])
    w = np.diag([1.0, 1e4, 1e5])
    r = d.T @ w @ d + 1e-6
    n = c.T @ w @ d
    p = solve_continuous_are(a, b, c.T @ w @ c, r, s=n)
    k = np.linalg.solve(r, b.T @ p + n.T).ravel()
    design = qc.control.lqr(car, LQR_WEIGHTS)
    assert np.allclose(design.gains, -k, rtol=1e-8)
    assert np.all(design.poles.real < 0)
    # closed loop: the analytic FRF of the unlimited actuator equals the design's state space
    law = design.actuator()
    acl = a + b @ design.gains[None, :]
    f = np.array([1.0, 5.0])
    s = 2j * np.pi * f
    bx = np.array([0, 0, 0, kt / mu])
    xs = np.array([np.linalg.solve(si * np.eye(4) - acl, bx) for si in s])
    acc = (acl @ xs.T)[1]
    ana = qc.frequency.frf_linear(car, law, f)
    assert np.allclose(ana.response["body_acc"], acc, rtol=1e-10)


def test_active_force_limit_against_solve_ivp(car):
    pytest.importorskip("control")
    design = qc.control.lqr(car, LQR_WEIGHTS)
    f_max = 600.0
    law = design.actuator(f_max)
    r = _kernel(car, law)
    g = design.gains
    ref, _ = reference(car, lambda side, y: (float(np.clip(g @ y[:4], -f_max, f_max)), []), r.t, [0.0] * 4,
                       rtol=1e-12)
    assert np.max(np.abs(r.damper_force)) == pytest.approx(f_max, rel=1e-12)  # the limit is reached
    assert np.all(np.abs(r.damper_force) <= f_max)
    err = _rel_err(_states(r), ref[:4])
    assert err < 1e-8, err


def test_lqr_bad_weights(car):
    pytest.importorskip("control")
    with pytest.raises(InputError, match="weights"):
        qc.control.lqr(car, {"body_accel": 1.0})
    with pytest.raises(InputError, match="weights"):
        qc.control.lqr(car, {"susp_defl": 1.0})


def test_optimise_tunes_controller_gains(car):
    """optimise varies c_sky and c_max through the law's dict; its best variant's metrics
    equal a single run of the law it reports."""
    from quartercar.studies import optimise, sweep

    road = qc.roads.cosine_bumps([BUMP])
    base = sweep.Base(car, dampers.Skyhook(2000.0, C_MIN, C_MAX), road, t_end=2.0)
    res = optimise.optimise(base, {"c_sky": (500.0, 8000.0), "c_max": (1000.0, 6000.0)}, maxiter=2, popsize=3)
    assert isinstance(res.damper, dampers.Skyhook)
    assert res.damper.c_sky == pytest.approx(res.x[0], rel=1e-15) and res.damper.c_max == pytest.approx(res.x[1])
    single = qc.simulate(car, res.damper, road, 2.0).metrics()
    assert res.value == pytest.approx(single["rms_body_acc"], rel=1e-12)
    with pytest.raises(InputError, match="c_gnd"):
        sweep.target(base.damper, "c_gnd")


def test_dyno_refuses_controlled_laws():
    with pytest.raises(InputError, match="body and wheel velocities"):
        qc.dyno.sine_test(dampers.Skyhook(1000.0, C_MIN, C_MAX), 0.02, 1.0)


def test_optimise_tunes_hybrid_weight(car):
    """optimise varies the hybrid law's c_sky and alpha (bounds must be positive: 0.05..1)."""
    from quartercar.studies import optimise, sweep

    road = qc.roads.cosine_bumps([BUMP])
    base = sweep.Base(car, dampers.HybridHook(2000.0, 1500.0, 0.5, C_MIN, C_MAX), road, t_end=2.0)
    res = optimise.optimise(base, {"c_sky": (500.0, 8000.0), "alpha": (0.05, 1.0)}, maxiter=2, popsize=3)
    assert isinstance(res.damper, dampers.HybridHook) and 0.0 <= res.damper.alpha <= 1.0
    assert res.damper.alpha == pytest.approx(res.x[1], rel=1e-15)
    single = qc.simulate(car, res.damper, road, 2.0).metrics()
    assert res.value == pytest.approx(single["rms_body_acc"], rel=1e-12)

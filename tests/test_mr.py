"""MR damper (Spencer et al. 1997) against references written here, independently of the kernel.

The reference integrates the model in its published form, with the internal
displacement ``y`` itself as the state (the kernel carries ``e = x - y``), by
scipy's solve_ivp (DOP853); under clipped-optimal control as a hybrid system
whose command switches are located by solve_ivp's event finder.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from conftest import cosine_bump_road
from scipy.integrate import solve_ivp

import quartercar as qc
from quartercar import dampers
from quartercar.dampers.mr import SPENCER_1997
from quartercar.errors import InputError

BUMP = (0.5, 0.75, 0.11)  # the paper's first bump: start, end (s), height (m)
T_END = 1.5
TIGHT = qc.SolverOptions(rtol=1e-10, atol=1e-12)
P = SPENCER_1997



def spencer(x, xd, y, z, u, scale=1.0):
    """Force and ``(y', z')`` of Spencer et al.'s Eq. (model of Fig. 5), SI units."""
    alpha = scale * (P["alpha_a"] + P["alpha_b"] * u)
    c0 = scale * (P["c0a"] + P["c0b"] * u)
    c1 = scale * (P["c1a"] + P["c1b"] * u)
    yd = (alpha * z + c0 * xd + scale * P["k0"] * (x - y)) / (c0 + c1)
    r = xd - yd
    zd = -P["gamma"] * abs(r) * z * abs(z) ** (P["n"] - 1) - P["beta"] * r * abs(z) ** P["n"] + P["A"] * r
    return c1 * yd + scale * P["k1"] * (x - P["x0"]), yd, zd


def car_reference(car, t_eval, voltage=None, c_sky=None, v_max=2.25, scale=1.0, band=20.0):
    """Car states (4, n), damper force (n,) and switch times; ``c_sky`` given: clipped-optimal."""
    ms, mu, ks, kt, ct = car.as_array()
    edges = [0.0, BUMP[0], BUMP[1], float(t_eval[-1])]

    def force(y):
        u = voltage if c_sky is None else y[6]
        return spencer(y[0] - y[2], y[1] - y[3], y[4], y[5], u, scale)

    def rhs(t, y, on):
        xr, xrd = cosine_bump_road(BUMP, t)
        f, yd, zd = force(y)
        tyre = kt * (xr - y[2]) + ct * (xrd - y[3])
        d = y[0] - y[2]
        dy = [y[1], (-ks * d - f) / ms, y[3], (ks * d + tyre + f) / mu, yd, zd]
        if c_sky is not None:
            dy.append(-P["eta"] * (y[6] - (v_max if on else 0.0)))
        return dy

    def s(t, y, on):  # the relay: off -> on where the force error rises past band, on -> off below -band
        f = force(y)[0]
        return (c_sky * y[1] - f) * f / (abs(f) + 1.0) + (band if on else -band)

    s.terminal = True
    y = np.zeros(6 if c_sky is None else 7)
    out = np.full((y.size, t_eval.size), np.nan)
    on = False  # at rest the preload force -k1 x0 makes s = -f^2 < 0: command off
    switches = []
    t, k = 0.0, 1
    while t < t_eval[-1]:  # rtol 1e-13: at 1e-10 DOP853 is itself off by 1.6e-7 at 2.25 V (SciPy 1.17.1)
        t_stop = edges[k]
        sel = (t_eval >= t) & (t_eval <= t_stop)
        sol = solve_ivp(rhs, (t, t_stop), y, method="DOP853", rtol=1e-13, atol=1e-15, args=(on,),
                        dense_output=True, events=None if c_sky is None else s)
        out[:, sel] = sol.sol(t_eval[sel])
        y = sol.y[:, -1].copy()
        t = float(sol.t[-1])
        if sol.status == 1:
            switches.append(t)
            on = not on
        elif t >= t_stop:
            k += 1
    f = np.array([force(out[:, i])[0] for i in range(t_eval.size)])
    return out, f, np.array(switches)


def _kernel(car, law):
    return qc.simulate(car, law, qc.roads.cosine_bumps([BUMP]), T_END, dt_out=1e-3, solver=TIGHT)


def _states(res):
    return np.vstack([res.body_disp, res.body_vel, res.wheel_disp, res.wheel_vel])


def _rel_err(res, ref, f_ref):
    st = _states(res)
    worst = max(np.max(np.abs(st[i] - ref[i])) / np.max(np.abs(ref[i])) for i in range(4))
    return worst, np.max(np.abs(res.damper_force - f_ref)) / np.max(np.abs(f_ref))


@pytest.mark.parametrize("voltage", [0.0, 2.25])
def test_constant_voltage_against_solve_ivp(voltage):
    car = qc.QuarterCar.paper()
    res = _kernel(car, dampers.MRDamper(voltage))
    ref, f_ref, _ = car_reference(car, res.t, voltage=voltage)
    err, ferr = _rel_err(res, ref, f_ref)
    # reached: 8e-11 and 4.5e-9 at 0 V, 1.5e-10 and 1.7e-8 at 2.25 V
    assert err < 1e-9 and ferr < 1e-7, (err, ferr)


def test_scale_multiplies_the_force():
    car = qc.QuarterCar.paper()
    res = _kernel(car, dampers.MRDamper(1.0, scale=0.45))
    ref, f_ref, _ = car_reference(car, res.t, voltage=1.0, scale=0.45)
    err, ferr = _rel_err(res, ref, f_ref)
    assert err < 1e-9 and ferr < 1e-7, (err, ferr)  # reached: 1.3e-10 and 1.7e-8


def test_clipped_optimal_skyhook_against_solve_ivp():
    car = qc.QuarterCar.paper()
    law = dampers.MRDamper(c_sky=2500.0, band=50.0)
    res = _kernel(car, law)
    ref, f_ref, switches = car_reference(car, res.t, c_sky=2500.0, band=50.0)
    assert switches.size >= 4 and res.stats["segment_switches"] == switches.size
    err, ferr = _rel_err(res, ref, f_ref)
    assert err < 5e-8 and ferr < 2e-6, (err, ferr)  # reached: 8.5e-9 and 2.4e-7 over 222 switches
    # the controlled damper differs from both fixed voltages
    off = _kernel(car, dampers.MRDamper(0.0))
    assert np.max(np.abs(res.body_acc - off.body_acc)) > 0.05 * np.max(np.abs(off.body_acc))


def test_equilibrium_holds_with_the_accumulator_spring():
    car = qc.QuarterCar.paper()
    res = qc.simulate(car, dampers.MRDamper(1.0), qc.roads.cosine_bumps([BUMP]), 0.4, initial="equilibrium",
                      gravity=True, solver=TIGHT)
    assert np.max(np.abs(res.body_vel)) < 1e-9 and np.max(np.abs(res.body_acc)) < 1e-7


def dyno_reference(voltage, stroke, freq, t):
    """Force along ``x = X sin(2 pi f t)`` from rest at the times ``t``."""
    w = 2 * np.pi * freq

    def rhs(t, s):
        x, xd = stroke * np.sin(w * t), stroke * w * np.cos(w * t)
        _, yd, zd = spencer(x, xd, s[0], s[1], voltage)
        return [yd, zd]

    sol = solve_ivp(rhs, (0.0, t[-1]), [0.0, 0.0], method="DOP853", rtol=1e-11, atol=1e-13, t_eval=t)
    x, xd = stroke * np.sin(w * t), stroke * w * np.cos(w * t)
    return np.array([spencer(x[i], xd[i], sol.y[0, i], sol.y[1, i], voltage)[0] for i in range(t.size)])


def rig(law, stroke, freq, cycles=4, n=20_000):
    """The dyno's compiled driver (RK4, ``n`` steps a cycle) from rest: times and force."""
    from quartercar.kernels.dyno import drive
    from quartercar.kernels.laws import as_kernel_params

    w = 2 * np.pi * freq
    t = np.linspace(0.0, cycles / freq, cycles * n + 1)
    tm = 0.5 * (t[1:] + t[:-1])
    kind, p = law.kernel_spec()
    f = np.empty(t.size)
    zs = np.empty((t.size, law.n_states))
    drive(kind, as_kernel_params(kind, p), t, stroke * np.sin(w * t), stroke * w * np.cos(w * t),
          stroke * np.sin(w * tm), stroke * w * np.cos(w * tm), law.initial_states(), f, zs)
    return t, f


def _cycle_work(t, f, stroke, freq, n=20_000):
    """Work done on the damper over the last cycle, J (periodic rectangle rule)."""
    tl, fl = t[-n - 1:-1], f[-n - 1:-1]
    return float(np.sum(fl * stroke * 2 * np.pi * freq * np.cos(2 * np.pi * freq * tl)) * (tl[1] - tl[0]))


@pytest.mark.parametrize("voltage", [0.0, 1.5])
def test_rig_loop_and_dissipation(voltage):
    stroke, freq = 0.015, 2.5  # the paper's tests: 2.5 Hz, 1.5 cm
    t, f = rig(dampers.MRDamper(voltage), stroke, freq)
    sel = slice(None, None, 100)
    f_ref = dyno_reference(voltage, stroke, freq, t[sel])
    assert np.max(np.abs(f[sel] - f_ref)) < 1e-6 * np.max(np.abs(f_ref))
    assert _cycle_work(t, f, stroke, freq) > 0.0  # a passive MR damper dissipates


def test_dissipation_rises_with_voltage():
    e = [_cycle_work(*rig(dampers.MRDamper(v), 0.015, 2.5), 0.015, 2.5) for v in (0.0, 0.75, 1.5, 2.25)]
    assert all(b > a > 0 for a, b in itertools.pairwise(e))


def test_round_trip_and_kernel_spec():
    for law in (dampers.MRDamper(1.2, scale=0.5, x0=0.0), dampers.MRDamper(c_sky=2000.0, v_max=2.0),
                dampers.MRDamper(gains=[0.0, 2000.0, 0.0, -500.0])):
        back = dampers.from_dict(law.to_dict())
        assert back.to_dict() == law.to_dict()
        np.testing.assert_array_equal(back.kernel_spec()[1], law.kernel_spec()[1])
        assert back.n_states == law.n_states


@pytest.mark.parametrize("kwargs, words", [
    ({"voltage": -1.0}, "'voltage'"),
    ({"voltage": 1.0, "c_sky": 100.0}, "'voltage' does not apply"),
    ({"v_max": 2.0}, "'v_max' applies only"),
    ({"c_sky": 1.0, "gains": [0, 1, 0, 0]}, "either 'c_sky' or 'gains'"),
    ({"gains": [1.0, 2.0]}, "'gains' must hold 4"),
    ({"scale": 0.0}, "'scale'"),
    ({"c0a": -1.0}, "'c0a'"),
    ({"n": 0.5}, "'n' must be at least 1"),
    ({"c2": 1.0}, "Unknown MR damper parameter 'c2'"),
])
def test_bad_input(kwargs, words):
    v = kwargs.pop("voltage", None)
    with pytest.raises(InputError, match=words):
        dampers.MRDamper(v, **kwargs)


def test_dyno_refuses_the_controlled_damper():
    with pytest.raises(InputError, match="controlled from the body and wheel velocities"):
        qc.dyno.sine_test(dampers.MRDamper(c_sky=1000.0), 0.015, 2.5)


def test_optimise_tunes_the_mr_controller():
    """optimise varies the clipped-optimal skyhook's c_sky; its best value equals a single run."""
    from quartercar.studies import optimise, sweep

    car = qc.QuarterCar.paper()
    road = qc.roads.cosine_bumps([BUMP])
    base = sweep.Base(car, dampers.MRDamper(c_sky=2000.0, band=50.0, scale=0.45), road, t_end=1.0)
    res = optimise.optimise(base, {"c_sky": (500.0, 8000.0)}, maxiter=1, popsize=3)
    assert isinstance(res.damper, dampers.MRDamper) and res.damper.c_sky == pytest.approx(res.x[0], rel=1e-15)
    assert res.damper.scale == 0.45 and res.damper.band == 50.0
    single = qc.simulate(car, res.damper, road, 1.0).metrics()
    assert res.value == pytest.approx(single["rms_body_acc"], rel=1e-12)

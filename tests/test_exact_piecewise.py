"""Exact band crossings of piecewise-linear laws (:mod:`quartercar.kernels.lti_bands`).

The references are independent of the kernel: ``solve_ivp`` (DOP853) with a segment-frozen
right-hand side written here, SciPy's own event location for the band edges, the Filippov
sliding mode written out (force from ``x_s'' = x_u''``, events where it leaves the jump), and
Eq. 11 inline; for single crossings, ``scipy.linalg.expm`` with ``brentq``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import quartercar as qc
from quartercar.batch import pack, run_packed
from quartercar.kernels import integrator as ki
from quartercar.kernels import lti
from quartercar.kernels import lti_bands as lb

BUMPS = ((0.50, 0.75, 0.11), (3.00, 3.25, 0.055))  # Eq. 11, as qc.roads.paper_bump()
STATES = ("body_disp", "body_vel", "wheel_disp", "wheel_vel")
TIGHT = qc.SolverOptions(rtol=1e-11, atol=1e-14)
T_END = 8.0


def reference(car, law, t_end, dt_out, fine=None):
    """Grid states (4, n), switch instants and sliding intervals of ``law`` on Eq. 11 from rest.

    ``fine = (t_a, t_b)``: steps of at most 1 us there (SciPy looks for events only
    between its steps, so a graze shorter than a step needs them)."""
    ms, mu, ks, kt, ct = car.as_array()
    edges, origin, coef = law.segments()
    assert coef.shape[1] == 2

    def force(i, v):
        return coef[i, 0] + coef[i, 1] * (v - origin[i])

    def road(t):
        xr = xrd = 0.0
        for t0, t1, a in BUMPS:
            if t0 <= t < t1:
                om = 2.0 * math.pi / (t1 - t0)
                xr += 0.5 * a * (1.0 - math.cos(om * (t - t0)))
                xrd += 0.5 * a * om * math.sin(om * (t - t0))
        return xr, xrd

    def accelerations(t, y, f):
        xr, xrd = road(t)
        d = y[0] - y[2]
        return (-ks * d - f) / ms, (ks * d + kt * (xr - y[2]) + ct * (xrd - y[3]) + f) / mu

    def slide_force(t, y):  # x_s'' = x_u'' solved for the damper force
        xr, xrd = road(t)
        d = y[0] - y[2]
        return -(ks * d / ms + (ks * d + kt * (xr - y[2]) + ct * (xrd - y[3])) / mu) / (1.0 / ms + 1.0 / mu)

    def vdot(t, y, i):
        a_s, a_u = accelerations(t, y, force(i, y[1] - y[3]))
        return a_s - a_u

    def event(fun, direction):
        fun.terminal = True
        fun.direction = direction
        return fun

    grid = np.arange(int(round(t_end / dt_out)) + 1) * dt_out
    out = np.full((4, grid.size), np.nan)
    stops = sorted({b for t0, t1, _ in BUMPS for b in (t0, t1) if b < t_end} | set(fine or ()) | {t_end})
    y, t = np.zeros(4), 0.0
    mode, seg = "band", int(np.searchsorted(edges, 0.0, side="right"))
    switches, slides = [], []
    while t < t_end:
        t_stop = min(s for s in stops if s > t)
        if mode == "band":
            def rhs(tt, yy, i=seg):
                a_s, a_u = accelerations(tt, yy, force(i, yy[1] - yy[3]))
                return [yy[1], a_s, yy[3], a_u]
            # an edge value of exactly 0 (the state put on the edge, or at rest) counts as inside
            evs = []
            if seg > 0:
                evs.append(event(lambda tt, yy, e=edges[seg - 1]: (yy[1] - yy[3] - e) or 1e-300, -1))
            if seg < edges.size:
                evs.append(event(lambda tt, yy, e=edges[seg]: (yy[1] - yy[3] - e) or -1e-300, 1))
        else:
            def rhs(tt, yy):
                a_s, a_u = accelerations(tt, yy, slide_force(tt, yy))
                return [yy[1], a_s, yy[3], a_u]
            f_a, f_b = force(seg, edges[seg]), force(seg + 1, edges[seg])
            evs = [event(lambda tt, yy, f=min(f_a, f_b): slide_force(tt, yy) - f, -1),
                   event(lambda tt, yy, f=max(f_a, f_b): slide_force(tt, yy) - f, 1)]
        in_fine = fine is not None and fine[0] <= t < fine[1]
        s = solve_ivp(rhs, (t, t_stop), y, method="DOP853", rtol=1e-12, atol=1e-15, events=evs,
                      dense_output=True, max_step=1e-6 if in_fine else np.inf)
        assert s.success, s.message
        hit = [k for k, te in enumerate(s.t_events) if te.size]
        t_new = s.t_events[hit[0]][0] if hit else t_stop
        sel = (grid >= t) & ((grid < t_new) if t_new < t_end else (grid <= t_end + 1e-9 * dt_out))
        out[:, sel] = s.sol(np.minimum(grid[sel], t_new))
        y = s.y_events[hit[0]][0].copy() if hit else s.y[:, -1].copy()
        if hit:
            switches.append(t_new)
            up = evs[hit[0]].direction > 0
            if mode == "band":
                to = seg + 1 if up else seg - 1
                y[3] = y[1] - edges[seg if up else seg - 1]  # on the edge
                sd_to = vdot(t_new, y, to)
                if sd_to == 0.0 or (sd_to > 0.0) == up:
                    seg = to
                elif (vdot(t_new, y, seg) > 0.0) == up:  # both sides push onto the edge
                    mode, seg = "slide", min(seg, to)
                    slides.append([t_new, np.nan])
                # else: grazing, stay
            else:
                slides[-1][1] = t_new
                mode, seg = "band", seg + 1 if up else seg
        t = t_new
    assert not np.isnan(out).any()
    return out, np.array(switches), slides


LAWS = {
    "proportional": qc.dampers.Piecewise.paper(643.0),
    "continuous": qc.dampers.Piecewise.paper(522.0, form="continuous"),
    # the force rises across the 0.1 m/s edges (1000 -> 6000 N s/m): sliding modes on the bumps
    "sliding": qc.dampers.Piecewise((1000.0, 6000.0), (1000.0, 6000.0), (0.1,), (0.1,)),
    "lookup": qc.dampers.Lookup([-1.0, -0.3, -0.05, 0.1, 0.3, 1.0], [-2500.0, -900.0, -100.0, 250.0, 700.0, 2000.0],
                                method="linear"),
}


@pytest.fixture(scope="module")
def references():
    car = qc.QuarterCar.paper()
    return {name: reference(car, law, T_END, 1e-3) for name, law in LAWS.items()}


def _max_rel(res, states):
    return max(np.abs(getattr(res, q) - states[i]).max() / np.abs(states[i]).max() for i, q in enumerate(STATES))


@pytest.mark.parametrize("name", list(LAWS))
def test_exact_bands_against_solve_ivp_and_stepping(name, references):
    """Exact crossings against the solve_ivp reference (measured 4e-12 to 3e-11) and against the
    Runge-Kutta path at rtol 1e-11 (measured 1e-11 to 5e-9, the stepped path's own error);
    the same number of band switches as the reference's events."""
    car, road, law = qc.QuarterCar.paper(), qc.roads.paper_bump(), LAWS[name]
    states, switches, slides = references[name]
    exact = qc.simulate(car, law, road, t_end=T_END, solver=TIGHT)
    stepped = qc.simulate(car, law, road, t_end=T_END, solver=qc.SolverOptions(rtol=1e-11, atol=1e-14,
                                                                                exact_linear=False))
    assert _max_rel(exact, states) <= 2e-10
    assert _max_rel(stepped, states) <= 1e-8
    # the stepped path's accelerations while it slides are off by up to 2.7e-8 (its states by 5e-9)
    names = STATES + ("susp_defl", "damper_vel") + (() if name == "sliding" else
                                                     ("body_acc", "wheel_acc", "damper_force", "tyre_force"))
    for q in names:
        x, r = getattr(exact, q), getattr(stepped, q)
        assert np.abs(x - r).max() <= 1e-8 * np.abs(r).max(), q
    assert exact.stats["segment_switches"] == switches.size == stepped.stats["segment_switches"]
    assert (len(slides) > 0) == (name == "sliding")
    if name != "sliding":  # no Runge-Kutta step at all
        assert exact.stats["accepted_steps"] == 0
    else:  # steps only while sliding
        assert 0 < exact.stats["accepted_steps"] < 0.05 * stepped.stats["accepted_steps"]


def test_sliding_mode_holds_the_edge(references):
    """While the reference slides, the exact run keeps v on the 0.1 m/s edge; at default tolerances
    the whole run stays within 1e-8 of the reference (measured 9e-10)."""
    car, road, law = qc.QuarterCar.paper(), qc.roads.paper_bump(), LAWS["sliding"]
    states, _, slides = references["sliding"]
    r = qc.simulate(car, law, road, t_end=T_END)
    assert _max_rel(r, states) <= 1e-8
    longest = max(slides, key=lambda s: s[1] - s[0])
    assert longest[1] - longest[0] > 5e-3
    inside = (r.t > longest[0] + 1e-4) & (r.t < longest[1] - 1e-4)
    assert inside.sum() >= 4
    assert np.abs(np.abs(r.damper_vel[inside]) - 0.1).max() <= 1e-9


def _band_args(car_arr, c1, dt_out):
    mats = np.empty((lb.N_MATS, 4, 4))
    lb.band_matrices(car_arr, c1, dt_out, mats)
    return mats, np.empty((lb.W_ROWS, lb.W_COLS)), np.empty((2, 8), dtype=np.complex128)


@pytest.mark.parametrize("dt_out", [1e-3, 0.05])
def test_crossing_instant_against_expm_and_brentq(dt_out):
    """One band on a flat road with gravity and an offset force: the crossing instant and the state
    there against brentq on v(t) = e_v^T expm(A t) e_0 (SciPy), on a fine and a coarse grid
    (the coarse one samples at a fraction of it)."""
    car = qc.QuarterCar(290.0, 59.0, 16812.0, 190000.0, c_t=150.0)
    ca = np.r_[car.as_array(), 1.0 / car.m_s, 1.0 / car.m_u]
    c0, c1, grav, x0 = 35.0, 1200.0, 9.81, 0.02
    mats, work, cw = _band_args(ca, c1, dt_out)
    y_eq = np.empty(4)
    lti.equilibrium(ca, grav, c0, x0, y_eq)
    y = y_eq + np.array([0.01, 0.05, -0.002, -0.1])  # v = 0.15 m/s, band [-0.05, 0.3)
    a = np.empty((4, 4))
    lti.system_matrix(ca, c1, a)
    e0 = y - y_eq

    def v(t, edge):
        e = scipy.linalg.expm(a * t) @ e0
        return e[1] - e[3] - edge
    ts = np.linspace(0.0, 2.0, 2001)
    vs = np.array([v(t, 0.0) for t in ts])
    lo, hi = -0.05, 0.3
    k = np.flatnonzero((vs >= hi) | (vs < lo))[0]
    edge = hi if vs[k] >= hi else lo
    t_ref = brentq(v, ts[k - 1], ts[k], args=(edge,), xtol=1e-15, rtol=1e-15)
    fold = np.zeros((3, ki.N_METRIC))
    out = np.empty((ki.N_OUT, 2001))
    yk = y.copy()
    kb, _, t_new, direction = lb.advance_bands(ca, grav, c0, c1, x0, 0, np.empty((4, 1)), mats, work, cw, lo, hi, yk,
                                              0.0, 2.0, 0, out.shape[1], dt_out, False, 2.0, 0.0, 2.0, 0, out, fold)
    assert direction == (1 if edge == hi else -1)
    assert t_new == pytest.approx(t_ref, abs=1e-13)
    np.testing.assert_allclose(yk, scipy.linalg.expm(a * t_new) @ e0 + y_eq, rtol=0, atol=1e-13)
    assert kb == math.ceil(t_new / dt_out - 1e-12)  # the grid points before the crossing, all written
    for j in range(kb):
        np.testing.assert_allclose(out[2:4, j], (scipy.linalg.expm(a * j * dt_out) @ e0 + y_eq)[:2], rtol=0,
                                   atol=1e-13)


def test_graze_between_grid_points_is_found():
    """An edge 1e-6 m/s below a velocity peak: v is above it for about 0.1 ms, between two grid
    points, and both crossings are found (two more switches than with the edge above the peak),
    against a reference stepping at most 1 us around the peak."""
    car, road = qc.QuarterCar.paper(), qc.roads.paper_bump()
    one = qc.dampers.Piecewise((2775.0,), (1665.0,), (), ())
    fine = qc.simulate(car, one, road, t_end=1.0, dt_out=1e-6, solver=TIGHT)
    k = int(np.argmax(fine.damper_vel))
    v_peak, t_peak = fine.damper_vel[k], fine.t[k]
    assert 0.1 < v_peak
    below = qc.dampers.Piecewise((2775.0, 1875.0), (1665.0,), (v_peak - 1e-6,), ())
    above = qc.dampers.Piecewise((2775.0, 1875.0), (1665.0,), (v_peak + 1e-6,), ())
    r_below = qc.simulate(car, below, road, t_end=1.0)
    r_above = qc.simulate(car, above, road, t_end=1.0)
    assert r_below.stats["segment_switches"] == r_above.stats["segment_switches"] + 2
    states, switches, _ = reference(car, below, 1.0, 1e-3, fine=(t_peak - 1e-3, t_peak + 1e-3))
    assert switches.size == r_below.stats["segment_switches"]
    assert _max_rel(r_below, states) <= 1e-9


@pytest.mark.parametrize("window", [None, (0.7, 7.3)])
def test_metrics_only_equals_the_stored_grid(window):
    """Metrics-only batches on the exact band path against the stored grid of the same run."""
    car = qc.QuarterCar.paper()
    p = pack([car, car], [LAWS["proportional"], LAWS["lookup"]], qc.roads.paper_bump())
    acc, info, *_ = run_packed(p, T_END, dt_out=1e-3, window=window, store=False)
    _, _, out, *_ = run_packed(p, T_END, dt_out=1e-3, store=True)
    t = out[0, 0]
    mask = np.ones(t.size, bool) if window is None else (t >= window[0] - 1e-12) & (t <= window[1] + 1e-12)
    for v in range(2):
        assert acc[v, 0, 3] == mask.sum()
        for q, qname in enumerate(ki.METRIC_NAMES):
            x = out[v, ki.OUTPUT_NAMES.index(qname), mask]
            scale = np.abs(x).max()
            assert acc[v, q, 0] == pytest.approx(x.max(), abs=1e-12 * scale), (qname, "max")
            assert acc[v, q, 1] == pytest.approx(x.min(), abs=1e-12 * scale), (qname, "min")
            assert acc[v, q, 2] == pytest.approx((x * x).sum(), rel=1e-11), (qname, "sum of squares")


def test_road_faster_than_the_lattice_steps():
    """A 200 Hz sine road turns by more than a quarter radian between the 1 ms lattice samples,
    where crossings could hide: that stretch steps, and agrees with stepping everywhere."""
    car, law = qc.QuarterCar.paper(), LAWS["proportional"]
    road = qc.roads.sine(2e-4, 200.0, 0.0, 0.1, 0.4)
    exact = qc.simulate(car, law, road, t_end=0.6, solver=TIGHT)
    stepped = qc.simulate(car, law, road, t_end=0.6, solver=qc.SolverOptions(rtol=1e-11, atol=1e-14,
                                                                              exact_linear=False))
    assert exact.stats["segment_switches"] == stepped.stats["segment_switches"] > 50
    for q in STATES:
        x, r = getattr(exact, q), getattr(stepped, q)
        assert np.abs(x - r).max() <= 1e-8 * np.abs(r).max(), q

"""Kernel speed against scipy.integrate.solve_ivp, in one process, at equal or better accuracy.

For each damper law of the paper, one 10 s paper-bump run with output on a
1 ms grid:

* baseline: what a competent user writes: ``solve_ivp(method="RK45",
  rtol=1e-6, atol=1e-9, max_step=0.05)`` with ``t_eval`` on the grid and a
  plain scalar right-hand side (floats, the damper law and the Eq. 11 road
  inline with ``math.cos``; :func:`plain_rhs`); body acceleration evaluated
  from the equations at the sampled states;
* quartercar: ``simulate()`` after warm-up, with its default tolerances
  (rtol 1e-7, atol 1e-10) and with ``MATCHED`` tolerances (rtol 3e-6,
  atol 3e-9), a fixed point of comparison: the printed errors show that a
  stepped run is less accurate than the baseline there (the polynomial law);
* "equal accuracy": the loosest tolerances of the ``LADDER`` (rtol, with atol
  = 1e-3 rtol, from the default up) at which quartercar is still at least as
  accurate as the baseline on both printed measures (body acceleration and
  peaks), found per law before the timing: the comparison the speed target
  names ("none" if not even the default is);
* the same search with ``exact_linear=False`` ("steps", its rtol printed):
  Runge-Kutta everywhere. With the default ``exact_linear=True`` the linear law
  and the piecewise law in both forms take no step at all on this road (the bumps
  and flat stretches are crossed with the exact solution, :mod:`quartercar.kernels.lti`,
  the piecewise law band by band with the switches located on it,
  :mod:`quartercar.kernels.lti_bands`), so their "default", "matched" and "equal"
  rows measure that exact path (tolerance-free) and "steps" the integrator;
* accuracy of both against a reference: ``solve_ivp(method="DOP853",
  rtol=1e-12, atol=1e-14)`` integrated interval by interval between the
  road's breakpoints (so the reference never steps over a bump edge).

Baseline and quartercar runs are interleaved in ``--repeat`` rounds (one
baseline run, then 20 runs of each setting) and the ratio is the median of the
per-round ratios, so a drift of the machine's speed cancels. Prints per law
the median wall times, that ratio, and the max error of body acceleration and
of the peaks. Run:
``python benchmarks/bench_kernel.py``.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from scipy.integrate import solve_ivp

import quartercar as qc
from timing import paper_laws  # benchmarks/timing.py, next to this script

#: the baseline: RK45 at rtol 1e-6, atol 1e-9 (SciPy's 1e-6 would make it less accurate for the same
#: cost), max_step 0.05 s, a fifth of a bump (without it RK45 steps over both 0.25 s bumps after the
#: flat first 0.5 s; at atol 1e-9 the tolerance, not this limit, sets the step count)
BASELINE = dict(method="RK45", rtol=1e-6, atol=1e-9, max_step=0.05)
MATCHED = qc.SolverOptions(rtol=3e-6, atol=3e-9)
LADDER = (1e-7, 2e-7, 3e-7, 5e-7, 7e-7, 1e-6, 1.5e-6, 2e-6, 3e-6, 1e-5, 3e-5, 1e-4, 3e-4)


def plain_rhs(name, car, law):
    """The right-hand side a competent user writes: scalar floats, the law and Eq. 11 inline."""
    ms, mu, ks, kt, ct = (float(x) for x in car.as_array())
    bumps = ((0.50, 0.75, 0.11), (3.00, 3.25, 0.055))  # Eq. 11, as qc.roads.paper_bump()
    w = 8.0 * math.pi
    if name == "linear":
        c = float(law.c)

        def force(v):
            return c * v
    elif name.startswith("piecewise"):
        (cr1, cr2), (cc1, cc2) = (float(x) for x in law.rebound), (float(x) for x in law.compression)
        if law.form == "proportional":
            def force(v):
                if v >= 0.0:
                    return cr1 * v if v < 0.2 else cr2 * v
                return cc1 * v if v >= -0.2 else cc2 * v
        else:
            def force(v):
                if v >= 0.0:
                    return cr1 * v if v < 0.2 else cr1 * 0.2 + cr2 * (v - 0.2)
                return cc1 * v if v >= -0.2 else -cc1 * 0.2 + cc2 * (v + 0.2)
    else:
        a0, a1, a2, a3, a4 = (float(x) for x in law.coefficients)

        def force(v):
            return a0 + v * (a1 + v * (a2 + v * (a3 + v * a4)))

    def f(t, y):
        xs, vs, xu, vu = y
        xr = xrd = 0.0
        for t0, t1, a in bumps:
            if t0 <= t < t1:
                xr = 0.5 * a * (1.0 - math.cos(w * (t - t0)))
                xrd = 0.5 * a * w * math.sin(w * (t - t0))
        fs = ks * (xs - xu)
        fd = force(vs - vu)
        return [vs, (-fs - fd) / ms, vu, (fs + kt * (xr - xu) + ct * (xrd - vu) + fd) / mu]

    return f


def body_acc(car, damper, y):
    return (-car.k_s * (y[0] - y[2]) - damper.force(y[1] - y[3])) / car.m_s


def baseline(rhs, car, damper, t_grid):
    s = solve_ivp(rhs, (0.0, t_grid[-1]), np.zeros(4), t_eval=t_grid, **BASELINE)
    return s.y, body_acc(car, damper, s.y)


def reference(name, car, damper, road, t_grid):
    """DOP853 at rtol 1e-12 restarted at every road breakpoint."""
    edges = np.unique(np.concatenate([[0.0], road.breakpoints(), [t_grid[-1]]]))
    edges = edges[edges <= t_grid[-1]]
    y0 = np.zeros(4)
    ys = np.empty((4, t_grid.size))
    rhs = plain_rhs(name, car, damper)
    for a, b in zip(edges[:-1], edges[1:]):
        sel = (t_grid >= a) & (t_grid <= b)
        s = solve_ivp(rhs, (a, b), y0, method="DOP853", rtol=1e-12, atol=1e-14, t_eval=t_grid[sel],
                      dense_output=True)
        ys[:, sel] = s.y
        y0 = s.sol(b)
    return ys, body_acc(car, damper, ys)


def peaks(y, acc):
    return np.array([acc.max(), y[0].max(), (y[0] - y[2]).max()])


def errors(r, a_ref, p_ref, scale):
    """Max error of body acceleration (relative to its largest magnitude) and of the peaks."""
    y = np.vstack([r.body_disp, r.body_vel, r.wheel_disp, r.wheel_vel])
    return np.abs(r.body_acc - a_ref).max() / scale, np.abs(peaks(y, r.body_acc) / p_ref - 1).max()


def equal_accuracy(car, law, road, a_ref, p_ref, scale, e_b, ep_b, exact=True):
    """The loosest LADDER tolerances at least as accurate as the baseline on both measures,
    from the tightest up to the first that is not (None if the tightest is not)."""
    best = None
    for rtol in LADDER:
        opts = qc.SolverOptions(rtol=rtol, atol=1e-3 * rtol, exact_linear=exact)
        e_q, ep_q = errors(qc.simulate(car, law, road, solver=opts), a_ref, p_ref, scale)
        if e_q > e_b or ep_q > ep_b:
            break
        best = opts
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    car, road = qc.QuarterCar.paper(), qc.roads.paper_bump()
    laws = paper_laws()
    t = np.arange(10001) * 1e-3
    t0 = time.perf_counter()
    qc.simulate(car, laws["linear"], road)
    print(f"first call (compile or cache load): {time.perf_counter() - t0:.2f} s")
    print(f"{'law':22s} {'tolerance':>10s} {'solve_ivp ms':>12s} {'quartercar ms':>13s} {'ratio':>7s} "
          f"{'err acc ivp':>11s} {'err acc qc':>11s} {'err peaks ivp':>13s} {'err peaks qc':>12s}")
    for name, law in laws.items():
        rhs = plain_rhs(name, car, law)
        y_ref, a_ref = reference(name, car, law, road, t)
        scale = np.abs(a_ref).max()
        p_ref = peaks(y_ref, a_ref)
        y_b, a_b = baseline(rhs, car, law, t)
        e_b = np.abs(a_b - a_ref).max() / scale
        ep_b = np.abs(peaks(y_b, a_b) / p_ref - 1).max()
        equal = equal_accuracy(car, law, road, a_ref, p_ref, scale, e_b, ep_b)
        stepped = equal_accuracy(car, law, road, a_ref, p_ref, scale, e_b, ep_b, exact=False)
        opts_list = [("default", None), ("matched", MATCHED)]
        for label, opts in (("equal", equal), ("steps", stepped)):
            if opts is None:
                print(f"{name}: not even the default tolerances are as accurate as the baseline ({label})")
            else:
                opts_list.append((f"{label} {opts.rtol:.2g}", opts))
        for _, opts in opts_list:
            qc.simulate(car, law, road, solver=opts)  # warm
        # Interleaved rounds: one baseline run, then 20 runs of each quartercar setting;
        # the ratio is taken per round (so a drift of the machine's speed during the
        # benchmark cancels) and its median over rounds is reported.
        tb, tq, ratios = [], {lab: [] for lab, _ in opts_list}, {lab: [] for lab, _ in opts_list}
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            baseline(rhs, car, law, t)
            tb.append(time.perf_counter() - t0)
            for label, opts in opts_list:
                ts = []
                for _ in range(20):
                    t0 = time.perf_counter()
                    qc.simulate(car, law, road, solver=opts)
                    ts.append(time.perf_counter() - t0)
                tq[label].append(np.median(ts))
                ratios[label].append(tb[-1] / tq[label][-1])
        mb = np.median(tb)
        for label, opts in opts_list:
            e_q, ep_q = errors(qc.simulate(car, law, road, solver=opts), a_ref, p_ref, scale)
            mq = np.median(tq[label])
            print(f"{name:22s} {label:>10s} {mb * 1e3:12.2f} {mq * 1e3:13.3f} {np.median(ratios[label]):7.0f} "
                  f"{e_b:11.2e} {e_q:11.2e} {ep_b:13.2e} {ep_q:12.2e}", flush=True)

if __name__ == "__main__":
    main()

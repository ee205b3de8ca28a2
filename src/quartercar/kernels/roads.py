"""Compiled road evaluation: x_r(t) and x_r'(t) from a piecewise table.

Every road of :mod:`quartercar.roads` is packed (in Python, once) into one
row per interval between its breakpoints ``tb`` (interval ``i`` is
``tb[i-1] <= t < tb[i]``, interval 0 extends to -inf, the last to +inf)::

    row = [origin, c0, c1, c2, c3, A1, w1, p1, A2, w2, p2]
    x_r = c0 + c1 tau + c2 tau^2 + c3 tau^3 + A1 cos(w1 tau + p1) + A2 cos(w2 tau + p2)
    tau = t - origin

Cosine bumps, sines, Adams STEP cubics, steps and sampled tables all take
this form. The integrator never lets a step cross a breakpoint and passes the
interval index of the step, so evaluation is O(1), branch-light, and every
stage of a step uses the formula of one interval (a jump or kink of the road
is never smeared over a step).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

ROW = 11


@njit(cache=True, error_model="numpy", inline="always")
def road_eval(rp, iv, t):
    """Return ``(x_r, x_r')`` (m, m/s) at time ``t`` (s) in interval ``iv``."""
    b = iv * ROW
    tau = t - rp[b]
    c1 = rp[b + 2]
    c2 = rp[b + 3]
    c3 = rp[b + 4]
    x = rp[b + 1] + tau * (c1 + tau * (c2 + tau * c3))
    xd = c1 + tau * (2.0 * c2 + 3.0 * c3 * tau)
    a1 = rp[b + 5]
    if a1 != 0.0:
        arg = rp[b + 6] * tau + rp[b + 7]
        x += a1 * math.cos(arg)
        xd -= a1 * rp[b + 6] * math.sin(arg)
    a2 = rp[b + 8]
    if a2 != 0.0:
        arg = rp[b + 9] * tau + rp[b + 10]
        x += a2 * math.cos(arg)
        xd -= a2 * rp[b + 9] * math.sin(arg)
    return x, xd


@njit(cache=True, error_model="numpy")
def road_eval_many(rp, tb, t):
    """Vectorised :func:`road_eval` (right-continuous at breakpoints)."""
    x = np.empty(t.size)
    xd = np.empty(t.size)
    iv = np.searchsorted(tb, t, side="right")
    for i in range(t.size):
        x[i], xd[i] = road_eval(rp, iv[i], t[i])
    return x, xd

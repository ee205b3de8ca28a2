"""Compiled road evaluation: x_r(t) and x_r'(t) from a packed term list (a short loop over
terms measured faster than a per-interval polynomial table).

Packed layout (see :mod:`quartercar.roads`)::

    rp = [n_terms, (kind, a, b, c, d, e) * n_terms, table data...]

Kinds: 0 cosine bump (t0, t1, amp); 1 Adams STEP (t0, h0, t1, h1);
2 Heaviside step (t0, height); 3 sine (amp, freq_hz, phase_rad, t_start,
t_stop); 4 sampled table, linear (offset, n) with t at rp[offset:offset+n] and
x at rp[offset+n:offset+2n].

``ts`` selects the interval between road breakpoints: the kernel never lets a
step cross a breakpoint and evaluates every stage of a step with the formula
of the interval the step starts in, so a jump or kink of the road is never
smeared over a step. For plain evaluation pass ``ts = t``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

TERM_WIDTH = 6
COS_BUMP, STEP, HEAVISIDE, SINE, TABLE = 0, 1, 2, 3, 4


@njit(cache=True, error_model="numpy", inline="always")
def road_eval(rp, t, ts):
    """Return ``(x_r, x_r')`` at time ``t`` (s), with the interval chosen by ``ts``."""
    n = int(rp[0])
    x = 0.0
    xd = 0.0
    for i in range(n):
        j = 1 + TERM_WIDTH * i
        kind = int(rp[j])
        a = rp[j + 1]
        b = rp[j + 2]
        c = rp[j + 3]
        if kind == COS_BUMP:
            if a <= ts < b:
                w = 2.0 * math.pi / (b - a)
                x += 0.5 * c * (1.0 - math.cos(w * (t - a)))
                xd += 0.5 * c * w * math.sin(w * (t - a))
        elif kind == STEP:
            d = rp[j + 4]
            if ts < a:
                x += b
            elif ts >= c:
                x += d
            else:
                u = (t - a) / (c - a)
                x += b + (d - b) * u * u * (3.0 - 2.0 * u)
                xd += (d - b) * 6.0 * u * (1.0 - u) / (c - a)
        elif kind == HEAVISIDE:
            if ts >= a:
                x += b
        elif kind == SINE:
            if rp[j + 4] <= ts < rp[j + 5]:
                w = 2.0 * math.pi * b
                arg = w * (t - rp[j + 4]) + c
                x += a * math.sin(arg)
                xd += a * w * math.cos(arg)
        else:  # TABLE
            off = int(a)
            m = int(b)
            if ts < rp[off]:
                x += rp[off + m]
            elif ts >= rp[off + m - 1]:
                x += rp[off + 2 * m - 1]
            else:
                lo = 0
                hi = m - 1
                while hi - lo > 1:  # bisection: rp[off+lo] <= ts < rp[off+hi]
                    mid = (lo + hi) // 2
                    if rp[off + mid] <= ts:
                        lo = mid
                    else:
                        hi = mid
                t0 = rp[off + lo]
                slope = (rp[off + m + hi] - rp[off + m + lo]) / (rp[off + hi] - t0)
                x += rp[off + m + lo] + slope * (t - t0)
                xd += slope
    return x, xd


@njit(cache=True, error_model="numpy", inline="always")
def road_const(rp, ts):
    """``(True, x_r)`` if the road is constant over the interval between breakpoints
    that ``ts`` selects (no term varies there, as :func:`road_eval` evaluates it),
    else ``(False, x_r(ts))``. (One exit, no early return: see :mod:`.laws` on
    reference counts.)"""
    flat = True
    for i in range(int(rp[0])):
        j = 1 + TERM_WIDTH * i
        kind = int(rp[j])
        if kind == COS_BUMP:
            flat = flat and not (rp[j + 1] <= ts < rp[j + 2])
        elif kind == STEP:
            flat = flat and not (rp[j + 1] <= ts < rp[j + 3])
        elif kind == SINE:
            flat = flat and not (rp[j + 4] <= ts < rp[j + 5])
        elif kind == TABLE:
            off = int(rp[j + 1])
            flat = flat and not (rp[off] <= ts < rp[off + int(rp[j + 2]) - 1])
    x, _ = road_eval(rp, ts, ts)
    return flat, x


@njit(cache=True, error_model="numpy")
def road_phasors(rp, ts, ph):
    """The road over the interval that ``ts`` selects as ``x_r(t) = x_c + Re sum_m
    alpha_m exp(i w_m (t - t_m))`` (constant, cosine-bump and sine terms active).

    Writes ``ph[:, m] = (Re alpha_m, Im alpha_m, w_m (rad/s), t_m (s))`` and returns
    ``(n, x_c)``; ``n = -1`` if a term varies otherwise there (STEP transition,
    table). The same term formulas as :func:`road_eval`; the tests compare them.
    """
    n = 0
    xc = 0.0
    for i in range(int(rp[0])):
        j = 1 + TERM_WIDTH * i
        kind = int(rp[j])
        a = rp[j + 1]
        b = rp[j + 2]
        c = rp[j + 3]
        if kind == COS_BUMP:
            if a <= ts < b:  # c/2 (1 - cos(w (t - a)))
                xc += 0.5 * c
                ph[0, n] = -0.5 * c
                ph[1, n] = 0.0
                ph[2, n] = 2.0 * math.pi / (b - a)
                ph[3, n] = a
                n += 1
        elif kind == STEP:
            if ts < a:
                xc += b
            elif ts >= c:
                xc += rp[j + 4]
            else:
                return -1, 0.0
        elif kind == HEAVISIDE:
            if ts >= a:
                xc += b
        elif kind == SINE:
            if rp[j + 4] <= ts < rp[j + 5]:  # a sin(w (t - t_s) + phase) = Re(-i a e^{i phase} e^{i w (t - t_s)})
                ph[0, n] = a * math.sin(c)
                ph[1, n] = -a * math.cos(c)
                ph[2, n] = 2.0 * math.pi * b
                ph[3, n] = rp[j + 4]
                n += 1
        else:  # TABLE
            off = int(a)
            m = int(b)
            if ts < rp[off]:
                xc += rp[off + m]
            elif ts >= rp[off + m - 1]:
                xc += rp[off + 2 * m - 1]
            else:
                return -1, 0.0
    return n, xc


@njit(cache=True, error_model="numpy")
def road_eval_many(rp, t):
    """Vectorised :func:`road_eval` (right-continuous) for plotting and checks."""
    x = np.empty(t.size)
    xd = np.empty(t.size)
    for i in range(t.size):
        x[i], xd[i] = road_eval(rp, t[i], t[i])
    return x, xd

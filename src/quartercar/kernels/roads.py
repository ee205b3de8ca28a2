"""Compiled road evaluation: x_r(t) and x_r'(t) from a packed term list (one short loop over
the terms, so a road is a sum of any number of them).

Packed layout (written by the term classes of :mod:`quartercar.roads.terms`)::

    rp = [n_terms, (kind, c1, c2, c3, c4, c5) * n_terms, table data...]

Each term is a row of ``TERM_WIDTH`` numbers starting at ``j = 1 + TERM_WIDTH * i``;
``rp[j + KIND]`` is its kind and the named column constants below say where its
parameters sit: cosine bump ``BUMP_*``, Adams STEP ``STEP_*``, Heaviside step
``JUMP_*``, sine ``SINE_*``, sampled table ``TABLE_*`` (linear, with t at
``rp[off:off+n]`` and x at ``rp[off+n:off+2n]``, ``off = rp[j + TABLE_OFFSET]``).

``ts`` selects the interval between road breakpoints: the kernel never lets a
step cross a breakpoint and evaluates every stage of a step with the formula
of the interval the step starts in, so a jump or kink of the road is never
smeared over a step. For plain evaluation pass ``ts = t``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .lti import _first_at_or_after

TERM_WIDTH = 6
COS_BUMP, STEP, HEAVISIDE, SINE, TABLE = 0, 1, 2, 3, 4
#: column of the kind in a term's row
KIND = 0
#: cosine bump a (1 - cos(2 pi (t - t0)/(t1 - t0)))/2 on [t0, t1), packed as its ends, its angular
#: frequency 2 pi/(t1 - t0) and a/2 (no division per evaluation)
BUMP_T0, BUMP_T1, BUMP_W, BUMP_HALF = 1, 2, 3, 4
#: Adams STEP from h0 at t0 to h1 at t1
STEP_T0, STEP_H0, STEP_T1, STEP_H1 = 1, 2, 3, 4
#: Heaviside step of height h at t0
JUMP_T0, JUMP_H = 1, 2
#: a sin(2 pi f (t - t_start) + phase) on [t_start, t_stop)
SINE_AMP, SINE_FREQ, SINE_PHASE, SINE_START, SINE_STOP = 1, 2, 3, 4, 5
#: sampled table: offset of its data in rp, number of samples, (n - 1) / (t[n-1] - t[0]) for the index guess
TABLE_OFFSET, TABLE_N, TABLE_INV_H = 1, 2, 3


@njit(cache=True, error_model="numpy", inline="always")
def table_interval(rp, off, m, inv_h, ts):
    """Index ``lo`` with ``t[lo] <= ts < t[lo + 1]`` in the table at ``rp[off:off+m]``
    (``t[0] <= ts < t[m - 1]`` assumed): the guess of a uniform spacing, which
    is exact for evenly sampled profiles, else bisection."""
    g = int((ts - rp[off]) * inv_h)
    g = min(max(g, 0), m - 2)
    if rp[off + g] <= ts < rp[off + g + 1]:
        return g
    return _bisect(rp, off, m, ts)


@njit(cache=True, error_model="numpy")  # a call: only uneven tables get here (compile time)
def _bisect(rp, off, m, ts):
    """:func:`table_interval` by bisection."""
    lo = 0
    hi = m - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if rp[off + mid] <= ts:
            lo = mid
        else:
            hi = mid
    return lo


@njit(cache=True, error_model="numpy", inline="always")
def term_at(rp, i):
    """``(j, kind)``: where the row of term ``i`` starts in ``rp`` and its kind."""
    j = 1 + TERM_WIDTH * i
    return j, int(rp[j + KIND])


@njit(cache=True, error_model="numpy", inline="always")
def bump_of(rp, j):
    """``(t0, t1)``: the ends of the cosine bump term at ``rp[j:]``."""
    return rp[j + BUMP_T0], rp[j + BUMP_T1]


@njit(cache=True, error_model="numpy", inline="always")
def step_of(rp, j):
    """``(t0, h0, t1, h1)`` of the Adams STEP term at ``rp[j:]``."""
    return rp[j + STEP_T0], rp[j + STEP_H0], rp[j + STEP_T1], rp[j + STEP_H1]


@njit(cache=True, error_model="numpy", inline="always")
def sine_of(rp, j):
    """``(amp, freq, phase, t_start, t_stop)`` of the sine term at ``rp[j:]``."""
    return rp[j + SINE_AMP], rp[j + SINE_FREQ], rp[j + SINE_PHASE], rp[j + SINE_START], rp[j + SINE_STOP]


@njit(cache=True, error_model="numpy", inline="always")
def _ends(ts, t0, h0, t1, h1):
    """``(True, h0)`` before ``t0``, ``(True, h1)`` from ``t1`` on, else ``(False, 0)``: the
    constant ends of a transition from ``h0`` to ``h1`` over ``[t0, t1)``."""
    if ts < t0:
        return True, h0
    if ts >= t1:
        return True, h1
    return False, 0.0


@njit(cache=True, error_model="numpy", inline="always")
def step_ends(rp, j, ts):
    """:func:`_ends` of the Adams STEP term at ``rp[j:]``."""
    t0, h0, t1, h1 = step_of(rp, j)
    return _ends(ts, t0, h0, t1, h1)


@njit(cache=True, error_model="numpy", inline="always")
def table_ends(rp, j, ts):
    """:func:`_ends` of the sampled table term at ``rp[j:]``: its first and last sample."""
    off = int(rp[j + TABLE_OFFSET])
    m = int(rp[j + TABLE_N])
    return _ends(ts, rp[off], rp[off + m], rp[off + m - 1], rp[off + 2 * m - 1])


@njit(cache=True, error_model="numpy", inline="always")
def jump_level(rp, j, ts):
    """Height of the Heaviside step term at ``rp[j:]`` on the interval ``ts`` selects."""
    return rp[j + JUMP_H] if ts >= rp[j + JUMP_T0] else 0.0


@njit(cache=True, error_model="numpy", inline="always")
def bump_at(cos_p, sin_p, w, half):
    """``(x, x')`` of a cosine bump of angular frequency ``w`` and half height ``half`` at the
    phase whose cosine and sine are given (scalars: inlined in a loop, no reference counts)."""
    return half * (1.0 - cos_p), half * w * sin_p


@njit(cache=True, error_model="numpy", inline="always")
def sine_at(cos_p, sin_p, w, amp):
    """``(x, x')`` of a sine term of angular frequency ``w`` and amplitude ``amp`` at the
    phase whose cosine and sine are given (as :func:`bump_at`)."""
    return amp * sin_p, amp * w * cos_p


@njit(cache=True, error_model="numpy", inline="always")
def road_eval(rp, t, ts):
    """Return ``(x_r, x_r')`` at time ``t`` (s), with the interval chosen by ``ts``."""
    x = 0.0
    xd = 0.0
    for i in range(int(rp[0])):
        j, kind = term_at(rp, i)
        if kind == COS_BUMP:
            t0, t1 = bump_of(rp, j)
            if t0 <= ts < t1:
                w = rp[j + BUMP_W]
                dx, dxd = bump_at(math.cos(w * (t - t0)), math.sin(w * (t - t0)), w, rp[j + BUMP_HALF])
                x += dx
                xd += dxd
        elif kind == STEP:
            ends, level = step_ends(rp, j, ts)
            if ends:
                x += level
            else:
                t0, h0, t1, h1 = step_of(rp, j)
                u = (t - t0) / (t1 - t0)
                x += h0 + (h1 - h0) * u * u * (3.0 - 2.0 * u)
                xd += (h1 - h0) * 6.0 * u * (1.0 - u) / (t1 - t0)
        elif kind == HEAVISIDE:
            x += jump_level(rp, j, ts)
        elif kind == SINE:
            amp, freq, phase, t_start, t_stop = sine_of(rp, j)
            if t_start <= ts < t_stop:
                w = 2.0 * math.pi * freq
                arg = w * (t - t_start) + phase
                dx, dxd = sine_at(math.cos(arg), math.sin(arg), w, amp)
                x += dx
                xd += dxd
        else:  # TABLE
            ends, level = table_ends(rp, j, ts)
            if ends:
                x += level
            else:
                off = int(rp[j + TABLE_OFFSET])
                m = int(rp[j + TABLE_N])
                lo = table_interval(rp, off, m, rp[j + TABLE_INV_H], ts)
                hi = lo + 1
                t0 = rp[off + lo]
                slope = (rp[off + m + hi] - rp[off + m + lo]) / (rp[off + hi] - t0)
                x += rp[off + m + lo] + slope * (t - t0)
                xd += slope
    return x, xd


#: road_grid re-anchors its rotation with libm every ANCHOR points (error growth ~ ANCHOR ulp)
ANCHOR = 16


@njit(cache=True, error_model="numpy", inline="always")
def on_grid_kinds(rp):
    """True if every term is a cosine bump, a sine or a Heaviside step: the kinds of :func:`road_grid`."""
    ok = True
    for i in range(int(rp[0])):
        kind = term_at(rp, i)[1]
        ok = ok and (kind == COS_BUMP or kind == SINE or kind == HEAVISIDE)
    return ok


@njit(cache=True, error_model="numpy")
def road_grid(rp, dt, k0, k1, x, xd):
    """:func:`road_eval` (right-continuous) at the grid points ``k dt``, ``k0 <= k < k1``, into
    ``x[k - k0]`` and ``xd[k - k0]``, for the kinds of :func:`on_grid_kinds`: term by term in
    its order, each over the points where it adds. A bump's or sine's phase grows by the same
    ``w dt`` from point to point, so its cosine and sine follow by rotation (angle addition),
    re-anchored with libm every :data:`ANCHOR` points; hand-written because libm per point was
    most of the grid's road time (the error: see the tests)."""
    for c in range(k1 - k0):
        x[c] = 0.0
        xd[c] = 0.0
    for i in range(int(rp[0])):
        j, kind = term_at(rp, i)
        if kind == HEAVISIDE:
            h = rp[j + JUMP_H]
            for kk in range(_first_at_or_after(k0, k1, dt, rp[j + JUMP_T0]), k1):
                x[np.uint64(kk - k0)] += h
            continue
        if kind == COS_BUMP:
            t0, t1 = bump_of(rp, j)
            w, a, phase = rp[j + BUMP_W], rp[j + BUMP_HALF], 0.0
        else:
            a, freq, phase, t0, t1 = sine_of(rp, j)
            w = 2.0 * math.pi * freq
        ka = _first_at_or_after(k0, k1, dt, t0)
        kb = _first_at_or_after(ka, k1, dt, t1)
        c_d, s_d = math.cos(w * dt), math.sin(w * dt)
        co = 1.0
        si = 0.0
        for kk in range(ka, kb):
            if (kk - ka) % ANCHOR == 0:
                arg = w * (kk * dt - t0) + phase
                co, si = math.cos(arg), math.sin(arg)
            else:
                co, si = co * c_d - si * s_d, si * c_d + co * s_d
            dx, dxd = bump_at(co, si, w, a) if kind == COS_BUMP else sine_at(co, si, w, a)
            c = np.uint64(kk - k0)
            x[c] += dx
            xd[c] += dxd


@njit(cache=True, error_model="numpy", inline="always")
def road_const(rp, ts):
    """``(True, x_r)`` if the road is constant over the interval between breakpoints
    that ``ts`` selects (no term varies there, as :func:`road_eval` evaluates it),
    else ``(False, .)``. ``x_r`` sums the terms' levels in :func:`road_eval`'s order,
    so it is its value to the bit, without a copy of it inlined here (compile time).
    (One exit, no early return: see :mod:`.laws` on reference counts.)"""
    flat = True
    x = 0.0
    for i in range(int(rp[0])):
        j, kind = term_at(rp, i)
        if kind == COS_BUMP:
            t0, t1 = bump_of(rp, j)
            flat = flat and not (t0 <= ts < t1)
        elif kind == STEP:
            ends, level = step_ends(rp, j, ts)
            flat = flat and ends
            x += level
        elif kind == HEAVISIDE:
            x += jump_level(rp, j, ts)
        elif kind == SINE:
            _, _, _, t_start, t_stop = sine_of(rp, j)
            flat = flat and not (t_start <= ts < t_stop)
        else:  # TABLE
            ends, level = table_ends(rp, j, ts)
            flat = flat and ends
            x += level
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
        j, kind = term_at(rp, i)
        if kind == COS_BUMP:
            t0, t1 = bump_of(rp, j)
            if t0 <= ts < t1:  # amp/2 (1 - cos(w (t - t0)))
                xc += rp[j + BUMP_HALF]
                ph[0, n] = -rp[j + BUMP_HALF]
                ph[1, n] = 0.0
                ph[2, n] = rp[j + BUMP_W]
                ph[3, n] = t0
                n += 1
        elif kind == SINE:
            amp, freq, phase, t_start, t_stop = sine_of(rp, j)
            if t_start <= ts < t_stop:
                # amp sin(w (t - t_s) + phase) = Re(-i amp e^{i phase} e^{i w (t - t_s)})
                ph[0, n] = amp * math.sin(phase)
                ph[1, n] = -amp * math.cos(phase)
                ph[2, n] = 2.0 * math.pi * freq
                ph[3, n] = t_start
                n += 1
        else:  # a level (Heaviside) or a transition's constant ends (STEP, table)
            if kind == HEAVISIDE:
                ends, level = True, jump_level(rp, j, ts)
            elif kind == STEP:
                ends, level = step_ends(rp, j, ts)
            else:
                ends, level = table_ends(rp, j, ts)
            if not ends:
                return -1, 0.0
            xc += level
    return n, xc


@njit(cache=True, error_model="numpy")
def road_eval_many(rp, t):
    """Vectorised :func:`road_eval` (right-continuous) for plotting and checks."""
    x = np.empty(t.size)
    xd = np.empty(t.size)
    for i in range(t.size):
        x[i], xd[i] = road_eval(rp, t[i], t[i])
    return x, xd

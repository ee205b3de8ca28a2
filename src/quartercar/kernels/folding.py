"""Metrics of the integrator: online, the max, min and sum of squares of the metric
quantities, folded point by point or, on an affine step, per step from their
polynomials in theta (see :func:`.integrator.integrate`); and the same accumulators
of stored histories in one compiled pass (:func:`fold_histories`, for the batches
that store; :func:`fold_result`, for ``SimulationResult.metrics``). No I/O.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .lti import accelerations

# Quantities with online metrics (rows of the integrator's ``metrics_out``).
METRIC_NAMES = ("body_acc", "body_disp", "susp_defl", "wheel_acc", "tyre_force", "damper_force", "damper_vel")
N_METRIC = len(METRIC_NAMES)


@njit(cache=True, error_model="numpy", inline="always")
def fold_point(fold, q, v):
    """Fold value ``v`` of metric quantity ``q`` into its max, min and sum of squares."""
    fold[0, q] = max(fold[0, q], v)
    fold[1, q] = min(fold[1, q], v)
    fold[2, q] += v * v


@njit(cache=True, error_model="numpy", inline="always")
def fold_quantities(fold, body_acc, body_disp, susp_defl, wheel_acc, tyre, f, damper_vel):
    """Fold one output point's METRIC_NAMES quantities (in that order) into ``fold``."""
    fold_point(fold, 0, body_acc)
    fold_point(fold, 1, body_disp)
    fold_point(fold, 2, susp_defl)
    fold_point(fold, 3, wheel_acc)
    fold_point(fold, 4, tyre)
    fold_point(fold, 5, f)
    fold_point(fold, 6, damper_vel)


@njit(cache=True, error_model="numpy", inline="always")
def write_metrics(metrics_out, q, mx, mn, s2):
    metrics_out[q, 0] = mx
    metrics_out[q, 1] = mn
    metrics_out[q, 2] = s2
    metrics_out[q, 3] = 0.0


@njit(cache=True, error_model="numpy", inline="always")
def project_affine(metric_poly, k, e, h, c0, c1, x0, car, grav):
    """Row ``k`` of the dense-output coefficients of the METRIC_NAMES quantities
    where all of them are affine in the state (force ``c0 + c1 v``, road constant at
    ``x0``): the same affine map applied to the state's coefficient vector ``e``.
    ``h = 1`` for the state at the step start (it carries the constant terms), 0 for
    the difference vectors r2..r5. Eq. 6-7 as in :func:`rhs`."""
    defl = e[0] - e[2]
    vel = e[1] - e[3]
    f = h * c0 + c1 * vel
    tyre = h * car[3] * x0 - car[3] * e[2] - car[4] * e[3]
    metric_poly[k, 0], metric_poly[k, 3] = accelerations(car, h * grav, defl, tyre, f)
    metric_poly[k, 1] = e[0]
    metric_poly[k, 2] = defl
    metric_poly[k, 4] = tyre
    metric_poly[k, 5] = f
    metric_poly[k, 6] = vel


@njit(cache=True, error_model="numpy", inline="always")
def _in_step(k, dt_out, t1, last, t_end):
    """True while grid point ``k`` belongs to the step ending at ``t1`` (the last step
    also takes the point at ``t_end``)."""
    tg = k * dt_out
    return tg < t1 or (last and tg <= t_end + 1e-9 * dt_out)


@njit(cache=True, error_model="numpy", inline="always")
def emit_affine(metric_poly, fold, k_out, n_out, dt_out, t, t1, inv_hs, last, t_end, w0, w1):
    """Fold the grid points of one step into ``fold`` (max, min, sum of squares) where
    the metric quantities are the polynomials ``metric_poly`` in theta (power basis).

    The sums of squares come from the power sums of theta over the step's points
    (one pass for all quantities); a quantity's max/min is evaluated point by point
    only when a bound of its polynomial over the step could beat the running
    value, so the peaks equal those of evaluating every point. Returns the next
    grid index and the number of points folded.
    """
    k_first = k_out
    s0 = s1 = s2 = s3 = s4 = s5 = s6 = s7 = s8 = 0.0
    while k_out < n_out and _in_step(k_out, dt_out, t1, last, t_end):
        tg = k_out * dt_out
        if w0 <= tg <= w1:
            th = min((tg - t) * inv_hs, 1.0)
            p2 = th * th
            p4 = p2 * p2
            s0 += 1.0
            s1 += th
            s2 += p2
            s3 += p2 * th
            s4 += p4
            s5 += p4 * th
            s6 += p4 * p2
            s7 += p4 * p2 * th
            s8 += p4 * p4
        k_out += 1
    if s0 > 0.0:
        for q in range(N_METRIC):
            a0 = metric_poly[0, q]
            a1 = metric_poly[1, q]
            a2 = metric_poly[2, q]
            a3 = metric_poly[3, q]
            a4 = metric_poly[4, q]
            fold[2, q] += (a0 * a0 * s0 + 2.0 * a0 * a1 * s1 + (a1 * a1 + 2.0 * a0 * a2) * s2
                           + 2.0 * (a0 * a3 + a1 * a2) * s3 + (a2 * a2 + 2.0 * (a0 * a4 + a1 * a3)) * s4
                           + 2.0 * (a1 * a4 + a2 * a3) * s5 + (a3 * a3 + 2.0 * a2 * a4) * s6
                           + 2.0 * a3 * a4 * s7 + a4 * a4 * s8)
            # theta in [0, 1]: every power in [0, 1], so these bound the polynomial
            hi = a0 + max(a1, 0.0) + max(a2, 0.0) + max(a3, 0.0) + max(a4, 0.0)
            lo = a0 + min(a1, 0.0) + min(a2, 0.0) + min(a3, 0.0) + min(a4, 0.0)
            if hi > fold[0, q] or lo < fold[1, q]:
                mx = fold[0, q]
                mn = fold[1, q]
                for k in range(k_first, k_out):
                    tg = k * dt_out
                    if w0 <= tg <= w1:
                        th = min((tg - t) * inv_hs, 1.0)
                        v = (a0 + th * a1) + th * th * ((a2 + th * a3) + th * th * a4)
                        mx = max(mx, v)
                        mn = min(mn, v)
                fold[0, q] = mx
                fold[1, q] = mn
    return k_out, s0


@njit(cache=True, error_model="numpy")
def _ordered_extremes(bits):
    """Max and min of the doubles whose bit patterns are ``bits`` (int64), as such
    patterns. Doubles order as sign-magnitude integers: flipping the magnitude bits of
    the negative ones makes that the int64 order, whose max/min LLVM vectorises (the
    float max/min it does not, in IEEE arithmetic). Exact; -0.0 sorts below 0.0."""
    hi = np.int64(-0x7FFFFFFFFFFFFFFF - 1)
    lo = np.int64(0x7FFFFFFFFFFFFFFF)
    for i in range(bits.size):
        k = bits[i] ^ ((bits[i] >> 63) & 0x7FFFFFFFFFFFFFFF)
        hi = k if k > hi else hi
        lo = k if k < lo else lo
    return hi ^ ((hi >> 63) & 0x7FFFFFFFFFFFFFFF), lo ^ ((lo >> 63) & 0x7FFFFFFFFFFFFFFF)


@njit(cache=True, error_model="numpy")
def _sum_squares(x):
    """Sum of ``x**2`` in eight interleaved chains (one is latency-bound); a few ulp
    from the sequential sum."""
    n = x.size
    s0 = s1 = s2 = s3 = s4 = s5 = s6 = s7 = 0.0
    for k in range(n // 8):
        j = 8 * k
        s0 += x[j] * x[j]
        s1 += x[j + 1] * x[j + 1]
        s2 += x[j + 2] * x[j + 2]
        s3 += x[j + 3] * x[j + 3]
        s4 += x[j + 4] * x[j + 4]
        s5 += x[j + 5] * x[j + 5]
        s6 += x[j + 6] * x[j + 6]
        s7 += x[j + 7] * x[j + 7]
    for i in range(n - n % 8, n):
        s0 += x[i] * x[i]
    return ((s0 + s1) + (s2 + s3)) + ((s4 + s5) + (s6 + s7))


@njit(cache=True, error_model="numpy")
def _fold_row(x, scratch):
    """Max, min and sum of squares of ``x`` (C-contiguous); ``scratch`` (2,) int64."""
    if x.size == 0:
        return -np.inf, np.inf, 0.0
    scratch[0], scratch[1] = _ordered_extremes(x.view(np.int64))
    both = scratch.view(np.float64)
    return both[0], both[1], _sum_squares(x)


@njit(cache=True, error_model="numpy")
def _fold_row_weighted(x, w):
    """Max, min, sum of ``w x^2`` and sum of ``w``."""
    mx, mn, s2, sw = -np.inf, np.inf, 0.0, 0.0
    for i in range(x.size):
        v = x[i]
        mx = v if v > mx else mx
        mn = v if v < mn else mn
        s2 += w[i] * v * v
        sw += w[i]
    return mx, mn, s2, sw


@njit(cache=True, error_model="numpy")
def fold_histories(hist, rows, contact_row, stop_row, starts, stops, dts, w, acc):
    """The accumulators of :func:`.integrator.integrate`'s metrics mode from stored
    histories ``hist`` (N, N_OUT, n), variant ``r`` over its samples
    ``starts[r]:stops[r]`` (spacing ``dts[r]``), into ``acc``
    (N, N_METRIC + 1, 4): per quantity (output row ``rows[q]``) max, min, sum of
    squares and count; then the events row: airborne time, lift-offs (contact to
    airborne between consecutive samples) and stop contacts (no stop force to a stop
    force); ``contact_row`` -1 for runs that can have no event (no lift-off, no
    stops): zeros without reading the rows. ``w`` empty: each sample stands for
    ``dts[r]`` (count = samples); else ``w`` (n, one variant) is the time each one
    stands for, weighting the squares, the count and the airborne time."""
    scratch = np.empty(2, np.int64)
    for r in range(hist.shape[0]):
        # hist[r] is 2-D and C-contiguous: its row slices index as fast as 1-D arrays (hist[r, j, a:b] does not)
        _fold_variant(hist[r], rows, contact_row, stop_row, starts[r], stops[r], dts[r], w, scratch, acc[r])


@njit(cache=True, error_model="numpy")
def fold_result(data, rows, contact_row, stop_row, settle_q, start, stop, dt, w, band):
    """``SimulationResult.metrics``' kinematic values of one stored result ``data``
    (N_OUT, n) over its samples ``start:stop``, in one call: per quantity (output row
    ``rows[q]``) peak, absolute peak and RMS (``3 q`` to ``3 q + 2``); then the index,
    from ``start``, of the last sample of quantity ``settle_q`` outside its settling
    band (-1: none; :func:`quartercar.metrics.settling_time`: ``band`` times the
    largest ``|x - x_end|``, which the fold's extremes give exactly, as ``x - x_end``
    rounds monotonically in ``x``); then the events of :func:`fold_histories`."""
    nq = rows.size
    acc = np.empty((nq + 1, 4))
    _fold_variant(data, rows, contact_row, stop_row, start, stop, dt, w, np.empty(2, np.int64), acc)
    out = np.empty(3 * nq + 4)
    for q in range(nq):
        hi = acc[q, 0]
        lo = acc[q, 1]
        out[3 * q] = hi
        out[3 * q + 1] = -lo if -lo > hi else hi  # Python's max(hi, -lo)
        out[3 * q + 2] = math.sqrt(acc[q, 2] / acc[q, 3])
    x = data[rows[settle_q], start:stop]
    ref = x[-1]
    hi = acc[settle_q, 0]
    lo = acc[settle_q, 1]
    out[3 * nq] = last_outside(x, ref, band * (ref - lo if ref - lo > hi - ref else hi - ref))
    out[3 * nq + 1] = acc[nq, 0]
    out[3 * nq + 2] = acc[nq, 1]
    out[3 * nq + 3] = acc[nq, 2]
    return out


@njit(cache=True, error_model="numpy")
def _fold_variant(h, rows, contact_row, stop_row, start, stop, dt, w, scratch, acc):
    """One variant of :func:`fold_histories`: ``h`` (N_OUT, n), ``acc`` (N_METRIC + 1, 4)."""
    weighted = w.size > 0
    for q in range(rows.size):
        x = h[rows[q], start:stop]
        if weighted:
            acc[q, 0], acc[q, 1], acc[q, 2], acc[q, 3] = _fold_row_weighted(x, w[start:stop])
        else:
            acc[q, 0], acc[q, 1], acc[q, 2] = _fold_row(x, scratch)
            acc[q, 3] = x.size
    e = rows.size
    acc[e, :] = 0.0
    if contact_row < 0:
        return
    contact = h[contact_row, start:stop]
    engaged = h[stop_row, start:stop]
    n_air = 0
    n_engaged = 0
    for i in range(contact.size):  # a branch-free count first: most runs have no event
        n_air += contact[i] == 0.0
        n_engaged += engaged[i] != 0.0
    air = n_air * dt
    liftoffs = contacts = 0
    if n_air:
        air = 0.0
        for i in range(contact.size):
            if contact[i] == 0.0:
                air += w[start + i] if weighted else dt
                liftoffs += i > 0 and contact[i - 1] != 0.0
    if n_engaged:
        for i in range(1, engaged.size):
            contacts += engaged[i - 1] == 0.0 and engaged[i] != 0.0
    acc[e, 0] = air
    acc[e, 1] = liftoffs
    acc[e, 2] = contacts


@njit(cache=True, error_model="numpy")
def last_outside(x, reference, limit):
    """Index of the last sample with ``|x - reference| > limit`` (-1 if none): the
    settling time's sample (:func:`quartercar.metrics.settling_time`). Blocks of 16
    from the end, each tested without a branch (which vectorises), then the sample
    searched for in the block that holds it."""
    i = x.size
    while i >= 16:
        outside = False
        for j in range(i - 16, i):
            outside |= abs(x[j] - reference) > limit
        if outside:
            break
        i -= 16
    for j in range(i - 1, -1, -1):
        if abs(x[j] - reference) > limit:
            return j
    return -1

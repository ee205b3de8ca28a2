"""Tyre lift-off and travel stops: the integrator's second kind of switching surface.

Three switching variables, each with segments like a damper law's bands
(segment 0 is the free one, where the variable is negative; an edge belongs to
the upper segment):

* ``j = 0``, lift: minus the total tyre force ``-(k_t (x_r - x_u) + c_t (x_r' - x_u'))``
  (N); segment 1 is airborne (only with lift-off): the tyre force is then 0;
* ``j = 1``, bump stop: penetration ``(d_ref - d) - clearance`` (m) in compression;
* ``j = 2``, rebound stop: penetration ``(d - d_ref) - clearance`` (m) in extension,

with ``d = x_s - x_u`` and ``d_ref = -m_s g / k_s`` the static deflection under the
car's weight. A power-law stop has one engaged segment (force ``k p^e``); a
tabulated one, one per interval of its table (linear interpolation, the last
interval extrapolated), so every kink of the right-hand side is a segment edge
that the integrator locates on the dense output. The stop force enters Eq. 6-7
as the damper force does (positive in rebound): the bump stop's is negative.

Car row of the kernel (``QuarterCar.as_array``)::

    [m_s, m_u, k_s, k_t, c_t, lift_off, bump block, rebound block]
    block = [kind, clearance, m, data]: kind 0 none (no data), 1 power law
            (data = stiffness, exponent), 2 table (data = m deflections from 0, m forces)

A row of only the first five numbers is a car with neither. The integrator's
working copy (:func:`work_car`) keeps the current segments in it, so the
right-hand side reads them without another argument. No I/O.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .arith import dense
from .roads import road_eval
from .roots import illinois_update

# the integrator's working car array: [m_s, m_u, k_s, k_t, c_t, 1/m_s, 1/m_u] (as .lti reads it), then
W_LIFT = 7  # 1.0: the tyre only pushes
W_DREF = 8  # static deflection under the car's weight, m
W_SEG = 9  # W_SEG + j: current segment of switching variable j (0 = free)
W_ACTIVE = 12  # 1.0 while some segment is not 0 (airborne or a stop engaged)
W_HAS = 13  # 1.0 if the car has lift-off or a stop
W_BLOCK = 14  # W_BLOCK + s: offset of the bump (s = 0) and rebound (s = 1) block, -1 for none
W_TYRE_ON = 16  # 0.0 while airborne, else 1.0
# W_FORM + 4 (j - 1): stop j's force in its current segment, [clearance (inf: free), a, b, e]:
# magnitude a + b max(p, 0)^e at penetration p (the integrator's rhs reads these scalars only)
W_FORM = 17
W_DATA = 25  # the car row's stop blocks are copied from here
ROW_BASE = 6  # first stop block in the car row
STOP_NONE, STOP_POWER, STOP_TABLE = 0, 1, 2
N_SWITCH = 3
# events in the metrics-only mode: [mode of the last folded grid point (-1: none), airborne time (s),
# lift-offs, stop contacts]; written to row N_METRIC of metrics_out
N_EVENTS = 4
MODE_AIRBORNE, MODE_STOP = 1, 2


def block_size(row, off):
    """Length of the stop block at ``row[off]`` (Python and compiled)."""
    kind = int(row[off])
    if kind == STOP_POWER:
        return 5
    if kind == STOP_TABLE:
        return 3 + 2 * int(row[off + 2])
    return 3


block_size_c = njit(cache=True, error_model="numpy", inline="always")(block_size)


@njit(cache=True, error_model="numpy", inline="always")
def work_car(car_in, grav):
    """The integrator's working car array from a car row and gravity (m/s^2)."""
    n_in = car_in.size
    car = np.zeros(W_DATA + max(n_in - ROW_BASE, 0))
    for q in range(5):
        car[q] = car_in[q]
    car[5] = 1.0 / car_in[0]
    car[6] = 1.0 / car_in[1]
    car[W_DREF] = -car_in[0] * grav / car_in[2]
    car[W_LIFT] = car_in[5] if n_in > 5 else 0.0
    has = car[W_LIFT] != 0.0
    off = ROW_BASE
    for s in range(2):
        car[W_BLOCK + s] = -1.0
        if off < n_in:
            if int(car_in[off]) != STOP_NONE:
                car[W_BLOCK + s] = off - ROW_BASE + W_DATA
                has = True
            off += block_size_c(car_in, off)
    for q in range(ROW_BASE, n_in):
        car[W_DATA + q - ROW_BASE] = car_in[q]
    car[W_HAS] = 1.0 if has else 0.0
    _cache(car)
    return car


@njit(cache=True, error_model="numpy", inline="always")
def _penetration(car, j, d):
    """Penetration of stop ``j`` (1 bump, 2 rebound) beyond its clearance, m, at deflection ``d``."""
    o = int(car[W_BLOCK + j - 1])
    travel = d - car[W_DREF]
    return (-travel if j == 1 else travel) - car[o + 1]


@njit(cache=True, error_model="numpy")
def _cache(car):
    """Write the current segments' formulas (W_TYRE_ON, W_FORM) and W_ACTIVE into ``car``."""
    car[W_TYRE_ON] = 0.0 if car[W_SEG] != 0.0 else 1.0
    for j in (1, 2):
        w = W_FORM + 4 * (j - 1)
        car[w], car[w + 1], car[w + 2], car[w + 3] = np.inf, 0.0, 0.0, 1.0
        s = int(car[W_SEG + j])
        if s == 0:
            continue
        o = int(car[W_BLOCK + j - 1])
        car[w] = car[o + 1]
        if int(car[o]) == STOP_POWER:
            car[w + 2], car[w + 3] = car[o + 3], car[o + 4]
            continue
        m = int(car[o + 2])
        i = s - 1  # interval [x_i, x_{i+1}] of the table, the last one extended
        x0 = car[o + 3 + i]
        f0 = car[o + 3 + m + i]
        slope = (car[o + 3 + m + i + 1] - f0) / (car[o + 3 + i + 1] - x0)
        car[w + 1], car[w + 2] = f0 - slope * x0, slope
    car[W_ACTIVE] = 1.0 if (car[W_SEG] != 0.0 or car[W_SEG + 1] != 0.0 or car[W_SEG + 2] != 0.0) else 0.0


@njit(cache=True, error_model="numpy", inline="always")
def stops(travel, cb, ab, bb, eb, cr, ar, br, er):
    """Signed stop force, N (positive in rebound, as the damper force), at ``travel = d - d_ref`` (m),
    from the cached formulas (scalars only: inlined into the rhs without array references)."""
    pb = max(-travel - cb, 0.0)
    pr = max(travel - cr, 0.0)
    return (ar + br * (pr if er == 1.0 else pr ** er)) - (ab + bb * (pb if eb == 1.0 else pb ** eb))


@njit(cache=True, error_model="numpy")
def stop_force(car, d):
    """Signed stop force, N, at deflection ``d`` in the current segments (as the rhs computes it)."""
    w = W_FORM
    return stops(d - car[W_DREF], car[w], car[w + 1], car[w + 2], car[w + 3], car[w + 4], car[w + 5], car[w + 6],
                 car[w + 7])


@njit(cache=True, error_model="numpy", inline="always")
def _edges(car, j, s):
    """Lower and upper edge of segment ``s`` of switching variable ``j``."""
    if s == 0:
        return -np.inf, 0.0
    if j == 0:
        return 0.0, np.inf
    o = int(car[W_BLOCK + j - 1])
    if int(car[o]) == STOP_POWER:
        return 0.0, np.inf
    m = int(car[o + 2])
    return car[o + 3 + s - 1], (car[o + 3 + s] if s < m - 1 else np.inf)


@njit(cache=True, error_model="numpy", inline="always")
def _active(car, j):
    if j == 0:
        return car[W_LIFT] != 0.0
    return car[W_BLOCK + j - 1] >= 0.0


@njit(cache=True, error_model="numpy")  # a call: inlined, locate would carry four copies of road_eval (compile time)
def _value(car, j, tq, ts, y, road):
    """Switching variable ``j`` at time ``tq`` and state ``y``."""
    if j == 0:
        xr, xrd = road_eval(road, tq, ts)
        return -(car[3] * (xr - y[2]) + car[4] * (xrd - y[3]))
    return _penetration(car, j, y[0] - y[2])


@njit(cache=True, error_model="numpy", inline="always")
def _distances(car, j, s, g):
    """``(g - lo, g - hi)`` of segment ``s``; ``g = hi`` counts as past the upper edge."""
    lo, hi = _edges(car, j, s)
    return g - lo, (g - hi) if g < hi else max(g - hi, 1e-300)


@njit(cache=True, error_model="numpy")
def set_segments(car, t, y, road):
    """Segments of the state ``y`` at ``t`` (the run's start)."""
    for j in range(N_SWITCH):
        s = 0
        if _active(car, j):
            g = _value(car, j, t, t, y, road)
            while True:
                lo, hi = _edges(car, j, s)
                if g >= hi:
                    s += 1
                elif g < lo and s > 0:
                    s -= 1
                else:
                    break
        car[W_SEG + j] = s
    _cache(car)


@njit(cache=True, error_model="numpy")
def locate(car, t, ts, h, y, y1, r2, r3, r4, r5, road, yt):
    """The first switching variable that leaves its segment during the step ``[t, t + h]``.

    Returns ``(j, up, theta)``: ``j = -1`` if none; else the variable, the direction
    and the fraction of the step where it crosses (Illinois root finding on the dense
    output ``y, r2..r5``, the side past the edge; 0 if already past at the step start).
    """
    j_best = -1
    up_best = False
    th_best = 2.0
    for j in range(N_SWITCH):
        if not _active(car, j):
            continue
        s = int(car[W_SEG + j])
        glo, ghi = _distances(car, j, s, _value(car, j, t + h, ts, y1, road))
        down = glo < 0.0
        if not (down or ghi > 0.0):
            continue
        sgn = -1.0 if down else 1.0
        g0lo, g0hi = _distances(car, j, s, _value(car, j, t, ts, y, road))
        fa = sgn * (g0lo if down else g0hi)
        fb = sgn * (glo if down else ghi)
        theta = 0.0
        if fa < 0.0:
            a_ = 0.0
            b_ = min(1.0, th_best)  # only an earlier crossing matters
            if b_ < 1.0:
                dense(b_, y, r2, r3, r4, r5, yt)
                gl, gh = _distances(car, j, s, _value(car, j, t + b_ * h, ts, yt, road))
                fb = sgn * (gl if down else gh)
                if fb <= 0.0:
                    continue
            side = 0
            for _it in range(100):
                theta = b_ - fb * (b_ - a_) / (fb - fa)
                if not a_ < theta < b_:  # a start just short of the edge rounds theta onto a_: bisect
                    theta = 0.5 * (a_ + b_)
                dense(theta, y, r2, r3, r4, r5, yt)
                gl, gh = _distances(car, j, s, _value(car, j, t + theta * h, ts, yt, road))
                fm = sgn * (gl if down else gh)
                a_, b_, fa, fb, side = illinois_update(theta, fm, a_, b_, fa, fb, side)
                if b_ - a_ < 1e-15:
                    break
            theta = b_
        if theta < th_best:
            th_best = theta
            j_best = j
            up_best = not down
    return j_best, up_best, th_best


@njit(cache=True, error_model="numpy")
def crossed(car, j, up, t, y, road):
    """True if variable ``j`` at state ``y`` (time ``t``) is past the edge it was heading to."""
    glo, ghi = _distances(car, j, int(car[W_SEG + j]), _value(car, j, t, t, y, road))
    return ghi > 0.0 if up else glo < 0.0


@njit(cache=True, error_model="numpy")
def switch(car, j, up):
    """Move variable ``j`` to the next segment up or down."""
    car[W_SEG + j] += 1.0 if up else -1.0
    _cache(car)


@njit(cache=True, error_model="numpy", inline="always")
def mode_code(car):
    """MODE_AIRBORNE and MODE_STOP bits of the current segments."""
    return (MODE_AIRBORNE if car[W_SEG] != 0.0 else 0) | (
        MODE_STOP if (car[W_SEG + 1] != 0.0 or car[W_SEG + 2] != 0.0) else 0)


@njit(cache=True, error_model="numpy")
def count_events(ev, car, n_pts, dt_out):
    """Fold a step's ``n_pts`` grid points in the metric window (all in the step's segments)
    into the events ``ev``: airborne time, a lift-off or stop contact where the mode of
    these points differs from that of the previous folded point."""
    if n_pts <= 0.0:
        return
    code = mode_code(car)
    if code & MODE_AIRBORNE:
        ev[1] += n_pts * dt_out
    if ev[0] >= 0.0:
        prev = int(ev[0])
        if code & MODE_AIRBORNE and not prev & MODE_AIRBORNE:
            ev[2] += 1.0
        if code & MODE_STOP and not prev & MODE_STOP:
            ev[3] += 1.0
    ev[0] = code


@njit(cache=True, error_model="numpy")
def stays_free(car, grav, c0, x0, y):
    """True if, on a flat road at ``x0`` with damper force ``c0 + c1 v`` (``c1 >= 0``,
    ``c_t >= 0``), the wheel provably stays on the ground and both stops free for all
    later time: the energy about equilibrium bounds the deflection (``k_s e_d^2 <= 2E``)
    and the tyre force (``|dF|^2 <= 2E (k_t + c_t^2 / m_u)``, Cauchy-Schwarz)."""
    ms, mu, ks, kt, ct = car[0], car[1], car[2], car[3], car[4]
    d_eq = -(c0 + ms * grav) / ks
    e2 = y[2] - (x0 - (ms + mu) * grav / kt)
    e_d = (y[0] - y[2]) - d_eq
    en2 = ms * y[1] * y[1] + mu * y[3] * y[3] + ks * e_d * e_d + kt * e2 * e2
    margin = 1.0 + 1e-9
    if car[W_LIFT] != 0.0 and not (ms + mu) * grav > math.sqrt(en2 * (kt + ct * ct / mu)) * margin:
        return False
    b_d = math.sqrt(en2 / ks) * margin
    for j in (1, 2):
        if _active(car, j):
            off = d_eq - car[W_DREF]
            if not (-off if j == 1 else off) + b_d < car[int(car[W_BLOCK + j - 1]) + 1]:
                return False
    return True


@njit(cache=True, error_model="numpy", inline="always")
def write_events(metrics_out, row, ev):
    """The events into row ``row`` of ``metrics_out``: airborne time, lift-offs, stop contacts."""
    if metrics_out.shape[0] > row:
        metrics_out[row, 0] = ev[1]
        metrics_out[row, 1] = ev[2]
        metrics_out[row, 2] = ev[3]
        metrics_out[row, 3] = 0.0


@njit(cache=True, error_model="numpy")
def new_events():
    """The events array of :func:`count_events`, before any grid point."""
    ev = np.zeros(N_EVENTS)
    ev[0] = -1.0
    return ev

"""The quarter car's right-hand side (Eq. 6-7) as the integrator evaluates it, and the
switching surfaces of the damper law: where a step leaves its segment, and which segment
(or Filippov sliding mode) the run continues in. No I/O.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numba.extending import intrinsic

from . import modes as _md
from .arith import dense_one, inline_call
from .laws import (
    law_can_slide,
    law_edge_values,
    law_edges,
    law_eval,
    law_segment_of,
    law_slide_force,
    law_switch_rate,
    law_switch_var,
    segment_force_rows,
    segment_force_v,
)
from .lti import _grid_range, accelerations, tyre_force
from .roads import road_eval

# Half-width, relative to the forces acting, of the band a sliding mode's force may
# stay in at an edge where the law's force is continuous (the state rests on the edge)
SLIDE_REL = 1e-9


@njit(cache=False, error_model="numpy")  # not cached: see .arith.inline_call
def _road_at(road, t, ts, flat, x0):
    """The road as the right-hand side takes it: ``(x0, 0)`` on a flat interval (see
    :func:`.roads.road_const`), else :func:`.roads.road_eval`."""
    if flat:
        return x0, 0.0
    return road_eval(road, t, ts)


@intrinsic
def road_at(typingctx, road, t, ts, flat, x0):
    """``(x_r, x_r')`` at ``t`` as :func:`rhs` takes them (``x0`` on a flat interval)."""
    return inline_call(_road_at, (road, t, ts, flat, x0))


@intrinsic
def rhs(typingctx, t, ts, y, car, grav, kind, law, seg, road, dy, flat, x0):
    """:func:`_rhs`, inlined by LLVM at each site (see :func:`.arith.inline_call`)."""
    return inline_call(_rhs, (t, ts, y, car, grav, kind, law, seg, road, dy, flat, x0))


@njit(cache=False, error_model="numpy")  # not cached: see .arith.inline_call
def _rhs(t, ts, y, car, grav, kind, law, seg, road, dy, flat, x0):
    """Eq. 6-7 right-hand side; returns ``(damper force, tyre force, x_r)``.

    ``ts`` (the start time of the step) selects the road interval (see
    :mod:`.roads`). ``seg >= 0`` evaluates
    the law in that segment; ``seg = -(j+1)`` is a sliding mode on edge
    ``j``: the force that keeps ``v' = 0``.
    """
    xr, xrd = road_at(road, t, ts, flat, x0)
    f, zd = law_eval(kind, law, max(seg, 0), y)  # outside any branch: see laws.py on reference counts
    acc_s, acc_u, f, tyre = _forces(xr, xrd, y[0], y[2], y[3], f, car, grav, kind, seg)
    dy[0] = y[1]
    dy[1] = acc_s
    dy[2] = y[3]
    # the law's internal states (at most laws.MAX_STATES), unrolled: a tuple indexed at run time
    # costs the memoryless laws a stack copy of it at every evaluation
    if dy.size > 4:
        dy[4] = zd[0]
    if dy.size > 5:
        dy[5] = zd[1]
    if dy.size > 6:
        dy[6] = zd[2]
    # last use of dy outside any branch, so the reference the inlined call takes is pruned
    dy[3] = acc_u
    return f, tyre, xr


@njit(cache=True, error_model="numpy", inline="always")
def _forces(xr, xrd, xs, xu, vu, f, car, grav, kind, seg):
    """``(x_s'', x_u'', damper force, tyre force)`` at the road ``(xr, xrd)`` and the state
    ``(xs, ., xu, vu)``, with the law's force ``f`` (N), as :func:`_rhs` and :func:`_rhs4` take them."""
    ms = car[0]
    mu = car[1]
    ks = car[2]
    d = xs - xu
    tyre = tyre_force(car, xr, xrd, xu, vu)
    fs = 0.0
    if car[_md.W_ACTIVE] != 0.0:  # airborne or a stop engaged: scalars cached in car, no array use (.modes)
        tyre *= car[_md.W_TYRE_ON]  # car[8] is W_DREF, car[17:25] the stops' formulas (W_FORM)
        fs = _md.stops(d - car[8], car[17], car[18], car[19], car[20], car[21], car[22], car[23], car[24])
    if seg < 0:  # Filippov: the force that keeps the switching variable on the edge (kind 0: v' = 0)
        f = law_slide_force(kind, ks * d + fs, tyre, ms, mu, grav)
    acc_s, acc_u = accelerations(car, grav, d, tyre, f + fs)
    return acc_s, acc_u, f, tyre


@njit(cache=False, error_model="numpy")  # not cached: see .arith.inline_call
def _rhs4(t, ts, xs, vs, xu, vu, car, grav, kind, q, seg, road, flat, x0):
    """:func:`_rhs` of a memoryless law (``q`` its parameter row) at a state of four scalars: the
    accelerations ``(x_s'', x_u'')``, all the integrator's stages use. They keep the state
    and the newest stage in registers through it (an array costs a store and a load on the
    chain each stage waits on)."""
    xr, xrd = road_at(road, t, ts, flat, x0)
    f = segment_force_v(q, max(seg, 0), vs - vu)
    acc_s, acc_u, _, _ = _forces(xr, xrd, xs, xu, vu, f, car, grav, kind, seg)
    return acc_s, acc_u


@intrinsic
def rhs4(typingctx, t, ts, xs, vs, xu, vu, car, grav, kind, q, seg, road, flat, x0):
    """:func:`_rhs4`, inlined by LLVM at each site (see :func:`.arith.inline_call`)."""
    return inline_call(_rhs4, (t, ts, xs, vs, xu, vu, car, grav, kind, q, seg, road, flat, x0))


@njit(cache=True, error_model="numpy")
def rhs_call(t, ts, y, car, grav, kind, law, seg, road, dy):
    """:func:`rhs` as a real call, for rare paths (keeps the compiled kernel small)."""
    return rhs(t, ts, y, car, grav, kind, law, seg, road, dy, False, 0.0)


@njit(cache=True, error_model="numpy")
def _event_values(t, ts, y, car, grav, kind, law, seg, road, work):
    """Signed distances to leaving ``seg``: leave down if ``g_lo < 0``, up if ``g_hi > 0``."""
    if seg >= 0:
        return law_edge_values(kind, law, seg, y)
    j = -seg - 1
    f, tyre, _ = rhs_call(t, ts, y, car, grav, kind, law, seg, road, work)
    fa = fb = 0.0
    for e in range(2):  # the forces on both sides of edge j (the law's force in j + e; a call: compile time)
        fe, _, _ = rhs_call(t, ts, y, car, grav, kind, law, j + e, road, work)
        if e == 0:
            fa = fe
        else:
            fb = fe
    f_lo = min(fa, fb)
    f_hi = max(fa, fb)
    # a continuous force leaves no room between the sides: allow rounding about it
    tol = SLIDE_REL * (abs(car[2] * (y[0] - y[2])) + abs(tyre) + abs(f) + car[0] * grav)
    if f_hi - f_lo < 2.0 * tol:
        mid = 0.5 * (f_lo + f_hi)
        f_lo = mid - tol
        f_hi = mid + tol
    return f - f_lo, f - f_hi


@njit(cache=True, error_model="numpy")
def _settle_segment(t, ts, y, car, grav, kind, law, seg_from, seg_to, edge, road, work):
    """Segment to continue in after reaching edge ``edge`` from ``seg_from``
    heading to ``seg_to``: ``seg_to`` if the flow there leaves the edge,
    a sliding mode if both sides push onto the edge, else stay (grazing)."""
    up = seg_to > seg_from
    rhs_call(t, ts, y, car, grav, kind, law, seg_to, road, work)
    sdot_to = law_switch_rate(kind, work)
    if sdot_to == 0.0 or (sdot_to > 0.0) == up or not law_can_slide(kind):
        return seg_to
    rhs_call(t, ts, y, car, grav, kind, law, seg_from, road, work)
    sdot_from = law_switch_rate(kind, work)
    if sdot_from != 0.0 and (sdot_from > 0.0) == up:
        return -(edge + 1)  # both sides push onto the edge: slide
    return seg_from


@njit(cache=True, error_model="numpy")  # a call: once per run (compile time)
def initial_segment(t, y, car, grav, kind, law, road, work):
    """Segment of the state ``y`` at the run's start ``t``; on an edge, the one the flow enters."""
    seg = law_segment_of(kind, law, law_switch_var(kind, law, y))
    lo, _ = law_edges(kind, law, seg)
    if law_switch_var(kind, law, y) == lo and seg > 0:
        rhs_call(t, t, y, car, grav, kind, law, seg, road, work)
        if law_switch_rate(kind, work) < 0.0:
            seg = _settle_segment(t, t, y, car, grav, kind, law, seg, seg - 1, seg - 1, road, work)
    return seg


@njit(cache=True, error_model="numpy")
def finish_rows(out, car, grav, q, n):
    """Rows 4 and 7-13 of the first ``n`` output columns from rows 1-3, 5 and 6 (road,
    states) and the road velocity left in row 11, for a memoryless one-segment law without
    lift-off and stops: per element the operations of :func:`rhs` and
    :func:`.lti.write_row` (the same bits), as loops over the columns that vectorise."""
    for j in range(n):
        out[8, j] = out[2, j] - out[5, j]
        out[9, j] = out[3, j] - out[6, j]
        out[11, j] = tyre_force(car, out[1, j], out[11, j], out[5, j], out[6, j])
    segment_force_rows(q, 0, out[9], out[10], n)
    for j in range(n):
        acc_s, acc_u = accelerations(car, grav, out[8, j], out[11, j], out[10, j] + 0.0)
        out[4, j] = acc_s
        out[7, j] = acc_u
        out[12, j] = 1.0
        out[13, j] = 0.0


@njit(cache=False, error_model="numpy")  # not cached: see .arith.inline_call
def _emit_states(out, k_out, k_store, n_out, dt_out, t, t1, inv_hs, last, t_end, y, r2, r3, r4, r5, road, ts, flat,
                 x0, grid_road):
    """A deferring run's grid points in one accepted step ``[t, t1)`` (at the end up to ``t_end``):
    time, the four states from the dense output (:func:`.arith.dense_one`), road and road
    velocity (in row 11, where :func:`finish_rows` puts the tyre force); the road only in the
    last step if ``grid_road`` (the others' from :func:`.roads.road_grid` at the end). Returns
    the first grid point past the step. The points are counted first, so the loops have no
    exit test per point and the states' loop vectorises."""
    k_end = _grid_range(k_out, n_out, dt_out, t, t1, last, t_end)
    y0, y1, y2, y3 = y[0], y[1], y[2], y[3]  # scalars: the stores into out cannot alias them
    a0, a1, a2, a3 = r2[0], r2[1], r2[2], r2[3]
    b0, b1, b2, b3 = r3[0], r3[1], r3[2], r3[3]
    c0, c1, c2, c3 = r4[0], r4[1], r4[2], r4[3]
    d0, d1, d2, d3 = r5[0], r5[1], r5[2], r5[3]
    first = max(k_out, k_store)
    for kk in range(first, k_end):
        tg = kk * dt_out
        th = min((tg - t) * inv_hs, 1.0)
        th1 = 1.0 - th
        c = np.uint64(kk - k_store)
        out[0, c] = tg
        out[2, c] = dense_one(th, th1, y0, a0, b0, c0, d0)
        out[3, c] = dense_one(th, th1, y1, a1, b1, c1, d1)
        out[5, c] = dense_one(th, th1, y2, a2, b2, c2, d2)
        out[6, c] = dense_one(th, th1, y3, a3, b3, c3, d3)
    # with grid_road, the last step's only: its end point may lie past a breakpoint (its road is then the step's)
    if last or not grid_road:
        if flat:
            for kk in range(first, k_end):
                c = np.uint64(kk - k_store)
                out[1, c] = x0
                out[11, c] = 0.0
        else:
            for kk in range(first, k_end):
                c = np.uint64(kk - k_store)
                out[1, c], out[11, c] = road_eval(road, kk * dt_out, ts)
    return k_end


@intrinsic
def emit_states(typingctx, out, k_out, k_store, n_out, dt_out, t, t1, inv_hs, last, t_end, y, r2, r3, r4, r5, road, ts,
                flat, x0, grid_road):
    """:func:`_emit_states`, inlined by LLVM (see :func:`.arith.inline_call`)."""
    return inline_call(_emit_states, (out, k_out, k_store, n_out, dt_out, t, t1, inv_hs, last, t_end, y, r2, r3, r4,
                                      r5, road, ts, flat, x0, grid_road))

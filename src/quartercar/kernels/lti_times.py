"""The integrator's exact advance over a linear stretch (the closed form of :mod:`.lti`).

One frame for every case: the stretch's solution ``y(t') = y_eq + y_p(t') + exp(A (t' - t))
e_h`` (:func:`.lti.forced_start`), its output, and the state at the stretch's end
(:func:`.lti.state_at`). The output is the uniform grid ``k dt_out``, by powers of
``exp(A dt_out)`` (:func:`.lti.emit_flat` on a flat road, with the sums of squares in
``O(log n)``; :func:`_emit_forced` on a road of sinusoids), or the output times
``t_eval`` (:func:`quartercar.simulate` with ``t_eval``), each point carried from the
stretch's start in one exponential (:func:`_emit_at_times`). No I/O.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .folding import fold_point
from .lti import (
    _grid_range,
    _mv,
    _phasor_part,
    _quantities_r,
    emit_flat,
    expm4,
    forced_start,
    grid_start,
    state_at,
    write_row,
)


@njit(cache=True, error_model="numpy")
def advance(car, grav, law, road, y, stretch, grid, window, out, fold):
    """Advance the state ``y`` (4,) exactly from ``t`` to ``t_b`` and emit the output points.

    ``law`` is ``(c0, c1, x0)``: the force ``c0 + c1 v`` (N) and the road's constant
    part, m; ``road`` is ``(n_phasors, phasors)``: the road's sinusoids of
    :func:`.roads.road_phasors` (``n_phasors = 0``: flat); ``stretch`` is ``(t, t_b,
    k_out, last)``: the stretch, its first output index and whether it ends the run;
    ``grid`` and ``window`` are the integrator's tuples (``grid[4]`` the output times,
    empty for the uniform grid). As the integrator's modes: ``out`` with columns writes
    the points ``k >= k_store`` into ``out``; ``out`` with none folds those in the window
    ``[w0, w1]`` into ``fold`` (max, min, sum of squares per METRIC_NAMES quantity;
    the integrator's ``metrics_out`` is not passed here). Returns ``(next output index,
    number of points folded)``; ``y`` becomes the state at ``t_b``. Returns ``(-1, 0)``
    and leaves ``y`` alone if a phasor meets an undamped resonance.
    """
    c0, c1, x0 = law
    n_phasors, phasors = road
    t, t_b, k_out, last = stretch
    ok, a, y_eq, yps, eh = forced_start(car, grav, c0, c1, x0, n_phasors, phasors, y, t)
    if not ok:
        return -1, 0.0
    if grid[4].size:
        kb, n_pts = _emit_at_times(car, grav, law, road, a, y_eq, yps, eh, stretch, grid, window, out, fold)
    else:
        kb = _grid_range(k_out, grid[2], grid[1], t, t_b, last, grid[0])
        n_pts = 0.0
        if kb > k_out and n_phasors > 0:
            n_pts = _emit_forced(car, grav, law, road, a, y_eq, yps, eh, t, k_out, kb, grid, window, out, fold)
        elif kb > k_out:
            n_pts = emit_flat(car, grav, c0, c1, x0, a, y_eq, eh, t, k_out, kb, grid, window, out, fold)
    state_at(a, eh, y_eq, n_phasors, phasors, yps, t, t_b, y)
    return kb, n_pts


@njit(cache=True, error_model="numpy", inline="always")
def _emit_point(car, grav, c0, c1, xr, xrd, yj, tg, kk, store, out, fold, q):
    """Write (``store``: column ``kk`` of ``out``) or fold (metrics only) the output point
    at time ``tg``: state ``yj``, road ``(x_r, x_r')``."""
    f, tyre = _quantities_r(yj, car, grav, c0, c1, xr, xrd, q)
    if store:
        write_row(out, kk, tg, xr, yj, q[0], q[3], f, tyre)
    else:
        for r in range(q.size):
            fold_point(fold, r, q[r])


@njit(cache=True, error_model="numpy")
def _emit_forced(car, grav, law, road, a, y_eq, yps, eh, t, k_out, kb, grid, window, out, fold):
    """Emit the uniform grid points ``[k_out, kb)`` (``kb > k_out``) on a road of sinusoids: the homogeneous
    part by powers of ``exp(A dt_out)``, the phasors rotated by ``exp(i w dt_out)`` per
    point (the stretches are short: a bump, a sine road). Returns the number folded."""
    c0, c1, x0 = law
    n_phasors, phasors = road
    _, dt_out, _, k_store, _ = grid
    w0, w1 = window
    store = out.shape[1] > 0  # else metrics only
    phi, ej = grid_start(a, eh, t, k_out, dt_out)
    w4 = np.empty(4)
    yj = np.empty(4)
    q = np.empty(fold.shape[1])
    n_pts = 0.0
    # phasors at the first grid point and their rotation per grid step
    tg0 = k_out * dt_out
    z = np.empty(n_phasors, dtype=np.complex128)
    rot = np.empty(n_phasors, dtype=np.complex128)
    for m in range(n_phasors):
        z[m] = complex(phasors[0, m], phasors[1, m]) * np.exp(1j * (phasors[2, m] * (tg0 - phasors[3, m])))
        rot[m] = np.exp(1j * (phasors[2, m] * dt_out))
    for k in range(k_out, kb):
        tg = k * dt_out
        xr = x0
        xrd = 0.0
        for i in range(4):
            yj[i] = ej[i] + y_eq[i]
        for m in range(n_phasors):
            zm = z[m]
            xr += zm.real
            xrd += (1j * phasors[2, m] * zm).real
            for i in range(4):
                yj[i] += (yps[m, i] * zm).real
            z[m] = zm * rot[m]
        if (k >= k_store) if store else (w0 <= tg <= w1):
            _emit_point(car, grav, c0, c1, xr, xrd, yj, tg, k - k_store, store, out, fold, q)
            if not store:
                n_pts += 1.0
        _mv(phi, ej, w4)
        for i in range(4):
            ej[i] = w4[i]
    return n_pts


@njit(cache=True, error_model="numpy")
def _emit_at_times(car, grav, law, road, a, y_eq, yps, eh, stretch, grid, window, out, fold):
    """Emit the output times ``t_eval[k]`` of the stretch from ``k_out`` on, each point
    from the state at ``t`` in one exponential, ``y(t_k) = y_eq + y_p(t_k) + exp(A (t_k
    - t)) e_h``, so no error accumulates between unevenly spaced points. Returns
    ``(next output index, number of points folded)``."""
    c0, c1, x0 = law
    n_phasors, phasors = road
    t, t_b, k_out, last = stretch
    t_end, dt_out, n_out, k_store, t_eval = grid
    w0, w1 = window
    store = out.shape[1] > 0  # else metrics only
    ypr = np.empty(4)
    phi = np.empty((4, 4))
    w4 = np.empty(4)
    yj = np.empty(4)
    q = np.empty(fold.shape[1])
    n_pts = 0.0
    k = k_out
    while k < n_out:
        tg = t_eval[k]
        if tg >= t_b and not (last and tg <= t_end + 1e-9 * dt_out):
            break
        if (k >= k_store) if store else (w0 <= tg <= w1):
            expm4(a, max(tg - t, 0.0), phi)
            _mv(phi, eh, w4)
            xr, xrd = _phasor_part(n_phasors, phasors, yps, tg, ypr)
            for i in range(4):
                yj[i] = w4[i] + y_eq[i] + ypr[i]
            _emit_point(car, grav, c0, c1, x0 + xr, xrd, yj, tg, k - k_store, store, out, fold, q)
            if not store:
                n_pts += 1.0
        k += 1
    return k, n_pts

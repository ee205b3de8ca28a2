"""The one compiled integrator behind single runs, batches and sweeps.

Dormand-Prince 5(4) (the tableau of ``scipy.integrate.solve_ivp``'s RK45) with
Hairer's error control and Shampine's 4th-order dense output, plus:

* road breakpoints: a step never crosses a time where the road is not smooth
  (bump start/end, table knot), so a bump after a long flat stretch is never
  stepped over and a kink is never inside a step;
* segment switching: every step is taken with the damper law frozen in one
  segment (a smooth formula); when the damper velocity leaves the segment, the
  crossing is located on the dense output (Illinois root finding) and the step
  is redone to end exactly there. A force jump that pushes the velocity back
  onto the edge from both sides is continued as a Filippov sliding mode;
* output on a uniform grid, every quantity evaluated from the dense-output
  state at that instant with the formula of the step's segment;
* online metrics (max, min, sum of squares in a time window), so that a batch
  need not keep time histories; on an affine step (force linear in v in the
  segment, road flat over the step: the linear and piecewise laws after a bump)
  they are folded per step from the metric quantities' polynomials in theta;
* tyre lift-off and travel stops (:mod:`.modes`): their switching instants are
  located on the dense output as the band edges are;
* a fixed-step mode (same stages, no error control).

No I/O, no Python objects: arrays in, arrays out.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from . import modes as _md
from .arith import dense, exp2_approx, fma, log2_approx
from .flow import _event_values, _settle_segment, emit_states, finish_rows, initial_segment, rhs, rhs4, rhs_call
from .folding import METRIC_NAMES as METRIC_NAMES  # the metric rows, read through this module
from .folding import N_METRIC, emit_affine, fold_quantities, project_affine, write_metrics
from .laws import (
    has_state,
    law_affine,
    law_edge_values,
    law_edges,
    law_next_segment,
    law_nseg,
    law_params,
    law_step_ok,
)
from .lti import accelerations, stays_in_segment, tyre_force, write_row
from .lti_bands import N_MATS, W_COLS, W_ROWS, advance_bands, band_matrices
from .lti_times import advance as lti_advance
from .roads import on_grid_kinds, road_const, road_grid, road_phasors
from .roots import illinois_update

# Output rows of ``out`` (row 0 is time).
OUTPUT_NAMES = (
    "t",
    "road",
    "body_disp",
    "body_vel",
    "body_acc",
    "wheel_disp",
    "wheel_vel",
    "wheel_acc",
    "susp_defl",
    "damper_vel",
    "damper_force",
    "tyre_force",
    "contact",
    "stop_force",
)
N_OUT = len(OUTPUT_NAMES)
# info vector; INFO_ABORT is set by the caller (another thread) to stop a run, and
# the kernel never clears it
INFO_STATUS, INFO_T, INFO_COMPONENT, INFO_ACCEPTED, INFO_REJECTED, INFO_SWITCHES, INFO_ABORT = range(7)
INFO_MODE_SWITCHES = 7  # lift-off/contact and stop switches made (their locations count in INFO_SWITCHES)
INFO_NOW = 8  # the time reached, written every step for a progress report read from another thread
N_INFO = 9
(STATUS_OK, STATUS_NONFINITE, STATUS_MAXSTEPS, STATUS_DIVERGED, STATUS_CHATTER, STATUS_ABORTED,
 STATUS_STEPSIZE) = range(7)
# INFO_COMPONENT of STATUS_DIVERGED: 0-3 a state, or one of these accelerations
COMPONENT_BODY_ACC, COMPONENT_WHEEL_ACC = 100, 101

# Dormand-Prince 5(4): stages 1..6 of the tableau; the last row is b (FSAL), so
# the 7th stage is f(t + h, y1).
_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
_A = np.array([
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1 / 5, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3 / 40, 9 / 40, 0.0, 0.0, 0.0, 0.0],
    [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0, 0.0],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0, 0.0],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0.0],
    [35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84],
])
E1, E3, E4, E5, E6, E7 = 71 / 57600, -71 / 16695, 71 / 1920, -17253 / 339200, 22 / 525, -1 / 40
# Shampine's dense output (Hairer & Wanner, DOPRI5)
D1 = -12715105075 / 11282082432
D3 = 87487479700 / 32700410799
D4 = -10690763975 / 1880347072
D5 = 701980252875 / 199316789632
D6 = -1453857185 / 822651844
D7 = 69997945 / 29380423

MAX_STEPS = 50_000_000  # default of SolverOptions.max_steps
# Bounds past which a run has diverged: a quarter car's travel is centimetres to
# metres, so states beyond these are a blown-up model, not a result.
LIMIT_DISPLACEMENT = 1e4  # m
LIMIT_VELOCITY = 1e4  # m/s
LIMIT_ACCELERATION = 1e8  # m/s^2 (about 10^7 g)
# Smallest step after a rejection, relative to max(1 s, t): below it the problem is too
# stiff for an explicit method (it would only exhaust max_steps)
MIN_STEP_REL = 1e-14
# Segment switches allowed: SWITCH_ALLOWANCE plus SWITCH_RATE per simulated second
# (a sine road of 1 kHz crosses a band edge a few thousand times a second).
SWITCH_ALLOWANCE = 10_000
SWITCH_RATE = 100_000.0  # 1/s
# Grid points per exact stretch: a longer stretch is crossed in parts, so the abort
# flag is seen within a fraction of a second
EXACT_CHUNK = 1 << 20
_LOG2_SAFETY = math.log2(0.9)  # the step-size factor's safety factor, in base 2
_LOG_ERR_MIN = math.log2(1e-4)  # floor of the remembered error norm's log2 (Hairer's DOPRI5)


@njit(cache=True, error_model="numpy", inline="always")
def _diverged(y, acc_s, acc_u):
    """Component beyond the LIMIT_* bounds or non-finite (-1 if none): 0-3 a state, else
    COMPONENT_BODY_ACC or COMPONENT_WHEEL_ACC."""
    for i in range(4):
        lim = LIMIT_VELOCITY if i & 1 else LIMIT_DISPLACEMENT
        if not abs(y[i]) <= lim:
            return i
    for i in range(4, y.size):
        if not math.isfinite(y[i]):
            return i
    if not abs(acc_s) <= LIMIT_ACCELERATION:
        return COMPONENT_BODY_ACC
    if not abs(acc_u) <= LIMIT_ACCELERATION:
        return COMPONENT_WHEEL_ACC
    return -1


@njit(cache=True, error_model="numpy")
def _count_switch(info, t):
    """Count a located switch at ``t``; False (and STATUS_CHATTER in ``info``) past
    SWITCH_ALLOWANCE + SWITCH_RATE t switches."""
    info[INFO_SWITCHES] += 1
    if info[INFO_SWITCHES] <= SWITCH_ALLOWANCE + SWITCH_RATE * t:
        return True
    info[INFO_STATUS] = STATUS_CHATTER
    info[INFO_T] = t
    return False


@njit(cache=True, error_model="numpy")
def _check_state(t, ts, y, car, grav, kind, law, seg, road, work, info):
    """False (and the status in ``info``) if the state ``y`` at ``t`` has diverged."""
    rhs_call(t, ts, y, car, grav, kind, law, seg, road, work)
    bad = _diverged(y, work[1], work[3])
    if bad < 0:
        return True
    info[INFO_STATUS] = STATUS_DIVERGED
    info[INFO_T] = t
    info[INFO_COMPONENT] = bad
    return False


@njit(cache=True, error_model="numpy", inline="always")
def deferring(kind, law, has_modes):
    """True for a memoryless law of one segment that steps (not affine), on a car without lift-off
    and stops (``has_modes`` False): a run that stores the uniform grid then leaves the grid's road
    and derived rows to the end (see :func:`integrate`)."""
    return not has_state(law) and law_nseg(kind, law) == 1 and not has_modes and not law_affine(kind, law, 0)[0]


@njit(cache=True, error_model="numpy")
def all_deferring(car, kind, law):
    """True if every variant of a batch in the memoryless layout (rows of ``car``, ``kind``, ``law``)
    is :func:`deferring`."""
    ok = True
    for i in range(kind.size):
        ok = ok and deferring(kind[i], law[i], _md.work_car(car[i], 0.0)[_md.W_HAS] != 0.0)
    return ok


# No fastmath (here and in every kernel module): with IEEE arithmetic a result does not
# depend on how LLVM optimised the code, so a cached and a fresh compile agree to the bit.
@njit(cache=True, error_model="numpy")
def _finish(defer, out, car, grav, law, road, dt_out, k_road, k_out, k_store):
    """At every exit of :func:`integrate`, whatever the status (a failed run's stored columns
    are complete too): the rows that a deferring run leaves to the end, the road of the grid
    points before ``k_road`` (:func:`.roads.road_grid`) and :func:`.flow.finish_rows`."""
    if defer:
        if k_road > k_store:
            road_grid(road, dt_out, k_store, k_road, out[1], out[11])
        finish_rows(out, car, grav, law_params(law), max(k_out - k_store, 0))


@njit(cache=True, error_model="numpy", nogil=True)  # nogil: the SIGINT watcher thread runs meanwhile
def integrate(model, grid, tolerances, window, out, metrics_out, info):
    """Integrate one quarter car from ``t = 0`` to ``t_end``.

    Parameters
    ----------
    model : tuple ``(car, grav, kind, law, road, breaks, y_init)``
        ``car`` [m_s, m_u, k_s, k_t, c_t] (kg, N/m, N s/m), then lift-off and stops (:mod:`.modes`);
        ``grav`` gravity, m/s^2
        (0 = none); ``kind, law`` the damper law (see :mod:`.laws`); ``road`` the packed
        road (see :mod:`.roads`); ``breaks`` sorted road breakpoints, s (may be padded
        with ``inf``); ``y_init`` the initial state ``[x_s, x_s', x_u, x_u', z...]``.
    grid : tuple ``(t_end, dt_out, n_out, k_store, t_eval)``
        End time (s), output spacing (s), number of grid points, first grid point
        stored (see the modes below), and ``t_eval``: empty for the uniform grid
        ``k dt_out``, else the ``n_out`` increasing output times in ``[0, t_end]``, s
        (``dt_out`` then only scales the end-point tolerance and the first step).
    tolerances : tuple ``(rtol, atol, hmax, hfixed, max_steps, exact)``
        Error tolerances (adaptive mode); largest step, s; fixed step, s (> 0 selects
        fixed-step mode); most steps (attempts, accepted or not) before
        STATUS_MAXSTEPS; ``exact``: in adaptive mode, cross a stretch where the law is
        linear in its segment (``c0 + c1 v``) and the road a sum of constants and
        sinusoids with the exact solution instead of steps (see :mod:`.lti`); with
        several segments up to the first band edge, located on it (see
        :mod:`.lti_bands`; sliding modes step, and so do output times ``t_eval``).
    window : tuple ``(w0, w1)``
        Metric window, s.
    out, metrics_out : two modes, told apart by ``out``. Storing: ``out`` (N_OUT, n_out - k_store),
        at least one column: write the grid points ``k >= k_store`` into it (``metrics_out``,
        any (., 4) array, is not touched). Metrics only: ``out`` (N_OUT, 0) and
        ``metrics_out`` (N_METRIC, 4): accumulate the max, min, sum of squares and (row 0
        only) count of the METRIC_NAMES quantities in the window. The mode is a run-time
        flag, so both modes share one compiled specialisation per parameter layout (a
        specialisation per mode doubled the install's compile time).
    info : (N_INFO,) status, failure time, failing component, step counters; a
        non-zero ``info[INFO_ABORT]`` (set from another thread) stops the run with
        STATUS_ABORTED. A state beyond the LIMIT_* bounds stops it with
        STATUS_DIVERGED, more segment switches than SWITCH_ALLOWANCE + SWITCH_RATE t
        with STATUS_CHATTER.
    """
    car_in, grav, kind, law, road, breaks, y_init = model
    t_end, dt_out, n_out, k_store, t_eval = grid
    rtol, atol, hmax, hfixed, max_steps, exact = tolerances
    w0, w1 = window
    has_times = t_eval.size > 0
    store = out.shape[1] > 0  # else metrics only
    car = _md.work_car(car_in, grav)  # [m_s, m_u, k_s, k_t, c_t, 1/m_s, 1/m_u, lift-off and stops]
    has_modes = car[_md.W_HAS] != 0.0
    events = _md.new_events()
    # a memoryless law (1-D layout) has the four states only: a constant there, so the
    # per-state loops unroll
    ny = 4 if not has_state(law) else y_init.size
    y = y_init.copy()
    y1 = np.empty(ny)
    yt = np.empty(ny)
    k = np.empty((7, ny))
    r2 = np.empty(ny)
    r3 = np.empty(ny)
    r4 = np.empty(ny)
    r5 = np.empty(ny)
    work = np.empty(ny)
    # the metric quantities' max, min and sum of squares (fold), and on affine steps
    # (see the emission below) their polynomials in theta, power basis (metric_poly)
    metric_poly = np.zeros((5, N_METRIC))
    fold = np.zeros((3, N_METRIC))
    for q in range(N_METRIC):
        fold[0, q] = -np.inf
        fold[1, q] = np.inf
    n_folded = 0.0
    phasors = np.empty((4, max(int(road[0]), 1)))  # road phasors of an exact stretch (see .lti)
    for q in range(INFO_ABORT):
        info[q] = 0.0
    info[INFO_MODE_SWITCHES] = 0.0

    t = 0.0
    ib = 0
    while ib < breaks.size and breaks[ib] <= t:
        ib += 1
    seg = initial_segment(t, y, car, grav, kind, law, road, work)
    nseg = law_nseg(kind, law)
    k_out = np.int64(0)  # not the literal 0, which would compile the exact path a second time
    # a memoryless one-segment law that steps (not affine), without lift-off and stops, storing the
    # uniform grid: the step loop stores the states and the road (or road_grid at the end, for the
    # kinds it takes), and finish_rows derives the rest
    defer = store and not has_times and deferring(kind, law, has_modes)
    grid_road = defer and on_grid_kinds(road)
    k_road = k_out
    # exact band crossings (see .lti_bands): per segment A and exp(A h_s), made on first use
    band_mats = np.empty((nseg, N_MATS, 4, 4))
    band_ready = np.zeros(nseg, dtype=np.bool_)
    band_work = np.empty((W_ROWS, W_COLS))
    band_cw = np.empty((phasors.shape[1], 8), dtype=np.complex128)
    n_xinplace = 0  # exact band switches in a row that made no progress in time
    if has_modes:
        _md.set_segments(car, t, y, road)
    if not _check_state(t, t, y, car, grav, kind, law, seg, road, work, info):
        return _finish(defer, out, car, grav, law, road, dt_out, k_road, k_out, k_store)

    adaptive = hfixed <= 0.0
    h = hfixed if not adaptive else min(hmax, dt_out, 1e-3)  # proposed step
    h_loc = 0.0  # step that ends at a located switching point (0: none)
    h_after = h  # proposal to resume with after a located step
    facmax = 5.0
    log_err_old = _LOG_ERR_MIN  # log2 of the previous accepted step's error norm (floored)
    log2_ny = math.log2(ny)
    z_base = _LOG2_SAFETY + 0.085 * log2_ny
    need_k1 = True
    seg_next = seg
    edge_next = 0
    n_steps = 0
    n_inplace = 0
    # .modes: the variable a located step ends on (-1: none); not literals, which would compile
    # modes.crossed a second time
    loc_mode, up_mode, m_inplace = np.int64(-1), np.bool_(False), 0
    while True:
        if t >= t_end:
            break
        n_steps += 1
        if n_steps > max_steps or info[INFO_ABORT] != 0.0:
            info[INFO_STATUS] = STATUS_MAXSTEPS if n_steps > max_steps else STATUS_ABORTED
            info[INFO_T] = t
            return _finish(defer, out, car, grav, law, road, dt_out, k_road, k_out, k_store)
        info[INFO_NOW] = t
        # actual step: the proposal, clipped at the next road breakpoint and t_end
        t_lim = t_end
        if ib < breaks.size and breaks[ib] < t_lim:
            t_lim = breaks[ib]
        located = h_loc > 0.0
        h_step = h_loc if located else min(h, hmax)
        at_break = False
        if t + h_step >= t_lim - 1e-13 * max(1.0, abs(t_lim)):
            h_step = t_lim - t
            at_break = True
        t1 = t_lim if at_break else t + h_step
        ts = t  # the road formula of the interval this step starts in
        # An affine step (force c0 + c1 v in this segment, road constant over the
        # interval): the same right-hand side without the road and law evaluation.
        affine, c0, c1 = law_affine(kind, law, seg)
        affine = affine and car[_md.W_ACTIVE] == 0.0
        linear_law = affine
        flat, x0 = road_const(road, ts)
        affine = affine and flat
        # ... and if the system is linear up to the next breakpoint (a linear law segment on a
        # road of constants and sinusoids), the exact solution crosses the whole stretch, or
        # up to the first band edge the damper velocity reaches (see .lti and .lti_bands)
        if exact and linear_law and adaptive and not located and ny == 4 and c1 >= 0.0 and car[4] >= 0.0 \
                and n_xinplace <= 4:
            n_phasors, xc = road_phasors(road, ts, phasors)
            bands = False
            if nseg > 1 and n_phasors >= 0:
                lo, hi = law_edges(kind, law, seg)
                bands = n_phasors > 0 or not stays_in_segment(car, grav, c0, c1, xc, y, lo, hi)
                if bands and has_times:  # the band path emits only the uniform grid: step instead
                    bands = False
                    n_phasors = -1
            if has_modes and n_phasors >= 0 and (n_phasors > 0 or bands or not _md.stays_free(car, grav, c0, xc, y)):
                n_phasors = -1  # a stop or lift-off could engage on this stretch: step it
                bands = False
            kb = -1
            n_pts = 0.0
            t_x = min(t_lim, (k_out + EXACT_CHUNK) * dt_out)  # at most EXACT_CHUNK grid points
            if t_x <= t:
                t_x = t_lim
            last = t_x >= t_end
            t_new = t_x
            sdir = 0
            if bands:
                if not band_ready[seg]:
                    band_matrices(car, c1, dt_out, band_mats[seg])
                    band_ready[seg] = True
                kb, n_pts, t_new, sdir = advance_bands(car, grav, c0, c1, xc, n_phasors, phasors, band_mats[seg],
                                                       band_work, band_cw, lo, hi, y, t, t_x, k_out, n_out, dt_out,
                                                       last, t_end, w0, w1, k_store, out, fold)
            elif n_phasors >= 0:
                kb, n_pts = lti_advance(car, grav, (c0, c1, xc), (n_phasors, phasors), y, (t, t_x, k_out, last), grid,
                                        window, out, fold)
            if kb >= 0:
                k_out = kb
                n_folded += n_pts
                if has_modes and not store:
                    _md.count_events(events, car, n_pts, dt_out)
                if not _check_state(t_new, ts, y, car, grav, kind, law, seg, road, work, info):
                    return _finish(defer, out, car, grav, law, road, dt_out, k_road, k_out, k_store)
                need_k1 = True
                n_inplace = 0
                if sdir != 0:  # v reached a band edge at t_new: switch there as a located step does
                    n_xinplace = n_xinplace + 1 if t_new - t <= 1e-13 * max(1.0, t) else 0
                    t = t_new
                    if not _count_switch(info, t):
                        return _finish(defer, out, car, grav, law, road, dt_out, k_road, k_out, k_store)
                    edge_next = seg - 1 if sdir < 0 else seg
                    seg = _settle_segment(t, ts, y, car, grav, kind, law, seg, seg - 1 if sdir < 0 else seg + 1,
                                          edge_next, road, work)
                    continue
                n_xinplace = 0
                t = t_x
                if not last and t_x == t_lim:
                    ib += 1
                    while ib < breaks.size and breaks[ib] <= t:
                        ib += 1
                continue
        # stages (k[0] = f(t, y) is reused from the previous step unless the
        # segment or road interval changed; the 7th stage is f(t1, y1))
        # the newest stage's derivatives as scalars (memoryless laws): the next stage takes them from
        # registers, not through an array's store and load
        n0, n1, n2, n3 = k[0, 0], k[0, 1], k[0, 2], k[0, 3]
        lp = law_params(law)
        for st in range(0 if need_k1 else 1, 7):
            # y + h (sum of a_j k_j), the newest stage's term added last and in one fused operation
            # (each stage waits on the one before)
            last_j = st - 1
            ha = h_step * _A[st, max(last_j, 0)]
            if not has_state(law):  # the four states' sums side by side, in registers
                if st == 0:
                    z0, z1, z2, z3 = y[0], y[1], y[2], y[3]
                elif last_j == 0:  # y + h a_10 k_0 (an empty sum would put h on the chain)
                    z0 = fma(ha, n0, y[0])
                    z1 = fma(ha, n1, y[1])
                    z2 = fma(ha, n2, y[2])
                    z3 = fma(ha, n3, y[3])
                else:
                    s0 = s1 = s2 = s3 = 0.0
                    for j in range(last_j):
                        a = _A[st, j]
                        s0 = fma(a, k[j, 0], s0)
                        s1 = fma(a, k[j, 1], s1)
                        s2 = fma(a, k[j, 2], s2)
                        s3 = fma(a, k[j, 3], s3)
                    z0 = fma(ha, n0, fma(h_step, s0, y[0]))
                    z1 = fma(ha, n1, fma(h_step, s1, y[1]))
                    z2 = fma(ha, n2, fma(h_step, s2, y[2]))
                    z3 = fma(ha, n3, fma(h_step, s3, y[3]))
                if affine:
                    n1, n3 = accelerations(car, grav, z0 - z2, tyre_force(car, x0, 0.0, z2, z3), c0 + c1 * (z1 - z3))
                else:
                    n1, n3 = rhs4(t1 if st >= 5 else t + _C[st] * h_step, ts, z0, z1, z2, z3, car, grav, kind, lp,
                                  seg, road, flat, x0)
                n0, n2 = z1, z3
                k[st, 0] = n0
                k[st, 1] = n1
                k[st, 2] = n2
                k[st, 3] = n3
                yt[0] = z0
                yt[1] = z1
                yt[2] = z2
                yt[3] = z3
                continue
            if st == 0:
                for i in range(ny):
                    yt[i] = y[i]
            else:
                for i in range(ny):
                    stage_sum = 0.0
                    for j in range(last_j):
                        stage_sum = fma(_A[st, j], k[j, i], stage_sum)
                    yt[i] = fma(ha, k[last_j, i], fma(h_step, stage_sum, y[i]))
            if affine:
                fa = c0 + c1 * (yt[1] - yt[3])
                k[st, 0] = yt[1]
                k[st, 1], k[st, 3] = accelerations(car, grav, yt[0] - yt[2], tyre_force(car, x0, 0.0, yt[2], yt[3]),
                                                   fa)
                k[st, 2] = yt[3]
            else:
                tst = t1 if st >= 5 else t + _C[st] * h_step
                rhs(tst, ts, yt, car, grav, kind, law, seg, road, k[st], flat, x0)
        need_k1 = False
        for i in range(ny):
            y1[i] = yt[i]

        # error estimate (Hairer's mixed absolute/relative RMS norm); the next step waits on the factor
        # taken from it, so h / scale is formed before the error is known, the newest stage enters last
        # and the factor comes from the sum of squares (no square root or division on that chain)
        sum2 = 0.0
        bad = -1
        for i in range(ny):
            k6 = k[6, i]
            if not has_state(law):  # the last stage from registers (see the stages)
                k6 = n0 if i == 0 else n1 if i == 1 else n2 if i == 2 else n3
            e = fma(E7, k6, E1 * k[0, i] + E3 * k[2, i] + E4 * k[3, i] + E5 * k[4, i] + E6 * k[5, i])
            r = e * (h_step / (atol + rtol * max(abs(y[i]), abs(y1[i]))))
            if bad < 0 and not (math.isfinite(r) and math.isfinite(y1[i])):
                bad = i
            sum2 += r * r
        err = math.sqrt(sum2 / ny) if bad < 0 else np.inf
        if bad >= 0 and (not adaptive or h_step < MIN_STEP_REL * max(1.0, t)):
            info[INFO_STATUS] = STATUS_NONFINITE
            info[INFO_T] = t
            info[INFO_COMPONENT] = bad
            return _finish(defer, out, car, grav, law, road, dt_out, k_road, k_out, k_store)
        if not law_step_ok(kind, law, seg, y, y1):  # e.g. a sliding mode that cannot last this long: reject
            err = max(err, 32.0)
        if adaptive and err > 1.0:  # reject
            info[INFO_REJECTED] += 1
            h_loc, loc_mode = 0.0, np.int64(-1)
            h = h_step * (max(0.2, 0.9 * err ** -0.2) if bad < 0 else 0.2)
            facmax = 1.0
            if h < MIN_STEP_REL * max(1.0, t):
                info[INFO_STATUS] = STATUS_STEPSIZE
                info[INFO_T] = t
                return _finish(defer, out, car, grav, law, road, dt_out, k_road, k_out, k_store)
            continue
        # PI step-size control (Gustafsson; Hairer's DOPRI5: beta = 0.04) damps step-size oscillation;
        # in base 2 with the approximations of .arith (the factor to 1e-6), its exponent clamped
        # where the bounds 0.2 and 5 apply anyway: 0.9 err^-0.17 err_old^0.04 = 2^z with
        # z = log2(0.9) + 0.04 log2(err_old) + 0.085 log2(ny) - 0.085 log2(sum2), all but the last
        # term formed before the error is known
        l2 = log2_approx(sum2)
        log_err = max(0.5 * (l2 - log2_ny), _LOG_ERR_MIN)
        z = max(-8.0, min(8.0, fma(-0.085, l2, fma(0.04, log_err_old, z_base))))
        fac = facmax if err == 0.0 else min(facmax, max(0.2, exp2_approx(z)))
        facmax = 5.0

        # dense output coefficients
        for i in range(ny):
            dlt = y1[i] - y[i]
            bsp = h_step * k[0, i] - dlt
            r2[i] = dlt
            r3[i] = bsp
            r4[i] = dlt - h_step * k[6, i] - bsp
            r5[i] = h_step * (D1 * k[0, i] + D3 * k[2, i] + D4 * k[3, i] + D5 * k[4, i] + D6 * k[5, i] + D7 * k[6, i])

        # did the switching variable leave the segment during the step?
        if nseg > 1 and not located:
            if seg >= 0:  # the common case, inline: the distances to the segment's edges
                g0lo, g0hi = law_edge_values(kind, law, seg, y)
                glo, ghi = law_edge_values(kind, law, seg, y1)
            else:
                g0lo, g0hi = _event_values(t, ts, y, car, grav, kind, law, seg, road, work)
                glo, ghi = _event_values(t1, ts, y1, car, grav, kind, law, seg, road, work)
            down = glo < 0.0
            if down or ghi > 0.0:
                # phi > 0 once the edge is crossed; Illinois root finding on theta
                sgn = -1.0 if down else 1.0
                fa = sgn * (g0lo if down else g0hi)
                fb = sgn * (glo if down else ghi)
                if fa >= 0.0 or n_inplace > 4:
                    theta = 0.0  # on (or past) the edge at the step start
                else:
                    a_ = 0.0
                    b_ = 1.0
                    side = 0
                    nudge = 5e-16
                    for _it in range(80):
                        if fa == 0.0:  # a_ rounds onto the edge, where regula falsi returns a_: step past it
                            theta = min(a_ + nudge, 0.5 * (a_ + b_))
                            nudge *= 4.0
                        else:
                            theta = b_ - fb * (b_ - a_) / (fb - fa)
                        dense(theta, y, r2, r3, r4, r5, yt)
                        if seg >= 0:  # inline (a call costs the atomic reference counts of its array arguments)
                            gl, gh = law_edge_values(kind, law, seg, yt)
                        else:
                            gl, gh = _event_values(t + theta * h_step, ts, yt, car, grav, kind, law, seg, road, work)
                        fm = sgn * (gl if down else gh)
                        a_, b_, fa, fb, side = illinois_update(theta, fm, a_, b_, fa, fb, side)
                        if b_ - a_ < 1e-15 or (fa == 0.0 and fm > 0.0):  # or the first point past a_ on the edge
                            break
                    theta = b_
                if seg >= 0:
                    edge_next = seg - 1 if down else seg
                    dense(theta, y, r2, r3, r4, r5, yt)  # the state just past the edge
                    seg_next = law_next_segment(kind, law, seg, down, yt)
                else:
                    edge_next = -seg - 1
                    seg_next = edge_next if down else edge_next + 1
                if not _count_switch(info, t):
                    return _finish(defer, out, car, grav, law, road, dt_out, k_road, k_out, k_store)
                if theta * h_step <= 1e-13 * max(1.0, t) and n_inplace <= 4:
                    # switch in place, no step
                    n_inplace += 1
                    if seg >= 0:
                        seg = _settle_segment(t, t, y, car, grav, kind, law, seg, seg_next, edge_next, road, work)
                    else:
                        seg = seg_next
                    need_k1 = True
                    continue
                if theta * h_step > 1e-13 * max(1.0, t):
                    h_loc = theta * h_step
                    h_after = h_step * fac
                    continue
        if has_modes and loc_mode < 0:  # lift-off/contact or a stop: the same location on the dense output
            jm, upm, theta = _md.locate(car, t, ts, h_step, y, y1, r2, r3, r4, r5, road, yt)
            if jm >= 0:
                if not _count_switch(info, t):
                    return _finish(defer, out, car, grav, law, road, dt_out, k_road, k_out, k_store)
                if theta * h_step <= 1e-13 * max(1.0, t) and m_inplace <= 4:
                    m_inplace += 1  # switch in place (the right-hand side is continuous there), no step
                    _md.switch(car, jm, upm)
                    info[INFO_MODE_SWITCHES] += 1
                    h_loc, need_k1 = 0.0, True
                    continue
                if theta * h_step > 1e-13 * max(1.0, t):
                    h_after = h_after if located else h_step * fac
                    h_loc, loc_mode, up_mode = theta * h_step, jm, upm
                    continue
        n_inplace = 0
        n_xinplace = 0

        # accept the step: emit the grid points in [t, t1) (and t_end at the end), here in the loop body:
        # as an inlined helper its fourteen array arguments cost atomic reference counts at every step
        info[INFO_ACCEPTED] += 1
        bad = _diverged(y1, k[6, 1], k[6, 3])
        if bad >= 0:
            info[INFO_STATUS] = STATUS_DIVERGED if bad >= ny or math.isfinite(y1[bad]) else STATUS_NONFINITE
            info[INFO_T] = t1
            info[INFO_COMPONENT] = bad
            return _finish(defer, out, car, grav, law, road, dt_out, k_road, k_out, k_store)
        log_err_old, n_before = log_err, n_folded
        inv_hs = 1.0 / h_step
        last = t1 >= t_end
        # Metrics only, on an affine step: every metric quantity is then the same affine
        # map of the state, so on the grid it is a polynomial in theta whose
        # coefficients are that map of the dense-output coefficients (equal to the
        # right-hand side at the interpolated state up to rounding). Folded per step
        # by emit_affine instead of a right-hand-side evaluation per grid point.
        if not store and affine and not has_times and k_out < n_out and (k_out * dt_out < t1 or last):
            project_affine(metric_poly, 0, y, 1.0, c0, c1, x0, car, grav)
            project_affine(metric_poly, 1, r2, 0.0, c0, c1, x0, car, grav)
            project_affine(metric_poly, 2, r3, 0.0, c0, c1, x0, car, grav)
            project_affine(metric_poly, 3, r4, 0.0, c0, c1, x0, car, grav)
            project_affine(metric_poly, 4, r5, 0.0, c0, c1, x0, car, grav)
            for q in range(N_METRIC):  # to the power basis in theta
                b3 = metric_poly[2, q]
                b4 = metric_poly[3, q]
                b5 = metric_poly[4, q]
                metric_poly[1, q] += b3
                metric_poly[2, q] = b4 + b5 - b3
                metric_poly[3, q] = -(b4 + 2.0 * b5)
            k_out, n_pts = emit_affine(metric_poly, fold, k_out, n_out, dt_out, t, t1, inv_hs, last, t_end, w0, w1)
            n_folded += n_pts
        if defer:
            k_out = emit_states(out, k_out, k_store, n_out, dt_out, t, t1, inv_hs, last, t_end, y, r2, r3, r4, r5, road,
                                ts, flat, x0, grid_road)
            if grid_road and not last:
                k_road = k_out
        while k_out < n_out:
            # indexed here, not in an inlined helper: a helper's array arguments cost atomic reference counts
            tg = t_eval[k_out] if has_times else k_out * dt_out
            if tg >= t1 and not (last and tg <= t_end + 1e-9 * dt_out):
                break
            if has_state(law):  # one body for both modes: the stateful laws' code inlined at one site (compile time)
                if (k_out >= k_store) if store else (w0 <= tg <= w1):
                    theta = min((tg - t) * inv_hs, 1.0)
                    dense(theta, y, r2, r3, r4, r5, yt)
                    f, tyre, xr = rhs(tg, ts, yt, car, grav, kind, law, seg, road, work, flat, x0)
                    if store:
                        write_row(out, k_out - k_store, tg, xr, yt, work[1], work[3], f, tyre)
                        if has_modes:
                            out[12, k_out - k_store] = 0.0 if car[_md.W_SEG] != 0.0 else 1.0
                            out[13, k_out - k_store] = _md.stop_force(car, yt[0] - yt[2])
                    else:
                        fold_quantities(fold, work[1], yt[0], yt[0] - yt[2], work[3], tyre, f, yt[1] - yt[3])
                        n_folded += 1.0
                k_out += 1
                continue
            # memoryless: a body per mode (one shared by both cost the storing loop about 8 ns a point);
            # law_params(law) is law there, and in the 2-D layout (where this is dead code) its 1-D row
            # keeps the stateful laws' code from being typed and inlined twice more (compile time)
            if store:
                if k_out >= k_store:
                    theta = min((tg - t) * inv_hs, 1.0)
                    dense(theta, y, r2, r3, r4, r5, yt)
                    f, tyre, xr = rhs(tg, ts, yt, car, grav, kind, law_params(law), seg, road, work, flat, x0)
                    write_row(out, k_out - k_store, tg, xr, yt, work[1], work[3], f, tyre)
                    if has_modes:
                        out[12, k_out - k_store] = 0.0 if car[_md.W_SEG] != 0.0 else 1.0
                        out[13, k_out - k_store] = _md.stop_force(car, yt[0] - yt[2])
                k_out += 1
                continue
            if w0 <= tg <= w1:
                theta = min((tg - t) * inv_hs, 1.0)
                dense(theta, y, r2, r3, r4, r5, yt)
                f, tyre, xr = rhs(tg, ts, yt, car, grav, kind, law_params(law), seg, road, work, flat, x0)
                # metrics folded in memory: as loop-carried scalars they would spill registers
                fold_quantities(fold, work[1], yt[0], yt[0] - yt[2], work[3], tyre, f, yt[1] - yt[3])
                n_folded += 1.0
            k_out += 1
        if has_modes and not store:
            _md.count_events(events, car, n_folded - n_before, dt_out)
        t = t1
        for i in range(ny):
            y[i] = y1[i]
            k[0, i] = k[6, i]
        if at_break:
            ib += 1
            while ib < breaks.size and breaks[ib] <= t:
                ib += 1
            need_k1 = True  # the road formula changes at a breakpoint
        m_inplace = 0
        if loc_mode >= 0:  # the step ends on a switching surface of .modes (if short of it, the next step relocates)
            if _md.crossed(car, loc_mode, up_mode, t, y, road):
                _md.switch(car, loc_mode, up_mode)
                info[INFO_MODE_SWITCHES] += 1
            loc_mode, h_loc, need_k1 = np.int64(-1), 0.0, True
            h = h_after if adaptive else hfixed
        elif located:
            h_loc = 0.0
            h = h_after if adaptive else hfixed
            if seg >= 0:
                seg = _settle_segment(t, t, y, car, grav, kind, law, seg, seg_next, edge_next, road, work)
            else:
                seg = seg_next
            need_k1 = True
        elif adaptive and not at_break:
            h = h_step * fac
        elif adaptive:
            h = max(h, h_step * fac)  # a clipped step: keep the larger proposal
    info[INFO_T] = t
    if not store:
        for q in range(N_METRIC):
            write_metrics(metrics_out, q, fold[0, q], fold[1, q], fold[2, q])
        metrics_out[0, 3] = n_folded
        _md.write_events(metrics_out, N_METRIC, events)
    return _finish(defer, out, car, grav, law, road, dt_out, k_road, k_out, k_store)


@njit(cache=True, error_model="numpy", nogil=True)
def integrate_batch(model, ny, grid, tolerances, window, out, metrics_out, info, start, stop):
    """:func:`integrate` for variants ``start`` to ``stop - 1`` of a batch, in turn.

    ``model`` ``(car, grav, kind, law, road, breaks, y_init)``, ``grid`` ``(t_end,
    dt_out, n_out, k_store)`` and ``window`` ``(w0, w1)`` are the tuples of
    :func:`integrate` (without ``t_eval``: a batch outputs on uniform grids) with a
    leading axis of length ``N`` on every member; ``tolerances`` is shared;
    ``ny[i]`` is the state size of variant ``i`` (rows of ``y_init`` are padded);
    ``info`` is (N, N_INFO). The mode is that of :func:`integrate`: ``out`` (N, N_OUT,
    m), ``m >= 1``, stores; ``out`` (N, N_OUT, 0) and ``metrics_out`` (N, N_METRIC, 4)
    folds the metrics only (``metrics_out`` has N rows in either mode).

    It releases the GIL: :func:`quartercar.batch.run_packed` runs blocks of
    variants on a pool of threads.
    """
    car, grav, kind, law, road, breaks, y_init = model
    t_end, dt_out, n_out, k_store = grid
    w0, w1 = window
    uniform = np.empty(0)
    for i in range(start, stop):
        if info[i, INFO_ABORT] != 0.0:
            info[i, INFO_STATUS] = STATUS_ABORTED
            continue
        model_i = (car[i], grav[i], kind[i], law[i], road[i], breaks[i], y_init[i, : ny[i]])
        grid_i = (t_end[i], dt_out[i], n_out[i], k_store[i], uniform)
        window_i = (w0[i], w1[i])
        integrate(model_i, grid_i, tolerances, window_i, out[i], metrics_out[i], info[i])

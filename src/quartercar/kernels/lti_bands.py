"""Exact advance across the velocity bands of a piecewise-linear damper law.

Inside one band the damper force is ``c0 + c1 v`` (the paper's piecewise law,
Eq. 1-2 in either form, a linear lookup table), so on a road of constants and
sinusoids Eq. 6-7 are the linear system of :mod:`.lti`:
``y(t) = y_eq + y_p(t) + exp(A (t - t_a)) e_a``, with the particular part ``y_p``
of the road phasors and the homogeneous deviation ``e_a`` at ``t_a``. The band is
left where the damper velocity ``v(t)`` reaches one of its edges:

* the solution is sampled on a lattice of spacing ``h_s`` (the output grid,
  subdivided so that ``h_s ||A||_E <= 1/4`` in the energy norm), carried from
  sample to sample by ``exp(A h_s)`` and its square (two samples from one);
* a sample past an edge, or a turning point of ``v`` between two samples (``v'``
  changes sign) near an edge, brackets the crossing (a graze inside one lattice
  interval is not stepped over);
* on that interval ``v`` is the Taylor series of the closed form,
  ``sum_k theta^k e_v^T (h A)^k e_a / k!`` plus the phasors, with as many terms as
  make the remainder below ``1e-17 ||e_a||_E`` (``||h A||_E <= 1/4``: the bound
  ``(h ||A||_E)^(m+1) / (m+1)!``), so it is exact up to rounding; the crossing is
  found on it by Illinois iteration, and the state there is the same series.

``||A||_E <= omega + c1 (1/m_s + 1/m_u) + c_t/m_u`` with
``omega^2 <= k_s/m_s + (k_s + k_t)/m_u`` (the trace of ``M^-1 K`` bounds the
largest squared natural frequency): in coordinates where the mechanical energy
is ``|z|^2 / 2``, the springs give a skew-symmetric part of norm ``omega_max`` and
the dampers a symmetric one.

The integrator (:func:`.integrator.integrate`) calls :func:`advance_bands` for
one band at a time and switches segment at the returned crossing with its own
``_settle_segment`` (so a force jump that pushes both sides onto the edge becomes
a Filippov sliding mode, which the integrator steps).

No I/O; arrays in, arrays out, and no allocation on a flat road (the caller owns
the work arrays: this runs once per band switch).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .folding import fold_quantities
from .lti import _particular, accelerations, expm4, static_equilibrium, system_matrix, tyre_force, write_row

N_MATS = 3  # band_matrices: A, exp(A h_s) and its square
SAMPLE_NORM = 0.25  # largest h_s ||A||_E: the Taylor series then needs at most 13 terms
TAYLOR_TOL = 1e-17  # remainder of the series relative to ||e_a||_E
MAX_TERMS = 40
GRAZE_REL = 1e-14  # a turning point past an edge by less than this (relative to v) is no crossing
# rows of the work array (W_COLS columns): Taylor vectors, a series' sum
W_KV = 0
W_EB = MAX_TERMS + 1
W_ROWS = W_EB + 1
W_COLS = 4


@njit(cache=True, error_model="numpy", inline="always")
def _energy_norm_bound(car, c1):
    """Bound of ``||A||_E``, 1/s (see the module docstring)."""
    omega = math.sqrt(car[2] * car[5] + (car[2] + car[3]) * car[6])
    return omega + c1 * (car[5] + car[6]) + car[4] * car[6]


@njit(cache=True, error_model="numpy", inline="always")
def sample_spacing(car, c1, dt_out):
    """``(n_sub, h_s, ||A||_E bound)``: lattice samples per output interval and their spacing, s."""
    alpha = _energy_norm_bound(car, c1)
    n_sub = max(1, int(math.ceil(dt_out * alpha / SAMPLE_NORM)))
    return n_sub, dt_out / n_sub, alpha


@njit(cache=True, error_model="numpy")
def band_matrices(car, c1, dt_out, mats):
    """``mats[0] = A`` (force slope ``c1``, N s/m), ``mats[1] = exp(A h_s)``, ``mats[2] = mats[1]^2``."""
    _, hs, _ = sample_spacing(car, c1, dt_out)
    system_matrix(car, c1, mats[0])
    expm4(mats[0], hs, mats[1])
    for i in range(4):
        for j in range(4):
            s = 0.0
            for k in range(4):
                s += mats[1, i, k] * mats[1, k, j]
            mats[2, i, j] = s


@njit(cache=True, error_model="numpy", inline="always")
def _sample_time(j, n_sub, hs, dt_out):
    """Time of lattice sample ``j``, s: grid points (``j`` a multiple of ``n_sub``) exactly ``k dt_out``."""
    if n_sub == 1:  # the common case, without the integer divisions
        return j * dt_out
    return (j // n_sub) * dt_out + (j % n_sub) * hs


@njit(cache=True, error_model="numpy", inline="always")
def _first_sample(tmin, strict, n_sub, hs, dt_out):
    """Smallest ``j >= 0`` with sample time ``>= tmin`` (``> tmin`` if ``strict``)."""
    j = max(int(tmin / hs) - 2, 0)
    while True:
        s = _sample_time(j, n_sub, hs, dt_out)
        if s > tmin or (s == tmin and not strict):
            return j
        j += 1


@njit(cache=True, error_model="numpy", inline="always")
def _turning(va, dva, vb, dvb, h, lo, hi):
    """True if ``v'`` changes sign between two samples ``(v, v')`` ``h`` apart near enough an edge
    that the turning point between them may reach it."""
    return (dva > 0.0 and dvb <= 0.0 and hi - max(va, vb) < h * max(dva, -dvb)) or \
        (dva < 0.0 and dvb >= 0.0 and min(va, vb) - lo < h * max(-dva, dvb))


@njit(cache=True, error_model="numpy")
def _taylor(a, work, tau, alpha):
    """``work[k, :4] = (tau A)^k e / k!`` for ``k = 1..m`` from ``e = work[0, :4]``; returns ``m``."""
    x = abs(tau) * alpha
    m = 0
    bound = x  # of the first term left out, relative to ||e||_E
    while bound > TAYLOR_TOL and m < MAX_TERMS:
        m += 1
        s = tau / m
        for i in range(4):
            work[m, i] = s * ((a[i, 0] * work[m - 1, 0] + a[i, 1] * work[m - 1, 1])
                              + (a[i, 2] * work[m - 1, 2] + a[i, 3] * work[m - 1, 3]))
        bound *= x / (m + 1)
    return m


@njit(cache=True, error_model="numpy", inline="always")
def _series_start(work, e0, e1, e2, e3):
    """The series' first term: ``work[0, :4] = e``."""
    work[W_KV, 0] = e0
    work[W_KV, 1] = e1
    work[W_KV, 2] = e2
    work[W_KV, 3] = e3


@njit(cache=True, error_model="numpy", inline="always")
def _series_state(work, m, theta, row):
    """``work[row, :4] = sum_k theta^k work[k, :4]`` (Horner)."""
    for i in range(4):
        s = work[m, i]
        for k in range(m - 1, -1, -1):
            s = s * theta + work[k, i]
        work[row, i] = s


@njit(cache=True, error_model="numpy")
def _series_v(work, m, theta, n_ph, cw, h):
    """``(v, dv/dtheta)`` on the series over ``[t_a, t_a + h]``: the homogeneous part plus the
    phasors' ``Re sum (e_v^T Y_q) z_q(t_a) e^{i w_q h theta}``."""
    p = work[m, 1] - work[m, 3]
    dp = 0.0
    for k in range(m - 1, -1, -1):
        dp = dp * theta + p
        p = p * theta + (work[k, 1] - work[k, 3])
    for q in range(n_ph):
        om = cw[q, 6].real
        z = (cw[q, 1] - cw[q, 3]) * cw[q, 5] * np.exp(1j * (om * h * theta))
        p += z.real
        dp += (1j * om * h * z).real
    return p, dp


@njit(cache=True, error_model="numpy", inline="always")
def _phasor_at(phasors, q, tq):
    """``alpha_q exp(i w_q (tq - t_q))``: phasor ``q`` of :func:`.roads.road_phasors` at ``tq``."""
    return complex(phasors[0, q], phasors[1, q]) * np.exp(1j * (phasors[2, q] * (tq - phasors[3, q])))


@njit(cache=True, error_model="numpy", inline="always")
def _side(work, m, n_ph, cw, h, edge, sg, deriv, theta):
    """The bracketed function at ``theta``: ``sg (v - edge)``, or ``-sg dv/dtheta`` (``deriv``)."""
    v, dv = _series_v(work, m, theta, n_ph, cw, h)
    return -sg * dv if deriv else sg * (v - edge)


@njit(cache=True, error_model="numpy")
def _illinois(work, m, n_ph, cw, h, edge, up, th_b, deriv):
    """Illinois iteration on the series over ``theta`` in ``[0, th_b]`` for the first point past
    the edge ``edge`` (``v >= edge`` going ``up``, ``v < edge`` going down) or, ``deriv``, past the
    turning point of ``v`` (its maximum ``up``, else its minimum). Returns the end of the final
    bracket on the far side. ``theta = 0`` counts as inside even if rounding put it on the edge
    (the state at a switch), so a crossing back after it is still found."""
    sg = 1.0 if up else -1.0
    a = 0.0
    b = th_b
    fa = min(_side(work, m, n_ph, cw, h, edge, sg, deriv, a), -1e-300)
    fb = _side(work, m, n_ph, cw, h, edge, sg, deriv, b)
    side = 0
    for _it in range(100):
        if b - a <= (1e-9 if deriv else 1e-15):  # v is flat at a turning point: 1e-9 gives it to rounding
            break
        th = b - fb * (b - a) / (fb - fa)
        if not a < th < b:
            th = 0.5 * (a + b)
        fm = _side(work, m, n_ph, cw, h, edge, sg, deriv, th)
        if fm > 0.0 or (fm == 0.0 and (up or deriv)):
            b = th
            fb = fm
            if side == -1:
                fa *= 0.5
            side = -1
        else:
            a = th
            fa = fm
            if side == 1:
                fb *= 0.5
            side = 1
    return b


@njit(cache=True, error_model="numpy")
def _crossing(work, m, n_ph, cw, h, edge, up, th_b):
    """First ``theta`` in ``(0, th_b]`` on the far side of ``edge`` (as :func:`_illinois` without
    ``deriv``): Newton's method on the series, which gives ``dv/dtheta`` with ``v``, kept inside the
    bracket (bisection otherwise), then the first point past the root it converged to."""
    sg = 1.0 if up else -1.0
    a = 0.0
    b = th_b
    fa = min(_side(work, m, n_ph, cw, h, edge, sg, False, a), -1e-300)
    fb = _side(work, m, n_ph, cw, h, edge, sg, False, b)
    th = b - fb * (b - a) / (fb - fa)
    if not a < th < b:
        th = 0.5 * (a + b)
    for _it in range(60):
        v, dv = _series_v(work, m, th, n_ph, cw, h)
        f = sg * (v - edge)
        if f > 0.0 or (f == 0.0 and up):
            b = th
        else:
            a = th
        if b - a <= 1e-15:
            return b
        th_n = th - f / (sg * dv) if dv != 0.0 else 0.5 * (a + b)
        if abs(th_n - th) <= 2e-16:
            break
        if not a < th_n < b:
            th_n = 0.5 * (a + b)
        th = th_n
    # converged to th_n: the first point past it, from a few units in the last place below
    if b - th_n <= 4.4e-16:
        return b
    a = max(a, th_n - 4.4e-16)
    d = 1.1e-16
    th = min(a + d, b)
    for _it in range(60):
        if th >= b:
            return b
        v, _ = _series_v(work, m, th, n_ph, cw, h)
        f = sg * (v - edge)
        if f > 0.0 or (f == 0.0 and up):
            return th
        a = th
        d *= 2.0
        th = min(a + d, b)
    return b


@njit(cache=True, error_model="numpy")
def advance_bands(car, grav, c0, c1, x0, n_ph, phasors, mats, work, cw, lo, hi, y, t, t_x, k_out, n_out, dt_out, last,
                  t_end, w0, w1, k_store, out, fold):
    """Advance ``y`` (4,) exactly from ``t`` in the band ``lo <= v < hi`` (force ``c0 + c1 v``) until
    ``t_x`` or the first crossing of an edge, whichever is first, and emit the grid points before it.

    The road is ``x0`` plus the ``n_ph`` phasors ``phasors`` of :func:`.roads.road_phasors`
    (0: flat). ``mats`` is :func:`band_matrices` of ``c1``; ``work`` (W_ROWS, W_COLS) and ``cw``
    (n_ph or more, 8; complex) are scratch.
    The modes (``out`` with columns or without), the grid and the window are those of :func:`.lti_times.advance`.

    Returns ``(next grid index, points folded, t_new, direction)``: ``y`` becomes the state at
    ``t_new``; direction 0: no crossing (``t_new = t_x``); +1 or -1: ``v`` crossed ``hi`` upward
    or ``lo`` downward at ``t_new`` (the state there is on the far side of the edge, or on it).
    ``(-1, 0, t, 0)`` and ``y`` unchanged if a phasor meets an undamped resonance or turns by more
    than SAMPLE_NORM radians between samples (the caller then steps).
    """
    store = out.shape[1] > 0  # else metrics only
    n_sub, hs, alpha = sample_spacing(car, c1, dt_out)
    a = mats[0]
    d_eq, xu_eq = static_equilibrium(car, grav, c0, x0)
    yeq0 = xu_eq + d_eq
    # cw[q]: Y_q (0-3), z_q at the current point (4), z_q at the interval start (5), w_q (6),
    # z_q's rotation over h_s (7)
    for q in range(n_ph):
        # a road faster than the lattice resolves (a sample may hide crossings), or a resonance: step
        if abs(phasors[2, q]) * hs > SAMPLE_NORM or not _particular(a, car, phasors[2, q], cw[q]):
            return -1, 0.0, t, 0
        cw[q, 6] = phasors[2, q]
        cw[q, 7] = np.exp(1j * (phasors[2, q] * hs))
        cw[q, 4] = _phasor_at(phasors, q, t)
    # the start: the homogeneous deviation at t
    vp_d = 0.0
    ea0 = y[0] - yeq0
    ea1 = y[1]
    ea2 = y[2] - xu_eq
    ea3 = y[3]
    for q in range(n_ph):
        z = cw[q, 4]
        ea0 -= (cw[q, 0] * z).real
        ea1 -= (cw[q, 1] * z).real
        ea2 -= (cw[q, 2] * z).real
        ea3 -= (cw[q, 3] * z).real
    r0 = a[1, 0] - a[3, 0]  # e_v^T A: v' of the homogeneous part
    r1 = a[1, 1] - a[3, 1]
    r2 = a[1, 2] - a[3, 2]
    r3 = a[1, 3] - a[3, 3]
    for q in range(n_ph):
        vp_d += ((cw[q, 1] - cw[q, 3]) * 1j * cw[q, 6].real * cw[q, 4]).real
    va = y[1] - y[3]
    dva = (r0 * ea0 + r1 * ea1) + (r2 * ea2 + r3 * ea3) + vp_d
    ta = t
    ja = -2  # lattice index of the current point (-2: the start, not a sample)
    # exp(A h_s) and its square in scalars (the loop's stores into work could alias them, which would
    # reload them per sample); two samples from one state halve the loop's chain of dependent products
    p00, p01, p02, p03 = mats[1, 0, 0], mats[1, 0, 1], mats[1, 0, 2], mats[1, 0, 3]
    p10, p11, p12, p13 = mats[1, 1, 0], mats[1, 1, 1], mats[1, 1, 2], mats[1, 1, 3]
    p20, p21, p22, p23 = mats[1, 2, 0], mats[1, 2, 1], mats[1, 2, 2], mats[1, 2, 3]
    p30, p31, p32, p33 = mats[1, 3, 0], mats[1, 3, 1], mats[1, 3, 2], mats[1, 3, 3]
    s00, s01, s02, s03 = mats[2, 0, 0], mats[2, 0, 1], mats[2, 0, 2], mats[2, 0, 3]
    s10, s11, s12, s13 = mats[2, 1, 0], mats[2, 1, 1], mats[2, 1, 2], mats[2, 1, 3]
    s20, s21, s22, s23 = mats[2, 2, 0], mats[2, 2, 1], mats[2, 2, 2], mats[2, 2, 3]
    s30, s31, s32, s33 = mats[2, 3, 0], mats[2, 3, 1], mats[2, 3, 2], mats[2, 3, 3]
    have_next = False
    ec0 = ec1 = ec2 = ec3 = 0.0
    j = _first_sample(t, False, n_sub, hs, dt_out)
    if last:
        j_end = _first_sample(t_end + 1e-9 * dt_out, True, n_sub, hs, dt_out)
    else:
        j_end = _first_sample(t_x, False, n_sub, hs, dt_out)
    n_pts = 0.0
    m = 0
    kq = j // n_sub  # sample j = kq n_sub + sub, kept as counters (no division per sample)
    sub = j - kq * n_sub
    flat = n_ph == 0 and n_sub == 1
    while True:
        if flat and ja == j - 1 and not have_next:
            # flat road, one sample a grid point: the general step below, for pairs of samples that
            # cross nothing, without its per-sample branches (the same operations, so the same bits)
            while j + 1 < j_end:
                tb = kq * dt_out
                h = tb - ta
                eb0 = (p00 * ea0 + p01 * ea1) + (p02 * ea2 + p03 * ea3)
                eb1 = (p10 * ea0 + p11 * ea1) + (p12 * ea2 + p13 * ea3)
                eb2 = (p20 * ea0 + p21 * ea1) + (p22 * ea2 + p23 * ea3)
                eb3 = (p30 * ea0 + p31 * ea1) + (p32 * ea2 + p33 * ea3)
                vb = eb1 - eb3
                dvb = (r0 * eb0 + r1 * eb1) + (r2 * eb2 + r3 * eb3) + 0.0
                if not (h > 0.0 and lo <= vb < hi) or _turning(va, dva, vb, dvb, h, lo, hi):
                    break
                tc = (kq + 1) * dt_out
                hc = tc - tb
                ec0 = (s00 * ea0 + s01 * ea1) + (s02 * ea2 + s03 * ea3)
                ec1 = (s10 * ea0 + s11 * ea1) + (s12 * ea2 + s13 * ea3)
                ec2 = (s20 * ea0 + s21 * ea1) + (s22 * ea2 + s23 * ea3)
                ec3 = (s30 * ea0 + s31 * ea1) + (s32 * ea2 + s33 * ea3)
                vc = ec1 - ec3
                dvc = (r0 * ec0 + r1 * ec1) + (r2 * ec2 + r3 * ec3) + 0.0
                if not (hc > 0.0 and lo <= vc < hi) or _turning(vb, dvb, vc, dvc, hc, lo, hi):
                    break  # the general step redoes both samples from ea
                yb0, yb1, yb2, yb3 = eb0 + yeq0, eb1, eb2 + xu_eq, eb3
                k = kq
                for _s in range(2):
                    if k_out <= k < n_out:
                        tg = k * dt_out
                        dd = yb0 - yb2
                        f = c0 + c1 * vb
                        tyre = tyre_force(car, x0, 0.0, yb2, yb3)
                        acc_s, acc_u = accelerations(car, grav, dd, tyre, f)
                        if store:
                            if k >= k_store:
                                write_row(out, k - k_store, tg, x0, (yb0, yb1, yb2, yb3), acc_s, acc_u, f, tyre)
                        if not store and w0 <= tg <= w1:
                            fold_quantities(fold, acc_s, yb0, dd, acc_u, tyre, f, vb)
                            n_pts += 1.0
                        k_out = k + 1
                    yb0, yb1, yb2, yb3, vb = ec0 + yeq0, ec1, ec2 + xu_eq, ec3, vc
                    k += 1
                ea0, ea1, ea2, ea3 = ec0, ec1, ec2, ec3
                va = vc
                dva = dvc
                ta = tc
                ja = j + 1
                j += 2
                kq += 2
        final = j >= j_end
        tb = t_x if final else kq * dt_out + sub * hs
        h = tb - ta
        have_series = False
        if not final and ja == j - 1 and have_next:  # the next lattice sample, made with the previous one
            eb0 = ec0
            eb1 = ec1
            eb2 = ec2
            eb3 = ec3
            have_next = False
            for q in range(n_ph):
                cw[q, 5] = cw[q, 4]
                cw[q, 4] = cw[q, 4] * cw[q, 7]
        elif not final and ja == j - 1:  # the next two lattice samples: exp(A h_s) and its square
            eb0 = (p00 * ea0 + p01 * ea1) + (p02 * ea2 + p03 * ea3)
            eb1 = (p10 * ea0 + p11 * ea1) + (p12 * ea2 + p13 * ea3)
            eb2 = (p20 * ea0 + p21 * ea1) + (p22 * ea2 + p23 * ea3)
            eb3 = (p30 * ea0 + p31 * ea1) + (p32 * ea2 + p33 * ea3)
            ec0 = (s00 * ea0 + s01 * ea1) + (s02 * ea2 + s03 * ea3)
            ec1 = (s10 * ea0 + s11 * ea1) + (s12 * ea2 + s13 * ea3)
            ec2 = (s20 * ea0 + s21 * ea1) + (s22 * ea2 + s23 * ea3)
            ec3 = (s30 * ea0 + s31 * ea1) + (s32 * ea2 + s33 * ea3)
            have_next = True
            for q in range(n_ph):
                cw[q, 5] = cw[q, 4]
                cw[q, 4] = cw[q, 4] * cw[q, 7]
        else:  # a partial interval (from the start, or to t_x): the series
            _series_start(work, ea0, ea1, ea2, ea3)
            m = _taylor(a, work, h, alpha)
            _series_state(work, m, 1.0, W_EB)
            eb0 = work[W_EB, 0]
            eb1 = work[W_EB, 1]
            eb2 = work[W_EB, 2]
            eb3 = work[W_EB, 3]
            have_series = True
            have_next = False
            for q in range(n_ph):
                cw[q, 5] = cw[q, 4]
                cw[q, 4] = _phasor_at(phasors, q, tb)
        # the full state, road and v, v' at tb
        yb0 = eb0 + yeq0
        yb1 = eb1
        yb2 = eb2 + xu_eq
        yb3 = eb3
        xr = x0
        xrd = 0.0
        vp_d = 0.0
        for q in range(n_ph):
            z = cw[q, 4]
            om = cw[q, 6].real
            xr += z.real
            xrd += (1j * om * z).real
            yb0 += (cw[q, 0] * z).real
            yb1 += (cw[q, 1] * z).real
            yb2 += (cw[q, 2] * z).real
            yb3 += (cw[q, 3] * z).real
            vp_d += ((cw[q, 1] - cw[q, 3]) * 1j * om * z).real
        vb = yb1 - yb3
        dvb = (r0 * eb0 + r1 * eb1) + (r2 * eb2 + r3 * eb3) + vp_d
        # crossing in (ta, tb]?
        direction = 0
        th_hi = 1.0
        if h > 0.0:
            if vb >= hi:
                direction = 1
            elif vb < lo:
                direction = -1
            elif _turning(va, dva, vb, dvb, h, lo, hi):
                # a turning point inside that may reach the edge: find it and look
                up = dva > 0.0
                if not have_series:
                    _series_start(work, ea0, ea1, ea2, ea3)
                    m = _taylor(a, work, h, alpha)
                    have_series = True
                th_x = _illinois(work, m, n_ph, cw, h, 0.0, up, 1.0, True)
                vx, _ = _series_v(work, m, th_x, n_ph, cw, h)
                # an excursion past the edge within rounding is none (the state at a switch lies
                # on the edge, and where v' = 0 there, as a sliding mode ends, it only touches it)
                tol = GRAZE_REL * max(abs(va), abs(vb), abs(hi if up else lo))
                if up and vx >= hi + tol:
                    direction = 1
                    th_hi = th_x
                elif not up and vx < lo - tol:
                    direction = -1
                    th_hi = th_x
        if direction != 0:
            if not have_series:
                _series_start(work, ea0, ea1, ea2, ea3)
                m = _taylor(a, work, h, alpha)
            up = direction > 0
            th = _crossing(work, m, n_ph, cw, h, hi if up else lo, up, th_hi)
            _series_state(work, m, th, W_EB)
            t_new = tb if th == 1.0 else ta + th * h
            for i in range(4):
                y[i] = work[W_EB, i]
            y[0] += yeq0
            y[2] += xu_eq
            for q in range(n_ph):
                z = cw[q, 5] * np.exp(1j * (cw[q, 6].real * (t_new - ta)))
                for i in range(4):
                    y[i] += (cw[q, i] * z).real
            return k_out, n_pts, t_new, direction
        if not final and sub == 0:
            k = kq
            if k_out <= k < n_out:
                tg = k * dt_out
                dd = yb0 - yb2
                f = c0 + c1 * vb
                tyre = tyre_force(car, xr, xrd, yb2, yb3)
                acc_s, acc_u = accelerations(car, grav, dd, tyre, f)
                if store:
                    if k >= k_store:
                        write_row(out, k - k_store, tg, xr, (yb0, yb1, yb2, yb3), acc_s, acc_u, f, tyre)
                if not store and w0 <= tg <= w1:
                    fold_quantities(fold, acc_s, yb0, dd, acc_u, tyre, f, vb)
                    n_pts += 1.0
                k_out = k + 1
        if final:
            y[0] = yb0
            y[1] = yb1
            y[2] = yb2
            y[3] = yb3
            return k_out, n_pts, t_x, 0
        ea0 = eb0
        ea1 = eb1
        ea2 = eb2
        ea3 = eb3
        va = vb
        dva = dvb
        ta = tb
        ja = j
        j += 1
        sub += 1
        if sub == n_sub:
            sub = 0
            kq += 1

"""Exact advance of the quarter car over a stretch where it is linear and time-invariant.

Where the road is flat (``x_r = x0``, ``x_r' = 0``) and the damper force is
``c0 + c1 v`` in one segment of its law, Eq. 6-7 are the affine system
``y' = A y + b``. Its solution is ``y(t) = y_eq + exp(A (t - t_a)) (y(t_a) - y_eq)``
about the equilibrium ``y_eq``, so the integrator can cross the whole stretch
at once, exactly up to rounding, instead of in Runge-Kutta steps:

* on the output grid the deviation from equilibrium is ``e_j = Phi^j e_0`` with
  ``Phi = exp(A dt_out)``;
* the sums of squares of the metric quantities (affine maps of the state) over
  ``n`` grid points come from ``G = sum_j e_j e_j^T`` and ``s = sum_j e_j``,
  which doubling gives in ``O(log n)`` 4x4 products;
* a quantity's max and min are evaluated point by point only while a bound
  could still beat the running value: with ``c1 >= 0`` and ``c_t >= 0`` the
  mechanical energy about equilibrium
  ``2E = m_s e1^2 + m_u e3^2 + k_s (e0 - e2)^2 + k_t e2^2`` never increases
  (``E' = -c1 v^2 - c_t x_u'^2``), and ``|c^T e| <= sqrt(2E c^T P^-1 c)`` where
  ``2E = e^T P e`` (Cauchy-Schwarz);
* the same energy bound on the damper velocity proves that the law stays in
  its segment for the rest of the stretch (no switching to locate).

No I/O; arrays in, arrays out.
"""

from __future__ import annotations

import numpy as np
from numba import njit

_TAYLOR_DEGREE = 14  # with ||X||_1 <= 1/2 the truncation is below 0.5**15 / 15! ~ 2e-17


@njit(cache=True, error_model="numpy", inline="always")
def _mm(a, b, c):
    """``c = a @ b`` for 4x4 arrays (``c`` distinct from ``a`` and ``b``)."""
    for i in range(4):
        for j in range(4):
            s = 0.0
            for k in range(4):
                s += a[i, k] * b[k, j]
            c[i, j] = s


@njit(cache=True, error_model="numpy", inline="always")
def _mv(a, x, y):
    """``y = a @ x`` for a 4x4 array and 4-vectors (``y`` distinct from ``x``)."""
    for i in range(4):
        y[i] = a[i, 0] * x[0] + a[i, 1] * x[1] + a[i, 2] * x[2] + a[i, 3] * x[3]


@njit(cache=True, error_model="numpy", inline="always")
def _copy(src, dst):
    """``dst[:] = src`` for 4-vectors, as a loop (a slice assignment compiles
    Numba's broadcasting and its error messages: seconds per first call)."""
    for i in range(4):
        dst[i] = src[i]


@njit(cache=True, error_model="numpy", inline="always")
def _copy44(src, dst):
    """``dst[:, :] = src`` for 4x4 arrays, as loops (see :func:`_copy`)."""
    for i in range(4):
        for j in range(4):
            dst[i, j] = src[i, j]


@njit(cache=True, error_model="numpy", inline="always")
def _eye(p):
    """``p = I`` (4x4)."""
    for i in range(4):
        for j in range(4):
            p[i, j] = 1.0 if i == j else 0.0


@njit(cache=True, error_model="numpy", inline="always")
def tyre_force(car, xr, xrd, xu, vu):
    """Tyre force ``k_t (x_r - x_u) + c_t (x_r' - x_u')``, N (Eq. 7)."""
    return car[3] * (xr - xu) + car[4] * (xrd - vu)


@njit(cache=True, error_model="numpy", inline="always")
def accelerations(car, grav, defl, tyre, f):
    """Body and wheel accelerations ``(x_s'', x_u'')``, m/s^2: Eq. 6-7 solved for them,
    from the deflection ``x_s - x_u`` (m), the tyre force and the damper force ``f`` (N).
    The one place the equations of motion are written: every kernel path calls it.

    ``car`` is the integrator's [m_s, m_u, k_s, k_t, c_t, 1/m_s, 1/m_u]. No fused multiply-add
    here: rounded apart, ``(m_s g)(1/m_s) - g`` is exactly 0 for most cars (3 in 4 random ones),
    so a car at rest in static equilibrium under gravity stays at rest; with one rounding it is
    never 0, and an on-off law then switches on the rounding-level velocities that follow.
    """
    return (-car[2] * defl - f) * car[5] - grav, (car[2] * defl + tyre + f) * car[6] - grav


@njit(cache=True, error_model="numpy", inline="always")
def equilibrium_offsets(m_s, m_u, k_s, k_t, grav, f0, x0):
    """Static equilibrium of Eq. 6-7 under damper force ``f0`` (N, at v = 0), gravity
    ``grav`` (m/s^2) and road height ``x0`` (m): ``(x_s - x_u, x_u)``, m::

        x_s - x_u = -(f0 + m_s g) / k_s,   x_u = x0 - (m_s + m_u) g / k_t

    Plain arithmetic, so ``equilibrium_offsets.py_func`` takes NumPy arrays (one
    variant per element) and Python code uses the same formula as the kernels.
    """
    return -(f0 + m_s * grav) / k_s, x0 - (m_s + m_u) * grav / k_t


@njit(cache=True, error_model="numpy", inline="always")
def static_equilibrium(car, grav, f0, x0):
    """:func:`equilibrium_offsets` for the integrator's packed ``car``."""
    return equilibrium_offsets(car[0], car[1], car[2], car[3], grav, f0, x0)


@njit(cache=True, error_model="numpy")
def system_matrix(car, c1, a):
    """``A`` of the deviation from equilibrium, Eq. 6-7 with force slope ``c1`` (N s/m):
    column ``j`` is the derivative at the unit state ``e_j`` (no road, no gravity).

    ``car`` is the integrator's [m_s, m_u, k_s, k_t, c_t, 1/m_s, 1/m_u];
    state ``[x_s, x_s', x_u, x_u']``.
    """
    e = np.empty(4)
    for j in range(4):
        for i in range(4):
            e[i] = 1.0 if i == j else 0.0
        acc_s, acc_u = accelerations(car, 0.0, e[0] - e[2], tyre_force(car, 0.0, 0.0, e[2], e[3]),
                                     c1 * (e[1] - e[3]))
        a[0, j] = e[1]
        a[1, j] = acc_s
        a[2, j] = e[3]
        a[3, j] = acc_u


@njit(cache=True, error_model="numpy")
def input_matrix(car, b):
    """``B`` (4, 2) of the road input ``[x_r, x_r']`` in Eq. 6-7: the derivative at a unit
    road displacement and a unit road velocity (state at zero, no gravity)."""
    for j in range(2):
        _, acc_u = accelerations(car, 0.0, 0.0, tyre_force(car, 1.0 - j, float(j), 0.0, 0.0), 0.0)
        b[0, j] = 0.0
        b[1, j] = 0.0
        b[2, j] = 0.0
        b[3, j] = acc_u


@njit(cache=True, error_model="numpy")
def expm4(a, tau, out):
    """``out = exp(a tau)`` for a 4x4 matrix ``a`` and ``tau >= 0``.

    Scaling and squaring of the degree-14 Taylor polynomial, scaled so that
    ``||a tau / 2^s||_1 <= 1/2``. Written by hand because SciPy's ``expm``
    cannot be called from compiled code; the tests compare it with
    ``scipy.linalg.expm``.
    """
    nrm = 0.0
    for j in range(4):
        col = 0.0
        for i in range(4):
            col += abs(a[i, j])
        nrm = max(nrm, col)
    nrm *= tau
    s = 0
    while nrm > 0.5:
        nrm *= 0.5
        s += 1
    sc = tau * 0.5 ** s
    x = np.empty((4, 4))
    for i in range(4):
        for j in range(4):
            x[i, j] = a[i, j] * sc
    p = np.empty((4, 4))
    _eye(p)
    w = np.empty((4, 4))
    for k in range(_TAYLOR_DEGREE, 0, -1):  # Horner: p = I + x p / k
        _mm(x, p, w)
        inv = 1.0 / k
        for i in range(4):
            for j in range(4):
                p[i, j] = w[i, j] * inv + (1.0 if i == j else 0.0)
    for _ in range(s):
        _mm(p, p, w)
        _copy44(w, p)
    _copy44(p, out)


@njit(cache=True, error_model="numpy")
def equilibrium(car, grav, c0, x0, y_eq):
    """Static equilibrium state of the affine system (force ``c0`` at v = 0, road at ``x0``, m)."""
    d, xu = static_equilibrium(car, grav, c0, x0)
    y_eq[0] = xu + d
    y_eq[1] = 0.0
    y_eq[2] = xu
    y_eq[3] = 0.0


@njit(cache=True, error_model="numpy", inline="always")
def energy2(car, e):
    """Twice the mechanical energy (J) of the deviation ``e`` from equilibrium."""
    d = e[0] - e[2]
    return car[0] * e[1] * e[1] + car[1] * e[3] * e[3] + car[2] * d * d + car[3] * e[2] * e[2]


@njit(cache=True, error_model="numpy", inline="always")
def bound_coef(car, c):
    """``c^T P^-1 c`` for the energy's ``2E = e^T P e``: ``|c^T e| <= sqrt(2E * this)``."""
    ks = car[2]
    kt = car[3]
    return ((ks + kt) * c[0] * c[0] + 2.0 * ks * c[0] * c[2] + ks * c[2] * c[2]) / (ks * kt) \
        + c[1] * c[1] * car[5] + c[3] * c[3] * car[6]


@njit(cache=True, error_model="numpy", inline="always")
def stays_in_segment(car, grav, c0, c1, x0, y, lo, hi):
    """True if the damper velocity provably stays in ``(lo, hi)`` for all later time
    on this stretch (energy bound; needs ``c1 >= 0``, ``c_t >= 0``). Scalars only and
    inlined: the integrator asks before every step on a flat road, where an
    allocating call would cost more than the step."""
    if not lo < 0.0 < hi:  # v = 0 at equilibrium must lie inside (the paper's bands meet at 0)
        return False
    d_eq, xu_eq = static_equilibrium(car, grav, c0, x0)
    e2 = y[2] - xu_eq
    d = (y[0] - y[2]) - d_eq
    en2 = car[0] * y[1] * y[1] + car[1] * y[3] * y[3] + car[2] * d * d + car[3] * e2 * e2
    b = np.sqrt(en2 * (car[5] + car[6])) * (1.0 + 1e-9)
    return lo < -b and b < hi


@njit(cache=True, error_model="numpy", inline="always")
def _quantities(y, car, grav, c0, c1, x0, q):
    """The METRIC_NAMES quantities at state ``y`` on a flat road at ``x0``."""
    return _quantities_r(y, car, grav, c0, c1, x0, 0.0, q)


@njit(cache=True, error_model="numpy", inline="always")
def _quantities_r(y, car, grav, c0, c1, xr, xrd, q):
    """The METRIC_NAMES quantities at state ``y``, road ``(x_r, x_r')`` (the affine
    form of the integrator's rhs); returns ``(damper force, tyre force)``."""
    dd = y[0] - y[2]
    v = y[1] - y[3]
    f = c0 + c1 * v
    tyre = tyre_force(car, xr, xrd, y[2], y[3])
    q[0], q[3] = accelerations(car, grav, dd, tyre, f)
    q[1] = y[0]
    q[2] = dd
    q[4] = tyre
    q[5] = f
    q[6] = v
    return f, tyre


@njit(cache=True, error_model="numpy", inline="always")
def _first_k(k_lo, k_hi, dt_out, t, after):
    """Smallest ``k`` in ``[k_lo, k_hi]`` with ``k dt_out > t`` (``after``) or ``k dt_out >= t``
    (``k_hi`` if none): from ``floor(t / dt_out)``, which is never past the answer (both roundings
    together are within 2 ulp of the exact ratio, less than 1 below ``2^51``), up to it, in
    one step as a rule: this runs once per integrator step."""
    est = t / dt_out
    if est - 2.0 >= k_hi:
        return k_hi
    k = k_lo if est <= k_lo else min(int(est), k_hi)
    while k < k_hi and (k * dt_out <= t if after else k * dt_out < t):
        k += 1
    return k


@njit(cache=True, error_model="numpy", inline="always")
def _first_at_or_after(k_lo, k_hi, dt_out, tmin):
    """Smallest ``k`` in ``[k_lo, k_hi]`` with ``k dt_out >= tmin`` (``k_hi`` if none)."""
    return _first_k(k_lo, k_hi, dt_out, tmin, False)


@njit(cache=True, error_model="numpy", inline="always")
def _first_after(k_lo, k_hi, dt_out, tmax):
    """Smallest ``k`` in ``[k_lo, k_hi]`` with ``k dt_out > tmax`` (``k_hi`` if none)."""
    return _first_k(k_lo, k_hi, dt_out, tmax, True)


@njit(cache=True, error_model="numpy", inline="always")
def _grid_range(k_out, n_out, dt_out, t, t_b, last, t_end):
    """Grid points of the stretch ``[t, t_b)`` (and ``t_end`` if ``last``): ``[k_out, kb)``."""
    if last:
        return _first_after(k_out, n_out, dt_out, t_end + 1e-9 * dt_out)
    return _first_at_or_after(k_out, n_out, dt_out, t_b)


@njit(cache=True, error_model="numpy", inline="always")
def write_row(out, kk, tg, xr, y, acc_s, acc_u, f, tyre):
    """Column ``kk`` of the integrator's output (OUTPUT_NAMES order) at time ``tg``: road
    ``xr``, state ``y``, body and wheel accelerations, damper and tyre forces (wheel on the
    ground, no stop force)."""
    kk = np.uint64(kk)  # unsigned: no code for a negative index at each store
    out[0, kk] = tg
    out[1, kk] = xr
    out[2, kk] = y[0]
    out[3, kk] = y[1]
    out[4, kk] = acc_s
    out[5, kk] = y[2]
    out[6, kk] = y[3]
    out[7, kk] = acc_u
    out[8, kk] = y[0] - y[2]
    out[9, kk] = y[1] - y[3]
    out[10, kk] = f
    out[11, kk] = tyre
    out[12, kk] = 1.0  # contact; the integrator overwrites both for a car with lift-off or stops
    out[13, kk] = 0.0  # stop force


@njit(cache=True, error_model="numpy")
def _affine_system(car, grav, c0, c1, x0):
    """``(A, y_eq)``: the system matrix and the static equilibrium of the affine
    system (force ``c0 + c1 v``, road at ``x0``), as :func:`forced_start` starts from."""
    a = np.empty((4, 4))
    system_matrix(car, c1, a)
    y_eq = np.empty(4)
    equilibrium(car, grav, c0, x0, y_eq)
    return a, y_eq


@njit(cache=True, error_model="numpy")
def grid_start(a, e, t, k_out, dt_out):
    """``(phi, ej)``: ``ej = exp(A (t_k - t)) e``, the homogeneous deviation ``e`` at time
    ``t`` carried to the first grid point ``t_k = k_out dt_out``, and
    ``phi = exp(A dt_out)``, the map from one grid point to the next."""
    phi = np.empty((4, 4))
    ej = np.empty(4)
    expm4(a, max(k_out * dt_out - t, 0.0), phi)
    _mv(phi, e, ej)
    expm4(a, dt_out, phi)
    return phi, ej


@njit(cache=True, error_model="numpy")
def emit_flat(car, grav, c0, c1, x0, a, y_eq, e, t, k_out, kb, grid, window, out, fold):
    """Emit the grid points ``[k_out, kb)`` (``kb > k_out``) of a stretch on a flat road (``x_r = x0``)
    that starts at ``t`` with the deviation ``e`` from the equilibrium ``y_eq`` of the
    system matrix ``a`` (force ``c0 + c1 v``): ``e_j = Phi^j e_0``, ``Phi = exp(A dt_out)``.

    The modes, ``grid`` and ``window`` are those of :func:`.lti_times.advance`: into
    ``out`` the points ``k >= k_store``; into ``fold`` those in the window, their
    sums of squares by doubling (:func:`_fold_exact`). Returns the number of points
    folded."""
    _, dt_out, _, k_store, _ = grid
    w0, w1 = window
    q = np.empty(fold.shape[1])
    phi, ej = grid_start(a, e, t, k_out, dt_out)
    store = out.shape[1] > 0  # else metrics only (see .integrator.integrate)
    if store:
        w4 = np.empty(4)
        yj = np.empty(4)
        for k in range(k_out, kb):
            if k >= k_store:
                for i in range(4):
                    yj[i] = ej[i] + y_eq[i]
                f, tyre = _quantities(yj, car, grav, c0, c1, x0, q)
                write_row(out, k - k_store, k * dt_out, x0, yj, q[0], q[3], f, tyre)
            _mv(phi, ej, w4)
            _copy(w4, ej)
    else:
        ka = _first_at_or_after(k_out, kb, dt_out, w0)
        n = _first_after(ka, kb, dt_out, w1) - ka
        if n > 0:
            # deviation at the first point in the window: ej <- Phi^(ka - k_out) ej
            _power_apply(phi, ka - k_out, ej)
            _fold_exact(phi, ej, n, y_eq, car, grav, c0, c1, x0, fold, q)
            return float(n)
    return 0.0


@njit(cache=True, error_model="numpy")
def _power_apply(phi, n, x):
    """``x <- phi^n x`` by binary powering."""
    m = phi.copy()
    w = np.empty((4, 4))
    v = np.empty(4)
    while n > 0:
        if n & 1:
            _mv(m, x, v)
            _copy(v, x)
        n >>= 1
        if n > 0:
            _mm(m, m, w)
            _copy44(w, m)


@njit(cache=True, error_model="numpy")
def _fold_exact(phi, e0, n, y_eq, car, grav, c0, c1, x0, fold, q):
    """Fold ``n`` grid points with deviations ``e_j = phi^j e0`` into ``fold``."""
    nq = fold.shape[1]
    # the quantities as affine maps of the deviation: q = cq @ e + qb
    cq = np.empty((nq, 4))
    qb = np.empty(nq)
    _quantities(y_eq, car, grav, c0, c1, x0, qb)
    u = np.empty(4)
    qu = np.empty(nq)
    for i in range(4):
        for m in range(4):
            u[m] = y_eq[m] + (1.0 if m == i else 0.0)
        _quantities(u, car, grav, c0, c1, x0, qu)
        for r in range(nq):
            cq[r, i] = qu[r] - qb[r]
    # sums of squares: g = sum e_j e_j^T, s = sum e_j by doubling
    g = np.zeros((4, 4))
    s = np.zeros(4)
    pa = np.empty((4, 4))  # phi^a, a = points summed so far
    _eye(pa)
    gb = np.empty((4, 4))  # the block of b points starting at e0
    for i in range(4):
        for j in range(4):
            gb[i, j] = e0[i] * e0[j]
    sb = e0.copy()
    mb = phi.copy()  # phi^b
    w = np.empty((4, 4))
    w2 = np.empty((4, 4))
    v = np.empty(4)
    rem = n
    while rem > 0:
        if rem & 1:  # append the block: g += pa gb pa^T, s += pa sb, pa <- pa mb
            _mm(pa, gb, w)
            _mm(w, pa.T, w2)
            for i in range(4):
                for j in range(4):
                    g[i, j] += w2[i, j]
            _mv(pa, sb, v)
            for i in range(4):
                s[i] += v[i]
            _mm(pa, mb, w)
            _copy44(w, pa)
        rem >>= 1
        if rem > 0:  # double the block: gb += mb gb mb^T, sb += mb sb, mb <- mb^2
            _mm(mb, gb, w)
            _mm(w, mb.T, w2)
            _mv(mb, sb, v)
            for i in range(4):
                for j in range(4):
                    gb[i, j] += w2[i, j]
                sb[i] += v[i]
            _mm(mb, mb, w)
            _copy44(w, mb)
    for r in range(nq):
        quad = 0.0
        lin = 0.0
        for i in range(4):
            lin += cq[r, i] * s[i]
            for j in range(4):
                quad += cq[r, i] * g[i, j] * cq[r, j]
        fold[2, r] += max(quad, 0.0) + 2.0 * qb[r] * lin + n * qb[r] * qb[r]
    # peaks: point by point while the energy bound could beat the running max/min
    kq = np.empty(nq)
    live = np.ones(nq, dtype=np.bool_)
    for r in range(nq):
        kq[r] = bound_coef(car, cq[r])
    n_live = nq
    ej = e0.copy()
    yj = np.empty(4)
    for j in range(n):
        e2 = energy2(car, ej)
        for i in range(4):
            yj[i] = ej[i] + y_eq[i]
        _quantities(yj, car, grav, c0, c1, x0, q)
        for r in range(nq):
            if live[r]:
                b = np.sqrt(max(e2, 0.0) * kq[r]) * (1.0 + 1e-12)
                if qb[r] + b <= fold[0, r] and qb[r] - b >= fold[1, r]:
                    live[r] = False  # E never increases: no later point can beat max/min
                    n_live -= 1
                else:
                    fold[0, r] = max(fold[0, r], q[r])
                    fold[1, r] = min(fold[1, r], q[r])
        if n_live == 0:
            break
        _mv(phi, ej, v)
        _copy(v, ej)


@njit(cache=True, error_model="numpy")
def _particular(a, car, w, yp):
    """Response ``yp`` (complex 4-vector) to the road ``x_r = exp(i w t)``:
    ``(i w I - A) yp = (0, 0, 0, (k_t + i w c_t) / m_u)``. False if singular."""
    m = np.empty((4, 4), dtype=np.complex128)
    for i in range(4):
        for j in range(4):
            m[i, j] = -a[i, j] + (1j * w if i == j else 0.0)
    rhs = np.zeros(4, dtype=np.complex128)
    rhs[3] = (car[3] + 1j * w * car[4]) * car[6]
    # Gaussian elimination with partial pivoting (4x4; np.linalg.solve would go
    # through LAPACK's workspace for every stretch)
    for c in range(4):
        piv = c
        for r in range(c + 1, 4):
            if abs(m[r, c]) > abs(m[piv, c]):
                piv = r
        if not abs(m[piv, c]) > 1e-12 * (1.0 + abs(w)):
            return False
        if piv != c:
            for j in range(4):
                tmp = m[c, j]
                m[c, j] = m[piv, j]
                m[piv, j] = tmp
            tmp = rhs[c]
            rhs[c] = rhs[piv]
            rhs[piv] = tmp
        for r in range(c + 1, 4):
            fct = m[r, c] / m[c, c]
            for j in range(c, 4):
                m[r, j] -= fct * m[c, j]
            rhs[r] -= fct * rhs[c]
    for c in range(3, -1, -1):
        total = rhs[c]
        for j in range(c + 1, 4):
            total -= m[c, j] * yp[j]
        yp[c] = total / m[c, c]
    for i in range(4):
        if not (np.isfinite(yp[i].real) and np.isfinite(yp[i].imag)):
            return False
    return True


@njit(cache=True, error_model="numpy", inline="always")
def _phasor_part(n_phasors, phasors, yps, tq, yp):
    """Particular solution ``yp`` (4,) and road ``(x_r - x_c, x_r')`` at time ``tq``."""
    for i in range(4):
        yp[i] = 0.0
    xr = 0.0
    xrd = 0.0
    for m in range(n_phasors):
        w = phasors[2, m]
        z = complex(phasors[0, m], phasors[1, m]) * np.exp(1j * (w * (tq - phasors[3, m])))
        xr += z.real
        xrd += (1j * w * z).real
        for i in range(4):
            yp[i] += (yps[m, i] * z).real
    return xr, xrd


@njit(cache=True, error_model="numpy")
def forced_start(car, grav, c0, c1, x0, n_phasors, phasors, y, t):
    """The pieces of ``y(t') = y_eq + Re sum_m Y_m e^{i w_m t'} + exp(A (t' - t)) e_h`` on a road
    of sinusoids: ``(ok, A, y_eq, Y, e_h)``, ``Y`` (n_phasors, 4) the particular solutions and
    ``e_h`` the homogeneous part fixed by ``y(t)``; ``ok`` False if a forcing frequency is resonant."""
    a, y_eq = _affine_system(car, grav, c0, c1, x0)
    yps = np.empty((n_phasors, 4), dtype=np.complex128)
    yp = np.empty(4, dtype=np.complex128)
    eh = np.empty(4)  # homogeneous part at t
    for m in range(n_phasors):
        if not _particular(a, car, phasors[2, m], yp):
            return False, a, y_eq, yps, eh
        for i in range(4):
            yps[m, i] = yp[i]
    ypr = np.empty(4)
    _phasor_part(n_phasors, phasors, yps, t, ypr)
    for i in range(4):
        eh[i] = y[i] - y_eq[i] - ypr[i]
    return True, a, y_eq, yps, eh


@njit(cache=True, error_model="numpy", inline="always")
def state_at(a, eh, y_eq, n_phasors, phasors, yps, t, tq, y):
    """``y <- y_eq + y_p(tq) + exp(A (tq - t)) e_h``: the state at ``tq`` from the pieces
    of :func:`forced_start` (no phasors: ``y_p = 0``)."""
    phi = np.empty((4, 4))
    w4 = np.empty(4)
    ypr = np.empty(4)
    expm4(a, tq - t, phi)
    _mv(phi, eh, w4)
    _phasor_part(n_phasors, phasors, yps, tq, ypr)
    for i in range(4):
        y[i] = w4[i] + y_eq[i] + ypr[i]

"""Compiled controlled damper laws (semi-active and active), kinds 4-8.

These laws see the absolute body and wheel velocities ``y[1] = x_s'`` and
``y[3] = x_u'`` besides the damper velocity ``v = x_s' - x_u'``; all use the
2-D parameter layout of :mod:`.laws` (a (1, P) row, read in place as ``p[0, i]``).
Coefficients in N s/m, forces in N (positive in rebound), ``tau`` in s.

Kind 4 (``KIND_CLIPPED``: continuous skyhook, groundhook, hybrid)::

    p = [a, b, c_min, c_max, tau, atan(c_min / c_ref), atan(c_max / c_ref), c_ref]
    wanted force w = a x_s' + b x_u'
    f = median(c_min v, w, c_max v)                    (tau = 0, no state)
    f = c v,  c' = (c_cmd - c) / tau,  c_cmd = clip(w / v, c_min, c_max)

The median is the wanted force clipped to what a damper of coefficient
``c_min <= c <= c_max`` can make: it equals ``c_min v`` wherever ``w v <= 0``.
It is continuous with kinks where the ratio ``r = w / v`` crosses ``c_min``
or ``c_max`` and on ``v = 0`` (where ``r`` jumps between -inf and inf). Three
segments: 0 where ``r < c_min`` (``f = c_min v``, ``c_cmd = c_min``), 1 where
``c_min <= r < c_max`` (``f = w``, ``c_cmd = w / v``), 2 where ``r >= c_max``
(``f = c_max v``, ``c_cmd = c_max``). A step is taken with its segment's own
formula (smooth, extended past the edges), so no step contains a kink. The
edges are the zeros of ``g_min = v (w - c_min v)`` and ``g_max = v (w - c_max
v)`` (N m/s, :func:`edge_values`), which are smooth where ``r`` jumps: segment
0 is ``g_min < 0``, 2 is ``g_max > 0``, 1 between. Both vanish on ``v = 0``,
where the run goes from segment 2 to segment 0 or back (``w v`` changes sign)
without passing through 1; :func:`next_segment` decides the entered segment
from the state just past the located crossing, and the force ``c v`` is 0
there on both sides. A step may cross only one of the lines ``v = 0``, ``w =
c_min v``, ``w = c_max v`` (:func:`crosses_one_line`). ``atan(r / c_ref)`` (bounded across ``v = 0``; ``c_ref =
c_max``) is the switching variable that places a state in its segment.

Kinds 5, 6 (``KIND_SKY_ONOFF``, ``KIND_GND_ONOFF``), two segments of the
switching variable ``s = x_s'`` (skyhook) or ``s = -x_u'`` (groundhook)::

    p = [c_min, c_max, tau]
    c_cmd = c_max where s v > 0, else c_min;   f = c_cmd v  (or the lagged c v)

The force jumps on ``s = 0`` (where ``v != 0``): the segment edge the
integrator locates, with a Filippov sliding mode on ``s = 0`` where both sides
push onto it (:func:`slide_force`). On ``v = 0`` the force is continuous (a
kink inside a segment, left to the error control).

Kind 7 (``KIND_ADD``, acceleration-driven damping), one state ``z`` (m/s)::

    p = [c_min, c_max, tau_a]
    a_est = (x_s' - z) / tau_a,  z' = a_est     (first-order high-pass of x_s')
    s = x_s' - z (sign of a_est);  f = c_max v where s v > 0, else c_min v

The body acceleration depends on the damper force (an algebraic loop); the
measured acceleration ``a_est`` is a filtered derivative of ``x_s'`` instead,
whose lag ``tau_a`` breaks the loop as an accelerometer's bandwidth does.

Kind 8 (``KIND_ACTIVE``, linear state feedback with a force limit)::

    p = [g_0, g_1, g_2, g_3, f_max]
    f = clip(g . [x_s, x_s', x_u, x_u'], -f_max, f_max)

Kind 9 (``KIND_MR``, Spencer et al.'s MR damper, :class:`quartercar.dampers.MRDamper`),
states ``e = x - y`` (m, the extension of the spring ``k_0``), the Bouc-Wen ``z`` (m)
and, under control, the filtered voltage ``u`` (V)::

    p = [c0a, c0b, k0, c1a, c1b, k1, x0, alpha_a, alpha_b, gamma, beta, A, n, eta,
         u_const, v_max, g_0, g_1, g_2, g_3, delta]
    alpha, c0, c1 = (alpha_a, c0a, c1a) + (alpha_b, c0b, c1b) u
    y' = (alpha z + c0 x' + k0 e) / (c0 + c1),   e' = x' - y'
    z' = -gamma |e'| z |z|^(n-1) - beta e' |z|^n + A e'
    f  = c1 y' + k1 (x - x0)
    u' = -eta (u - v_cmd),  v_cmd = v_max where (w - f) f > 0, else 0   (3 states)
    u  = u_const                                                       (2 states)

with ``x = d``, ``x' = v`` and ``w = g . [x_s, x_s', x_u, x_u']`` the wanted force
(clipped-optimal control, Dyke et al. 1996). Under control the command switches on
the sign of ``s = (w - f) f / (|f| + f_ref)`` (N; ``f_ref`` = 1 N keeps ``s``
continuous where ``f`` crosses zero, and ``s = (w - f) sign(f)`` elsewhere, the
force error), as a relay with the
band ``delta`` (N): on where ``s`` rises past ``delta``, off where it falls past
``-delta`` (segment 0 is ``s < delta``, segment 1 ``s > -delta``: they overlap).
``f`` is continuous at a switch (only ``u'`` jumps), so there is no sliding; on
``f = w`` both sides push ``s`` back to zero, and with ``delta = 0`` the command
chatters there at every step (each switch located).

Kinds 10-13 (``KIND_CURVES``, ``KIND_SKY_CURVES``, ``KIND_GND_CURVES``,
``KIND_ADD_CURVES``): kinds 4-7 with the range given by two measured curves,
``F_soft(v)`` and ``F_hard(v)`` (:class:`quartercar.dampers.curves.Curve`), in
place of ``c_min v`` and ``c_max v``::

    p = [a, b, tau, n_s, n_h, v_s.., e_s.., g_s.., v_h.., e_h.., g_h..]
    F(v) = e_i + g_i v in cell i, v_i <= v < v_{i+1} (the end cells continued)
    kind 10: f = median(F_soft, w, F_hard),  w = a x_s' + b x_u'
    kinds 11-13: f = F_hard where s v > 0, else F_soft  (s of kind 5, 6, 7)
    tau > 0: f = F_soft + l (F_hard - F_soft),  l' = (l_cmd - l) / tau,  l in [0, 1]

``l`` is the valve position (0 soft, 1 hard; for straight curves ``c = c_min + l
(c_max - c_min)``), commanded ``l_cmd = clip(r, 0, 1)`` with ``r = (w - F_soft) /
(F_hard - F_soft)`` (kind 10) or 1 / 0 (on-off); kind 13 reads ``tau_a`` as ``p[2]``.
Each curve is its ``n`` points' velocities, then per cell the intercept ``e_i``
(exactly 0 on the cells at the point ``(0, 0)`` every curve has) and the slope
``g_i``: a straight curve gives ``g v`` to the last bit, and ``F(v) v >= 0`` holds
in floating point too (a rounding of the wrong sign is set to 0).
Kind 10 has one segment: its kinks (where ``w`` meets a curve, on ``v = 0`` and at the
curves' points) are left to the error control. Locating them needs the curves in the
segment-edge tests, which every switching law's step runs, and a table lookup there (a loop
over ``p``, or a call) costs kinds 4-7 atomic reference counts; so the curves are read only
in the right-hand side (:func:`curves_eval`, after ``p``'s other reads). Kinds 11-13
switch, slide and locate as kinds 5-7 (``kind - CURVES_OFFSET``): both sides'
forces vanish at ``v = 0``, as :func:`slide_step_ok` needs.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numba.core import types
from numba.extending import overload

KIND_CLIPPED = 4
KIND_SKY_ONOFF = 5
KIND_GND_ONOFF = 6
KIND_ADD = 7
KIND_ACTIVE = 8
KIND_MR = 9
KIND_CURVES = 10
KIND_SKY_CURVES = 11
KIND_GND_CURVES = 12
KIND_ADD_CURVES = 13
#: kinds 11-13 have the switching surface of kinds 5-7
CURVES_OFFSET = KIND_SKY_CURVES - KIND_SKY_ONOFF
FIRST_KIND = KIND_CLIPPED
MR_F_REF = 1.0  # N, see kind 9 in the module docstring
V_FLOOR = 1e-12  # m/s: a sign change of v below this is rounding (a car at rest with gravity), not an exit


def _pv(p, i):  # pragma: no cover - replaced by the overload inside compiled code
    """Parameter ``i`` of the law's row in either layout."""
    return p[0, i] if np.ndim(p) == 2 else p[i]


# The functions reachable from the 1-D layout's integrator (switching variable,
# edges) must type for a 1-D array too, though they never run there.
@overload(_pv)  # a call that LLVM inlines: typed once per signature, not at each of its sites
def _pv_ov(p, i):
    if isinstance(p, types.Array) and p.ndim == 2:
        return lambda p, i: p[0, i]
    return lambda p, i: p[i]


@njit(cache=True, error_model="numpy", inline="always")
def is_switching(kind):
    """True for the two-segment (on-off) laws, whose force jumps at the edge (they may slide)."""
    kind = _surface_kind(kind)
    return kind == KIND_SKY_ONOFF or kind == KIND_GND_ONOFF or kind == KIND_ADD


@njit(cache=True, error_model="numpy", inline="always")
def nseg(kind, p):
    """Number of segments."""
    if kind == KIND_CLIPPED:
        return 3
    if kind == KIND_MR:
        return 2 if _pv(p, 15) > 0.0 else 1
    return 2 if is_switching(kind) else 1


@njit(cache=True, error_model="numpy", inline="always")
def edges(kind, p, seg):
    """Lower and upper edge of segment ``seg`` in the switching variable."""
    if kind == KIND_CLIPPED:
        lo = -np.inf if seg == 0 else _pv(p, 4 + seg)
        hi = np.inf if seg == 2 else _pv(p, 5 + seg)
        return lo, hi
    if kind == KIND_MR and _pv(p, 15) > 0.0:  # a relay: the segments overlap by the band 2 delta
        return (-np.inf, _pv(p, 20)) if seg == 0 else (-_pv(p, 20), np.inf)
    if is_switching(kind):
        return (-np.inf, 0.0) if seg == 0 else (0.0, np.inf)
    return -np.inf, np.inf


@njit(cache=True, error_model="numpy", inline="always")
def segment_of(kind, p, s):
    """Segment holding switching value ``s`` (edges belong to the upper segment)."""
    if kind == KIND_CLIPPED:
        return 2 if s >= _pv(p, 6) else (1 if s >= _pv(p, 5) else 0)
    if kind == KIND_MR:
        return 1 if _pv(p, 15) > 0.0 and s >= 0.0 else 0
    return 1 if is_switching(kind) and s >= 0.0 else 0


@njit(cache=True, error_model="numpy", inline="always")
def _clipped_gaps(p, xsd, xud):
    """Kind 4: ``(v (w - c_min v), v (w - c_max v))`` (N m/s), the segment edges' functions."""
    v = xsd - xud
    w = _pv(p, 0) * xsd + _pv(p, 1) * xud
    return v * (w - _pv(p, 2) * v), v * (w - _pv(p, 3) * v)


@njit(cache=True, error_model="numpy", inline="always")
def edge_values(p, seg, y):
    """Kind 4: ``(g_lo, g_hi)``, the state leaves segment ``seg`` down if ``g_lo < 0``,
    up if ``g_hi > 0`` (smooth across ``v = 0``, unlike the switching variable)."""
    gmin, gmax = _clipped_gaps(p, y[1], y[3])
    if seg == 0:
        return 1.0, gmin
    if seg == 1:
        return gmin, gmax
    return gmax, -1.0


@njit(cache=True, error_model="numpy", inline="always")
def next_segment(p, seg, down, y):
    """Kind 4: segment entered on leaving ``seg`` (``down``: by its lower edge) at the state
    ``y`` just past the edge: from 2 down to 0 where ``v`` changed sign (``g_min < 0``),
    else to 1; from 0 up to 2 where ``v`` changed sign (``g_max > 0``), else to 1."""
    gmin, gmax = _clipped_gaps(p, y[1], y[3])
    if down:
        return 0 if seg == 1 or gmin < 0.0 else 1
    return 2 if seg == 1 or gmax > 0.0 else 1


@njit(cache=True, error_model="numpy", inline="always")
def crosses_one_line(p, y0, y1):
    """Kind 4: False if more than one of ``v``, ``w - c_min v``, ``w - c_max v`` changes sign
    from ``y0`` to ``y1``, unless the step went through the origin of the ``(v, w)`` plane.

    Each segment edge is a ray of one of these lines through the origin; a step that passes
    near it (from one wedge of a segment to the opposite one, where ``g_min``, ``g_max`` keep
    their signs) crosses several edges and is rejected and shortened until it crosses one,
    which is then located. Through the origin (ends on opposite rays, to 1e-9 relative, as
    where the wanted force is ``c v`` with ``c_min <= c <= c_max``) it leaves no segment."""
    v0 = y0[1] - y0[3]
    v1 = y1[1] - y1[3]
    w0 = _pv(p, 0) * y0[1] + _pv(p, 1) * y0[3]
    w1 = _pv(p, 0) * y1[1] + _pv(p, 1) * y1[3]
    n = 1 if v0 * v1 < 0.0 else 0
    if (w0 - _pv(p, 2) * v0) * (w1 - _pv(p, 2) * v1) < 0.0:
        n += 1
    if (w0 - _pv(p, 3) * v0) * (w1 - _pv(p, 3) * v1) < 0.0:
        n += 1
    return n <= 1 or abs(v0 * w1 - w0 * v1) <= 1e-9 * (abs(v0 * w1) + abs(w0 * v1))


@njit(cache=True, error_model="numpy", inline="always")
def switch_var(kind, p, y):
    """Switching variable: ``atan(w / (c_ref v))`` (kind 4), the on-off surface's (m/s), else 0."""
    kind = _surface_kind(kind)
    if kind == KIND_CLIPPED:
        v = y[1] - y[3]
        w = _pv(p, 0) * y[1] + _pv(p, 1) * y[3]
        cv = _pv(p, 7) * v
        return np.arctan2(w, cv) if v >= 0.0 else np.arctan2(-w, -cv)  # atan(w / (c_ref v)), no division
    if kind == KIND_SKY_ONOFF:
        return y[1]
    if kind == KIND_GND_ONOFF:
        return -y[3]
    if kind == KIND_ADD:
        return y[1] - y[4]
    if kind == KIND_MR and y.size > 6:
        f, _, _ = _mr(p, y[0] - y[2], y[1] - y[3], y[4], y[5], y[6])
        w = _pv(p, 16) * y[0] + _pv(p, 17) * y[1] + _pv(p, 18) * y[2] + _pv(p, 19) * y[3]
        return (w - f) * f / (abs(f) + MR_F_REF)  # (w - f) sign(f), made continuous across f = 0
    return 0.0


@njit(cache=True, error_model="numpy", inline="always")
def switch_rate(kind, dy):
    """``ds/dt`` of the switching variable from the state derivative ``dy`` (on ``s = 0``:
    for ADD the filter term ``z' = s / tau_a`` vanishes there)."""
    kind = _surface_kind(kind)
    if kind == KIND_SKY_ONOFF or kind == KIND_ADD:
        return dy[1]
    if kind == KIND_GND_ONOFF:
        return -dy[3]
    if kind == KIND_MR:
        return 0.0  # its switch does not slide (see the module docstring)
    return dy[1] - dy[3]


@njit(cache=True, error_model="numpy", inline="always")
def slide_force(kind, ksd, tyre, ms, mu, grav):
    """Filippov force that keeps the switching variable on its edge (``ds/dt = 0``).

    Eq. 6-7: ``m_s x_s'' = -k_s d - f - m_s g``, ``m_u x_u'' = k_s d + F_t + f - m_u g``.
    Skyhook and ADD (``s = x_s'``): ``x_s'' = 0``; groundhook (``s = -x_u'``): ``x_u'' = 0``.
    """
    if _surface_kind(kind) == KIND_GND_ONOFF:
        return -ksd - tyre + mu * grav
    return -ksd - ms * grav


@njit(cache=True, error_model="numpy", inline="always")
def slide_step_ok(kind, y0, y1):
    """False if a sliding step changes the sign of the damper velocity ``v``.

    On the switching surface the sliding force must lie between the two sides'
    forces ``c_min v`` and ``c_max v``, an interval that shrinks to 0 at
    ``v = 0``: a sliding mode ends before ``v`` changes sign. The exit test
    at the step's ends cannot see an exit followed by a re-entry once ``v``
    has changed sign (the interval widens again), so such a step is rejected
    and halved until the exit is seen.
    """
    v0 = y0[1] - y0[3]
    v1 = y1[1] - y1[3]
    return v0 * v1 >= 0.0 or abs(v0) + abs(v1) <= V_FLOOR


@njit(cache=True, error_model="numpy", inline="always")
def _command(kind, p, seg, xsd, xud):
    """Commanded coefficient (N s/m) of the semi-active laws in segment ``seg``."""
    v = xsd - xud
    if kind == KIND_CLIPPED:  # the segment's own formula (see the module docstring)
        if seg == 0:
            return p[0, 2]
        if seg == 2:
            return p[0, 3]
        return (p[0, 0] * xsd + p[0, 1] * xud) / v
    on = (v > 0.0) == (seg == 1)  # seg 1: s >= 0, so s v > 0 iff v > 0 there
    return p[0, 1] if on else p[0, 0]


@njit(cache=True, error_model="numpy", inline="always")
def _mr(p, x, xd, e, z, u):
    """Spencer's MR damper at voltage ``u``: ``(f, e', z')`` (N, m/s, m/s)."""
    alpha = _pv(p, 7) + _pv(p, 8) * u
    c0 = _pv(p, 0) + _pv(p, 1) * u
    c1 = _pv(p, 3) + _pv(p, 4) * u
    yd = (alpha * z + c0 * xd + _pv(p, 2) * e) / (c0 + c1)
    ed = xd - yd
    az = abs(z)
    n = _pv(p, 12)
    zn1 = 1.0 if n == 1.0 else (az if n == 2.0 else az ** (n - 1.0))
    zd = -_pv(p, 9) * abs(ed) * z * zn1 - _pv(p, 10) * ed * zn1 * az + _pv(p, 11) * ed
    return c1 * yd + _pv(p, 5) * (x - _pv(p, 6)), ed, zd


@njit(cache=True, error_model="numpy", inline="always")
def mr_eval(p, seg, x, xd, e, z, u, nz):
    """``(f, e', z', u')`` of kind 9 in segment ``seg`` (``nz = 3``: voltage under control)."""
    if nz < 3:
        u = p[0, 14]
    f, ed, zd = _mr(p, x, xd, e, z, u)
    ud = -p[0, 13] * (u - (p[0, 15] if seg == 1 else 0.0)) if nz > 2 else 0.0
    return f, ed, zd, ud


# force and state_rhs take the state as scalars, read by the caller before its
# branches on the kind (see laws.py on reference counts): a use of the array y
# inside these branches costs an atomic reference count at every evaluation.
@njit(cache=True, error_model="numpy", inline="always")
def force(kind, p, seg, xs, xsd, xu, xud, z, nz):
    """Damper force (N) of a controlled law in segment ``seg``; ``z`` is the first
    internal state (``nz`` = number of internal states)."""
    v = xsd - xud
    if kind == KIND_ACTIVE:
        f = p[0, 0] * xs + p[0, 1] * xsd + p[0, 2] * xu + p[0, 3] * xud
        return min(max(f, -p[0, 4]), p[0, 4])
    if nz > 0 and kind != KIND_ADD:  # the lagged coefficient
        return z * v
    if kind == KIND_CLIPPED and seg == 1:  # the wanted force (segments 0, 2: c_min v, c_max v)
        return p[0, 0] * xsd + p[0, 1] * xud
    return _command(kind, p, seg, xsd, xud) * v


@njit(cache=True, error_model="numpy", inline="always")
def state_rhs(kind, p, seg, xsd, xud, z, nz):
    """Derivative of the law's first internal state ``z`` (0 for none)."""
    if kind == KIND_ADD:
        return (xsd - z) / p[0, 2]
    if kind == KIND_ACTIVE or nz == 0:
        return 0.0
    tau = p[0, 4] if kind == KIND_CLIPPED else p[0, 2]
    return (_command(kind, p, seg, xsd, xud) - z) / tau


# -- kinds 10-13: the range between two measured curves (see the module docstring) -----------------------
CURVES_HEAD = 5  # parameters before the soft curve's table


@njit(cache=True, error_model="numpy", inline="always")
def _surface_kind(kind):
    """The kind whose switching surface a kind has: 11-13 switch as 5-7, others as themselves."""
    return kind - CURVES_OFFSET if kind > KIND_CURVES else kind


@njit(cache=True, error_model="numpy", inline="always")
def cell(p, off, n, s):
    """Index ``i`` in ``[0, n-2]`` of the grid cell ``p[off+i] <= s < p[off+i+1]`` of the law's
    row (clamped to the end cells): bisection for the last cell whose left point is <= s.
    The one cell search of the tables (laws' kind 1) and the curves (kinds 10-13)."""
    lo = 0
    hi = n - 2
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if _pv(p, off + mid) <= s:
            lo = mid
        else:
            hi = mid - 1
    return lo


@njit(cache=True, error_model="numpy", inline="always")
def _curve(p, off, n, v):
    """``F(v)`` of the table of ``n`` points at ``p[off:]`` (velocities, n - 1 cell intercepts, n - 1
    cell slopes), linear in the cell holding ``v`` (an end cell past the ends)."""
    lo = cell(p, off, n, v)
    f = _pv(p, off + n + lo) + _pv(p, off + 2 * n - 1 + lo) * v
    return 0.0 if f * v < 0.0 else f


@njit(cache=True, error_model="numpy", inline="always")
def _curves(p, v):
    """``(F_soft(v), F_hard(v))``, N."""
    ns = int(_pv(p, 3))
    nh = int(_pv(p, 4))
    fs = _curve(p, CURVES_HEAD, ns, v)
    return fs, _curve(p, CURVES_HEAD + 3 * ns - 2, nh, v)


@njit(cache=True, error_model="numpy", inline="always")
def _clip_coef(w, v, cmin, cmax):
    """``clip(w / v, c_min, c_max)`` without dividing where ``w v`` is outside the range."""
    wv = w * v
    vv = v * v
    if wv <= cmin * vv:
        return cmin
    if wv >= cmax * vv:
        return cmax
    return w / v


@njit(cache=True, error_model="numpy", inline="always")
def curves_eval(kind, p, seg, xsd, xud, z, nz):
    """``(f, z')`` of kinds 10-13 in segment ``seg``: the force (N) and the derivative of the first
    internal state ``z`` (the valve position, or kind 13's filter state). The parameters are read
    before the table lookup, the last use of ``p`` (none in a branch: see laws.py)."""
    w = p[0, 0] * xsd + p[0, 1] * xud
    tau = p[0, 2]
    v = xsd - xud
    fs, fh = _curves(p, v)
    on = (v > 0.0) == (seg == 1)  # kinds 11-13, as kinds 5-7: seg 1 is s >= 0
    zd = 0.0
    if kind == KIND_ADD_CURVES:
        f = fh if on else fs
        zd = (xsd - z) / tau
    elif nz > 0:  # the lagged valve position l in [0, 1] (0: soft, 1: hard)
        f = fs + z * (fh - fs)
        cmd = _clip_coef(w - fs, fh - fs, 0.0, 1.0) if kind == KIND_CURVES else (1.0 if on else 0.0)
        zd = (cmd - z) / tau
    elif kind == KIND_CURVES:
        f = min(max(w, min(fs, fh)), max(fs, fh))
    else:
        f = fh if on else fs
    return f, zd

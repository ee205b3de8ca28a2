"""Compiled damper laws, dispatched on an integer ``kind``.

Every law is written in terms of *segments*: a segment is a region of the
law's switching variable (for memoryless laws, the damper velocity
``v = x_s' - x_u'``) in which the force is a smooth function of the state.
The integrator keeps each Runge-Kutta step inside one segment and locates the
crossing of a segment edge on the dense output (see :mod:`.integrator`).
The state is ``y = [x_s, x_s', x_u, x_u', z...]``; the damper displacement is
the suspension deflection ``d = y[0] - y[2]`` and its velocity ``v = y[1] - y[3]``.

Kind 0 (``KIND_SEGMENTS``, all memoryless laws of :mod:`quartercar.dampers`)::

    p = [n, d, b_1..b_{n-1}, (v0_i, C_i0..C_id) for i in 0..n-1]
    f = sum_k C_ik (v - v0_i)^k   for b_i <= v < b_{i+1}   (b_0 = -inf, b_n = inf)

Kind 1 (``KIND_TABLE2D``, :class:`quartercar.dampers.HysteresisTable`), no state::

    p = [nx, nv, x_0..x_{nx-1}, v_0..v_{nv-1}, F_00, F_01, .. (row-major, x major)]
    f = bilinear interpolation of F over (d, v); d held at the table's ends,
        v extrapolated linearly from the end cells

Kind 2 (``KIND_MAXWELL``, :class:`quartercar.dampers.Maxwell`), one state ``z``
(velocity of the damping element, m/s)::

    p = [k_h, d, a_0..a_d]
    f = g(z) = sum_i a_i z^i,   z' = k_h (v - z) / g'(z)

Kind 3 (``KIND_BOUCWEN``, :class:`quartercar.dampers.BoucWen`), one state ``z`` (m)::

    p = [alpha, A, beta, gamma, n, d, a_0..a_d]
    f = g(v) + alpha z,   z' = A v - beta |v| |z|^(n-1) z - gamma v |z|^n

The hysteresis laws are smooth (a single segment); the controlled laws (kinds
4-8, :mod:`.controlled`) read the absolute velocities ``y[1]``, ``y[3]``, and the
on-off ones have two segments of their own switching variable. To add a law:
give it a new kind, its force and state derivatives (``_other_eval``) and its
segments.

Kernel layout: kind 0 parameters reach the kernels as a 1-D array, every other
kind as a 2-D array of one row (:func:`as_kernel_params`). Numba compiles the
integrator once per layout, so the memoryless hot path carries none of the
hysteresis code (no runtime branch on ``kind`` there), and the memoryless
integrator does not even compile it (see ``_stateful_eval``).
"""

from __future__ import annotations

import warnings

import numpy as np
from numba import njit
from numba.core import types
from numba.core.errors import NumbaIRAssumptionWarning
from numba.extending import intrinsic, overload

from . import controlled as _ctl
from .arith import borrowed, fma, inline_call

# Inlining the stateful laws' overloads (typed inlining of code with branches and
# loops) trips a pedantic scope check of Numba's SSA pass on the inlined helper
# variables; the compiled code is checked against solve_ivp by the tests. Silence
# that check for these variables only.
warnings.filterwarnings("ignore", message=r"variable '_(stateful|ctl)_", category=NumbaIRAssumptionWarning)

KIND_SEGMENTS = 0
KIND_TABLE2D = 1
KIND_MAXWELL = 2
KIND_BOUCWEN = 3
# kinds 4-13: controlled laws, the MR damper and the curve ranges, see .controlled
#: internal states a law may have (the derivatives law_eval returns)
MAX_STATES = 3


def as_kernel_params(kind: int, p: np.ndarray) -> np.ndarray:
    """Parameters in kernel layout: 1-D for memoryless laws, (1, P) for the others."""
    p = np.ascontiguousarray(p, dtype=float)
    return p if kind == KIND_SEGMENTS else p.reshape(1, -1)


def has_state(p):  # pragma: no cover - replaced by the overload inside compiled code
    """Compile-time: True for the 2-D layout (laws other than kind 0)."""
    return np.ndim(p) == 2


def law_params(p):  # pragma: no cover - replaced by the overload inside compiled code
    """The 1-D parameter row of either layout."""
    return p if np.ndim(p) == 1 else p[0]


@overload(has_state)  # a call that LLVM inlines and folds: typed once, not at each use
def _has_state_ov(p):
    if isinstance(p, types.Array) and p.ndim == 2:
        return lambda p: True
    return lambda p: False


@overload(law_params, inline="always")
def _law_params_ov(p):
    if isinstance(p, types.Array) and p.ndim == 2:
        return lambda p: p[0]
    return lambda p: p


# The controlled laws' segment functions, reached only in the 2-D layout: like
# _stateful_eval (below), the 2-D layout inlines them and the 1-D layout gets a stub
# call in a branch that is constant-false there (which LLVM drops), so the memoryless
# integrator does not type and lower their code at every call site (compile time).
def _inline_if_2d_at(i):
    """Typed-inline cost model: inline only where argument ``i`` is a 2-D array."""

    def model(expr, caller, callee):
        t = caller.typemap[expr.args[i].name]
        return isinstance(t, types.Array) and t.ndim == 2

    return model


def _is_2d(p):
    return isinstance(p, types.Array) and p.ndim == 2


def _ctl_nseg(kind, p):  # pragma: no cover - replaced by the overload inside compiled code
    """:func:`.controlled.nseg` (2-D layout only)."""


def _ctl_edges(kind, p, seg):  # pragma: no cover - replaced by the overload inside compiled code
    """:func:`.controlled.edges` (2-D layout only)."""


def _ctl_segment_of(kind, p, s):  # pragma: no cover - replaced by the overload inside compiled code
    """:func:`.controlled.segment_of` (2-D layout only)."""


def _ctl_switch_var(kind, p, y):  # pragma: no cover - replaced by the overload inside compiled code
    """:func:`.controlled.switch_var` (2-D layout only)."""


def _ctl_edge_values(p, seg, y):  # pragma: no cover - replaced by the overload inside compiled code
    """:func:`.controlled.edge_values` (2-D layout only)."""


def _ctl_next_segment(p, seg, down, y):  # pragma: no cover - replaced by the overload inside compiled code
    """:func:`.controlled.next_segment` (2-D layout only)."""


def _ctl_crosses_one_line(p, y0, y1):  # pragma: no cover - replaced by the overload inside compiled code
    """:func:`.controlled.crosses_one_line` (2-D layout only)."""


@overload(_ctl_nseg, inline=_inline_if_2d_at(1))
def _ctl_nseg_ov(kind, p):
    if _is_2d(p):
        return lambda kind, p: _ctl.nseg(kind, p)
    return lambda kind, p: 1


@overload(_ctl_edges, inline=_inline_if_2d_at(1))
def _ctl_edges_ov(kind, p, seg):
    if _is_2d(p):
        return lambda kind, p, seg: _ctl.edges(kind, p, seg)
    return lambda kind, p, seg: (-np.inf, np.inf)


@overload(_ctl_segment_of, inline=_inline_if_2d_at(1))
def _ctl_segment_of_ov(kind, p, s):
    if _is_2d(p):
        return lambda kind, p, s: _ctl.segment_of(kind, p, s)
    return lambda kind, p, s: 0


@overload(_ctl_switch_var, inline=_inline_if_2d_at(1))
def _ctl_switch_var_ov(kind, p, y):
    if _is_2d(p):
        return lambda kind, p, y: _ctl.switch_var(kind, p, y)
    return lambda kind, p, y: 0.0


@overload(_ctl_edge_values, inline=_inline_if_2d_at(0))
def _ctl_edge_values_ov(p, seg, y):
    if _is_2d(p):
        return lambda p, seg, y: _ctl.edge_values(p, seg, y)
    return lambda p, seg, y: (0.0, 0.0)


@overload(_ctl_next_segment, inline=_inline_if_2d_at(0))
def _ctl_next_segment_ov(p, seg, down, y):
    if _is_2d(p):
        return lambda p, seg, down, y: _ctl.next_segment(p, seg, down, y)
    return lambda p, seg, down, y: seg


@overload(_ctl_crosses_one_line, inline=_inline_if_2d_at(0))
def _ctl_crosses_one_line_ov(p, y0, y1):
    if _is_2d(p):
        return lambda p, y0, y1: _ctl.crosses_one_line(p, y0, y1)
    return lambda p, y0, y1: True


@njit(cache=True, error_model="numpy", inline="always")
def law_nseg(kind, p):
    """Number of segments of the law."""
    if has_state(p) and kind != KIND_SEGMENTS:
        return _ctl_nseg(kind, p)
    return int(law_params(p)[0])


@njit(cache=True, error_model="numpy", inline="always")
def law_switch_var(kind, p, y):
    """The variable whose value selects the segment (damper velocity, m/s; the
    on-off controlled laws: see :func:`.controlled.switch_var`)."""
    if has_state(p) and kind >= _ctl.FIRST_KIND:
        return _ctl_switch_var(kind, p, y)
    return y[1] - y[3]


@njit(cache=True, error_model="numpy", inline="always")
def law_can_slide(kind):
    """True if a force jump at a segment edge may be resolved as a Filippov
    sliding mode on ``s = const`` (memoryless laws of the damper velocity, the
    on-off controlled laws on their switching surface)."""
    return kind == KIND_SEGMENTS or _ctl.is_switching(kind)


@njit(cache=True, error_model="numpy", inline="always")
def law_switch_rate(kind, dy):
    """``ds/dt`` of the switching variable from the state derivative ``dy``."""
    if kind == KIND_SEGMENTS:
        return dy[1] - dy[3]
    return _ctl.switch_rate(kind, dy)


@njit(cache=True, error_model="numpy", inline="always")
def law_slide_force(kind, ksd, tyre, ms, mu, grav):
    """Filippov force of a sliding mode (``ds/dt = 0``) at spring force ``ksd = k_s d``
    and tyre force ``tyre`` (N). Kind 0: ``v' = 0``, whatever the gravity."""
    if kind == KIND_SEGMENTS:
        return -(ksd / ms + (ksd + tyre) / mu) / (1.0 / ms + 1.0 / mu)
    return _ctl.slide_force(kind, ksd, tyre, ms, mu, grav)


@njit(cache=True, error_model="numpy", inline="always")
def law_slide_step_ok(kind, y0, y1):
    """False if a sliding step from ``y0`` to ``y1`` must be shortened (see
    :func:`.controlled.slide_step_ok`); always True for kind 0."""
    if kind == KIND_SEGMENTS:
        return True
    return _ctl.slide_step_ok(kind, y0, y1)


@intrinsic
def law_step_ok(typingctx, kind, p, seg, y0, y1):
    """:func:`_law_step_ok`, inlined by LLVM (:func:`.arith.inline_call`): inlined by Numba, its
    array arguments' references were taken and released (atomic operations) at every step; the
    views inline_call passes have none."""
    return inline_call(_law_step_ok, (kind, p, seg, y0, y1))


@njit(cache=False, error_model="numpy")  # not cached: see .arith.inline_call
def _law_step_ok(kind, p, seg, y0, y1):
    """False if a step from ``y0`` to ``y1`` in segment ``seg`` must be shortened: a sliding
    mode (:func:`law_slide_step_ok`), or kind 4 crossing two edges (see
    :func:`.controlled.crosses_one_line`)."""
    if seg < 0:
        return law_slide_step_ok(kind, y0, y1)
    if has_state(p) and kind == _ctl.KIND_CLIPPED:
        return _ctl_crosses_one_line(p, y0, y1)
    return True


@njit(cache=True, error_model="numpy", inline="always")
def law_edges(kind, p, seg):
    """Lower and upper edge of segment ``seg`` in the switching variable."""
    if has_state(p) and kind != KIND_SEGMENTS:
        return _ctl_edges(kind, p, seg)
    q = law_params(p)
    n = int(q[0])
    lo = -np.inf if seg == 0 else q[2 + seg - 1]
    hi = np.inf if seg == n - 1 else q[2 + seg]
    return lo, hi


@njit(cache=True, error_model="numpy", inline="always")
def law_edge_values(kind, p, seg, y):
    """``(g_lo, g_hi)``: the state ``y`` has left segment ``seg`` down if ``g_lo < 0``, up if
    ``g_hi > 0``; the switching variable's distances to the edges, ``s = hi`` counting as
    past (the upper edge belongs to the next segment), or kind 4's own (smooth) functions."""
    if has_state(p) and kind == _ctl.KIND_CLIPPED:
        return _ctl_edge_values(p, seg, y)
    lo, hi = law_edges(kind, p, seg)
    s = law_switch_var(kind, p, y)
    return s - lo, (s - hi) if s < hi else max(s - hi, 1e-300)


@njit(cache=True, error_model="numpy", inline="always")
def law_next_segment(kind, p, seg, down, y):
    """Segment entered on leaving ``seg`` (``down``: by its lower edge), ``y`` the state just
    past the edge: the neighbour, except where kind 4 crosses ``v = 0`` (see
    :func:`.controlled.next_segment`)."""
    if has_state(p) and kind == _ctl.KIND_CLIPPED:
        return _ctl_next_segment(p, seg, down, y)
    return seg - 1 if down else seg + 1


@njit(cache=True, error_model="numpy", inline="always")
def law_segment_of(kind, p, s):
    """Segment holding switching value ``s`` (edges belong to the upper segment: the
    number of kind-0 edges ``b_1..b_{n-1}`` at or below ``s``)."""
    if has_state(p) and kind != KIND_SEGMENTS:
        return _ctl_segment_of(kind, p, s)
    q = law_params(p)
    return np.searchsorted(q[2:int(q[0]) + 1], s, side="right")


@njit(cache=True, error_model="numpy", inline="always")
def _poly(p, base, d, x):
    """``sum_k p[base + k] x^k`` of the law's parameter row in either layout: Estrin's scheme
    in fused multiply-adds, ``(p_{k-1} + p_k x)`` pairs by Horner in ``x^2``, whose chain of
    dependent operations is half of Horner's (the stages of a step wait on the force). The
    laws other than kind 0 index their (1, P) parameter row in place: a row view ``p[0]``
    costs an atomic reference count per call."""
    y = x * x
    k = d - 1
    f = _ctl._pv(p, np.uint64(base + d))  # unsigned indices: no code for negative ones
    if d % 2 == 1:
        f = fma(f, x, _ctl._pv(p, np.uint64(base + k)))
        k -= 1
    while k >= 1:
        f = fma(f, y, fma(_ctl._pv(p, np.uint64(base + k)), x, _ctl._pv(p, np.uint64(base + k - 1))))
        k -= 2
    return f


@njit(cache=True, error_model="numpy")
def segment_force_rows(q, seg, v, f, n):
    """``f[:n]``: kind 0's force in segment ``seg`` at the damper velocities ``v[:n]``, each
    element by the operations of :func:`_poly` (the same bits), a coefficient pair at a time
    over all elements (loops that vectorise)."""
    base, d = _segment_row(q, seg)
    v0 = q[np.uint64(base)]
    c = base + 1
    top = q[np.uint64(c + d)]
    k = d - 1
    if d % 2 == 1:
        ck = q[np.uint64(c + k)]
        for j in range(n):
            f[j] = fma(top, v[j] - v0, ck)
        k -= 1
    else:
        for j in range(n):
            f[j] = top
    while k >= 1:
        ck = q[np.uint64(c + k)]
        ck1 = q[np.uint64(c + k - 1)]
        for j in range(n):
            x = v[j] - v0
            f[j] = fma(f[j], x * x, fma(ck, x, ck1))
        k -= 2


@njit(cache=True, error_model="numpy", inline="always")
def _poly_deriv(p, base, d, x):
    """Derivative of :func:`_poly` with respect to ``x``."""
    g = d * p[0, base + d]
    for k in range(d - 1, 0, -1):
        g = g * x + k * p[0, base + k]
    return g


@njit(cache=True, error_model="numpy", inline="always")
def _table2d(p, d, v):
    """Bilinear ``F(d, v)`` of a kind-1 table (``d`` clamped, ``v`` extrapolated)."""
    nx = int(p[0, 0])
    nv = int(p[0, 1])
    ox = 2
    ov = 2 + nx
    of = 2 + nx + nv
    if d < p[0, ox]:
        d = p[0, ox]
    elif d > p[0, ox + nx - 1]:
        d = p[0, ox + nx - 1]
    i = _ctl.cell(p, ox, nx, d)
    j = _ctl.cell(p, ov, nv, v)
    tx = (d - p[0, ox + i]) / (p[0, ox + i + 1] - p[0, ox + i])
    tv = (v - p[0, ov + j]) / (p[0, ov + j + 1] - p[0, ov + j])
    f00 = p[0, of + i * nv + j]
    f01 = p[0, of + i * nv + j + 1]
    f10 = p[0, of + (i + 1) * nv + j]
    f11 = p[0, of + (i + 1) * nv + j + 1]
    return (1.0 - tx) * ((1.0 - tv) * f00 + tv * f01) + tx * ((1.0 - tv) * f10 + tv * f11)


# Reference counts: Numba takes a reference to each array argument of an inlined
# function and releases it after the argument's last use; a last use split over
# branches (here: per law kind) is not pruned, and every call pays atomic
# increments. So the function below reads ``y`` before the kind branches and
# ``p`` once after them (``+ 0.0 * p[0, 0]``), which leaves one take and one release
# that the pruning removes; the rhs calls law_eval outside any branch for the same reason.
@njit(cache=False, error_model="numpy")  # not cached: see .arith.inline_call
def _other_eval(kind, p, seg, y):
    """Force and derivatives of the internal states ``y[4:7]`` (0 past the law's own) of the
    laws other than kind 0, in one pass (compiled only into the 2-D layout's integrator)."""
    xs = y[0]
    xsd = y[1]
    xu = y[2]
    xud = y[3]
    nz = y.size - 4
    z = y[4] if nz > 0 else 0.0
    z1 = y[5] if nz > 1 else 0.0
    z2 = y[6] if nz > 2 else 0.0
    d = xs - xu
    v = xsd - xud
    zd = 0.0
    zd1 = 0.0
    zd2 = 0.0
    if kind == KIND_MAXWELL:
        f = _poly(p, 2, int(p[0, 1]), z)
        # series spring k_h and dashpot g carry the same force: F' = k_h (v - z) = g'(z) z'
        zd = p[0, 0] * (v - z) / _poly_deriv(p, 2, int(p[0, 1]), z)
    elif kind == KIND_BOUCWEN:
        f = _poly(p, 6, int(p[0, 5]), v) + p[0, 0] * z
        az = abs(z)
        zn1 = 1.0 if p[0, 4] == 1.0 else az ** (p[0, 4] - 1.0)
        zd = p[0, 1] * v - p[0, 2] * abs(v) * zn1 * z - p[0, 3] * v * zn1 * az
    elif kind == KIND_TABLE2D:
        f = _table2d(p, d, v)
    elif kind == _ctl.KIND_MR:
        f, zd, zd1, zd2 = _ctl.mr_eval(p, seg, d, v, z, z1, z2, nz)
    elif kind >= _ctl.KIND_CURVES:
        f, zd = _ctl.curves_eval(kind, p, seg, xsd, xud, z, nz)
    elif kind >= _ctl.FIRST_KIND:
        f = _ctl.force(kind, p, seg, xs, xsd, xu, xud, z, nz)
        zd = _ctl.state_rhs(kind, p, seg, xsd, xud, z, nz)
    else:
        f = np.nan
    pz = 0.0 * p[0, 0]
    return f + pz, (zd + pz, zd1, zd2)


# The code of the laws other than kind 0 is chosen by the parameter layout when the
# integrator is typed: the 1-D layout gets a stub that is not inlined (a call in a
# branch that is constant-false there, which LLVM drops), so the memoryless
# integrator never compiles the hysteresis code (half the compile time). The 2-D
# layout inlines the real code; the 1-D stub stays a call, as inlining it slows the
# memoryless loop.
def _inline_if_2d(expr, caller, callee):
    """Typed-inline cost model: inline only where the parameters are in the 2-D layout."""
    t = caller.typemap[expr.args[1].name]
    return isinstance(t, types.Array) and t.ndim == 2


def _stateful_eval(kind, p, seg, y):  # pragma: no cover - replaced by the overload inside compiled code
    """Force and state derivatives of a law other than kind 0 (2-D parameter layout)."""
    return np.nan, (0.0, 0.0, 0.0)


@intrinsic
def _other_eval_inlined(typingctx, kind, p, seg, y):
    """:func:`_other_eval`, inlined by LLVM at each site (:func:`.arith.inline_call`): inlined by
    Numba (``inline='always'``) the stateful laws were typed and lowered at every site (the
    install's compile time); as a plain call they ran slower (the call, and the law's parameters
    loaded again at every evaluation)."""
    return inline_call(_other_eval, (kind, p, seg, y))


@overload(_stateful_eval, inline=_inline_if_2d)
def _stateful_eval_ov(kind, p, seg, y):
    if isinstance(p, types.Array) and p.ndim == 2:
        return lambda kind, p, seg, y: _other_eval_inlined(kind, p, seg, y)
    return lambda kind, p, seg, y: (np.nan, (0.0, 0.0, 0.0))


@njit(cache=True, error_model="numpy", inline="always")
def _segment_force(q, seg, y):
    """Kind 0: the band polynomial ``sum_k C_k (v - v0)^k`` of segment ``seg``."""
    return segment_force_v(q, seg, y[1] - y[3])


@njit(cache=True, error_model="numpy", inline="always")
def segment_force_v(q, seg, v):
    """:func:`_segment_force` at the damper velocity ``v`` (m/s)."""
    base, d = _segment_row(q, seg)
    return _poly(q, base + 1, d, v - q[np.uint64(base)])


@njit(cache=True, error_model="numpy", inline="always")
def _segment_row(q, seg):
    """``(base, d)``: kind 0's segment ``seg`` is ``q[base]`` (its origin ``v0``) and the
    ``d + 1`` coefficients after it."""
    d = int(q[1])
    return 2 + (int(q[0]) - 1) + seg * (d + 2), d


@njit(cache=True, error_model="numpy", inline="always")
def law_affine(kind, p, seg):
    """``(True, c0, c1)`` if the force in segment ``seg`` is ``c0 + c1 v`` (a
    memoryless law of degree <= 1 there: linear, piecewise), else ``(False, ., .)``."""
    if has_state(p):  # a compile-time constant
        return False, 0.0, 0.0
    q = law_params(p)
    base, d = _segment_row(q, max(seg, 0))
    c1 = q[base + 2] if d >= 1 else 0.0
    return d <= 1 and seg >= 0, q[base + 1] - c1 * q[base], c1


@njit(cache=True, error_model="numpy", inline="always")
def law_eval(kind, p, seg, y):
    """``(force, (z_0', z_1', z_2'))``: the damper force (N) in segment ``seg`` at state
    ``y`` and the derivatives of the law's internal states ``y[4:]`` (at most
    :data:`MAX_STATES`; 0 past the law's own and for memoryless laws). One call site
    per right-hand side keeps the stateful code inlined once there (compile time)."""
    if has_state(p):  # a compile-time constant: one branch per layout
        # views without reference counts: no atomic operations around the call (_other_eval_inlined)
        return _stateful_eval(kind, borrowed(p), seg, borrowed(y))
    return _segment_force(law_params(p), seg, y), (0.0, 0.0, 0.0)


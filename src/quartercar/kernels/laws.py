"""Compiled damper laws, dispatched on an integer ``kind``.

Every law is written in terms of *segments*: a segment is a region of the
law's switching variable (for memoryless laws, the damper velocity
``v = x_s' - x_u'``) in which the force is a smooth function of the state.
The integrator keeps each Runge-Kutta step inside one segment and locates the
crossing of a segment edge on the dense output (see :mod:`.integrator`).

Kind 0 (``KIND_SEGMENTS``, all memoryless laws of :mod:`quartercar.dampers`)::

    p = [n, d, b_1..b_{n-1}, (v0_i, C_i0..C_id) for i in 0..n-1]
    f = sum_k C_ik (v - v0_i)^k   for b_i <= v < b_{i+1}   (b_0 = -inf, b_n = inf)

To add a law with internal state: give it a new kind, a force, a state
derivative (``law_state_rhs``), and segments (a single segment if smooth).
"""

from __future__ import annotations

import numpy as np
from numba import njit

KIND_SEGMENTS = 0


@njit(cache=True, error_model="numpy", inline="always")
def law_nseg(kind, p):
    """Number of segments of the law."""
    return int(p[0])


@njit(cache=True, error_model="numpy", inline="always")
def law_switch_var(kind, p, y):
    """The variable whose value selects the segment (damper velocity, m/s)."""
    return y[1] - y[3]


@njit(cache=True, error_model="numpy", inline="always")
def law_can_slide(kind):
    """True if a force jump at a segment edge may be resolved as a Filippov
    sliding mode on ``v = const`` (memoryless laws of the damper velocity)."""
    return kind == KIND_SEGMENTS


@njit(cache=True, error_model="numpy", inline="always")
def law_edges(kind, p, seg):
    """Lower and upper edge of segment ``seg`` in the switching variable."""
    n = int(p[0])
    lo = -np.inf if seg == 0 else p[2 + seg - 1]
    hi = np.inf if seg == n - 1 else p[2 + seg]
    return lo, hi


@njit(cache=True, error_model="numpy", inline="always")
def law_segment_of(kind, p, s):
    """Segment holding switching value ``s`` (edges belong to the upper segment)."""
    n = int(p[0])
    lo = 0
    hi = n - 1
    while lo < hi:  # first segment whose upper edge is > s
        mid = (lo + hi) // 2
        if p[2 + mid] > s:
            hi = mid
        else:
            lo = mid + 1
    return lo


@njit(cache=True, error_model="numpy", inline="always")
def law_force(kind, p, seg, y):
    """Damper force (N, positive in rebound) in segment ``seg`` at state ``y``."""
    n = int(p[0])
    d = int(p[1])
    base = 2 + (n - 1) + seg * (d + 2)
    x = (y[1] - y[3]) - p[base]
    f = 0.0
    for k in range(d, -1, -1):
        f = f * x + p[base + 1 + k]
    return f


@njit(cache=True, error_model="numpy", inline="always")
def law_state_rhs(kind, p, seg, y, f, dy):
    """Write the derivatives of the law's internal states into ``dy[4:]``."""
    return

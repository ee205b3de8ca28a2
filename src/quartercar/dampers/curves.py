"""Measured force-velocity curves bounding a continuously variable damper (CVD).

A CVD is characterised on a damper rig by two curves: the force with the valve
fully open (``soft``) and fully closed (``hard``); any force between them can
be commanded. :class:`Curve` holds one such curve as a table, linear between
the points and continued linearly from the end cells past the ends (as
:class:`~quartercar.dampers.Lookup` with ``method="linear"`` and
:meth:`quartercar.vehicle.Stop.table`), and :func:`curve_range` checks a pair:
each curve dissipative, ``F(v) v >= 0`` (so through the origin) and
non-decreasing in ``v``, and ``hard`` at least as far from zero as ``soft``
at every velocity, so that every force between them is a damper's force.
Hand-written checks on a few points: no library states these rules.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError, finite_array, strictly_increasing
from ..inputs import NUMS, Table
from .base import MemorylessDamper

#: a curve in input files: ``{velocity = [...], force = [...]}`` (m/s, N)
CURVE_SCHEMA = Table({"velocity": NUMS, "force": NUMS}, ("velocity", "force"), what="a curve table")
# rounding allowed, relative to the curve's largest force, where a rule is an equality
_REL = 1e-9


def _from_law(name: str, law: MemorylessDamper) -> tuple[np.ndarray, np.ndarray]:
    """Points of a memoryless law that is linear on each velocity band and continuous."""
    bp, v0, c = law.segments()
    if c.shape[1] > 2 and np.any(c[:, 2:] != 0.0):
        raise InputError(f"The parameter '{name}' must be a piecewise-linear curve (a {law.name} law of degree "
                         f"{c.shape[1] - 1} is not; give its points as (velocity, force)).")
    slope = c[:, 1] if c.shape[1] > 1 else np.zeros(c.shape[0])

    def band(i, v):
        return c[i, 0] + slope[i] * (v - v0[i])

    left = np.array([band(i, b) for i, b in enumerate(bp)])
    right = np.array([band(i + 1, b) for i, b in enumerate(bp)])
    scale = max(np.max(np.abs(np.concatenate([left, right, [0.0]]))), 1.0)
    jump = np.abs(left - right) > _REL * scale
    if np.any(jump):
        b = bp[int(np.argmax(jump))]
        raise InputError(f"The parameter '{name}' must be a continuous curve (the {law.name} law jumps at "
                         f"v = {b:g} m/s; use its continuous form or give points).")
    v = list(bp) if bp.size else [-1.0, 0.0, 1.0]
    f = list(right) if bp.size else [band(0, x) for x in v]
    # one more point on each end band where the table's end cell would not continue it
    n_last = c.shape[0] - 1
    if len(v) < 2 or slope[0] != (f[1] - f[0]) / (v[1] - v[0]):
        v.insert(0, v[0] - 1.0)
        f.insert(0, band(0, v[0]))
    if slope[n_last] != (f[-1] - f[-2]) / (v[-1] - v[-2]):
        v.append(v[-1] + 1.0)
        f.append(band(n_last, v[-1]))
    return np.array(v), np.array(f)


class Curve:
    """One measured force-velocity curve of a damper.

    Parameters
    ----------
    name : str
        The parameter's name in messages (``soft``, ``hard``).
    curve : (velocity, force) pair, dict, Curve or memoryless damper law
        ``velocity`` in m/s, strictly increasing, at least 2 points; ``force``
        in N (positive in rebound), one per velocity. A dict holds the keys
        ``velocity`` and ``force``. A law linear on each band and continuous
        (:class:`~quartercar.dampers.Linear`, ``Piecewise(form="continuous")``,
        ``Lookup(method="linear")``) is taken as its points.

    The curve must be dissipative, ``F(v) v >= 0`` for every ``v``: with the
    linear continuation this is ``F(0) = 0`` (a point ``(0, 0)`` is added if
    the table has none) and ``F`` non-decreasing.
    """

    def __init__(self, name: str, curve) -> None:
        if isinstance(curve, Curve):
            v, f = curve.velocity, curve.force
        elif isinstance(curve, MemorylessDamper):
            v, f = _from_law(name, curve)
        elif isinstance(curve, dict):
            if set(curve) != {"velocity", "force"}:
                raise InputError(f"The parameter '{name}' must be a table of 'velocity' and 'force' "
                                 f"(got the keys {', '.join(map(str, curve))}).")
            v, f = curve["velocity"], curve["force"]
        elif isinstance(curve, (tuple, list)) and len(curve) == 2:
            v, f = curve
        else:
            raise InputError(f"The parameter '{name}' must be a (velocity, force) pair of arrays, a table of "
                             f"'velocity' and 'force', or a piecewise-linear damper law (got {type(curve).__name__}).")
        v = strictly_increasing(f"{name}.velocity", v, 2)
        f = finite_array(f"{name}.force", f, 1, 2)
        if f.size != v.size:
            raise InputError(f"The parameter '{name}' must have as many forces as velocities ({f.size} vs {v.size}).")
        wrong = f * v < 0.0
        if np.any(wrong):
            i = int(np.argmax(wrong))
            raise InputError(f"The parameter '{name}' must be dissipative, F(v) v >= 0 (F = {f[i]:g} N at "
                             f"v = {v[i]:g} m/s).")
        i = min(max(int(np.searchsorted(v, 0.0, side="right")) - 1, 0), v.size - 2)
        f0 = float(f[i] - v[i] * (f[i + 1] - f[i]) / (v[i + 1] - v[i]))  # the cell holding 0, or an end cell
        if abs(f0) > _REL * max(np.max(np.abs(f)), 1.0):
            raise InputError(f"The parameter '{name}' must pass through the origin, F(0) = 0, as F(v) v >= 0 "
                             f"needs (the curve gives F(0) = {f0:g} N).")
        if 0.0 in v:
            f = np.where(v == 0.0, 0.0, f)
        else:
            i = int(np.searchsorted(v, 0.0))
            v, f = np.insert(v, i, 0.0), np.insert(f, i, 0.0)
        down = np.diff(f) < 0.0
        if np.any(down):
            i = int(np.argmax(down))
            raise InputError(f"The parameter '{name}' must be non-decreasing in velocity (F = {f[i + 1]:g} N at "
                             f"v = {v[i + 1]:g} m/s follows {f[i]:g} N at {v[i]:g} m/s).")
        self.name = name
        self.velocity = v
        self.force = f
        self.slope = np.diff(f) / np.diff(v)
        # per cell F = e + g v; e is exactly 0 on the two cells at the origin (a straight curve is g v exactly)
        self.intercept = np.where((v[:-1] == 0.0) | (v[1:] == 0.0), 0.0, f[:-1] - self.slope * v[:-1])

    def __call__(self, v) -> np.ndarray:
        """Force (N) at damper velocity ``v`` (m/s): linear between the points and past the ends; vectorised."""
        v = np.asarray(v, dtype=float)
        i = np.clip(np.searchsorted(self.velocity, v, side="right") - 1, 0, self.velocity.size - 2)
        f = self.intercept[i] + self.slope[i] * v
        return np.where(f * v < 0.0, 0.0, f)  # as the kernel: no rounding of the wrong sign

    def packed(self) -> np.ndarray:
        """The kernel's table: velocities, cell intercepts, cell slopes (:mod:`quartercar.kernels.controlled`)."""
        return np.concatenate([self.velocity, self.intercept, self.slope])

    def to_dict(self) -> dict:
        return {"velocity": [float(x) for x in self.velocity], "force": [float(x) for x in self.force]}

    def __repr__(self) -> str:
        return f"Curve({self.velocity.size} points, {self.velocity[0]:g} to {self.velocity[-1]:g} m/s)"


def curve_range(soft, hard) -> tuple[Curve, Curve]:
    """Check a soft and a hard curve (see :class:`Curve`): the hard one at least as far from zero as the soft
    one at every velocity (at the points of both and in both continuations)."""
    if hard is None:
        raise InputError("The parameter 'hard' is required with 'soft' (the two curves bound the damper's range).")
    if soft is None:
        raise InputError("The parameter 'soft' is required with 'hard' (the two curves bound the damper's range).")
    s, h = Curve("soft", soft), Curve("hard", hard)
    v = np.union1d(s.velocity, h.velocity)
    gap = np.sign(v) * (h(v) - s(v))
    scale = max(np.max(np.abs(s.force)), np.max(np.abs(h.force)), 1.0)
    short = gap < -_REL * scale
    if np.any(short):
        i = int(np.argmax(short))
        raise InputError(f"The parameter 'hard' must be at least as far from zero as 'soft' at every velocity "
                         f"(at v = {v[i]:g} m/s: {float(h(v[i])):g} N against {float(s(v[i])):g} N).")
    for end, i in (("highest", -1), ("lowest", 0)):
        if h.slope[i] < s.slope[i]:
            raise InputError(f"The parameter 'hard' must be at least as far from zero as 'soft' at every velocity "
                             f"(past the {end} point its slope {h.slope[i]:g} N s/m is below the soft curve's "
                             f"{s.slope[i]:g} N s/m).")
    return s, h

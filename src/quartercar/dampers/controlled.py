"""Controlled dampers: semi-active (skyhook, groundhook, hybrid, ADD) and active laws.

Unlike the passive laws these read the absolute body and wheel velocities
``x_s'``, ``x_u'`` (m/s) besides the damper velocity ``v = x_s' - x_u'``. A
semi-active damper only dissipates: its force is ``c v`` with
``c_min <= c <= c_max`` (N s/m), or, for a continuously variable damper
characterised by two measured force-velocity curves, any force between
``soft`` and ``hard`` (:mod:`.curves`); so the damper power ``f v`` is never
negative. All run in the compiled kernel (:mod:`quartercar.kernels.controlled`).

Sources: Karnopp, Crosby, Harwood, "Vibration control using semi-active force
generators", J. Eng. Ind. 96 (1974) (skyhook); Valasek et al., "Extended
ground-hook", Vehicle System Dynamics 28 (1997) (groundhook); Ahmadian, Pare,
"A quarter-car experimental analysis of alternative semiactive control
methods", J. Intell. Mater. Syst. Struct. 11 (2000) (hybrid); Savaresi,
Silani, Bittanti, "Acceleration-driven-damper (ADD): an optimal control
algorithm for comfort-oriented semiactive suspensions", J. Dyn. Sys. Meas.
Control 127 (2005) (ADD).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError, finite_array, non_negative, positive, real
from ..inputs import NUMS, Choice, Num, Table
from ..kernels.controlled import (
    KIND_ACTIVE,
    KIND_ADD,
    KIND_ADD_CURVES,
    KIND_CLIPPED,
    KIND_CURVES,
    KIND_GND_CURVES,
    KIND_GND_ONOFF,
    KIND_SKY_CURVES,
    KIND_SKY_ONOFF,
)
from .base import Damper
from .curves import CURVE_SCHEMA, curve_range

MODES = ("continuous", "on-off")


def _range(c_min, c_max) -> tuple[float, float]:
    for key, value in (("c_min", c_min), ("c_max", c_max)):
        if value is None:
            raise InputError(f"The parameter '{key}' is required (the damper range: 'c_min' and 'c_max', "
                             "or 'soft' and 'hard' curves).")
    lo = non_negative("c_min", c_min)
    hi = non_negative("c_max", c_max)
    if not hi >= lo:
        raise InputError(f"The parameter 'c_max' must be at least 'c_min' (got {hi:g} < {lo:g}).")
    return lo, hi


class _Range:
    """The damper range of a semi-active law: ``c_min <= c <= c_max`` or the curves ``soft``, ``hard``."""

    def _set_range(self, c_min, c_max, soft, hard) -> None:
        if soft is None and hard is None:
            self.c_min, self.c_max = _range(c_min, c_max)
            self.curves = None
            return
        for key, value in (("c_min", c_min), ("c_max", c_max)):
            if value is not None:
                raise InputError(f"The parameter '{key}' does not apply with 'soft' and 'hard' curves (the curves "
                                 "are the damper's range).")
        self.c_min = self.c_max = None
        self.curves = curve_range(soft, hard)
        self.tunable = tuple(k for k in type(self).tunable if k not in ("c_min", "c_max"))

    @property
    def soft(self):
        """The soft curve (:class:`~quartercar.dampers.curves.Curve`), or None for a coefficient range."""
        return None if self.curves is None else self.curves[0]

    @property
    def hard(self):
        """The hard curve, or None for a coefficient range."""
        return None if self.curves is None else self.curves[1]

    def _range_dict(self) -> dict:
        if self.curves is None:
            return {"c_min": self.c_min, "c_max": self.c_max}
        return {"soft": self.soft.to_dict(), "hard": self.hard.to_dict()}

    def _range_repr(self) -> str:
        if self.curves is None:
            return f"c_min={self.c_min:g}, c_max={self.c_max:g}"
        return f"soft={self.soft!r}, hard={self.hard!r}"

    def _curves_spec(self, kind: int, a: float, b: float, t: float) -> tuple[int, np.ndarray]:
        s, h = self.curves
        return kind, np.concatenate([[a, b, t, s.velocity.size, h.velocity.size], s.packed(), h.packed()])


#: the range keys of a semi-active law's table in input files
RANGE_KEYS = {"c_min": Num(), "c_max": Num(), "soft": CURVE_SCHEMA, "hard": CURVE_SCHEMA}


def _mode(mode) -> str:
    if mode not in MODES:
        raise InputError(f"The parameter 'mode' must be one of {', '.join(MODES)} (got {mode!r}).")
    return mode


def _gain(name: str, value, mode: str) -> float:
    """The hook coefficient: required (>= 0) when continuous; the on-off law has none."""
    if mode == "on-off":
        if value not in (None, 0, 0.0):
            raise InputError(f"The parameter '{name}' does not apply to mode 'on-off' (it switches between "
                             "the ends of the damper range); leave it out or 0.")
        return 0.0
    if value is None:
        raise InputError(f"The parameter '{name}' is required in mode 'continuous'.")
    return non_negative(name, value)


class SemiActive(_Range, Damper):
    """Common part of the semi-active laws: the damper range and the valve lag.

    The range is ``c_min <= c <= c_max`` (force ``c v``), or two measured
    force-velocity curves ``soft`` and ``hard`` (:class:`~quartercar.dampers.curves.Curve`:
    a ``(velocity, force)`` pair in m/s and N, a table of ``velocity`` and
    ``force``, or a piecewise-linear law such as ``Lookup(..., method="linear")``),
    as a continuously variable damper is characterised: any force between them,
    ``F_soft(v)`` in place of ``c_min v`` and ``F_hard(v)`` of ``c_max v``.

    ``tau > 0`` adds a first-order lag ``c' = (c_cmd - c) / tau`` between the
    commanded coefficient ``c_cmd`` and the damper's ``c`` (valve or current
    dynamics); ``c`` is then an internal state, ``c_min`` at rest, and the force
    ``c v`` is continuous even where ``c_cmd`` switches. With curves the state
    is the valve position ``l`` in [0, 1] (0 at rest), the force
    ``F_soft + l (F_hard - F_soft)``, commanded where the wanted force lies
    between the curves (``l_cmd = 1`` on, 0 off in mode on-off).
    """

    #: the law reads the absolute body and wheel velocities (no damper rig test)
    needs_car = True

    def __init__(self, c_min: float | None, c_max: float | None, tau: float = 0.0, soft=None, hard=None) -> None:
        self._set_range(c_min, c_max, soft, hard)
        self.tau = non_negative("tau", tau)
        self.n_states = 1 if self.tau > 0.0 else 0

    def initial_states(self) -> np.ndarray:
        return np.full(self.n_states, self.c_min if self.curves is None else 0.0)

    def _tau_dict(self) -> dict:
        return {"tau": self.tau} if self.tau > 0.0 else {}


class _Hook(SemiActive):
    """Skyhook, groundhook, hybrid: a wanted force ``w = a x_s' + b x_u'`` made
    within the damper's range (continuous) or by switching (on-off)."""

    mode = "continuous"

    def _gains(self) -> tuple[float, float]:
        raise NotImplementedError

    def kernel_spec(self) -> tuple[int, np.ndarray]:
        sky = isinstance(self, Skyhook)
        if self.curves is not None:
            if self.mode == "on-off":
                return self._curves_spec(KIND_SKY_CURVES if sky else KIND_GND_CURVES, 0.0, 0.0, self.tau)
            return self._curves_spec(KIND_CURVES, *self._gains(), self.tau)
        if self.mode == "on-off":
            kind = KIND_SKY_ONOFF if sky else KIND_GND_ONOFF
            return kind, np.array([self.c_min, self.c_max, self.tau])
        a, b = self._gains()
        c_ref = self.c_max if self.c_max > 0.0 else 1.0
        return KIND_CLIPPED, np.array([a, b, self.c_min, self.c_max, self.tau,
                                       math.atan(self.c_min / c_ref), math.atan(self.c_max / c_ref), c_ref])

    def force(self, body_vel, wheel_vel) -> np.ndarray:
        """Force without the valve lag, N, at body and wheel velocities (m/s); vectorised."""
        xs, xu = np.broadcast_arrays(np.asarray(body_vel, dtype=float), np.asarray(wheel_vel, dtype=float))
        v = xs - xu
        a, b = self._gains()
        w = a * xs + b * xu
        if self.curves is not None:
            fs, fh = self.soft(v), self.hard(v)
            if self.mode == "on-off":
                return np.where(w * v > 0.0, fh, fs)
            return np.clip(w, np.minimum(fs, fh), np.maximum(fs, fh))
        if self.mode == "on-off":
            return np.where(w * v > 0.0, self.c_max, self.c_min) * v
        return np.clip(w, np.minimum(self.c_min * v, self.c_max * v), np.maximum(self.c_min * v, self.c_max * v))


class _SingleHook(_Hook):
    """Skyhook or groundhook: one gain, named by ``gain`` (its key in files and its argument)."""

    gain = ""

    @classmethod
    def schema(cls):
        """The checker of this law's table in input files (:mod:`quartercar.inputs`), ``type`` apart."""
        return Table({cls.gain: Num(), **RANGE_KEYS, "mode": Choice(*MODES), "tau": Num()})

    def to_dict(self) -> dict:
        gain = {self.gain: getattr(self, self.gain)} if self.mode == "continuous" else {}
        return {"type": self.name, **gain, **self._range_dict(), "mode": self.mode, **self._tau_dict()}

    @classmethod
    def from_dict(cls, d: dict):
        return cls(d.get(cls.gain), d.get("c_min"), d.get("c_max"), d.get("mode", "continuous"), d.get("tau", 0.0),
                   soft=d.get("soft"), hard=d.get("hard"))

    def __repr__(self) -> str:
        return (f"{type(self).__name__}({self.gain}={getattr(self, self.gain):g}, {self._range_repr()}, "
                f"mode={self.mode!r}, tau={self.tau:g})")


class Skyhook(_SingleHook):
    """Semi-active skyhook (Karnopp 1974): a damper to the sky on the body.

    Parameters
    ----------
    c_sky : float
        Skyhook coefficient, N s/m (>= 0): the wanted force is ``c_sky x_s'``.
    c_min, c_max : float
        Coefficient range of the damper, N s/m (``0 <= c_min <= c_max``); or
    soft, hard : curve
        The range as two measured force-velocity curves (see :class:`SemiActive`),
        in place of ``c_min v`` and ``c_max v`` below; not with ``c_min``, ``c_max``.
    mode : {"continuous", "on-off"}
        ``continuous``: where ``x_s' v > 0`` the wanted force clipped to
        ``[c_min v, c_max v]``, elsewhere ``c_min v`` (together:
        ``median(c_min v, c_sky x_s', c_max v)``). ``on-off``: ``c_max v`` where
        ``x_s' v > 0``, else ``c_min v`` (no ``c_sky``: None or 0); the force jumps on
        ``x_s' = 0``, which the kernel locates, sliding on it where both sides
        push the body velocity back to zero.
    tau : float
        Valve lag, s (0: none; see :class:`SemiActive`).
    """

    name = "skyhook"
    gain = "c_sky"
    #: to_dict keys a sweep or ``optimise`` may vary
    tunable = ("c_sky", "c_min", "c_max", "tau")

    def __init__(self, c_sky: float | None, c_min: float | None = None, c_max: float | None = None,
                 mode: str = "continuous", tau: float = 0.0, *, soft=None, hard=None):
        super().__init__(c_min, c_max, tau, soft, hard)
        self.mode = _mode(mode)
        self.c_sky = _gain("c_sky", c_sky, self.mode)

    def _gains(self):
        return (self.c_sky, 0.0) if self.mode == "continuous" else (1.0, 0.0)


class Groundhook(_SingleHook):
    """Semi-active groundhook: a damper to the ground on the wheel.

    Parameters
    ----------
    c_gnd : float
        Groundhook coefficient, N s/m (>= 0): the wanted force is ``-c_gnd x_u'``.
    c_min, c_max, soft, hard, mode, tau
        As :class:`Skyhook`, with ``-x_u'`` in place of ``x_s'`` (on-off:
        ``c_max v`` where ``-x_u' v > 0``; the jump is on ``x_u' = 0``).
    """

    name = "groundhook"
    gain = "c_gnd"
    #: to_dict keys a sweep or ``optimise`` may vary
    tunable = ("c_gnd", "c_min", "c_max", "tau")

    def __init__(self, c_gnd: float | None, c_min: float | None = None, c_max: float | None = None,
                 mode: str = "continuous", tau: float = 0.0, *, soft=None, hard=None):
        super().__init__(c_min, c_max, tau, soft, hard)
        self.mode = _mode(mode)
        self.c_gnd = _gain("c_gnd", c_gnd, self.mode)

    def _gains(self):
        return (0.0, -self.c_gnd) if self.mode == "continuous" else (0.0, -1.0)



class HybridHook(_Hook):
    """Hybrid skyhook-groundhook (Ahmadian and Pare 2000), continuous.

    Parameters
    ----------
    c_sky, c_gnd : float
        Skyhook and groundhook coefficients, N s/m (>= 0).
    alpha : float
        Weight in [0, 1]: the wanted force is
        ``alpha c_sky x_s' - (1 - alpha) c_gnd x_u'`` (1: skyhook, 0: groundhook),
        clipped to the damper's range as in :class:`Skyhook`.
    c_min, c_max, soft, hard, tau
        As :class:`Skyhook`.
    """

    name = "hybrid-hook"
    #: to_dict keys a sweep or ``optimise`` may vary
    tunable = ("c_sky", "c_gnd", "alpha", "c_min", "c_max", "tau")

    def __init__(self, c_sky: float, c_gnd: float, alpha: float, c_min: float | None = None,
                 c_max: float | None = None, tau: float = 0.0, *, soft=None, hard=None):
        super().__init__(c_min, c_max, tau, soft, hard)
        self.c_sky = non_negative("c_sky", c_sky)
        self.c_gnd = non_negative("c_gnd", c_gnd)
        self.alpha = real("alpha", alpha)
        if not 0.0 <= self.alpha <= 1.0:
            raise InputError(f"The parameter 'alpha' must be between 0 and 1 (got {self.alpha:g}).")

    def _gains(self):
        return self.alpha * self.c_sky, -(1.0 - self.alpha) * self.c_gnd

    @staticmethod
    def schema():
        """The checker of this law's table in input files (:mod:`quartercar.inputs`), ``type`` apart."""
        return Table({"c_sky": Num(), "c_gnd": Num(), "alpha": Num(), **RANGE_KEYS, "tau": Num()},
                     ("c_sky", "c_gnd", "alpha"))

    def to_dict(self) -> dict:
        return {"type": "hybrid-hook", "c_sky": self.c_sky, "c_gnd": self.c_gnd, "alpha": self.alpha,
                **self._range_dict(), **self._tau_dict()}

    @classmethod
    def from_dict(cls, d: dict) -> "HybridHook":
        return cls(d["c_sky"], d["c_gnd"], d["alpha"], d.get("c_min"), d.get("c_max"), d.get("tau", 0.0),
                   soft=d.get("soft"), hard=d.get("hard"))

    def __repr__(self) -> str:
        return (f"HybridHook(c_sky={self.c_sky:g}, c_gnd={self.c_gnd:g}, alpha={self.alpha:g}, "
                f"{self._range_repr()}, tau={self.tau:g})")


class ADD(_Range, Damper):
    """Acceleration-driven damping (Savaresi et al. 2005): ``c_max`` where
    ``x_s'' v > 0``, else ``c_min``.

    Parameters
    ----------
    c_min, c_max : float
        Coefficient range, N s/m.
    soft, hard : curve
        The range as two measured force-velocity curves (see :class:`SemiActive`):
        ``F_hard(v)`` where ``x_s'' v > 0``, else ``F_soft(v)``; not with ``c_min``, ``c_max``.
    tau_a : float
        Time constant of the acceleration measurement, s (> 0; default 1 ms).

    Notes
    -----
    The body acceleration depends on the damper force, so the switching rule
    is an algebraic loop. It is broken by measuring the acceleration as a
    filtered derivative of the body velocity, ``a = (x_s' - z) / tau_a`` with
    ``z' = a`` (an accelerometer of bandwidth ``1 / (2 pi tau_a)``); ``z`` is
    the internal state. The force jumps where ``a = 0``, which the kernel
    locates, sliding there where both sides push ``a`` back to zero: in that
    mode the body acceleration is zero. As ``tau_a -> 0`` the law tends to
    ``median(c_min v, -k_s d - m_s g, c_max v)``.
    """

    name = "add"
    needs_car = True
    #: to_dict keys a sweep or ``optimise`` may vary
    tunable = ("c_min", "c_max", "tau_a")
    n_states = 1

    def __init__(self, c_min: float | None = None, c_max: float | None = None, tau_a: float = 1e-3, *,
                 soft=None, hard=None) -> None:
        self._set_range(c_min, c_max, soft, hard)
        self.tau_a = positive("tau_a", tau_a)

    def kernel_spec(self) -> tuple[int, np.ndarray]:
        if self.curves is not None:
            return self._curves_spec(KIND_ADD_CURVES, 0.0, 0.0, self.tau_a)
        return KIND_ADD, np.array([self.c_min, self.c_max, self.tau_a])

    @staticmethod
    def schema():
        """The checker of this law's table in input files (:mod:`quartercar.inputs`), ``type`` apart."""
        return Table({**RANGE_KEYS, "tau_a": Num()})

    def to_dict(self) -> dict:
        return {"type": "add", **self._range_dict(), "tau_a": self.tau_a}

    @classmethod
    def from_dict(cls, d: dict) -> "ADD":
        return cls(d.get("c_min"), d.get("c_max"), d.get("tau_a", 1e-3), soft=d.get("soft"), hard=d.get("hard"))

    def __repr__(self) -> str:
        return f"ADD({self._range_repr()}, tau_a={self.tau_a:g})"


class ActiveForce(Damper):
    """Active actuator: linear full-state feedback with a force limit.

    Parameters
    ----------
    gains : sequence of 4 float
        ``g`` in ``f = g . [x_s, x_s', x_u, x_u']`` (N/m, N s/m); e.g. from
        :func:`quartercar.control.lqr` (which returns ``-K``).
    f_max : float
        Actuator force limit, N (> 0; default unlimited): ``f`` is clipped to
        ``[-f_max, f_max]``.

    The force is positive in rebound (pushing body and wheel apart), as every
    damper force here; the actuator replaces the damper, in parallel with the
    spring ``k_s``.
    """

    name = "active"
    needs_car = True

    def __init__(self, gains, f_max: float = math.inf) -> None:
        self.gains = finite_array("gains", gains)
        if self.gains.shape != (4,):
            raise InputError(f"The parameter 'gains' must hold 4 numbers (got {self.gains.size}).")
        self.f_max = float(f_max) if f_max == math.inf else positive("f_max", f_max)

    def kernel_spec(self) -> tuple[int, np.ndarray]:
        return KIND_ACTIVE, np.concatenate([self.gains, [self.f_max]])

    @staticmethod
    def schema():
        """The checker of this law's table in input files (:mod:`quartercar.inputs`), ``type`` apart."""
        return Table({"gains": NUMS, "f_max": Num(allow_inf=True)}, ("gains",))

    def to_dict(self) -> dict:
        d = {"type": "active-force", "gains": [float(g) for g in self.gains]}
        if self.f_max < math.inf:
            d["f_max"] = self.f_max
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "ActiveForce":
        return cls(d["gains"], d.get("f_max", math.inf))

    def __repr__(self) -> str:
        return f"ActiveForce(gains={[float(g) for g in self.gains]}, f_max={self.f_max:g})"


class IdealSkyhook(ActiveForce):
    """The active ideal skyhook: ``f = c_passive v + c_sky x_s'`` (Karnopp 1974).

    Parameters
    ----------
    c_sky : float
        Skyhook coefficient, N s/m (>= 0).
    c_passive : float
        Passive damping between body and wheel, N s/m (>= 0).

    A linear law (an actuator may add energy): the analytic frequency tools
    (:func:`quartercar.frequency.frf`) treat it exactly.
    """

    name = "ideal-skyhook"
    #: to_dict keys a sweep or ``optimise`` may vary
    tunable = ("c_sky", "c_passive")

    def __init__(self, c_sky: float, c_passive: float = 0.0) -> None:
        self.c_sky = non_negative("c_sky", c_sky)
        self.c_passive = non_negative("c_passive", c_passive)
        super().__init__([0.0, self.c_passive + self.c_sky, 0.0, -self.c_passive])

    @staticmethod
    def schema():
        """The checker of this law's table in input files (:mod:`quartercar.inputs`), ``type`` apart."""
        return Table({"c_sky": Num(), "c_passive": Num()}, ("c_sky",))

    def to_dict(self) -> dict:
        return {"type": "ideal-skyhook", "c_sky": self.c_sky, "c_passive": self.c_passive}

    @classmethod
    def from_dict(cls, d: dict) -> "IdealSkyhook":
        return cls(d["c_sky"], d.get("c_passive", 0.0))

    def __repr__(self) -> str:
        return f"IdealSkyhook(c_sky={self.c_sky:g}, c_passive={self.c_passive:g})"

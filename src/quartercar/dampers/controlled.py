"""Controlled dampers: semi-active (skyhook, groundhook, hybrid, ADD) and active laws.

Unlike the passive laws these read the absolute body and wheel velocities
``x_s'``, ``x_u'`` (m/s) besides the damper velocity ``v = x_s' - x_u'``. A
semi-active damper only dissipates: its force is ``c v`` with
``c_min <= c <= c_max`` (N s/m), so the damper power ``f v`` is never negative.
All run in the compiled kernel (:mod:`quartercar.kernels.controlled`).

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
    KIND_CLIPPED,
    KIND_GND_ONOFF,
    KIND_SKY_ONOFF,
)
from .base import Damper

MODES = ("continuous", "on-off")


def _range(c_min, c_max) -> tuple[float, float]:
    lo = non_negative("c_min", c_min)
    hi = non_negative("c_max", c_max)
    if not hi >= lo:
        raise InputError(f"The parameter 'c_max' must be at least 'c_min' (got {hi:g} < {lo:g}).")
    return lo, hi


def _mode(mode) -> str:
    if mode not in MODES:
        raise InputError(f"The parameter 'mode' must be one of {', '.join(MODES)} (got {mode!r}).")
    return mode


def _gain(name: str, value, mode: str) -> float:
    """The hook coefficient: required (>= 0) when continuous; the on-off law has none."""
    if mode == "on-off":
        if value not in (None, 0, 0.0):
            raise InputError(f"The parameter '{name}' does not apply to mode 'on-off' (it switches between "
                             "c_min and c_max); leave it out or 0.")
        return 0.0
    if value is None:
        raise InputError(f"The parameter '{name}' is required in mode 'continuous'.")
    return non_negative(name, value)


class SemiActive(Damper):
    """Common part of the semi-active laws: the coefficient range and the valve lag.

    ``tau > 0`` adds a first-order lag ``c' = (c_cmd - c) / tau`` between the
    commanded coefficient ``c_cmd`` and the damper's ``c`` (valve or current
    dynamics); ``c`` is then an internal state, ``c_min`` at rest, and the force
    ``c v`` is continuous even where ``c_cmd`` switches.
    """

    #: the law reads the absolute body and wheel velocities (no damper rig test)
    needs_car = True

    def __init__(self, c_min: float, c_max: float, tau: float = 0.0) -> None:
        self.c_min, self.c_max = _range(c_min, c_max)
        self.tau = non_negative("tau", tau)
        self.n_states = 1 if self.tau > 0.0 else 0

    def initial_states(self) -> np.ndarray:
        return np.full(self.n_states, self.c_min)

    def _tau_dict(self) -> dict:
        return {"tau": self.tau} if self.tau > 0.0 else {}


class _Hook(SemiActive):
    """Skyhook, groundhook, hybrid: a wanted force ``w = a x_s' + b x_u'`` made
    within the damper's range (continuous) or by switching (on-off)."""

    mode = "continuous"

    def _gains(self) -> tuple[float, float]:
        raise NotImplementedError

    def kernel_spec(self) -> tuple[int, np.ndarray]:
        if self.mode == "on-off":
            kind = KIND_SKY_ONOFF if isinstance(self, Skyhook) else KIND_GND_ONOFF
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
        if self.mode == "on-off":
            return np.where(w * v > 0.0, self.c_max, self.c_min) * v
        return np.clip(w, np.minimum(self.c_min * v, self.c_max * v), np.maximum(self.c_min * v, self.c_max * v))


class _SingleHook(_Hook):
    """Skyhook or groundhook: one gain, named by ``gain`` (its key in files and its argument)."""

    gain = ""

    @classmethod
    def schema(cls):
        """The checker of this law's table in input files (:mod:`quartercar.inputs`), ``type`` apart."""
        return Table({cls.gain: Num(), "c_min": Num(), "c_max": Num(), "mode": Choice(*MODES), "tau": Num()},
                     ("c_min", "c_max"))

    def to_dict(self) -> dict:
        gain = {self.gain: getattr(self, self.gain)} if self.mode == "continuous" else {}
        return {"type": self.name, **gain, "c_min": self.c_min, "c_max": self.c_max, "mode": self.mode,
                **self._tau_dict()}

    @classmethod
    def from_dict(cls, d: dict):
        return cls(d.get(cls.gain), d["c_min"], d["c_max"], d.get("mode", "continuous"), d.get("tau", 0.0))

    def __repr__(self) -> str:
        return (f"{type(self).__name__}({self.gain}={getattr(self, self.gain):g}, c_min={self.c_min:g}, "
                f"c_max={self.c_max:g}, mode={self.mode!r}, tau={self.tau:g})")


class Skyhook(_SingleHook):
    """Semi-active skyhook (Karnopp 1974): a damper to the sky on the body.

    Parameters
    ----------
    c_sky : float
        Skyhook coefficient, N s/m (>= 0): the wanted force is ``c_sky x_s'``.
    c_min, c_max : float
        Coefficient range of the damper, N s/m (``0 <= c_min <= c_max``).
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

    def __init__(self, c_sky: float | None, c_min: float, c_max: float, mode: str = "continuous",
                 tau: float = 0.0):
        super().__init__(c_min, c_max, tau)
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
    c_min, c_max, mode, tau
        As :class:`Skyhook`, with ``-x_u'`` in place of ``x_s'`` (on-off:
        ``c_max v`` where ``-x_u' v > 0``; the jump is on ``x_u' = 0``).
    """

    name = "groundhook"
    gain = "c_gnd"
    #: to_dict keys a sweep or ``optimise`` may vary
    tunable = ("c_gnd", "c_min", "c_max", "tau")

    def __init__(self, c_gnd: float | None, c_min: float, c_max: float, mode: str = "continuous",
                 tau: float = 0.0):
        super().__init__(c_min, c_max, tau)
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
    c_min, c_max, tau
        As :class:`Skyhook`.
    """

    name = "hybrid-hook"
    #: to_dict keys a sweep or ``optimise`` may vary
    tunable = ("c_sky", "c_gnd", "alpha", "c_min", "c_max", "tau")

    def __init__(self, c_sky: float, c_gnd: float, alpha: float, c_min: float, c_max: float, tau: float = 0.0):
        super().__init__(c_min, c_max, tau)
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
        return Table({"c_sky": Num(), "c_gnd": Num(), "alpha": Num(), "c_min": Num(), "c_max": Num(), "tau": Num()},
                     ("c_sky", "c_gnd", "alpha", "c_min", "c_max"))

    def to_dict(self) -> dict:
        return {"type": "hybrid-hook", "c_sky": self.c_sky, "c_gnd": self.c_gnd, "alpha": self.alpha,
                "c_min": self.c_min, "c_max": self.c_max, **self._tau_dict()}

    @classmethod
    def from_dict(cls, d: dict) -> "HybridHook":
        return cls(d["c_sky"], d["c_gnd"], d["alpha"], d["c_min"], d["c_max"], d.get("tau", 0.0))

    def __repr__(self) -> str:
        return (f"HybridHook(c_sky={self.c_sky:g}, c_gnd={self.c_gnd:g}, alpha={self.alpha:g}, "
                f"c_min={self.c_min:g}, c_max={self.c_max:g}, tau={self.tau:g})")


class ADD(Damper):
    """Acceleration-driven damping (Savaresi et al. 2005): ``c_max`` where
    ``x_s'' v > 0``, else ``c_min``.

    Parameters
    ----------
    c_min, c_max : float
        Coefficient range, N s/m.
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

    def __init__(self, c_min: float, c_max: float, tau_a: float = 1e-3) -> None:
        self.c_min, self.c_max = _range(c_min, c_max)
        self.tau_a = positive("tau_a", tau_a)

    def kernel_spec(self) -> tuple[int, np.ndarray]:
        return KIND_ADD, np.array([self.c_min, self.c_max, self.tau_a])

    @staticmethod
    def schema():
        """The checker of this law's table in input files (:mod:`quartercar.inputs`), ``type`` apart."""
        return Table({"c_min": Num(), "c_max": Num(), "tau_a": Num()}, ("c_min", "c_max"))

    def to_dict(self) -> dict:
        return {"type": "add", "c_min": self.c_min, "c_max": self.c_max, "tau_a": self.tau_a}

    @classmethod
    def from_dict(cls, d: dict) -> "ADD":
        return cls(d["c_min"], d["c_max"], d.get("tau_a", 1e-3))

    def __repr__(self) -> str:
        return f"ADD(c_min={self.c_min:g}, c_max={self.c_max:g}, tau_a={self.tau_a:g})"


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

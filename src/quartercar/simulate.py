"""``simulate()``: one quarter-car run, and the result object it returns."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import metrics as _metrics
from .dampers.base import Damper
from .errors import InputError, SimulationError, positive
from .kernels import integrator as _ki
from .kernels import laws as _laws
from .roads import Road
from .vehicle import STANDARD_GRAVITY, QuarterCar

#: result arrays, in CSV column order (SI units)
RESULT_NAMES = _ki.OUTPUT_NAMES
UNITS = {
    "t": "s",
    "road": "m",
    "body_disp": "m",
    "body_vel": "m/s",
    "body_acc": "m/s^2",
    "wheel_disp": "m",
    "wheel_vel": "m/s",
    "wheel_acc": "m/s^2",
    "susp_defl": "m",
    "damper_vel": "m/s",
    "damper_force": "N",
    "tyre_force": "N",
}
LABELS = {
    "road": "Road displacement",
    "body_disp": "Body displacement",
    "body_vel": "Body velocity",
    "body_acc": "Body acceleration",
    "wheel_disp": "Wheel displacement",
    "wheel_vel": "Wheel velocity",
    "wheel_acc": "Unsprung mass acceleration",
    "susp_defl": "Suspension deflection",
    "damper_vel": "Damper velocity",
    "damper_force": "Damper force",
    "tyre_force": "Tyre force",
}
STATE_NAMES = ("body_disp", "body_vel", "wheel_disp", "wheel_vel")
INITIAL = ("rest", "equilibrium")


@dataclass(frozen=True)
class SolverOptions:
    """How the kernel integrates (see :mod:`quartercar.kernels.integrator`).

    Parameters
    ----------
    rtol, atol : float
        Relative and absolute local error tolerances (adaptive mode).
    max_step : float
        Largest step, s.
    fixed_step : float or None
        If given, fixed-step Dormand-Prince with this step, s (no error control).
    exact_linear : bool
        Adaptive mode: where the road is flat and the damper force provably stays
        in one linear segment (``c0 + c1 v``, linear and piecewise laws) up to the
        next road breakpoint, cross that stretch with the exact solution (matrix
        exponential) instead of Runge-Kutta steps. Exact up to rounding and much
        faster after a bump; ``False`` steps everywhere.
    """

    rtol: float = 1e-7
    atol: float = 1e-10
    max_step: float = math.inf
    fixed_step: float | None = None
    exact_linear: bool = True

    def __post_init__(self) -> None:
        positive("rtol", self.rtol)
        positive("atol", self.atol)
        if not self.max_step > 0:
            raise InputError(f"The parameter 'max_step' must be positive (got {self.max_step!r}).")
        if self.fixed_step is not None:
            positive("fixed_step", self.fixed_step)


@dataclass
class SimulationResult:
    """Time histories of one run on a uniform grid (SI units; see ``UNITS``).

    Attributes are NumPy arrays named as in :data:`RESULT_NAMES`:
    ``t, road, body_disp, body_vel, body_acc, wheel_disp, wheel_vel,
    wheel_acc, susp_defl, damper_vel, damper_force, tyre_force``.
    ``tyre_force`` is ``k_t (x_r - x_u) + c_t (x_r' - x_u')`` (the dynamic
    part when gravity is off).
    """

    data: np.ndarray = field(repr=False)
    stats: dict = field(default_factory=dict)
    label: str = ""

    def __getattr__(self, name: str) -> np.ndarray:
        try:
            return self.data[RESULT_NAMES.index(name)]
        except ValueError:
            raise AttributeError(name) from None

    def to_frame(self):
        """All arrays as a :class:`pandas.DataFrame` (columns = ``RESULT_NAMES``)."""
        import pandas as pd

        return pd.DataFrame({n: self.data[i] for i, n in enumerate(RESULT_NAMES)})

    def metrics(self, window: tuple[float, float] | None = None, settling_band: float = 0.02) -> dict:
        """Peak, absolute peak and RMS of the response quantities in a time window.

        Parameters
        ----------
        window : (t0, t1), optional
            Inclusive time window, s (default: the whole run).
        settling_band : float
            Band for the settling time of the body displacement, as a fraction
            of its largest absolute excursion.

        Returns
        -------
        dict
            ``peak_<q>`` (largest positive value, what the paper's tables
            report), ``peak_abs_<q>`` and ``rms_<q>`` for ``q`` in
            :data:`quartercar.metrics.QUANTITIES`, and
            ``settling_time_body_disp`` (s).
        """
        t = self.t
        mask = _metrics.window_mask(t, window)
        out = {}
        for q in _metrics.QUANTITIES:
            x = getattr(self, q)[mask]
            out[f"peak_{q}"] = _metrics.peak(x)
            out[f"peak_abs_{q}"] = _metrics.peak_abs(x)
            out[f"rms_{q}"] = _metrics.rms(x)
        out["settling_time_body_disp"] = _metrics.settling_time(t[mask], self.body_disp[mask], settling_band)
        return out

    def plot(self, quantities=("body_acc", "body_disp", "susp_defl", "wheel_acc"), axes=None, **kwargs):
        """Plot quantities against time on labelled axes (units on every axis)."""
        import matplotlib.pyplot as plt

        if axes is None:
            fig, axes = plt.subplots(len(quantities), 1, sharex=True, figsize=(8, 2.2 * len(quantities)))
        axes = np.atleast_1d(axes)
        label = kwargs.pop("label", self.label or None)
        for ax, q in zip(axes, quantities):
            ax.plot(self.t, getattr(self, q), label=label, **kwargs)
            ax.set_ylabel(f"{LABELS[q]} [{UNITS[q]}]")
            ax.grid(True, alpha=0.3)
        axes[-1].set_xlabel("Time [s]")
        return axes


def _grid(t_end: float, dt_out: float) -> int:
    t_end = positive("t_end", t_end)
    dt_out = positive("dt_out", dt_out)
    if dt_out > t_end:
        raise InputError(f"The parameter 'dt_out' must not exceed 't_end' ({dt_out:g} > {t_end:g}).")
    return int(math.floor(t_end / dt_out + 1e-9)) + 1


def _gravity(gravity) -> float:
    if gravity is True:
        return STANDARD_GRAVITY
    if gravity is False or gravity is None:
        return 0.0
    return positive("gravity", gravity)


def initial_state(car: QuarterCar, damper: Damper, road: Road, initial: str = "rest",
                  gravity: float = 0.0) -> np.ndarray:
    """Initial state ``[x_s, x_s', x_u, x_u', z...]``.

    ``"rest"``: everything zero (the paper). ``"equilibrium"``: static
    equilibrium of Eq. 6-7 under the damper's force at rest ``f(0)``, gravity
    and the road height at ``t = 0``::

        x_s - x_u = -(f(0) + m_s g) / k_s,   x_u = x_r(0) - (m_s + m_u) g / k_t
    """
    if initial not in INITIAL:
        raise InputError(f"The parameter 'initial' must be one of {', '.join(INITIAL)} (got {initial!r}).")
    y = np.zeros(4 + damper.n_states)
    y[4:] = damper.initial_states()
    if initial == "equilibrium":
        f0 = damper.rest_force()
        xr0 = float(road.displacement(0.0)[0])
        y[2] = xr0 - (car.m_s + car.m_u) * gravity / car.k_t
        y[0] = y[2] - (f0 + car.m_s * gravity) / car.k_s
    return y


def simulate(
    car: QuarterCar,
    damper: Damper,
    road: Road,
    t_end: float = 10.0,
    *,
    dt_out: float = 1e-3,
    initial: str = "rest",
    gravity: bool | float = False,
    solver: SolverOptions | None = None,
    y0=None,
    label: str = "",
) -> SimulationResult:
    """Simulate the quarter car (Eq. 6-7) with a damper law over a road.

    Parameters
    ----------
    car : QuarterCar
    damper : Damper
        Any law of :mod:`quartercar.dampers`.
    road : Road
        Road displacement input (:mod:`quartercar.roads`).
    t_end : float
        End time, s (> 0).
    dt_out : float
        Output grid spacing, s (default 1 ms).
    initial : {"rest", "equilibrium"}
        Initial state (see :func:`initial_state`); ignored if ``y0`` is given.
    gravity : bool or float
        Include gravity (True = 9.80665 m/s^2, or a value); default off, the
        coordinates then being measured from static equilibrium.
    solver : SolverOptions, optional
    y0 : array_like, optional
        Explicit initial state ``[x_s, x_s', x_u, x_u', z...]``.

    Returns
    -------
    SimulationResult

    Raises
    ------
    SimulationError
        If the state becomes non-finite (the message says when and which state).
    """
    if not isinstance(car, QuarterCar):
        raise InputError("The parameter 'car' must be a QuarterCar.")
    if not isinstance(damper, Damper):
        raise InputError("The parameter 'damper' must be a damper law from quartercar.dampers.")
    if not isinstance(road, Road):
        raise InputError("The parameter 'road' must be a Road from quartercar.roads.")
    solver = solver or SolverOptions()
    n_out = _grid(t_end, dt_out)
    grav = _gravity(gravity)
    if y0 is None:
        y = initial_state(car, damper, road, initial, grav)
    else:
        y = np.asarray(y0, dtype=float)
        if y.shape != (4 + damper.n_states,) or not np.all(np.isfinite(y)):
            raise InputError(f"The parameter 'y0' must hold {4 + damper.n_states} finite numbers.")
    kind, lp = damper.kernel_spec()
    lp = _laws.as_kernel_params(kind, lp)
    out = np.empty((_ki.N_OUT, n_out))
    info = np.zeros(_ki.N_INFO)
    _ki.integrate(
        car.as_array(), grav, kind, lp, road.kernel_params(), road.breakpoints(), y, float(t_end),
        float(dt_out), n_out, solver.rtol, solver.atol, solver.max_step,
        solver.fixed_step or 0.0, bool(solver.exact_linear), 0.0, float(t_end), 0, out, None, info,
    )
    check_info(info)
    stats = {
        "accepted_steps": int(info[_ki.INFO_ACCEPTED]),
        "rejected_steps": int(info[_ki.INFO_REJECTED]),
        "segment_switches": int(info[_ki.INFO_SWITCHES]),
    }
    return SimulationResult(out, stats, label or getattr(damper, "name", ""))


def check_info(info: np.ndarray) -> None:
    """Raise :class:`SimulationError` for a failed kernel status vector."""
    status = int(info[_ki.INFO_STATUS])
    if status == _ki.STATUS_NONFINITE:
        comp = int(info[_ki.INFO_COMPONENT])
        name = STATE_NAMES[comp] if comp < 4 else f"damper state {comp - 4}"
        raise SimulationError(
            f"The state became non-finite at t = {info[_ki.INFO_T]:.6g} s in {name}; "
            "check the parameters (e.g. a damper law that injects energy)."
        )
    if status == _ki.STATUS_MAXSTEPS:
        raise SimulationError(f"Too many steps (stopped at t = {info[_ki.INFO_T]:.6g} s).")

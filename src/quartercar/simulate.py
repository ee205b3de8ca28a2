"""``simulate()``: one quarter-car run, and the result object it returns."""

from __future__ import annotations

import functools
import math
import os
import signal
import threading
from dataclasses import dataclass, field

import numpy as np

from . import comfort as _comfort
from . import metrics as _metrics
from .dampers.base import Damper
from .errors import InputError, SimulationError, positive
from .kernels import folding as _kf
from .kernels import integrator as _ki
from .kernels import laws as _laws
from .kernels import lti as _lti
from .progress import TimeProgress
from .roads import Road
from .vehicle import STANDARD_GRAVITY, QuarterCar, gravity_value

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
    "contact": "1",
    "stop_force": "N",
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
    "contact": "Wheel on the ground",
    "stop_force": "Stop force",
}
STATE_NAMES = ("body_disp", "body_vel", "wheel_disp", "wheel_vel")
INITIAL = ("rest", "equilibrium")
#: most output grid points of one run (any mode): beyond, a run takes hours
MAX_GRID_POINTS = 10**9
#: most memory for stored time histories (one run, or a whole batch), bytes
MAX_OUTPUT_BYTES = 2 * 1024**3
_UNIFORM = np.empty(0)  # the kernel's t_eval of a uniform grid (and fold_histories' weights)
_NO_METRICS = np.empty((0, 4))  # the kernel's metrics_out in the storing mode (not touched)
# output rows of the metric quantities and of the events, for fold_histories
_METRIC_ROWS = np.array([_ki.OUTPUT_NAMES.index(q) for q in _ki.METRIC_NAMES], dtype=np.int64)
_CONTACT_ROW, _STOP_ROW = _ki.OUTPUT_NAMES.index("contact"), _ki.OUTPUT_NAMES.index("stop_force")
# SimulationResult.metrics: its keys in the order of fold_result's values, the quantities'
# output rows, and which of them settles
_METRIC_KEYS = tuple(f"{m}_{q}" for q in _metrics.QUANTITIES for m in ("peak", "peak_abs", "rms"))
_RESULT_ROWS = np.array([_ki.OUTPUT_NAMES.index(q) for q in _metrics.QUANTITIES], dtype=np.int64)
_SETTLE_Q = _metrics.QUANTITIES.index("body_disp")


def fold_stored(hist: np.ndarray, starts, stops, dts, acc: np.ndarray, weights: np.ndarray = _UNIFORM) -> None:
    """The kernel's metric accumulators ``acc`` (N, N_METRIC + 1, 4) of stored histories ``hist``
    (N, N_OUT, n), variant ``r`` over samples ``starts[r]:stops[r]`` of spacing ``dts[r]``
    (:func:`.kernels.folding.fold_histories` with the output rows of this layout)."""
    _kf.fold_histories(hist, _METRIC_ROWS, _CONTACT_ROW, _STOP_ROW, starts, stops, dts, weights, acc)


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
        Adaptive mode: where the damper force is linear in its segment (``c0 + c1 v``:
        linear and piecewise laws, linear lookup tables) and the road is flat or a
        cosine bump or sine, cross the stretch with the exact solution (matrix
        exponential and phasors) instead of Runge-Kutta steps, band by band, the
        switches between bands located on it; sliding on a force jump still steps.
        Exact up to rounding; ``False`` steps everywhere.
    max_steps : int
        Most steps (accepted and rejected) of one run before it fails with
        :class:`~quartercar.errors.SimulationError`.
    """

    rtol: float = 1e-7
    atol: float = 1e-10
    max_step: float = math.inf
    fixed_step: float | None = None
    exact_linear: bool = True
    max_steps: int = _ki.MAX_STEPS

    def __post_init__(self) -> None:
        positive("rtol", self.rtol)
        positive("atol", self.atol)
        if isinstance(self.max_step, bool) or not self.max_step > 0:
            raise InputError(f"The parameter 'max_step' must be positive (got {self.max_step!r}).")
        if self.fixed_step is not None:
            positive("fixed_step", self.fixed_step)
        if not isinstance(self.exact_linear, (bool, np.bool_)):
            raise InputError(f"The parameter 'exact_linear' must be True or False (got {self.exact_linear!r}).")
        if isinstance(self.max_steps, (bool, np.bool_)) or not isinstance(self.max_steps, (int, np.integer)) \
                or not 0 < self.max_steps < 2**62:
            raise InputError(f"The parameter 'max_steps' must be a positive integer (got {self.max_steps!r}).")

    def kernel_args(self) -> tuple:
        """``(rtol, atol, hmax, hfixed, max_steps, exact)``: the kernel's ``tolerances`` tuple."""
        return (float(self.rtol), float(self.atol), float(self.max_step), float(self.fixed_step or 0.0),
                int(self.max_steps), bool(self.exact_linear))


_DEFAULT_SOLVER = SolverOptions()  # frozen: one instance serves every run without options


def _column(name: str, doc: str) -> property:
    row = RESULT_NAMES.index(name)

    def get(self) -> np.ndarray:
        return self.data[row]

    get.__name__ = name
    get.__doc__ = doc
    return property(get)


@dataclass
class SimulationResult:
    """Time histories of one run (SI units; see ``UNITS``).

    The arrays are the properties below, named as in :data:`RESULT_NAMES`;
    ``data`` holds them as rows of one (14, n) array. ``tyre_force`` is
    ``k_t (x_r - x_u) + c_t (x_r' - x_u')`` (the dynamic part when gravity is off; 0 while
    the wheel is off the ground with lift-off).
    ``static_load`` is the car's static wheel load ``(m_s + m_u) g``, N (None if
    unknown), with ``g`` the run's gravity, or 9.80665 m/s^2 for a run without
    gravity (``gravity`` = 0, m/s^2), whose tyre force is then the dynamic part.
    """

    data: np.ndarray = field(repr=False)
    stats: dict = field(default_factory=dict)
    label: str = ""
    static_load: float | None = None
    gravity: float = 0.0
    # False where the run's car has neither lift-off nor stops (its contact row is all
    # ones, its stop force all zeros): metrics() then counts no events without a pass
    _events: bool = field(default=True, init=False, repr=False, compare=False)

    t = _column("t", "Output times, s.")
    road = _column("road", "Road displacement x_r, m.")
    body_disp = _column("body_disp", "Body (sprung mass) displacement x_s, m.")
    body_vel = _column("body_vel", "Body velocity x_s', m/s.")
    body_acc = _column("body_acc", "Body acceleration x_s'' (Eq. 6), m/s^2.")
    wheel_disp = _column("wheel_disp", "Wheel (unsprung mass) displacement x_u, m.")
    wheel_vel = _column("wheel_vel", "Wheel velocity x_u', m/s.")
    wheel_acc = _column("wheel_acc", "Wheel acceleration x_u'' (Eq. 7), m/s^2.")
    susp_defl = _column("susp_defl", "Suspension deflection x_s - x_u, m.")
    damper_vel = _column("damper_vel", "Damper velocity v = x_s' - x_u', m/s (positive in rebound).")
    damper_force = _column("damper_force", "Damper force f(v), N (positive in rebound).")
    tyre_force = _column("tyre_force", "Tyre force k_t (x_r - x_u) + c_t (x_r' - x_u'), N.")
    stop_force = _column("stop_force", "Travel stop force, N (positive in rebound, as the damper force; "
                                       "it acts beside the damper's).")

    @property
    def contact(self) -> np.ndarray:
        """Wheel on the ground (bool; always True without lift-off)."""
        return self.data[RESULT_NAMES.index("contact")] != 0.0

    def to_frame(self):
        """All arrays as a :class:`pandas.DataFrame` (columns = ``RESULT_NAMES``)."""
        import pandas as pd

        return pd.DataFrame({n: self.data[i] for i, n in enumerate(RESULT_NAMES)})

    def metrics(self, window: tuple[float, float] | None = None, settling_band: float = 0.02, *,
                comfort: bool = False, weighting: str | None = None) -> dict:
        """Peak, absolute peak and RMS of the response quantities in a time window, and ISO 2631-1 comfort.

        Parameters
        ----------
        window : (t0, t1), optional
            Inclusive time window, s (default: the whole run).
        settling_band : float
            Band for the settling time of the body displacement, as a fraction
            of its largest absolute excursion.
        comfort : bool
            True adds the comfort metrics :data:`quartercar.comfort.COMFORT_METRICS`
            (they need a uniform grid finer than ``1 / (2 f2)``, 5 ms for Wk, and a
            window of at least 1 s; InputError saying why when they do not apply).
            Off by default: filtering the history costs several times the run itself,
            the kinematic metrics a fraction of it.
        weighting : str, optional
            ISO 2631-1 weighting of the body acceleration with ``comfort=True``
            (default ``"Wk"``, vertical seated); refused without it.

        Returns
        -------
        dict
            ``peak_<q>`` (largest positive value, what the paper's tables
            report), ``peak_abs_<q>`` and ``rms_<q>`` (with ``t_eval``: over time, each point
            weighted by half the intervals beside it) for ``q`` in
            :data:`quartercar.metrics.QUANTITIES`, ``settling_time_body_disp`` (s); on the
            output grid in the window ``airborne_time`` (s, grid points off the ground times the
            spacing; with ``t_eval`` each point counts half the intervals beside it),
            ``liftoff_count`` (contact to airborne between consecutive points) and
            ``stop_contacts`` (no stop force to a stop force between consecutive points);
            with comfort ``a_w`` (m/s^2), ``vdv`` (m/s^1.75), ``mtvv`` (m/s^2),
            ``crest_factor`` (:func:`quartercar.comfort.iso2631` of the window,
            the weighting filter running from the start of the run) and, when
            ``static_load`` is known, ``dtl``: RMS of ``tyre_force - static_load``
            (with gravity) or of ``tyre_force`` (without) over ``static_load``.
        """
        if isinstance(settling_band, bool) or not isinstance(settling_band, (int, float, np.number)) \
                or not 0.0 < settling_band < 1.0:
            raise InputError(f"The parameter 'settling_band' must be between 0 and 1 (got {settling_band!r}).")
        if not isinstance(comfort, (bool, np.bool_)):
            raise InputError(f"The parameter 'comfort' must be True or False (got {comfort!r}).")
        t = self.t
        start, stop = 0, t.size
        if window is not None:
            inside = np.flatnonzero(_metrics.window_mask(t, window))
            start, stop = int(inside[0]), int(inside[-1]) + 1  # the times increase: the window is one run
        if t.size < 2:
            dt, w = 0.0, _UNIFORM
        elif self._uniform:
            dt, w = float(t[1] - t[0]), _UNIFORM
        else:  # given output times: each point stands for the time around it
            dt, w = 0.0, _metrics.point_durations(t)
        # one compiled pass over the stored rows (the batches' storing runs fold the same way)
        values = _kf.fold_result(np.ascontiguousarray(self.data, dtype=float), _RESULT_ROWS,
                                 _CONTACT_ROW if self._events else -1, _STOP_ROW, _SETTLE_Q, start, stop, dt, w,
                                 float(settling_band)).tolist()
        out = dict(zip(_METRIC_KEYS, values))
        k = int(values[-4])
        out["settling_time_body_disp"] = float(t[start if k < 0 else min(start + k + 1, stop - 1)])
        events = values[-3:]
        out.update(airborne_time=events[0], liftoff_count=int(events[1]), stop_contacts=int(events[2]))
        if not comfort:
            if weighting is not None:
                raise InputError("The parameter 'weighting' applies only with comfort=True.")
            return out
        weighting = "Wk" if weighting is None else weighting
        reason = self._comfort_reason(stop - start, weighting)
        if reason:
            raise InputError(f"The comfort metrics (comfort=True) do not apply: {reason}.")
        fs = (t.size - 1) / (t[-1] - t[0])
        known = self.static_load is not None
        b = _comfort.block_metrics(self.body_acc, fs, tyre_force=self.tyre_force if known else None,
                                   static_load=self.static_load, total=self.gravity > 0.0, start=start,
                                   stop=stop, weighting=weighting)
        out.update({k: b[k] for k in _comfort.COMFORT_METRICS if k in b})
        return out

    @functools.cached_property
    def _uniform(self) -> bool:
        """True where the output times are uniformly spaced (two or more of them)."""
        dt = np.diff(self.t)
        return bool(dt.max() - dt.min() <= 1e-9 * dt[0])

    def _on_grid(self) -> SimulationResult:
        """This result, known to hold the kernel's grid ``k * dt_out`` (uniform by
        construction), so that ``metrics()`` need not check the spacing of its times
        (a pass over them and a copy)."""
        self.__dict__["_uniform"] = True  # where functools.cached_property keeps its value
        return self

    def _comfort_reason(self, n_samples: int, weighting: str) -> str:
        """Why the comfort metrics do not apply to a window of ``n_samples`` samples ("" if they do)."""
        t = self.t
        if t.size < 2:
            return "the run has a single output time (output='final')"
        if not self._uniform:
            return "the output times are not uniformly spaced"
        return _comfort.not_applicable((t.size - 1) / (t[-1] - t[0]), n_samples, weighting)

    def plot(self, quantities=("body_acc", "body_disp", "susp_defl", "wheel_acc"), axes=None, **kwargs):
        """Plot quantities against time on labelled axes (units on every axis).

        ``quantities`` are names of :data:`RESULT_NAMES`; ``axes`` (one per
        quantity) default to a new figure with constrained layout; ``kwargs``
        go to :meth:`matplotlib.axes.Axes.plot`. Returns the axes.
        """
        import textwrap

        import matplotlib.pyplot as plt

        quantities = (quantities,) if isinstance(quantities, str) else tuple(quantities)
        unknown = [q for q in quantities if q not in LABELS]
        if unknown or not quantities:
            raise InputError(f"The parameter 'quantities' must name some of {', '.join(LABELS)} (got {unknown!r}).")
        if axes is None:
            fig, axes = plt.subplots(len(quantities), 1, sharex=True, figsize=(8, 2.2 * len(quantities)),
                                     layout="constrained")
        axes = np.atleast_1d(axes)
        if axes.size != len(quantities):
            raise InputError(f"The parameter 'axes' must hold {len(quantities)} axes, one per quantity.")
        label = kwargs.pop("label", self.label or None)
        for ax, q in zip(axes, quantities):
            ax.plot(self.t, getattr(self, q), label=label, **kwargs)
            # wrapped, so a label is no taller than its axes and does not run into the next
            ax.set_ylabel(textwrap.fill(LABELS[q], 14) + f"\n[{UNITS[q]}]")
            ax.grid(True, alpha=0.3)
        axes[-1].set_xlabel("Time [s]")
        axes[-1].figure.align_ylabels(axes)
        return axes


def _fmt_bytes(n: float) -> str:
    for unit, size in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6)):
        if n >= size:
            return f"{n / size:.3g} {unit}"
    return f"{n:.0f} bytes"


def grid_points(t_end, dt_out, runs: int = 1, stored=None) -> np.ndarray:
    """Output grid points per run (``floor(t_end / dt_out) + 1``), refusing grids beyond the limits.

    Parameters
    ----------
    t_end, dt_out : float or ndarray
        End time and grid spacing, s (positive, ``dt_out <= t_end``).
    runs : int
        Runs the arrays describe (for the message).
    stored : ndarray or None
        Points kept per run (default: all); their memory, 12 float64 columns per
        point, must stay within :data:`MAX_OUTPUT_BYTES` in total. Pass 0 for a
        run that keeps no history.

    Raises
    ------
    InputError
        A grid of more than :data:`MAX_GRID_POINTS` points, or stored histories
        beyond :data:`MAX_OUTPUT_BYTES`; the message says what they would need.
    """
    t_end = np.asarray(t_end, dtype=float)
    dt_out = np.asarray(dt_out, dtype=float)
    ratio = t_end / dt_out
    if np.any(dt_out > t_end):
        raise InputError(f"The parameter 'dt_out' must not exceed 't_end' ({np.max(dt_out):g} > {np.min(t_end):g}).")
    big = float(np.max(ratio))
    if not big + 1 <= MAX_GRID_POINTS:
        raise InputError(f"The output grid t_end / dt_out = {big:.3g} points exceeds the limit of "
                         f"{MAX_GRID_POINTS:.0e} points per run; raise 'dt_out' or shorten 't_end'.")
    n = (np.floor(ratio + 1e-9) + 1).astype(np.int64)
    kept = n if stored is None else np.asarray(stored)
    need = float(np.sum(kept, dtype=float)) * _ki.N_OUT * 8
    if need > MAX_OUTPUT_BYTES:
        what = "the stored histories" if runs > 1 else f"the output ({int(np.max(n)):,} points)"
        raise InputError(f"The output grid is too large: {what} would need {_fmt_bytes(need)} of memory "
                         f"(limit {_fmt_bytes(MAX_OUTPUT_BYTES)}); raise 'dt_out' or shorten 't_end'.")
    return n


def _grid(t_end: float, dt_out: float) -> int:
    t_end = positive("t_end", t_end)
    dt_out = positive("dt_out", dt_out)
    ratio = t_end / dt_out
    if dt_out <= t_end and ratio + 1 <= MAX_GRID_POINTS and (ratio + 1) * _ki.N_OUT * 8 <= MAX_OUTPUT_BYTES:
        return int(math.floor(ratio + 1e-9)) + 1  # within the limits (the common case, without NumPy)
    return int(grid_points(t_end, dt_out))


def _output_times(t_eval, t_end: float) -> np.ndarray:
    """``t_eval`` as the kernel's output times, refusing what is not strictly increasing in ``[0, t_end]``."""
    try:
        times = np.array(t_eval, dtype=float) if np.ndim(t_eval) == 1 else None
    except (TypeError, ValueError):
        times = None
    if times is None or times.size == 0 or not np.all(np.isfinite(times)):
        raise InputError("The parameter 't_eval' must be a non-empty 1-D sequence of finite times, s.")
    if times[0] < 0.0 or times[-1] > t_end or np.any(np.diff(times) <= 0.0):
        raise InputError(f"The parameter 't_eval' must be strictly increasing within [0, t_end] = [0, {t_end:g}] s.")
    if times.size * _ki.N_OUT * 8 > MAX_OUTPUT_BYTES:
        raise InputError(f"The parameter 't_eval' holds {times.size:,} times: the output would need "
                         f"{_fmt_bytes(times.size * _ki.N_OUT * 8)} of memory (limit {_fmt_bytes(MAX_OUTPUT_BYTES)}).")
    return np.ascontiguousarray(times)



#: Static equilibrium of Eq. 6-7, ``(x_s - x_u, x_u)`` in m, from ``(m_s, m_u, k_s, k_t, g,
#: f(0), x_r(0))``; scalars or NumPy arrays (one variant per element). The kernels' own
#: formula (:func:`quartercar.kernels.lti.equilibrium_offsets`), for sweeps and batches.
static_equilibrium = _lti.equilibrium_offsets.py_func

class _SigintWatcher:
    """Sets the abort flag of the kernel running in the main thread when SIGINT arrives.

    A compiled kernel does not return to the interpreter, so Python's SIGINT
    handler cannot run during it; but CPython's C-level handler writes the
    signal number to the wakeup fd (:func:`signal.set_wakeup_fd`) at once. This
    thread reads that pipe, sets ``info[..., INFO_ABORT]`` of the running kernel
    (which polls it every step and returns), and passes the bytes on to a wakeup
    fd that was set before (an event loop's).
    """

    def __init__(self) -> None:
        self.read_fd, self.write_fd = os.pipe()
        os.set_blocking(self.write_fd, False)
        self.forward = -1
        self.info = None
        threading.Thread(target=self._watch, name="quartercar-sigint", daemon=True).start()

    def _watch(self) -> None:
        while True:
            data = os.read(self.read_fd, 512)
            info = self.info
            if int(signal.SIGINT) in data and info is not None:
                info[..., _ki.INFO_ABORT] = 1.0
            if self.forward >= 0:
                try:
                    os.write(self.forward, data)
                except OSError:
                    pass


_WATCHER: _SigintWatcher | None = None


def run_interruptible(kernel, args: tuple, info: np.ndarray) -> None:
    """Call the compiled ``kernel(*args)`` so that Ctrl-C stops it within a step.

    In the main thread the kernel (which releases the GIL) runs with
    :class:`_SigintWatcher` armed on ``info``: on SIGINT the kernel returns
    early and Python's handler then raises KeyboardInterrupt as usual. Other
    threads, which signals never reach, call the kernel directly.
    """
    global _WATCHER
    if threading.current_thread() is not threading.main_thread():
        kernel(*args)
        return
    try:
        if _WATCHER is None:
            _WATCHER = _SigintWatcher()
        watcher = _WATCHER
        previous = signal.set_wakeup_fd(watcher.write_fd, warn_on_full_buffer=False)
    except (AttributeError, ValueError, OSError):  # no pipes as wakeup fds (Windows), a sub-interpreter
        kernel(*args)
        return
    if previous != watcher.write_fd:
        watcher.forward = previous
    watcher.info = info
    try:
        kernel(*args)
    finally:
        watcher.info = None
        if previous != watcher.write_fd:
            signal.set_wakeup_fd(previous)
            watcher.forward = -1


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
        k_s = car.k_s + getattr(damper, "rest_stiffness", 0.0)  # a damper's own spring (MR accumulator)
        defl, y[2] = static_equilibrium(car.m_s, car.m_u, k_s, car.k_t, gravity, damper.rest_force(),
                                        float(road.displacement(0.0)[0]))
        y[0] = y[2] + defl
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
    output: str = "grid",
    t_eval=None,
    progress: bool = False,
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
    label : str
        Name of the run in plots (default: the damper's name).
    output : {"grid", "final"}
        ``"grid"``: every quantity at ``t = 0, dt_out, 2 dt_out, ..`` up to
        ``t_end``. ``"final"``: only at ``t_end`` (one column; ``dt_out`` must
        then be left at its default), from the same steps.
    t_eval : array_like, optional
        Output times instead of the uniform grid, s: strictly increasing, within
        ``[0, t_end]``. Each point is evaluated from the dense output of the step
        that contains it (or, on an exact linear stretch, from the exact
        solution), as the uniform grid is; the steps do not depend on it. Not
        with ``output="final"`` or a ``dt_out``.
    progress : bool
        Report the simulated time on stderr while a run lasts longer than 2 s (a bar in a
        terminal, a line every 10 s elsewhere).

    Returns
    -------
    SimulationResult

    Raises
    ------
    SimulationError
        If the state becomes non-finite (the message says when and which state).
    """
    check_model(car, damper, road)
    solver = solver or _DEFAULT_SOLVER
    if output not in ("grid", "final"):
        raise InputError(f"The parameter 'output' must be 'grid' or 'final' (got {output!r}).")
    if not isinstance(progress, (bool, np.bool_)):
        raise InputError(f"The parameter 'progress' must be True or False (got {progress!r}).")
    first_stored = 0  # grid points before it are not kept
    times = _UNIFORM
    if t_eval is not None:
        if output != "grid":
            raise InputError("The parameter 't_eval' does not apply with output='final' (only t_end is kept).")
        if dt_out != 1e-3:
            raise InputError("The parameter 'dt_out' does not apply with t_eval (the output times are given).")
        times = _output_times(t_eval, positive("t_end", t_end))
        dt_out = t_end  # the kernel's scale of the end-point tolerance and the first step, as for output="final"
    if output == "final":
        if dt_out != 1e-3:
            raise InputError("The parameter 'dt_out' does not apply with output='final' (only t_end is kept).")
        dt_out = positive("t_end", t_end)
        first_stored = 1  # keep grid point 1 of [0, t_end]: the end
    n_out = _grid(t_end, dt_out) if t_eval is None else times.size
    grav = gravity_value(gravity)
    car.lift_off_check(grav)
    if y0 is None:
        y = initial_state(car, damper, road, initial, grav)
    else:
        y = np.asarray(y0, dtype=float)
        if y.shape != (4 + damper.n_states,) or not np.all(np.isfinite(y)):
            raise InputError(f"The parameter 'y0' must hold {4 + damper.n_states} finite numbers.")
    kind, law = damper.kernel_spec()
    law = _laws.as_kernel_params(kind, law)
    out = np.empty((_ki.N_OUT, n_out - first_stored))
    info = np.zeros(_ki.N_INFO)
    model = (car.as_array(), grav, kind, law, road.kernel_params(), road.breakpoints(), y)
    grid = (float(t_end), float(dt_out), n_out, first_stored, times)
    args = (model, grid, solver.kernel_args(), (0.0, float(t_end)), out, _NO_METRICS, info)
    if progress:
        with TimeProgress(lambda: float(info[_ki.INFO_NOW]), float(t_end), "simulate"):
            run_interruptible(_ki.integrate, args, info)
    else:
        run_interruptible(_ki.integrate, args, info)
    check_info(info)
    stats = {
        "accepted_steps": int(info[_ki.INFO_ACCEPTED]),
        "rejected_steps": int(info[_ki.INFO_REJECTED]),
        "segment_switches": int(info[_ki.INFO_SWITCHES]),
        "mode_switches": int(info[_ki.INFO_MODE_SWITCHES]),
    }
    res = run_result(out, stats, label, car, damper, grav)
    return res if t_eval is not None else res._on_grid()


def check_model(car: QuarterCar, damper: Damper, road: Road) -> None:
    """Refuse a ``car``, ``damper`` or ``road`` that is not the package's object (one line
    naming the parameter): the check of every engine that runs the model."""
    if not isinstance(car, QuarterCar):
        raise InputError("The parameter 'car' must be a QuarterCar.")
    if not isinstance(damper, Damper):
        raise InputError("The parameter 'damper' must be a damper law from quartercar.dampers.")
    if not isinstance(road, Road):
        raise InputError("The parameter 'road' must be a Road from quartercar.roads.")


def run_result(data: np.ndarray, stats: dict, label: str, car: QuarterCar, damper: Damper,
               grav: float) -> SimulationResult:
    """The :class:`SimulationResult` of a run of ``car`` with ``damper`` at gravity ``grav``
    (m/s^2): labelled with the damper's name unless ``label`` is given; static load
    ``(m_s + m_u) g`` (standard gravity for a run without gravity)."""
    res = SimulationResult(data, stats, label or getattr(damper, "name", ""),
                           (car.m_s + car.m_u) * (grav if grav > 0.0 else STANDARD_GRAVITY), grav)
    res._events = car.has_stops_or_lift_off
    return res


def _component(comp: int) -> str:
    if comp < 0:
        return "a metric (non-finite)"
    if comp == _ki.COMPONENT_BODY_ACC:
        return f"body_acc (limit {_ki.LIMIT_ACCELERATION:g} m/s^2)"
    if comp == _ki.COMPONENT_WHEEL_ACC:
        return f"wheel_acc (limit {_ki.LIMIT_ACCELERATION:g} m/s^2)"
    if comp < 4:
        lim, unit = (_ki.LIMIT_VELOCITY, "m/s") if comp & 1 else (_ki.LIMIT_DISPLACEMENT, "m")
        return f"{STATE_NAMES[comp]} (limit {lim:g} {unit})"
    return f"damper state {comp - 4}"


def failure_reason(info: np.ndarray) -> str:
    """One sentence for a failed kernel status vector (empty if the run succeeded)."""
    status = int(info[_ki.INFO_STATUS])
    if status == _ki.STATUS_OK:
        return ""
    t = f"t = {float(info[_ki.INFO_T]):.6g} s"
    comp = int(info[_ki.INFO_COMPONENT])
    if status == _ki.STATUS_NONFINITE:
        return (f"The state became non-finite at {t} in {_component(comp)}; check the parameters "
                "(e.g. a damper law that injects energy).")
    if status == _ki.STATUS_DIVERGED:
        return (f"The run diverged at {t}: {_component(comp)} left the physical range; check the parameters "
                "(masses, stiffnesses, damping, gravity, initial state).")
    if status == _ki.STATUS_MAXSTEPS:
        return f"Too many steps (more than SolverOptions.max_steps; stopped at {t})."
    if status == _ki.STATUS_CHATTER:
        return (f"The damper velocity switched band {int(info[_ki.INFO_SWITCHES]):,} times by {t} (more than "
                f"{_ki.SWITCH_ALLOWANCE:,} + {_ki.SWITCH_RATE:,.0f} per second): it chatters on a band edge.")
    if status == _ki.STATUS_STEPSIZE:
        return (f"The step size fell below {_ki.MIN_STEP_REL:g} s at {t}: the system is too stiff for the "
                "explicit integrator; check the stiffnesses and damping (or use fixed_step).")
    if status == _ki.STATUS_ABORTED:
        return f"The run was interrupted at {t}."
    return f"The kernel reported status {status} at {t}."


def check_info(info: np.ndarray) -> None:
    """Raise :class:`SimulationError` for a failed kernel status vector."""
    reason = failure_reason(info)
    if reason:
        raise SimulationError(reason)

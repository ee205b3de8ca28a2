"""Frequency-domain analysis of the quarter car (paper Eq. 12-13, Fig. 10).

* Modes: :func:`linear_modes` (damped eigen-analysis of Eq. 6-7 with
  ``f = c_s v``), :func:`undamped_modes` (``det(K - w^2 M) = 0``), and
  :meth:`QuarterCar.paper_natural_frequencies` (Eq. 12-13 as printed);
  :func:`equivalent_damping` of a nonlinear law at a velocity amplitude.
* Linear FRF from the state space: :func:`frf_linear`; interop with
  :func:`linear_statespace` (``scipy.signal.StateSpace``) and
  :func:`to_control` (python-control, optional).
* Nonlinear laws: :func:`amplitude_spectrum` of any simulated response,
  :func:`stepped_sine` (describing-function FRF at a road amplitude, all
  frequencies in one :func:`~quartercar.batch.simulate_batch` call),
  :func:`random_frf` (H1 estimate from a broadband random road, Welch) and
  :func:`frf_equivalent_linear` (first harmonic balance with ``c_eq``, a
  quick approximation for smooth memoryless laws).
* :func:`paper_fig10`: the paper's Fig. 10 for a scenario.

Every FRF is a :class:`FrequencyResponse`: complex gains of the outputs
:data:`OUTPUTS` per metre of road displacement, as a function of frequency.
The phase is that of the output relative to the road displacement.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .dampers.base import Damper, MemorylessDamper
from .dampers.linear import Linear
from .errors import InputError, positive, real
from .vehicle import QuarterCar

#: outputs of every FRF (gain per metre of road displacement)
OUTPUTS = ("body_acc", "body_disp", "susp_defl", "wheel_acc", "tyre_force")
#: units of the gain of each output
GAIN_UNITS = {
    "body_acc": "(m/s^2)/m",
    "body_disp": "m/m",
    "susp_defl": "m/m",
    "wheel_acc": "(m/s^2)/m",
    "tyre_force": "N/m",
}
LABELS = {
    "body_acc": "Body acceleration",
    "body_disp": "Body displacement",
    "susp_defl": "Suspension deflection",
    "wheel_acc": "Unsprung mass acceleration",
    "tyre_force": "Tyre force",
}
#: the FRF methods of :func:`frf` and ``quartercar frf``
METHODS = ("analytic", "stepped-sine", "random", "equivalent-linear")
#: fewest frequencies of a grid
MIN_POINTS = 3


# -- modes ---------------------------------------------------------------------------------------------------------
def linear_modes(car: QuarterCar, c_s: float):
    """Damped modes of the linear quarter car (Eq. 6-7 with ``f = c_s v``).

    Eigenvalues ``lambda = -zeta w_n +- i w_n sqrt(1 - zeta^2)`` of the state
    matrix ``A`` of :meth:`QuarterCar.state_matrices`.

    Parameters
    ----------
    car : QuarterCar
    c_s : float
        Linear damping coefficient, N s/m.

    Returns
    -------
    pandas.DataFrame
        One row per mode (body first, then wheel hop) with
        ``undamped_hz`` (``|lambda| / 2 pi``), ``damped_hz``
        (``Im(lambda) / 2 pi``), ``damping_ratio`` (``-Re(lambda)/|lambda|``),
        ``decay_rate`` (``-Re(lambda)``, 1/s), and the complex mode shape as
        ``wheel_over_body`` (``|x_u / x_s|``) and ``wheel_phase_deg``
        (phase of ``x_u`` relative to ``x_s``, degrees). Overdamped modes
        (real eigenvalues) have ``damped_hz = 0``.

    Notes
    -----
    With ``c_s > 0`` the damping is not proportional, so ``undamped_hz``
    differs slightly from the frequencies of :func:`undamped_modes`; both
    agree at ``c_s = 0``.
    """
    import pandas as pd

    a, _ = car.state_matrices(c_s)
    lam, vec = np.linalg.eig(a)
    order = np.argsort(np.abs(lam))
    rows = []
    seen: list[complex] = []
    for i in order:
        lm = lam[i]
        if lm.imag < 0 or any(np.isclose(lm, s) for s in seen):
            continue
        seen.append(lm)
        wn = abs(lm)
        v = vec[:, i]
        ratio = v[2] / v[0] if abs(v[0]) > 0 else np.inf
        rows.append(
            {
                "undamped_hz": wn / (2 * np.pi),
                "damped_hz": abs(lm.imag) / (2 * np.pi),
                "damping_ratio": -lm.real / wn,
                "decay_rate": -lm.real,
                "wheel_over_body": abs(ratio),
                "wheel_phase_deg": float(np.degrees(np.angle(ratio))) if np.isfinite(ratio) else np.nan,
            }
        )
    df = pd.DataFrame(rows)
    df.insert(0, "mode", ["body", "wheel hop"][: len(df)] + [f"mode {k}" for k in range(2, len(df))])
    return df


def undamped_modes(car: QuarterCar):
    """Undamped natural frequencies and mode shapes: ``(K - w^2 M) phi = 0``.

    ``M = diag(m_s, m_u)``, ``K = [[k_s, -k_s], [-k_s, k_s + k_t]]``
    (Eq. 6-7 without damper and tyre damping), solved with
    :func:`scipy.linalg.eigh`.

    Returns
    -------
    pandas.DataFrame
        ``mode`` (body, wheel hop), ``hz`` (natural frequency, Hz),
        ``wheel_over_body`` (signed shape ratio ``phi_u / phi_s``: positive =
        in phase) and ``paper_hz`` (Eq. 12-13 as printed, for comparison).
    """
    import pandas as pd
    from scipy.linalg import eigh

    m = np.diag([car.m_s, car.m_u])
    k = np.array([[car.k_s, -car.k_s], [-car.k_s, car.k_s + car.k_t]])
    w2, phi = eigh(k, m)
    return pd.DataFrame(
        {
            "mode": ["body", "wheel hop"],
            "hz": np.sqrt(w2) / (2 * np.pi),
            "wheel_over_body": phi[1] / phi[0],
            "paper_hz": car.paper_natural_frequencies(),
        }
    )


def equivalent_damping(damper: Damper, velocity_amplitude) -> np.ndarray:
    """Energy-equivalent linear damping of a law at a damper velocity amplitude.

    For a sinusoidal damper motion ``v(t) = V cos(w t)`` (stroke amplitude
    ``X = V / w``), ``c_eq`` is the linear coefficient that dissipates the
    same energy per cycle ``E = oint f dx``::

        c_eq = E / (pi w X^2) = (1 / (pi V)) int_0^{2 pi} f(V cos th) cos th dth

    which is also the first Fourier (describing-function) coefficient of the
    force. For a memoryless law it does not depend on ``w``. Checks: a
    :class:`~quartercar.dampers.Linear` gives ``c``; Eq. 1-2 below the
    0.2 m/s breakpoint give ``(c_r1 + c_c1) / 2``; a polynomial (Eq. 4) gives
    ``a_1 + 3/4 a_3 V^2 + 5/8 a_5 V^4 + ...`` (even terms dissipate nothing).

    Parameters
    ----------
    damper : MemorylessDamper
        A law ``f(v)``; laws with internal state (hysteresis) are refused,
        their ``c_eq`` depends on frequency and needs a simulated cycle.
    velocity_amplitude : float or array_like
        ``V``, m/s (> 0).

    Returns
    -------
    ndarray
        ``c_eq``, N s/m, the shape of ``velocity_amplitude``.
    """
    from scipy.integrate import quad

    if not isinstance(damper, MemorylessDamper):
        raise InputError("The parameter 'damper' must be a memoryless law f(v) for equivalent_damping "
                         "(a law with internal state has a frequency-dependent c_eq).")
    v_amp = np.asarray(velocity_amplitude, dtype=float)
    if not np.all(np.isfinite(v_amp)) or not np.all(v_amp > 0):
        raise InputError("The parameter 'velocity_amplitude' must be positive and finite.")
    bp = damper.segments()[0]
    out = np.empty(v_amp.shape)
    for idx, vv in np.ndenumerate(v_amp):
        # the band edges inside [-V, V] are kinks/jumps of the integrand: tell quad where they are
        kinks = [math.acos(b / vv) for b in bp if abs(b) < vv]
        val, _ = quad(lambda th: float(damper.force(vv * math.cos(th))) * math.cos(th), 0.0, math.pi,
                      points=kinks or None, limit=200, epsabs=0.0, epsrel=1e-10)
        out[idx] = 2.0 * val / (math.pi * vv)  # the integrand is symmetric about th = pi
    return out


# -- the frequency grid --------------------------------------------------------------------------------------------
def frequency_grid(f_min: float = 0.5, f_max: float = 20.0, points: int = 200, spacing: str = "log") -> np.ndarray:
    """A frequency grid, Hz: ``points`` values from ``f_min`` to ``f_max``.

    Parameters
    ----------
    f_min, f_max : float
        Hz, ``0 < f_min < f_max``.
    points : int
        Number of frequencies (>= 3).
    spacing : {"log", "linear"}
    """
    f_min = positive("f_min", f_min)
    f_max = positive("f_max", f_max)
    if not f_min < f_max:
        raise InputError(f"The parameter 'f_min' must be smaller than 'f_max' (got {f_min:g} >= {f_max:g}).")
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) or points < MIN_POINTS:
        raise InputError(f"The parameter 'points' must be an integer of at least {MIN_POINTS} (got {points!r}).")
    if spacing == "log":
        return np.geomspace(f_min, f_max, int(points))
    if spacing == "linear":
        return np.linspace(f_min, f_max, int(points))
    raise InputError(f"The parameter 'spacing' must be 'log' or 'linear' (got {spacing!r}).")


def _freqs(freq_hz) -> np.ndarray:
    f = np.atleast_1d(np.asarray(freq_hz, dtype=float))
    if f.ndim != 1 or f.size == 0 or not np.all(np.isfinite(f)) or not np.all(f > 0):
        raise InputError("The parameter 'freq_hz' must be a 1-D array of positive, finite frequencies (Hz).")
    return f


# -- the result object ---------------------------------------------------------------------------------------------
@dataclass
class FrequencyResponse:
    """Complex gains of the outputs per metre of road displacement.

    Attributes
    ----------
    freq_hz : ndarray, shape (n,)
        Frequencies, Hz.
    response : dict of str -> complex ndarray, shape (n,)
        ``H_q(f) = Y_q / X_r`` for ``q`` in :data:`OUTPUTS`; units in
        :data:`GAIN_UNITS`.
    method : str
        ``"analytic"``, ``"stepped-sine"`` or ``"random"``.
    amplitude : float or None
        Road amplitude of the run, m (sine amplitude for stepped sine, RMS for
        random; None for the amplitude-independent analytic FRF).
    extra : dict of str -> ndarray
        Per-frequency side results: ``<q>_thd`` (stepped sine: RMS of the
        harmonics 2, 3, ... over the fundamental) or ``<q>_coherence``
        (random).
    """

    freq_hz: np.ndarray
    response: dict
    method: str = "analytic"
    amplitude: float | None = None
    label: str = ""
    extra: dict = field(default_factory=dict)

    def gain(self, q: str = "body_acc") -> np.ndarray:
        """``|H_q|`` (units :data:`GAIN_UNITS`)."""
        return np.abs(self._h(q))

    def phase_deg(self, q: str = "body_acc", unwrap: bool = False) -> np.ndarray:
        """Phase of output ``q`` relative to the road displacement, degrees."""
        ph = np.angle(self._h(q))
        return np.degrees(np.unwrap(ph) if unwrap else ph)

    def _h(self, q: str) -> np.ndarray:
        if q not in self.response:
            raise InputError(f"The parameter 'quantity' must be one of {', '.join(self.response)} (got {q!r}).")
        return self.response[q]

    def peak(self, q: str = "body_acc", f_range: tuple[float, float] | None = None) -> tuple[float, float]:
        """Frequency (Hz) and gain of the largest gain of ``q`` on the grid (within ``f_range``)."""
        mask = np.ones(self.freq_hz.shape, bool) if f_range is None else (
            (self.freq_hz >= f_range[0]) & (self.freq_hz <= f_range[1]))
        if not mask.any():
            raise InputError(f"The parameter 'f_range' {f_range!r} holds no frequency of the grid.")
        g = np.where(mask, self.gain(q), -np.inf)
        i = int(np.argmax(g))
        return float(self.freq_hz[i]), float(g[i])

    def to_frame(self):
        """``freq_hz``, then ``<q>_gain`` and ``<q>_phase_deg`` per output, then the extras."""
        import pandas as pd

        cols = {"freq_hz": self.freq_hz}
        for q in self.response:
            cols[f"{q}_gain"] = self.gain(q)
            cols[f"{q}_phase_deg"] = self.phase_deg(q)
        cols.update(self.extra)
        return pd.DataFrame(cols)

    def plot(self, quantities=("body_acc", "susp_defl"), axes=None, phase: bool = True, **kwargs):
        """Bode plot: gain (log-log) and, if ``phase``, phase (deg) against frequency (Hz, log).

        ``axes`` from an earlier call overlays several responses. Returns the
        axes array, shape (2 or 1, len(quantities)).
        """
        import matplotlib.pyplot as plt

        rows = 2 if phase else 1
        if axes is None:
            fig, axes = plt.subplots(rows, len(quantities), sharex=True, squeeze=False,
                                     figsize=(5.2 * len(quantities), 3.0 * rows))
        axes = np.asarray(axes).reshape(rows, len(quantities))
        label = kwargs.pop("label", self.label or self.method)
        for j, q in enumerate(quantities):
            ax = axes[0, j]
            ax.loglog(self.freq_hz, self.gain(q), label=label, **kwargs)
            ax.set_ylabel(f"{LABELS[q]} gain [{GAIN_UNITS[q]}]")
            ax.grid(True, which="both", alpha=0.3)
            if phase:
                axes[1, j].semilogx(self.freq_hz, self.phase_deg(q, unwrap=True), label=label, **kwargs)
                axes[1, j].set_ylabel(f"{LABELS[q]} phase [deg]")
                axes[1, j].grid(True, which="both", alpha=0.3)
            axes[-1, j].set_xlabel("Frequency [Hz]")
        axes[0, 0].legend(fontsize="small")
        return axes


# -- linear model: FRF and state space -----------------------------------------------------------------------------
def _output_matrices(car: QuarterCar, c_s: float):
    """``y = C x + D0 x_r + D1 x_r'`` for :data:`OUTPUTS` with the state of :meth:`QuarterCar.state_matrices`."""
    a, b = car.state_matrices(c_s)
    kt, ct = car.k_t, car.c_t
    c = np.array([a[1], [1.0, 0, 0, 0], [1.0, 0, -1.0, 0], a[3], [0, 0, -kt, -ct]])
    d0 = np.array([b[1, 0], 0.0, 0.0, b[3, 0], kt])
    d1 = np.array([b[1, 1], 0.0, 0.0, b[3, 1], ct])
    return a, b, c, d0, d1


def _linear_c(damper) -> float:
    if isinstance(damper, Linear):
        return damper.c
    if isinstance(damper, Damper):
        raise InputError("The analytic FRF needs a linear damper (the parameter 'damper' is "
                         f"{type(damper).__name__}); use method 'stepped-sine' or 'random' for nonlinear laws.")
    return float(real("c_s", damper))


def frf_linear(car: QuarterCar, c_s, freq_hz) -> FrequencyResponse:
    """Analytic FRF of the linear quarter car from its state space (Eq. 6-7, ``f = c_s v``).

    With ``x' = A x + B [x_r, x_r']`` (:meth:`QuarterCar.state_matrices`)
    and ``x_r = X e^{s t}``, the road enters as ``(B_0 + s B_1) X`` (the
    ``B_1`` column carries the tyre damping ``c_t``), so::

        H(s) = C (s I - A)^{-1} (B_0 + s B_1) + D_0 + s D_1,   s = i 2 pi f

    Parameters
    ----------
    car : QuarterCar
    c_s : float or Linear
        Linear damping coefficient, N s/m.
    freq_hz : array_like
        Frequencies, Hz.

    Returns
    -------
    FrequencyResponse
        ``method="analytic"``.
    """
    c_s = _linear_c(c_s)
    f = _freqs(freq_hz)
    y = _frf_many(car, np.full(f.shape, c_s), f)
    return FrequencyResponse(f, {q: y[:, i] for i, q in enumerate(OUTPUTS)}, "analytic", None,
                             f"linear c_s={c_s:g} N s/m")


def frf_equivalent_linear(car: QuarterCar, damper: MemorylessDamper, freq_hz, amplitude: float = 0.01, *,
                          tol: float = 1e-9, max_iter: int = 500) -> FrequencyResponse:
    """First-harmonic-balance FRF of a memoryless law: the linear FRF with ``c_eq`` at its own amplitude.

    At each frequency, solve the fixed point ``c = c_eq(V)`` with
    ``V = 2 pi f a |H_defl(f; c)|`` the damper velocity amplitude of the
    linear car with damping ``c`` under a road sine of amplitude ``a``
    (:func:`equivalent_damping`, :func:`frf_linear`), by damped iteration
    from ``c_eq`` at 0.1 m/s on a table of ``c_eq`` (300 log-spaced
    amplitudes, 1e-4 to 5 m/s, linear in ``log V``). A quick approximation
    of :func:`stepped_sine` that ignores the harmonics and the mean (jacking)
    a nonlinear law makes. Measured against :func:`stepped_sine` (Table 1
    car, 0.5-20 Hz): Eq. 5's polynomial within 0.1 % (2 mm road amplitude)
    and 0.8 % (1 cm); Eq. 1-2 continuous form within 1 % and 4 %; the
    proportional form, whose force jumps at 0.2 m/s, 13-37 % (2 mm) and
    5 % (1 cm) -- do not use it there.

    Returns
    -------
    FrequencyResponse
        ``method="equivalent-linear"``, with ``extra["c_eq"]`` (N s/m) and
        ``extra["damper_vel_amplitude"]`` (m/s).
    """
    if not isinstance(damper, MemorylessDamper):
        raise InputError("The parameter 'damper' must be a memoryless law f(v) for the equivalent-linear FRF.")
    f = _freqs(freq_hz)
    amplitude = positive("amplitude", amplitude)
    w = 2 * np.pi * f
    v_tab = np.geomspace(1e-4, 5.0, 300)
    c_tab = equivalent_damping(damper, v_tab)

    def c_eq(v):
        return np.interp(np.log(np.clip(v, v_tab[0], v_tab[-1])), np.log(v_tab), c_tab)

    c = np.full(f.size, float(equivalent_damping(damper, 0.1)))
    for _ in range(max_iter):
        v = w * amplitude * np.abs(_frf_many(car, c, f)[:, OUTPUTS.index("susp_defl")])
        c_new = c_eq(v)
        if np.max(np.abs(c_new - c) / np.maximum(c_new, 1e-9)) < tol:
            c = c_new
            break
        c = 0.5 * (c + c_new)
    else:
        raise RuntimeError("frf_equivalent_linear: the fixed point c = c_eq(V) did not converge")
    y = _frf_many(car, c, f)
    return FrequencyResponse(f, {q: y[:, i] for i, q in enumerate(OUTPUTS)}, "equivalent-linear", amplitude,
                             getattr(damper, "name", ""), {"c_eq": c, "damper_vel_amplitude": v})


def _frf_many(car: QuarterCar, c_s: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Linear FRF (n, len(OUTPUTS)) with its own damping ``c_s[i]`` at each frequency ``f[i]``."""
    a0, b, c0, d0, d1 = _output_matrices(car, 0.0)
    a1 = _output_matrices(car, 1.0)[0] - a0  # A and C are affine in c_s
    c1 = _output_matrices(car, 1.0)[2] - c0
    s = 2j * np.pi * f
    cs = np.broadcast_to(np.asarray(c_s, dtype=float), f.shape)
    a = a0[None] + cs[:, None, None] * a1[None]
    cm = c0[None] + cs[:, None, None] * c1[None]
    rhs = b[:, 0][None, :] + s[:, None] * b[:, 1][None, :]
    x = np.linalg.solve(s[:, None, None] * np.eye(4) - a, rhs[..., None])  # (n, 4, 1)
    return (cm @ x)[..., 0] + d0[None, :] + s[:, None] * d1[None, :]


def linear_statespace(car: QuarterCar, c_s, input: str = "road_displacement"):
    """The linear quarter car as a :class:`scipy.signal.StateSpace`.

    Outputs, in order, :data:`OUTPUTS`: body acceleration (m/s^2), body
    displacement (m), suspension deflection (m), unsprung mass acceleration
    (m/s^2), tyre force (N).

    Parameters
    ----------
    car : QuarterCar
    c_s : float or Linear
        N s/m.
    input : {"road_displacement", "road_velocity"}
        ``"road_displacement"``: input ``x_r`` (m), state
        ``[x_s, x_s', x_u, x_u']``; needs ``c_t = 0`` (with tyre damping the
        tyre force has a ``c_t x_r'`` term, not a proper state space).
        ``"road_velocity"``: input ``x_r'`` (m/s), state
        ``[x_s, x_s', x_u, x_u', x_r]``, valid for any ``c_t``; the FRF per
        unit road displacement is then ``H(s) s``.
    """
    from scipy.signal import StateSpace

    return StateSpace(*_ss_matrices(car, _linear_c(c_s), input))


def _ss_matrices(car: QuarterCar, c_s: float, input: str):
    a, b, c, d0, d1 = _output_matrices(car, c_s)
    if input == "road_displacement":
        if car.c_t != 0.0:
            raise InputError("The parameter 'input' cannot be 'road_displacement' with tyre damping c_t > 0 "
                             "(improper transfer); use 'road_velocity'.")
        return a, b[:, :1], c, d0[:, None]
    if input == "road_velocity":
        a5 = np.zeros((5, 5))
        a5[:4, :4] = a
        a5[:4, 4] = b[:, 0]  # x_r is the 5th state, x_r' the input
        b5 = np.zeros((5, 1))
        b5[:4, 0] = b[:, 1]
        b5[4, 0] = 1.0
        c5 = np.column_stack([c, d0])
        return a5, b5, c5, d1[:, None]
    raise InputError(f"The parameter 'input' must be 'road_displacement' or 'road_velocity' (got {input!r}).")


def to_control(car: QuarterCar, c_s, input: str = "road_displacement"):
    """The linear quarter car as a python-control ``StateSpace`` (``pip install control``).

    Same matrices, inputs and outputs as :func:`linear_statespace`, with the
    signals named.
    """
    try:
        import control
    except ImportError:
        raise InputError("python-control is not installed: 'pip install control' (or quartercar[control]).") \
            from None
    a, b, c, d = _ss_matrices(car, _linear_c(c_s), input)
    states = ["x_s", "x_s_dot", "x_u", "x_u_dot"] + (["x_r"] if input == "road_velocity" else [])
    return control.ss(a, b, c, d, inputs=["x_r" if input == "road_displacement" else "x_r_dot"],
                      outputs=list(OUTPUTS), states=states, name="quartercar")


# -- amplitude spectrum of a simulated response --------------------------------------------------------------------
@dataclass
class Spectrum:
    """Single-sided amplitude spectra of simulated responses.

    ``amplitude[q]`` is in the unit of the quantity (m/s^2, m, N...): a
    sinusoid of amplitude ``A`` at a bin frequency gives ``A`` at that bin
    (the window's coherent gain is divided out).
    """

    freq_hz: np.ndarray
    amplitude: dict
    window: str = "hann"
    label: str = ""

    def to_frame(self):
        """``freq_hz`` and ``<q>_amplitude`` columns."""
        import pandas as pd

        return pd.DataFrame({"freq_hz": self.freq_hz, **{f"{q}_amplitude": a for q, a in self.amplitude.items()}})

    def plot(self, quantities=None, axes=None, f_range: tuple[float, float] | None = (0.1, 30.0), **kwargs):
        """Amplitude against frequency (log axes), one panel per quantity."""
        import matplotlib.pyplot as plt

        from .simulate import LABELS as QL, UNITS

        quantities = tuple(quantities or self.amplitude)
        if axes is None:
            fig, axes = plt.subplots(len(quantities), 1, sharex=True, squeeze=False,
                                     figsize=(7, 2.6 * len(quantities)))
        axes = np.asarray(axes).ravel()
        m = np.ones(self.freq_hz.shape, bool) if f_range is None else (
            (self.freq_hz >= f_range[0]) & (self.freq_hz <= f_range[1]))
        label = kwargs.pop("label", self.label or None)
        for ax, q in zip(axes, quantities):
            ax.loglog(self.freq_hz[m], self.amplitude[q][m], label=label, **kwargs)
            ax.set_ylabel(f"{QL[q]} amplitude [{UNITS[q]}]")
            ax.grid(True, which="both", alpha=0.3)
        axes[-1].set_xlabel("Frequency [Hz]")
        return axes


def amplitude_spectrum(result, quantities=("body_acc", "susp_defl"), window: str = "hann",
                       t_range: tuple[float, float] | None = None, detrend: bool = True,
                       pad_to: int | None = None) -> Spectrum:
    """Amplitude spectrum (FFT) of a simulated response, as the paper did from its bump runs.

    ``A(f_k) = 2 |sum_n w_n x_n e^{-i 2 pi k n / N}| / sum_n w_n`` (``numpy.fft.rfft``,
    window from :func:`scipy.signal.get_window`); DC and Nyquist are not doubled.

    Parameters
    ----------
    result : SimulationResult
        Any run (uniform output grid).
    quantities : sequence of str
        Result arrays (``body_acc``, ``susp_defl``, ``road``...).
    window : str
        Any :func:`scipy.signal.get_window` name (``"boxcar"`` for none,
        ``"hann"``, ``"flattop"``...). A transient that has died out within
        the record is best taken with ``"boxcar"``.
    t_range : (t0, t1), optional
        Part of the record to transform, s (default all).
    detrend : bool
        Remove the mean first.
    pad_to : int, optional
        Zero-pad to this many samples (finer frequency spacing; no new information).
    """
    from scipy.signal import get_window

    t = np.asarray(result.t)
    mask = np.ones(t.shape, bool) if t_range is None else (t >= t_range[0] - 1e-12) & (t <= t_range[1] + 1e-12)
    n = int(mask.sum())
    if n < 4:
        raise InputError("The parameter 't_range' must hold at least 4 output samples.")
    dt = float(np.mean(np.diff(t[mask])))
    try:
        w = get_window(window, n, fftbins=True)
    except (ValueError, TypeError):
        raise InputError(f"The parameter 'window' must be a scipy.signal window name (got {window!r}).") from None
    nfft = n if pad_to is None else int(pad_to)
    if nfft < n:
        raise InputError(f"The parameter 'pad_to' must be at least the record length ({n}).")
    freq = np.fft.rfftfreq(nfft, dt)
    amp = {}
    for q in quantities:
        x = np.asarray(getattr(result, q))[mask]
        if detrend:
            x = x - x.mean()
        a = 2.0 * np.abs(np.fft.rfft(x * w, nfft)) / w.sum()
        a[0] /= 2.0
        if nfft % 2 == 0:
            a[-1] /= 2.0
        amp[q] = a
    return Spectrum(freq, amp, window, getattr(result, "label", ""))


# -- stepped sine (describing-function FRF) ------------------------------------------------------------------------
def settle_time(car: QuarterCar, damper: Damper, decay: float = 1e-6, t_max: float = 60.0) -> float:
    """Time for the free transient to decay by ``decay``, s (used by :func:`stepped_sine`).

    ``ln(1/decay) / sigma`` with ``sigma`` the slowest modal decay rate of
    the linear car with the law's smallest energy-equivalent damping over
    velocity amplitudes 1 mm/s-2 m/s (:func:`equivalent_damping`), bounded by
    ``[2, t_max]``. Laws with internal state get ``t_max``.
    """
    if isinstance(damper, Linear):
        c_ref = damper.c
    elif isinstance(damper, MemorylessDamper):
        c_ref = float(np.min(equivalent_damping(damper, np.geomspace(1e-3, 2.0, 24))))
    elif getattr(damper, "backbone", None) is not None:
        # hysteresis laws built on a backbone law: the backbone's damping sets the decay
        from .dampers import Polynomial

        c_ref = float(np.min(equivalent_damping(Polynomial(damper.backbone), np.geomspace(1e-3, 2.0, 24))))
    else:
        return t_max
    if c_ref <= 0:
        return t_max
    sigma = float(linear_modes(car, c_ref)["decay_rate"].min())
    return float(np.clip(math.log(1.0 / decay) / sigma, 2.0, t_max)) if sigma > 0 else t_max


def stepped_sine(
    car: QuarterCar,
    damper: Damper,
    freq_hz,
    amplitude: float = 0.01,
    *,
    samples_per_period: int = 64,
    measure_periods: int = 4,
    settle: float | None = None,
    min_settle_periods: int = 10,
    solver=None,
    progress: bool = False,
    on_error: str = "raise",
) -> FrequencyResponse:
    """Describing-function FRF: drive the road with a sine at each frequency, keep the fundamental.

    For each ``f``: road ``x_r = a sin(2 pi f t)`` (:func:`quartercar.roads.sine`)
    from rest; run ``n_s`` whole periods to let the transient decay (at least
    ``settle`` seconds and ``min_settle_periods`` periods), then keep
    ``measure_periods`` whole periods sampled ``samples_per_period`` times per
    period. The fundamental of each output and of the road is the FFT bin of
    the drive frequency over those whole periods (exact for a periodic
    response: the mean and the harmonics fall in other bins); the gain is the
    ratio of the two. All frequencies run in one
    :func:`~quartercar.batch.simulate_batch` call (same compiled kernel, in
    parallel; no Python loop over time steps).

    For a nonlinear law the result depends on ``amplitude`` and the ratio of
    the harmonics to the fundamental is returned as ``extra["<q>_thd"]``.

    Parameters
    ----------
    car : QuarterCar
    damper : Damper
        Any law, with or without internal state.
    freq_hz : array_like
        Frequencies, Hz.
    amplitude : float
        Road sine amplitude, m (> 0).
    samples_per_period : int
        Output samples per period (>= 8).
    measure_periods : int
        Whole periods analysed (>= 1).
    settle : float, optional
        Settling time, s (default :func:`settle_time`).
    min_settle_periods : int
        Fewest settling periods.
    solver : SolverOptions, optional
    progress : bool
        A tqdm progress bar (stderr) over chunks of frequencies.
    on_error : {"raise", "nan"}
        A run that fails (e.g. Eq. 5's polynomial, whose ``-77.14 v^4`` term
        injects energy above a few m/s, at large amplitude near wheel hop)
        raises :class:`~quartercar.errors.SimulationError` naming the
        frequencies, or gives NaN there (``extra["failed"]`` is True).
    """
    from . import roads
    from .batch import simulate_batch
    from .errors import SimulationError
    from .kernels import integrator as _ki

    f = _freqs(freq_hz)
    amplitude = positive("amplitude", amplitude)
    if not (isinstance(samples_per_period, (int, np.integer)) and samples_per_period >= 8):
        raise InputError(f"The parameter 'samples_per_period' must be an integer >= 8 (got {samples_per_period!r}).")
    if not (isinstance(measure_periods, (int, np.integer)) and measure_periods >= 1):
        raise InputError(f"The parameter 'measure_periods' must be an integer >= 1 (got {measure_periods!r}).")
    settle = settle_time(car, damper) if settle is None else positive("settle", settle)
    period = 1.0 / f
    n_settle = np.maximum(min_settle_periods, np.ceil(settle / period)).astype(int)
    t_end = (n_settle + measure_periods) * period
    dt_out = period / samples_per_period
    m = measure_periods * samples_per_period
    road_list = [roads.sine(amplitude, fi) for fi in f]
    if on_error not in ("raise", "nan"):
        raise InputError(f"The parameter 'on_error' must be 'raise' or 'nan' (got {on_error!r}).")
    res = simulate_batch(car, damper, road_list, t_end, dt_out=dt_out, solver=solver, store=True,
                         store_from=n_settle * period, progress=progress,
                         chunk_size=max(1, math.ceil(f.size / 20)) if progress else 4096, on_error="nan",
                         metrics=False)  # the amplitudes come from the histories
    from .simulate import RESULT_NAMES

    failed = res.info[:, _ki.INFO_STATUS] != _ki.STATUS_OK
    if failed.any() and on_error == "raise":
        bad = ", ".join(f"{x:.4g}" for x in f[failed][:8]) + (" ..." if failed.sum() > 8 else "")
        raise SimulationError(f"The stepped-sine run failed at {failed.sum()} of {f.size} frequencies "
                              f"({bad} Hz) with road amplitude {amplitude:g} m: the state became non-finite "
                              "(a damper law used outside its range can inject energy); lower the amplitude.")
    hist = res.histories[:, :, :m]  # whole periods only (the last grid point repeats the first phase)
    hist[failed] = np.nan
    if hist.shape[2] < m or np.isnan(hist[~failed]).any():
        raise RuntimeError("stepped_sine: the stored steady-state window is shorter than expected")  # a bug
    spec = np.fft.rfft(hist, axis=2)
    road = spec[:, RESULT_NAMES.index("road"), measure_periods]
    response, extra = {}, {}
    with np.errstate(invalid="ignore", divide="ignore"):  # NaN rows of failed runs
        for q in OUTPUTS:
            sq = spec[:, RESULT_NAMES.index(q)]
            fund = sq[:, measure_periods]
            response[q] = fund / road
            harm = sq[:, 2 * measure_periods::measure_periods]
            extra[f"{q}_thd"] = np.sqrt(np.sum(np.abs(harm) ** 2, axis=1)) / np.abs(fund)
    if failed.any():
        extra["failed"] = failed
    return FrequencyResponse(f, response, "stepped-sine", amplitude, getattr(damper, "name", ""), extra)


# -- random road, H1 -----------------------------------------------------------------------------------------------
def random_road(duration: float, rms: float, f_min: float, f_max: float, *, dt: float | None = None,
                seed: int = 0, profile: str = "white"):
    """A seeded band-limited random road, as a :func:`quartercar.roads.sampled` table.

    Random-phase synthesis (``numpy.fft.irfft``) of a one-sided displacement
    PSD that is zero outside ``[f_min, f_max]``: flat (``profile="white"``)
    or ISO 8608-like (``"iso8608"``: ``G_d(n) = G_d(n_0) (n / n_0)^-2`` in
    spatial frequency ``n``; at a constant speed ``V``, ``f = V n`` and the
    temporal PSD is ``~ f^-2`` whatever ``V``), scaled to the given RMS
    (which stands for the road class and speed).

    Parameters
    ----------
    duration : float
        s.
    rms : float
        Road displacement RMS, m.
    f_min, f_max : float
        Band, Hz.
    dt : float, optional
        Sample spacing, s (default ``1 / (20 f_max)``).
    seed : int
        :func:`numpy.random.default_rng` seed.
    profile : {"white", "iso8608"}

    Returns
    -------
    Road
    """
    from . import roads

    duration = positive("duration", duration)
    rms = positive("rms", rms)
    f_min = positive("f_min", f_min)
    f_max = positive("f_max", f_max)
    if not f_min < f_max:
        raise InputError(f"The parameter 'f_min' must be smaller than 'f_max' (got {f_min:g} >= {f_max:g}).")
    dt = 1.0 / (20.0 * f_max) if dt is None else positive("dt", dt)
    n = int(round(duration / dt)) + 1
    freq = np.fft.rfftfreq(n, dt)
    band = (freq >= f_min) & (freq <= f_max)
    if profile == "white":
        psd = band.astype(float)
    elif profile == "iso8608":
        psd = np.where(band, np.maximum(freq, 1e-12) ** -2.0, 0.0)
    else:
        raise InputError(f"The parameter 'profile' must be 'white' or 'iso8608' (got {profile!r}).")
    if band.sum() < 2:
        raise InputError("The parameter 'duration' is too short to resolve the band [f_min, f_max].")
    rng = np.random.default_rng(seed)
    spec = np.sqrt(psd) * np.exp(2j * np.pi * rng.random(freq.size))
    x = np.fft.irfft(spec, n)
    x *= rms / np.sqrt(np.mean(x**2))
    t = np.arange(n) * dt
    return roads.sampled(t, x, name=f"random-{profile}")


def random_frf(
    car: QuarterCar,
    damper: Damper,
    *,
    rms: float = 0.01,
    f_min: float = 0.5,
    f_max: float = 20.0,
    duration: float | None = None,
    seed: int = 0,
    profile: str = "iso8608",
    nperseg: int | None = None,
    window: str = "hann",
    settle: float | None = None,
    solver=None,
) -> FrequencyResponse:
    """H1 estimate of the FRF from a broadband random road: ``H1 = S_ry / S_rr``.

    The road is :func:`random_road` (band ``[f_min / 2, 1.5 f_max]`` so the
    band edges of the estimate are excited); the response is simulated once,
    the first ``settle`` seconds are dropped, and the cross- and auto-spectra
    are Welch averages (:func:`scipy.signal.csd`, :func:`scipy.signal.welch`,
    50 % overlap) of the *simulated* road and outputs on the output grid.
    Coherence (:func:`scipy.signal.coherence`) is returned as
    ``extra["<q>_coherence"]``. For a nonlinear law the estimate is the best
    linear approximation at this road RMS.

    Parameters
    ----------
    rms : float
        Road displacement RMS, m.
    f_min, f_max : float
        Band of the returned estimate, Hz.
    seed, profile
        Road seed and PSD shape (:func:`random_road`). The default
        ``"iso8608"`` (displacement PSD ~ f^-2, white road velocity) is the
        realistic one; a ``"white"`` displacement of the same RMS drives the
        damper far faster (Eq. 5's polynomial then leaves its fitted range and
        diverges).
    duration : float, optional
        Analysed record, s (default: 12.5 segments, i.e. 24 averages with 50 % overlap).
    nperseg : int, optional
        Welch segment length in samples (default: the power of two giving a
        resolution of ``f_min / 8`` or finer; long segments against the
        leakage of the system's memory across segment edges).
    """
    from scipy.signal import coherence, csd, welch

    from .simulate import simulate

    f_min = positive("f_min", f_min)
    f_max = positive("f_max", f_max)
    if not f_min < f_max:
        raise InputError(f"The parameter 'f_min' must be smaller than 'f_max' (got {f_min:g} >= {f_max:g}).")
    rms = positive("rms", rms)
    dt_out = 1.0 / (40.0 * f_max)
    fs = 1.0 / dt_out
    if nperseg is None:
        nperseg = int(2 ** math.ceil(math.log2(fs / (f_min / 8.0))))
    seg_t = nperseg * dt_out
    duration = 12.5 * seg_t if duration is None else positive("duration", duration)
    settle = settle_time(car, damper) if settle is None else positive("settle", settle)
    road = random_road(duration + settle, rms, 0.5 * f_min, 1.5 * f_max, dt=2 * dt_out, seed=seed, profile=profile)
    res = simulate(car, damper, road, duration + settle, dt_out=dt_out, solver=solver)
    keep = res.t >= settle - 1e-12
    x = res.road[keep]
    if x.size < nperseg:
        raise InputError(f"The parameter 'duration' must cover at least one Welch segment ({seg_t:g} s).")
    kw = dict(fs=fs, window=window, nperseg=nperseg, detrend="constant")
    freq, pxx = welch(x, **kw)
    band = (freq >= f_min) & (freq <= f_max)
    response, extra = {}, {}
    for q in OUTPUTS:
        y = getattr(res, q)[keep]
        _, pxy = csd(x, y, **kw)
        response[q] = (pxy / pxx)[band]
        extra[f"{q}_coherence"] = coherence(x, y, **kw)[1][band]
    return FrequencyResponse(freq[band], response, "random", rms, getattr(damper, "name", ""), extra)


# -- one entry point -----------------------------------------------------------------------------------------------
def frf(car: QuarterCar, damper: Damper, method: str = "analytic", *, amplitude: float = 0.01,
        f_min: float = 0.5, f_max: float = 20.0, points: int = 200, progress: bool = False,
        **kwargs) -> FrequencyResponse:
    """FRF by ``method`` (:data:`METHODS`) on a log grid of ``points`` from ``f_min`` to ``f_max`` Hz.

    ``"analytic"`` (:func:`frf_linear`, linear laws only), ``"stepped-sine"``
    (:func:`stepped_sine`, road sine amplitude ``amplitude`` m) or
    ``"random"`` (:func:`random_frf`, road RMS ``amplitude`` m; its
    frequencies are the Welch bins in the band, ``points`` is only checked)
    or ``"equivalent-linear"`` (:func:`frf_equivalent_linear`, memoryless laws,
    road sine amplitude ``amplitude`` m).
    """
    if method not in METHODS:
        raise InputError(f"The parameter 'method' must be one of {', '.join(METHODS)} (got {method!r}).")
    grid = frequency_grid(f_min, f_max, points)
    amplitude = positive("amplitude", amplitude)
    if method == "analytic":
        return frf_linear(car, _linear_c(damper), grid)
    if method == "stepped-sine":
        return stepped_sine(car, damper, grid, amplitude, progress=progress, **kwargs)
    if method == "equivalent-linear":
        return frf_equivalent_linear(car, damper, grid, amplitude)
    return random_frf(car, damper, rms=amplitude, f_min=f_min, f_max=f_max, **kwargs)


# -- Fig. 10 -------------------------------------------------------------------------------------------------------
@dataclass
class Fig10:
    """Data of the paper's Fig. 10 (see :func:`paper_fig10`)."""

    spectra: dict  # name -> Spectrum of the bump run
    frfs: dict  # name -> FrequencyResponse (stepped sine; "linear (analytic)" too)
    amplitude: float

    def to_frame(self):
        """Long table: ``source, model, freq_hz, body_acc, susp_defl``.

        Spectra (up to 50 Hz): amplitudes, m/s^2 and m; FRFs: gains, (m/s^2)/m and m/m.
        """
        import pandas as pd

        parts = []
        for name, s in self.spectra.items():
            keep = s.freq_hz <= 50.0
            parts.append(pd.DataFrame({"source": "bump spectrum", "model": name, "freq_hz": s.freq_hz[keep],
                                       "body_acc": s.amplitude["body_acc"][keep],
                                       "susp_defl": s.amplitude["susp_defl"][keep]}))
        for name, r in self.frfs.items():
            parts.append(pd.DataFrame({"source": f"{r.method} a={self.amplitude:g} m" if r.amplitude else r.method,
                                       "model": name, "freq_hz": r.freq_hz, "body_acc": r.gain("body_acc"),
                                       "susp_defl": r.gain("susp_defl")}))
        return pd.concat(parts, ignore_index=True)


def paper_fig10(scenario=None, out_path: str | Path | None = None, *, amplitude: float = 0.01,
                f_min: float = 0.5, f_max: float = 20.0, points: int = 80, models=None,
                progress: bool = False) -> Fig10:
    """The paper's Fig. 10: body acceleration and suspension deflection against frequency.

    Left column: amplitude spectra (FFT, boxcar window over the whole run:
    the transient has died out) of the scenario's bump runs, as the paper
    did. Right column: stepped-sine gains (describing function at road
    amplitude ``amplitude``) per model, with the analytic FRF of each linear
    law. One row per quantity: (a) body acceleration, (b) suspension
    deflection; frequency on a log axis.

    Parameters
    ----------
    scenario : Scenario, str or Path, optional
        A :class:`~quartercar.scenario.Scenario` or a scenario file (default:
        the shipped paper scenario). All its damper laws are drawn (a
        hysteresis law in it is drawn too).
    out_path : str or Path, optional
        PNG (or any Matplotlib format) to write, atomically.
    amplitude : float
        Stepped-sine road amplitude, m.
    f_min, f_max, points
        Stepped-sine grid (log), Hz.
    models : sequence of str, optional
        Subset of the scenario's damper names.
    """
    import matplotlib.pyplot as plt

    from . import scenario as _sc
    from .io import save_figure

    if scenario is None:
        scenario = _sc.load(_sc.builtin("paper"))
    elif isinstance(scenario, (str, Path)):
        scenario = _sc.load(scenario)
    names = list(scenario.dampers) if models is None else list(models)
    for n in names:
        if n not in scenario.dampers:
            raise InputError(f"The parameter 'models' must name dampers of the scenario "
                             f"({', '.join(scenario.dampers)}); got {n!r}.")
    grid = frequency_grid(f_min, f_max, points)
    amplitude = positive("amplitude", amplitude)
    spectra, frfs = {}, {}
    for n in names:
        spectra[n] = amplitude_spectrum(scenario.run(n), ("body_acc", "susp_defl"), window="boxcar")
        # a law used beyond its range (e.g. Eq. 5 past ~2 m/s) leaves gaps, not a failed figure
        frfs[n] = stepped_sine(scenario.car, scenario.dampers[n], grid, amplitude, progress=progress,
                               on_error="nan")
        if isinstance(scenario.dampers[n], Linear):
            frfs[f"{n} (analytic)"] = frf_linear(scenario.car, scenario.dampers[n].c, grid)
    data = Fig10(spectra, frfs, amplitude)
    if out_path is not None:
        fig, axes = plt.subplots(2, 2, figsize=(12, 7.5), sharex="col")
        for n, s in spectra.items():
            s.plot(("body_acc", "susp_defl"), axes=axes[:, 0], f_range=(0.2, 30.0), label=n)
        for ax, q in zip(axes[:, 0], ("body_acc", "susp_defl")):  # the notches between bump fringes go to ~0
            top = max(float(np.max(s.amplitude[q][(s.freq_hz >= 0.2) & (s.freq_hz <= 30.0)]))
                      for s in spectra.values())
            ax.set_ylim(top * 1e-4, top * 2.0)
        for n, r in frfs.items():
            style = dict(ls="--", color="k", lw=1) if n.endswith("(analytic)") else {}
            r.plot(("body_acc", "susp_defl"), axes=axes[:, 1:].T, phase=False, label=n, **style)
        axes[0, 0].set_title("Spectrum of the bump response (Eq. 11 road)")
        axes[0, 1].set_title(f"Stepped-sine gain, road amplitude {amplitude * 1000:g} mm")
        axes[1, 1].set_ylabel("Suspension deflection gain [m/m]")
        for ax in axes[0]:
            ax.set_xlabel("")
        axes[0, 0].legend(fontsize="small")
        axes[0, 1].legend(fontsize="small")
        fig.suptitle("Fig. 10: (a) body acceleration, (b) suspension deflection in the frequency domain")
        fig.tight_layout()
        save_figure(fig, out_path)
    return data


__all__ = [
    "OUTPUTS", "GAIN_UNITS", "METHODS", "FrequencyResponse", "Spectrum", "Fig10", "linear_modes", "undamped_modes",
    "equivalent_damping", "frequency_grid", "frf_linear", "frf_equivalent_linear", "linear_statespace", "to_control",
    "amplitude_spectrum", "settle_time", "stepped_sine", "random_road", "random_frf", "frf", "paper_fig10",
]

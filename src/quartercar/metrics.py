"""Response metrics: peak, absolute peak, RMS, settling time.

Definitions (used identically by :meth:`SimulationResult.metrics` and the
batched kernel, which accumulates them online on the same output grid):

* ``peak``: the largest *positive* value ``max x(t)`` (what the paper's
  Tables 2-3 report as "peak amplitude");
* ``peak_abs``: ``max |x(t)|``;
* ``rms``: ``sqrt(mean(x_k^2))`` over the output samples ``t_k`` in the
  inclusive window ``[t0, t1]`` (uniform grid, so equal to the time RMS to
  the grid's resolution);
* settling time: the last time at which ``|x - x_ref|`` exceeds ``band``
  times its largest value in the window (2 % criterion by default), with
  ``x_ref`` the final value.
"""

from __future__ import annotations

import numpy as np

from .errors import InputError

#: quantities that have peak / peak_abs / rms metrics (names of the result arrays);
#: the batch kernel folds the same ones online (its ``METRIC_NAMES``)
QUANTITIES = ("body_acc", "body_disp", "susp_defl", "wheel_acc", "tyre_force", "damper_force", "damper_vel")


def window_mask(t: np.ndarray, window: tuple[float, float] | None) -> np.ndarray:
    """Boolean mask of samples with ``t0 <= t <= t1`` (all if ``window`` is None)."""
    if window is None:
        return np.ones(t.shape, dtype=bool)
    t0, t1 = (float(w) for w in window)
    if not t1 > t0:
        raise InputError(f"The parameter 'window' must have t1 > t0 (got {window!r}).")
    mask = (t >= t0 - 1e-12) & (t <= t1 + 1e-12)
    if not mask.any():
        raise InputError(f"The parameter 'window' {window!r} contains no output sample.")
    return mask


def peak(x: np.ndarray) -> float:
    """Largest value of ``x`` (signed)."""
    return float(np.max(x))


def peak_abs(x: np.ndarray) -> float:
    """Largest absolute value of ``x``."""
    return float(np.max(np.abs(x)))


def rms(x: np.ndarray) -> float:
    """Root mean square of the samples ``x``."""
    return float(np.sqrt(np.mean(np.square(x))))


def settling_time(t: np.ndarray, x: np.ndarray, band: float = 0.02, reference: float | None = None) -> float:
    """Time (s) after which ``|x - reference|`` stays within ``band * max|x - reference|``.

    ``reference`` defaults to the last sample. Returns ``t[0]`` if ``x`` never
    leaves the band.
    """
    if not 0.0 < band < 1.0:
        raise InputError(f"The parameter 'band' must be between 0 and 1 (got {band!r}).")
    ref = x[-1] if reference is None else reference
    dev = np.abs(x - ref)
    outside = dev > band * dev.max()
    k = outside.size - 1 - int(np.argmax(outside[::-1]))  # the last sample outside (argmax stops at the first)
    if not outside[k]:
        return float(t[0])
    return float(t[min(k + 1, t.size - 1)])


#: events of lift-off and travel stops (single runs, batches and sweeps alike)
EVENT_METRICS = ("airborne_time", "liftoff_count", "stop_contacts")


def point_durations(t: np.ndarray) -> np.ndarray:
    """Time each output point stands for, s: half of each interval beside it, the whole
    interval at the two ends (on a uniform grid every point stands for the spacing, as the
    kernel counts it)."""
    d = np.diff(t)
    w = np.empty(t.size)
    w[0], w[-1] = d[0], d[-1]
    w[1:-1] = 0.5 * (d[:-1] + d[1:])
    return w


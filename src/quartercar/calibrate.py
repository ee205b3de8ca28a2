"""Identify unknown model parameters from target response metrics (least squares).

The paper lost ``c_c2`` from Table 1, and its hysteresis loops are not
published; both can be recovered from the published *responses*. The same
tool serves users who have measured responses (peaks, RMS values) of their
own vehicle and want the model parameters that explain them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Mapping, Sequence

import numpy as np

from .errors import InputError, real
from .simulate import SimulationResult, simulate


@dataclass(frozen=True)
class Parameter:
    """One unknown: initial guess and bounds, in the parameter's own unit."""

    name: str
    initial: float
    lower: float = -math.inf
    upper: float = math.inf

    def __post_init__(self) -> None:
        real(f"{self.name}.initial", self.initial)
        if not self.lower < self.upper:
            raise InputError(f"The parameter '{self.name}' needs lower < upper (got {self.lower} >= {self.upper}).")
        if not self.lower <= self.initial <= self.upper:
            raise InputError(f"The initial value of '{self.name}' ({self.initial:g}) lies outside its bounds.")


@dataclass
class CalibrationResult:
    """Outcome of :func:`calibrate`.

    Attributes
    ----------
    parameters : dict
        Identified values by name.
    metrics : dict
        Metrics simulated with the identified values.
    residuals : dict
        Relative residual ``simulated / target - 1`` per target (or absolute
        ``simulated - target`` where ``relative=False``).
    rms_residual : float
        Root mean square of the (unweighted) residuals.
    success : bool
    message : str
    nfev : int
        Number of model evaluations.
    """

    parameters: dict
    metrics: dict
    residuals: dict
    rms_residual: float
    success: bool
    message: str
    nfev: int
    targets: dict = field(repr=False, default_factory=dict)

    def to_frame(self):
        """Targets, simulated values and residuals as a pandas DataFrame."""
        import pandas as pd

        return pd.DataFrame(
            {
                "metric": list(self.targets),
                "target": list(self.targets.values()),
                "simulated": [self.metrics[k] for k in self.targets],
                "residual": [self.residuals[k] for k in self.targets],
            }
        )


def _as_parameters(parameters) -> list[Parameter]:
    if isinstance(parameters, Mapping):
        out = []
        for name, spec in parameters.items():
            if isinstance(spec, Parameter):
                out.append(spec)
            else:
                spec = tuple(np.atleast_1d(spec))
                out.append(Parameter(name, *spec))
        parameters = out
    params = list(parameters)
    if not params:
        raise InputError("The parameter 'parameters' needs at least one unknown.")
    return params


def calibrate(
    model: Callable[..., object],
    parameters,
    targets: Mapping[str, float],
    *,
    weights: Mapping[str, float] | None = None,
    relative: bool = True,
    window: tuple[float, float] | None = None,
    simulate_kwargs: Mapping | None = None,
    starts: int | Sequence = 1,
    seed: int = 0,
    **least_squares_kwargs,
) -> CalibrationResult:
    """Find parameters whose simulated metrics best match ``targets``.

    Minimises ``sum_k w_k r_k^2`` with ``r_k = m_k(p) / target_k - 1``
    (``relative=True``) using :func:`scipy.optimize.least_squares` (trust
    region reflective, bounds respected, finite-difference Jacobian).

    Parameters
    ----------
    model : callable
        ``model(**params)`` returns either a :class:`SimulationResult`, a
        tuple ``(car, damper, road)`` to simulate, or a dict of metrics.
    parameters : mapping or sequence of Parameter
        ``{name: (initial, lower, upper)}`` or :class:`Parameter` objects.
    targets : mapping
        Metric name (as in :meth:`SimulationResult.metrics`) -> target value.
    weights : mapping, optional
        Weight per target (default 1).
    relative : bool
        Relative residuals (default) or absolute ones.
    window : (t0, t1), optional
        Metric window, s.
    simulate_kwargs : mapping, optional
        Extra arguments for :func:`simulate` when ``model`` returns a tuple.
    starts : int or sequence
        An int: number of starting points, the initial guess plus
        ``starts - 1`` Latin-hypercube points inside the bounds
        (``scipy.stats.qmc``). A sequence: explicit extra starting points
        (each a value per parameter, or a number for a single parameter),
        tried after the initial guess. The best solution is returned. Useful
        when the residual is not convex or not smooth (a metric that is a
        maximum over time can jump when another instant becomes the peak).
    seed : int
        Seed of the Latin hypercube.
    **least_squares_kwargs
        Passed to :func:`scipy.optimize.least_squares`.
    """
    from scipy.optimize import least_squares

    params = _as_parameters(parameters)
    if not targets:
        raise InputError("The parameter 'targets' needs at least one metric.")
    targets = {k: real(f"targets[{k!r}]", v) for k, v in targets.items()}
    if relative and any(v == 0.0 for v in targets.values()):
        raise InputError("Relative residuals need non-zero targets; use relative=False.")
    weights = dict(weights or {})
    unknown = set(weights) - set(targets)
    if unknown:
        raise InputError(f"The parameter 'weights' names metrics that are not targets: {', '.join(sorted(unknown))}.")
    w = np.sqrt(np.array([float(weights.get(k, 1.0)) for k in targets]))
    sim_kw = dict(simulate_kwargs or {})
    names = [p.name for p in params]

    def evaluate(x) -> dict:
        out = model(**dict(zip(names, map(float, x))))
        if isinstance(out, tuple):
            out = simulate(*out, **sim_kw)
        if isinstance(out, SimulationResult):
            out = out.metrics(window=window)
        missing = set(targets) - set(out)
        if missing:
            raise InputError(f"The model gives no metric named {', '.join(sorted(missing))}.")
        return out

    def raw(m: dict) -> np.ndarray:
        sim = np.array([m[k] for k in targets])
        tgt = np.array(list(targets.values()))
        return sim / tgt - 1.0 if relative else sim - tgt

    def fun(x):
        return w * raw(evaluate(x))

    lo = np.array([p.lower for p in params])
    hi = np.array([p.upper for p in params])
    x0s = [np.array([p.initial for p in params])]
    if not isinstance(starts, (int, np.integer)):
        extra = [np.atleast_1d(np.asarray(x, dtype=float)) for x in starts]
        for i, x in enumerate(extra):
            if x.shape != (len(params),) or not np.all(np.isfinite(x)):
                raise InputError(f"The parameter 'starts[{i}]' must hold {len(params)} finite value(s).")
            if np.any(x < lo) or np.any(x > hi):
                raise InputError(f"The parameter 'starts[{i}]' lies outside the bounds.")
        x0s += extra
    elif starts > 1:
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise InputError("Several starting points need finite bounds on every parameter.")
        from scipy.stats import qmc

        x0s += list(qmc.scale(qmc.LatinHypercube(d=len(params), seed=seed).random(starts - 1), lo, hi))
    kw = {"diff_step": 1e-4, "x_scale": "jac", **least_squares_kwargs}
    best, nfev = None, 0
    for x0 in x0s:
        sol = least_squares(fun, x0, bounds=(lo, hi), **kw)
        nfev += sol.nfev
        if best is None or sol.cost < best.cost:
            best = sol
    m = evaluate(best.x)
    r = raw(m)
    return CalibrationResult(
        parameters=dict(zip(names, map(float, best.x))),
        metrics={k: float(m[k]) for k in targets},
        residuals=dict(zip(targets, map(float, r))),
        rms_residual=float(np.sqrt(np.mean(r**2))),
        success=bool(best.success),
        message=str(best.message),
        nfev=int(nfev),
        targets=targets,
    )

"""Damper optimisation with batched population evaluation, and the comfort vs
road-holding Pareto front.

:func:`optimise` chooses law coefficients (any names of
:mod:`quartercar.studies.sweep`, e.g. ``c_s``; ``c_r1, c_r2, c_c1, c_c2``;
``a0..aN``; car fields too) within bounds to minimise one metric (default
``rms_body_acc``, the comfort objective) subject to upper limits on others
(e.g. ``peak_abs_susp_defl`` for the rattle space, ``peak_abs_tyre_force`` for
road holding). It uses :func:`scipy.optimize.differential_evolution` with
``vectorized=True``: every generation's whole population is one call of the
batched kernel. Limits are a :class:`scipy.optimize.NonlinearConstraint`
(SciPy's feasibility-first rule, Lampinen 2002), evaluated from the same batch
(metrics are cached per parameter vector, so no variant is simulated twice).

Spec (``quartercar optimise SPEC.toml --out DIR``)::

    [base]                    # as in a sweep spec
    scenario = "paper"
    damper = "piecewise"
    [parameters.c_r1]         # bounds of each optimised parameter (min, max)
    min = 500.0
    max = 6000.0
    ...
    [optimise]
    objective = "rms_body_acc"     # any metric column, minimised; or a_w (ISO 2631-1, Wk)
    seed = 1
    popsize = 15                   # population = popsize * number of parameters
    maxiter = 60                   # generations
    tol = 0.001                    # SciPy's relative convergence tolerance
    [optimise.limits]              # metric <= limit (SI units)
    peak_abs_susp_defl = 0.08      # m
    peak_abs_tyre_force = 5160.0   # N
    # dtl = 0.15                   # RMS dynamic tyre force / static wheel load (a comfort column)
    [pareto]                       # optional: a Latin-hypercube sweep of the same bounds
    samples = 2000
    x = "rms_body_acc"             # comfort, m/s^2
    y = "rms_tyre_force"           # road holding: RMS dynamic tyre force, N

Outputs in DIR: ``optimum.toml`` (the ``[damper]`` and ``[car]`` found, usable
as ``--damper-file``, and a ``[result]`` table), ``pareto.csv`` and
``pareto.png`` (with a ``[pareto]`` table).
"""

from __future__ import annotations

import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..batch import COMFORT_COLUMNS, METRIC_COLUMNS, check_comfort, metrics_frame, run_packed
from ..dampers.base import Damper
from ..errors import InputError, SimulationError, positive, real
from ..io import save_figure, staged_dir, write_frame, write_text
from ..kernels.integrator import INFO_STATUS
from ..simulate import simulate
from ..vehicle import QuarterCar
from . import spec_schema as _schema
from . import sweep as _sweep

_PARETO_KEYS = {"samples", "seed", "x", "y", "chunk_size"}
#: axis labels with units for Pareto plots
AXIS_LABELS = {
    "rms_body_acc": "RMS body acceleration [m/s²]",
    "peak_body_acc": "Peak body acceleration [m/s²]",
    "peak_abs_body_acc": "Peak |body acceleration| [m/s²]",
    "rms_tyre_force": "RMS dynamic tyre force [N]",
    "peak_abs_tyre_force": "Peak |dynamic tyre force| [N]",
    "rms_susp_defl": "RMS suspension deflection [m]",
    "peak_abs_susp_defl": "Peak |suspension deflection| [m]",
    "a_w": "ISO 2631-1 weighted RMS body acceleration a_w [m/s²]",
    "vdv": "Vibration dose value VDV [m/s^1.75]",
    "mtvv": "MTVV (1 s running RMS) [m/s²]",
    "dtl": "Dynamic tyre load coefficient dtl [-]",
}


def _metric(name: str, value) -> str:
    if value not in METRIC_COLUMNS + COMFORT_COLUMNS:
        raise InputError(f"The parameter '{name}' must be a metric column such as rms_body_acc, peak_body_acc, "
                         f"peak_abs_susp_defl, rms_tyre_force, or a comfort column ({', '.join(COMFORT_COLUMNS)}) "
                         f"(got {value!r}).")
    return value


def _comfort_of(names) -> tuple[str, ...]:
    """The comfort columns among metric names, in :data:`COMFORT_COLUMNS` order."""
    return tuple(c for c in COMFORT_COLUMNS if c in names)


class BatchEvaluator:
    """Metrics of many parameter vectors per batched kernel call, cached per vector.

    Parameters
    ----------
    base : sweep.Base
    names : list of str
        Parameter names (see :mod:`quartercar.studies.sweep`), one per column of ``x``.
    comfort : tuple of str
        Comfort columns (:data:`quartercar.batch.COMFORT_COLUMNS`) evaluated too, after
        :data:`METRIC_COLUMNS` (the batch then runs in the storing mode, :func:`quartercar.batch.run_comfort`).
    """

    def __init__(self, base: _sweep.Base, names: list[str], comfort: tuple[str, ...] = ()) -> None:
        self.base, self.names = base, list(names)
        self.comfort = tuple(comfort)
        self.columns = METRIC_COLUMNS + self.comfort
        self.cache: dict[bytes, np.ndarray] = {}
        self.evaluations = 0
        self.failed = 0
        self.calls = 0

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """Metrics (S, len(self.columns)) for ``x`` of shape (S, P); NaN for failed runs
        (a kernel status, or any metric not finite: see :func:`quartercar.studies.sweep.with_status`)."""
        x = np.atleast_2d(np.asarray(x, dtype=float))
        keys = [row.tobytes() for row in x]
        new = [i for i, k in enumerate(keys) if k not in self.cache]
        new = list({keys[i]: i for i in new}.values())  # one run per distinct vector
        if new:
            design = {nm: x[new, j].copy() for j, nm in enumerate(self.names)}
            b = self.base
            packed = _sweep.pack_design(b, design)
            if self.comfort:
                rows = _sweep.run_chunk(packed, b.t_end, b.dt_out, b.window, b.solver, self.comfort)
            else:
                acc, info, *_ = run_packed(packed, b.t_end, dt_out=b.dt_out, window=b.window, solver=b.solver,
                                           on_error="nan")
                rows = _sweep.with_status(metrics_frame(acc).to_numpy(), info[:, INFO_STATUS])
            m = rows[:, :-1]
            for r, i in enumerate(new):
                self.cache[keys[i]] = m[r]
            self.evaluations += len(new)
            self.failed += int(np.count_nonzero(rows[:, -1] != 0))
            self.calls += 1
        if not keys:
            return np.empty((0, len(self.columns)))
        return np.array([self.cache[k] for k in keys])


@dataclass
class OptimiseResult:
    """Outcome of :func:`optimise`.

    ``metrics`` come from a single :func:`~quartercar.simulate.simulate` run at
    the optimum (not from the batch), so they check the batched evaluation.
    """

    names: list[str]
    x: np.ndarray
    car: QuarterCar
    damper: Damper
    objective: str
    value: float
    limits: dict
    feasible: bool
    metrics: dict
    evaluations: int
    batch_calls: int
    generations: int
    message: str
    history: list = field(default_factory=list, repr=False)

    def summary(self) -> str:
        lines = [f"{self.objective} = {self.value:.6g} at " + ", ".join(
            f"{n} = {v:.6g}" for n, v in zip(self.names, self.x))]
        for k, lim in self.limits.items():
            lines.append(f"  {k} = {self.metrics[k]:.6g} (limit {lim:.6g})")
        lines.append(f"  feasible: {self.feasible}; {self.evaluations} variants in {self.batch_calls} batch calls, "
                     f"{self.generations} generations ({self.message})")
        return "\n".join(lines)


def optimise(base: _sweep.Base, bounds: dict[str, tuple[float, float]], objective: str = "rms_body_acc",
             limits: dict[str, float] | None = None, *, seed: int = 0, popsize: int = 15, maxiter: int = 100,
             tol: float = 1e-3, progress: bool = False) -> OptimiseResult:
    """Minimise a metric over parameter bounds subject to metric limits.

    Parameters
    ----------
    base : sweep.Base
        The scenario (car, damper law, road, settings) being modified.
    bounds : dict
        Parameter name -> (min, max), in the parameter's SI unit.
    objective : str
        Metric column to minimise (e.g. ``rms_body_acc``, m/s^2; ``peak_body_acc``; ``a_w``,
        the ISO 2631-1 Wk-weighted RMS, m/s^2).
    limits : dict, optional
        Metric column -> upper limit, e.g. ``{"peak_abs_susp_defl": 0.08}`` (m) or ``{"dtl": 0.15}``
        (RMS dynamic tyre force / static wheel load). A comfort column (:data:`COMFORT_COLUMNS`) as
        objective or limit evaluates every generation from stored histories, over ``base.window``; it is
        refused where it does not apply (a grid of 5 ms or coarser for Wk, a window under 1 s).
    seed, popsize, maxiter, tol
        Passed to :func:`scipy.optimize.differential_evolution`
        (``rng``, ``popsize``, ``maxiter``, ``tol``); no gradient polishing.
    progress : bool
        A tqdm bar over generations.

    Returns
    -------
    OptimiseResult
    """
    from scipy.optimize import NonlinearConstraint, differential_evolution

    objective = _metric("objective", objective)
    limits = {_metric(f"limits.{k}", k): real(f"limits.{k}", v) for k, v in (limits or {}).items()}
    if not bounds:
        raise InputError("The parameter 'bounds' needs at least one parameter.")
    names = list(bounds)
    lo = np.array([real(f"parameters.{n}.min", bounds[n][0]) for n in names])
    hi = np.array([real(f"parameters.{n}.max", bounds[n][1]) for n in names])
    law = _sweep.extend_law(base.damper, names)
    base = _sweep.Base(base.car, law, base.road, base.t_end, base.dt_out, base.initial, base.gravity, base.solver,
                       base.window)
    for j, n in enumerate(names):
        t = _sweep.target(law, n)
        _sweep.check_values(t, lo[j:j + 1], f"parameters.{n}.min")
        _sweep.check_values(t, hi[j:j + 1], f"parameters.{n}.max")
        if not lo[j] < hi[j]:
            raise InputError(f"The parameter 'parameters.{n}.max' must be greater than 'parameters.{n}.min' "
                             f"(got {lo[j]:g} >= {hi[j]:g}).")
    if not (isinstance(popsize, int) and popsize > 0 and isinstance(maxiter, int) and maxiter > 0):
        raise InputError("The parameters 'optimise.popsize' and 'optimise.maxiter' must be positive integers.")
    positive("optimise.tol", tol)
    comfort = _comfort_of([objective, *limits])
    if comfort:
        check_comfort(base.t_end, base.dt_out, base.window)
    ev = BatchEvaluator(base, names, comfort)
    jo = ev.columns.index(objective)
    jl = [ev.columns.index(k) for k in limits]

    def f(xt: np.ndarray) -> np.ndarray:  # xt: (P, S) with vectorized=True
        v = ev(np.asarray(xt).T)[:, jo]
        return np.where(np.isfinite(v), v, np.inf)

    def g(xt: np.ndarray) -> np.ndarray:  # (M, S)
        v = ev(np.asarray(xt).T)[:, jl].T
        return np.where(np.isfinite(v), v, 1e30)

    constraints = (NonlinearConstraint(g, -np.inf, np.array(list(limits.values()))),) if limits else ()
    history: list = []
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=maxiter, unit="generation", desc="optimise", disable=None)

    def callback(intermediate_result):
        history.append((float(intermediate_result.fun), np.array(intermediate_result.x)))
        if bar is not None:
            bar.update(1)

    try:
        kw = dict(constraints=constraints, vectorized=True, updating="deferred", polish=False, popsize=popsize,
                  maxiter=maxiter, tol=tol, callback=callback)
        try:
            res = differential_evolution(f, list(zip(lo, hi)), rng=seed, **kw)
        except TypeError:  # pragma: no cover - SciPy < 1.15 names it seed
            res = differential_evolution(f, list(zip(lo, hi)), seed=seed, **kw)
    finally:
        if bar is not None:
            bar.close()
    if ev.failed == ev.evaluations:  # there is no optimum to report
        raise SimulationError(f"The optimisation found no variant that runs: all {ev.evaluations} evaluated "
                              f"variants failed (non-finite state or metrics) within the bounds "
                              + ", ".join(f"{n} {a:g}..{b:g}" for n, a, b in zip(names, lo, hi)) + ".")
    x = np.asarray(res.x, dtype=float)
    car, damper = _sweep.design_objects(base, {n: np.array([v]) for n, v in zip(names, x)}, 0)
    message = str(res.message)
    try:
        r = simulate(car, damper, base.road, base.t_end, dt_out=base.dt_out, initial=base.initial,
                     gravity=base.gravity, solver=base.solver)
        m = r.metrics(window=base.window, comfort=True) if comfort else r.metrics(window=base.window)
    except SimulationError as e:
        m, message = {c: math.nan for c in ev.columns}, f"the check run at the optimum failed: {e}"
    checked = [objective, *limits]
    finite = all(math.isfinite(m[k]) for k in checked)
    if not finite and not message.startswith("the check run"):
        message = "the check run at the optimum gave non-finite metrics"
    feasible = finite and all(m[k] <= lim for k, lim in limits.items())
    if ev.failed:
        message += f"; {ev.failed} of {ev.evaluations} evaluated variants failed and counted as infeasible"
    return OptimiseResult(names, x, car, damper, objective, float(m[objective]), limits, bool(feasible), m,
                          ev.evaluations, ev.calls, int(res.nit), message, history)


# --------------------------------------------------------------------------- Pareto front
def pareto_front(x, y) -> np.ndarray:
    """Indices of the non-dominated points when minimising both ``x`` and ``y``, by ascending ``x``.

    A point is dominated if another is no worse in both and better in one;
    of identical points the first is kept. NaN points are never on the front.
    """
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    ok = np.nonzero(np.isfinite(x) & np.isfinite(y))[0]
    order = ok[np.lexsort((ok, y[ok], x[ok]))]  # by x, then y, then index
    front = []
    best = np.inf
    for i in order:  # sweep in x: on the front iff strictly below every y seen so far
        if y[i] < best:
            front.append(i)
            best = y[i]
    return np.array(front, dtype=np.int64)


def plot_pareto(frame, front: np.ndarray, path: str | Path, x: str = "rms_body_acc", y: str = "rms_tyre_force",
                optimum: tuple[float, float] | None = None, title: str | None = None) -> None:
    """Scatter of all variants with the Pareto front, labelled axes with units, to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 5))
    ax.scatter(frame[x], frame[y], s=4, color="0.7", label=f"variants ({len(frame)})", rasterized=True)
    fx, fy = frame[x].to_numpy()[front], frame[y].to_numpy()[front]
    ax.plot(fx, fy, "-o", color="tab:red", ms=3, lw=1.2, label=f"Pareto front ({front.size})")
    if optimum is not None:
        ax.plot(*optimum, "*", color="tab:blue", ms=14, label="constrained optimum")
    ax.set_xlabel(AXIS_LABELS.get(x, x))
    ax.set_ylabel(AXIS_LABELS.get(y, y))
    ax.set_title(title or "Comfort vs road holding")
    ax.grid(True, alpha=0.3)
    ax.legend()
    save_figure(fig, path)


# --------------------------------------------------------------------------- spec and outputs
@dataclass
class OptimiseSpec:
    base: _sweep.Base
    bounds: dict
    objective: str = "rms_body_acc"
    limits: dict = field(default_factory=dict)
    seed: int = 0
    popsize: int = 15
    maxiter: int = 100
    tol: float = 1e-3
    pareto: _sweep.SweepSpec | None = None
    pareto_axes: tuple[str, str] = ("rms_body_acc", "rms_tyre_force")
    raw: dict = field(default_factory=dict, repr=False)


def load_optimise_spec(path: str | Path) -> OptimiseSpec:
    """Read an optimisation spec (see the module docstring); checks everything before any run."""
    path = Path(path)
    data = _schema.read_spec(path)
    _schema.check_spec(data, ("base", "parameters", "optimise", "pareto"))
    base = _sweep.base_from_dict(data.get("base", {"scenario": "paper"}), path.parent)
    params = data.get("parameters") or {}
    if not params:
        raise InputError("The spec needs at least one [parameters.<name>] table with min and max.")
    plist = [_sweep.parameter_from_dict(n, p, base.damper) for n, p in params.items()]
    for p in plist:
        if not p.sampled:
            raise InputError(f"The parameter 'parameters.{p.name}' must give only min and max (bounds) "
                             "for an optimisation.")
    base.damper = _sweep.extend_law(base.damper, [p.name for p in plist])
    opt = dict(data.get("optimise") or {})
    limits = opt.get("limits") or {}
    if not isinstance(limits, dict):
        raise InputError("The parameter 'optimise.limits' must be a table of metric = upper limit.")
    limits = {_metric(f"optimise.limits.{k}", k): real(f"optimise.limits.{k}", v) for k, v in limits.items()}
    ints = {}
    for k, default in (("seed", 0), ("popsize", 15), ("maxiter", 100)):
        v = opt.get(k, default)
        if isinstance(v, bool) or not isinstance(v, int) or v < (0 if k == "seed" else 1):
            raise InputError(f"The parameter 'optimise.{k}' must be a {'non-negative' if k == 'seed' else 'positive'}"
                             f" integer (got {v!r}).")
        ints[k] = v
    spec = OptimiseSpec(base, {p.name: (p.low, p.high) for p in plist},
                        _metric("optimise.objective", opt.get("objective", "rms_body_acc")), limits,
                        ints["seed"], ints["popsize"], ints["maxiter"], positive("optimise.tol", opt.get("tol", 1e-3)),
                        raw=data)
    if _comfort_of([spec.objective, *limits]):
        try:
            check_comfort(base.t_end, base.dt_out, base.window)
        except InputError as e:
            raise InputError(f"The parameter 'optimise.objective' or 'optimise.limits': {str(e)[0].lower()}"
                             f"{str(e)[1:]}") from None
    if "pareto" in data:
        pt = dict(data["pareto"])
        bad = set(pt) - _PARETO_KEYS
        if bad:
            raise InputError(f"Unknown key(s) in [pareto]: {', '.join(sorted(bad))} "
                             f"(allowed: {', '.join(sorted(_PARETO_KEYS))}).")
        spec.pareto_axes = (_metric("pareto.x", pt.get("x", "rms_body_acc")),
                            _metric("pareto.y", pt.get("y", "rms_tyre_force")))
        sweep_tbl = {k: pt[k] for k in ("samples", "seed", "chunk_size") if k in pt}
        if _comfort_of(spec.pareto_axes):
            sweep_tbl["metrics"] = list(_comfort_of(spec.pareto_axes))
        sweep_tbl.setdefault("samples", 2000)
        if base.window is not None:
            sweep_tbl["window"] = list(base.window)
        spec.pareto = _sweep.spec_from_dict({"base": data.get("base", {"scenario": "paper"}), "sweep": sweep_tbl,
                                             "parameters": params}, path.parent)
    return spec


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, (list, tuple, np.ndarray)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):  # an inline table (a semi-active law's soft and hard curves)
        return "{" + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + "}"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    v = float(v)
    return repr(v) if math.isfinite(v) else ("nan" if math.isnan(v) else ("inf" if v > 0 else "-inf"))


def _toml_table(name: str, d: dict) -> str:
    return f"[{name}]\n" + "".join(f"{k} = {_toml_value(v)}\n" for k, v in d.items())


#: files of an optimisation's output set
OUTPUT_FILES = ("pareto.csv", "pareto.png", "optimum.toml")
#: folder inside the output folder where the Pareto sweep keeps its finished chunks until the set is in place
SWEEP_RESUME = ".partial"


def run_optimise_spec(spec: OptimiseSpec, out_dir: str | Path, progress: bool = True):
    """Run an :class:`OptimiseSpec`; write ``optimum.toml`` (and the Pareto files) into ``out_dir``.

    The set is written through :func:`quartercar.io.staged_dir`, so an error
    or an interrupt leaves none of it in ``out_dir``. The Pareto sweep's
    finished chunks are kept in ``out_dir/.partial/`` until the set is in place,
    so a rerun resumes from them.
    """
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise InputError(f"The parameter '--out' must be a folder (got the file '{out_dir}').")
    resume = out_dir / SWEEP_RESUME
    with staged_dir(out_dir) as stage:  # made before the search: an unwritable --out costs nothing
        res = optimise(spec.base, spec.bounds, spec.objective, spec.limits, seed=spec.seed, popsize=spec.popsize,
                       maxiter=spec.maxiter, tol=spec.tol, progress=progress)
        car = {f: getattr(res.car, f) for f in _sweep.CAR_FIELDS}
        text = ("# Written by 'quartercar optimise'. Usable as --damper-file; SI units.\n"
                + _toml_table("damper", res.damper.to_dict()) + "\n" + _toml_table("car", car) + "\n"
                + _toml_table("result", {"objective": res.objective, "value": res.value, "feasible": res.feasible,
                                         "evaluations": res.evaluations, "batch_calls": res.batch_calls,
                                         "generations": res.generations, "message": res.message,
                                         **{f"x_{n}": v for n, v in zip(res.names, res.x)}}) + "\n"
                + _toml_table("result.limits", res.limits) + "\n"
                + _toml_table("result.metrics", {k: v for k, v in res.metrics.items()}))
        frame = front = None
        if spec.pareto is not None:
            frame = _sweep.run_sweep(spec.pareto, resume / "pareto.csv", progress=progress, keep_chunks=True)
            xa, ya = spec.pareto_axes
            front = pareto_front(frame[xa], frame[ya])
            frame.insert(len(spec.pareto.names), "pareto", np.isin(np.arange(len(frame)), front))
            write_frame(stage / "pareto.csv", frame, float_format="%.17g")
            plot_pareto(frame, front, stage / "pareto.png", xa, ya, optimum=(res.metrics[xa], res.metrics[ya]),
                        title=f"{res.damper.name} damper: {', '.join(res.names)} swept, {len(frame)} variants")
        write_text(stage / "optimum.toml", text)
    shutil.rmtree(resume, ignore_errors=True)
    return res, frame, front


__all__ = ["optimise", "OptimiseResult", "BatchEvaluator", "pareto_front", "plot_pareto", "OptimiseSpec",
           "load_optimise_spec", "run_optimise_spec"]

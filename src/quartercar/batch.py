"""Many variants in one call: the same compiled kernel as :func:`simulate`, run
in parallel threads over variants, returning metrics without keeping time
histories unless asked (memory grows with N, not N x steps)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from . import comfort as _comfort
from . import metrics as _metrics
from .dampers.base import Damper
from .errors import InputError, SimulationError
from .kernels import integrator as _ki
from .kernels import laws as _laws
from .roads import Road
from .simulate import (RESULT_NAMES, SimulationResult, SolverOptions, check_info, failure_reason, fold_stored,
                       grid_points, initial_state, run_interruptible)
from .vehicle import STANDARD_GRAVITY, QuarterCar, gravity_value

#: metric columns of a batch, in order (as in SimulationResult.metrics(), without settling time)
METRIC_COLUMNS = tuple(f"{kind}_{q}" for q in _metrics.QUANTITIES for kind in ("peak", "peak_abs", "rms")) + \
    _metrics.EVENT_METRICS
#: comfort and road-holding columns a batch adds on request, from stored histories (:func:`run_comfort`)
COMFORT_COLUMNS = _comfort.COMFORT_METRICS
#: bytes of time histories one kernel call of :func:`run_comfort` may hold (14 quantities x points x 8 bytes a run)
HISTORY_BUDGET = 128 * 2**20
#: rows of the kernel's metric accumulators: the METRIC_NAMES quantities, then the events of .kernels.modes
N_ACC_ROWS = _ki.N_METRIC + 1


@dataclass
class PackedBatch:
    """Kernel-ready arrays for N variants (see :func:`pack`)."""

    car: np.ndarray  # (N, 5)
    grav: np.ndarray  # (N,)
    kind: np.ndarray  # (N,) int64
    law: np.ndarray  # (N, P) or (N, K, P): each damper's kernel_spec() parameters
    road: np.ndarray  # (N, R): each road's packed terms
    breaks: np.ndarray  # (N, B): road breakpoints, s, padded with inf
    y0: np.ndarray  # (N, S), padded with 0
    ny: np.ndarray  # (N,) int64

    def __len__(self) -> int:
        return self.car.shape[0]

    def take(self, sl) -> "PackedBatch":
        """Rows ``sl`` (a slice or index array) as a new PackedBatch."""
        return PackedBatch(*(np.ascontiguousarray(getattr(self, f)[sl]) for f in self.__dataclass_fields__))


@dataclass
class BatchResult:
    """Results of :func:`simulate_batch`.

    Attributes
    ----------
    metrics : pandas.DataFrame
        One row per variant, columns :data:`METRIC_COLUMNS` (SI units).
    histories : ndarray or None
        (N, 14, m) quantities of :data:`~quartercar.simulate.RESULT_NAMES`
        from ``store_from`` on, NaN-padded (only with ``store=True``).
    info : ndarray
        (N, 8) kernel status and step counters per variant (see
        :mod:`quartercar.kernels.integrator`); :meth:`reasons` says why a
        variant failed.
    """

    metrics: object
    histories: np.ndarray | None
    info: np.ndarray
    t_end: np.ndarray = field(repr=False)
    dt_out: np.ndarray = field(repr=False)
    first_stored: np.ndarray = field(repr=False)  # index of the first stored grid point per variant
    static_load: np.ndarray | None = field(default=None, repr=False)
    gravity: np.ndarray | None = field(default=None, repr=False)

    def __len__(self) -> int:
        return self.info.shape[0]

    def reasons(self) -> list[str]:
        """Per variant, why it failed (one sentence), or "" where it succeeded."""
        return failure_reasons(self.info)

    def t(self, i: int) -> np.ndarray:
        """Output times (s) of the stored history of variant ``i``."""
        n = int(math.floor(self.t_end[i] / self.dt_out[i] + 1e-9)) + 1
        return np.arange(self.first_stored[i], n) * self.dt_out[i]

    def result(self, i: int) -> SimulationResult:
        """Variant ``i`` as a :class:`SimulationResult` (needs ``store=True``)."""
        if self.histories is None:
            raise InputError("The batch was run with store=False: no time histories were kept.")
        n = self.t(i).size
        load = None if self.static_load is None else float(self.static_load[i])
        grav = 0.0 if self.gravity is None else float(self.gravity[i])
        return SimulationResult(self.histories[i, :, :n].copy(), {}, f"variant {i}", load, grav)._on_grid()


def _broadcast(name: str, values, cls) -> list:
    if isinstance(values, cls):
        return [values]
    try:
        items = list(values)
    except TypeError:
        raise InputError(f"The parameter '{name}' must be a {cls.__name__} or a sequence of them.") from None
    if not items:
        raise InputError(f"The parameter '{name}' must not be empty.")
    for i, v in enumerate(items):
        if not isinstance(v, cls):
            raise InputError(f"The parameter '{name}[{i}]' must be a {cls.__name__}.")
    return items


def _rows(arrays: list[np.ndarray], n: int, fill: float) -> np.ndarray:
    """Stack 1-D arrays (one per variant, or one shared) into an (n, max_len) array."""
    width = max(a.size for a in arrays)
    out = np.full((len(arrays), width), fill)
    for i, a in enumerate(arrays):
        out[i, : a.size] = a
    if len(arrays) == 1 and n > 1:
        out = np.repeat(out, n, axis=0)
    return out


def pack(cars, dampers, roads, *, initial: str = "rest", gravity: bool | float = False) -> PackedBatch:
    """Pack cars, damper laws and roads (each one object or N of them) for the kernel.

    Shared objects are packed once and repeated, so a sweep that varies one
    thing does not pay for the others.
    """
    cars = _broadcast("cars", cars, QuarterCar)
    dampers = _broadcast("dampers", dampers, Damper)
    roads = _broadcast("roads", roads, Road)
    n = max(len(cars), len(dampers), len(roads))
    for name, seq in (("cars", cars), ("dampers", dampers), ("roads", roads)):
        if len(seq) not in (1, n):
            raise InputError(f"The parameter '{name}' must have 1 or {n} entries (got {len(seq)}).")
    grav = gravity_value(gravity)
    for c in cars:
        c.lift_off_check(grav)
    specs = [d.kernel_spec() for d in dampers]
    kinds = np.array([k for k, _ in specs], dtype=np.int64)
    if kinds.size == 1:
        kinds = np.repeat(kinds, n)
    car = _rows([c.as_array() for c in cars], n, 0.0)
    law = _rows([p for _, p in specs], n, 0.0)
    if np.any(kinds != _laws.KIND_SEGMENTS):  # kernel layout of laws with state: one row per variant
        law = law[:, None, :].copy()
    road = _rows([r.kernel_params() for r in roads], n, 0.0)
    breaks = _rows([r.breakpoints() if r.breakpoints().size else np.array([np.inf]) for r in roads], n, np.inf)
    if initial == "rest" and len(dampers) == 1:  # the rest state depends on the law only
        y0s = [initial_state(cars[0], dampers[0], roads[0], initial, grav)]
    elif initial == "rest":
        y0s = [initial_state(cars[0], d, roads[0], initial, grav) for d in dampers]
    else:
        y0s = [initial_state(cars[i % len(cars)], dampers[i % len(dampers)], roads[i % len(roads)], initial, grav)
               for i in range(n)]
    y0 = _rows(y0s, n, 0.0)
    ny = np.array([y.size for y in y0s], dtype=np.int64)
    if ny.size == 1:
        ny = np.repeat(ny, n)
    return PackedBatch(car, np.full(n, grav), kinds, law, road, breaks, y0, ny)


def _per_variant(name: str, value, n: int) -> np.ndarray:
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        a = np.full(n, float(a))
    if a.shape != (n,) or not np.all(np.isfinite(a)) or not np.all(a > 0):
        raise InputError(f"The parameter '{name}' must be a positive number or {n} positive numbers.")
    return a


def n_threads() -> int:
    """Threads a batch runs on: Numba's thread count (``numba.set_num_threads``
    or ``NUMBA_NUM_THREADS``; default one per core)."""
    import numba

    return max(1, int(numba.get_num_threads()))


def _run_blocks(args: tuple, n: int) -> None:
    """Run the kernel over variants ``0 .. n-1`` in blocks on a thread pool.

    The kernel releases the GIL, so the blocks run in parallel; small blocks
    balance the load (a lightly damped variant takes several times the steps of
    a well damped one). Each variant's numbers do not depend on its block or
    thread. Ctrl-C sets every variant's abort flag (``args[-1]`` is the info
    array): the running variants stop within a step, the others do not start,
    and the interrupt is raised again.
    """
    info = args[-1]
    threads = min(n_threads(), n)
    if threads <= 1:
        run_interruptible(_ki.integrate_batch, args + (0, n), info)
        return
    size = max(1, min(_BLOCK, -(-n // (4 * threads))))
    starts = range(0, n, size)
    from concurrent.futures import ThreadPoolExecutor, wait

    with ThreadPoolExecutor(threads) as pool:
        futures = [pool.submit(_ki.integrate_batch, *args, a, min(a + size, n)) for a in starts]
        try:
            for f in futures:
                while not wait([f], timeout=0.25).done:
                    pass
                f.result()
        except KeyboardInterrupt:
            info[..., _ki.INFO_ABORT] = 1.0
            for f in futures:
                f.cancel()
            raise


def _layout_groups(packed: PackedBatch) -> list[tuple[np.ndarray | None, np.ndarray]]:
    """``(rows, law parameters)`` per kernel parameter layout (``rows=None``: all).

    A batch that mixes memoryless laws (kind 0, 1-D layout per variant) with
    laws that have a state or a table (2-D layout) is packed in the 2-D layout,
    which compiles only the latter's code (:mod:`quartercar.kernels.laws`): its
    memoryless rows run apart, in their own layout.
    """
    law = packed.law
    if law.ndim == 2:
        return [(None, law)]
    memoryless = packed.kind == _laws.KIND_SEGMENTS
    if not memoryless.any():
        return [(None, law)]
    groups = [(np.nonzero(memoryless)[0], np.ascontiguousarray(law[memoryless, 0, :]))]
    if not memoryless.all():
        groups.append((np.nonzero(~memoryless)[0], np.ascontiguousarray(law[~memoryless])))
    return groups


_BLOCK = 64  # variants per block: enough work per block that dispatching it is negligible
#: histories per chunk of :func:`_metrics_by_storing`, bytes: under the C allocator's largest threshold for
#: fresh pages (32 MiB in glibc), so its memory is reused from call to call, not paged in again
_STORE_CHUNK_BYTES = 16 * 2**20


def _metrics_by_storing(args: tuple, n: int, m: int, acc: np.ndarray, info: np.ndarray, starts, stops, dts) -> None:
    """The metrics of variants whose storing run defers its rows (:func:`.kernels.integrator.all_deferring`:
    a memoryless one-segment law that steps): stored in chunks of variants and folded
    (:func:`fold_stored`), cheaper than the metrics-only mode, which evaluates the right-hand side
    at every grid point. One chunk's histories take at most :data:`_STORE_CHUNK_BYTES`."""
    model, ny, grid, tol, window = args
    per = min(n, _STORE_CHUNK_BYTES // (_ki.N_OUT * 8 * m))
    hist = np.empty((per, _ki.N_OUT, m))
    for a in range(0, n, per):
        b = min(a + per, n)
        part = (tuple(x[a:b] for x in model), ny[a:b], tuple(x[a:b] for x in grid), tol, tuple(x[a:b] for x in window))
        _run_blocks(part + (hist[: b - a], np.empty((b - a, 0, 4)), info[a:b]), b - a)
        fold_stored(hist[: b - a], starts[a:b], stops[a:b], dts[a:b], acc[a:b])


def run_packed(packed: PackedBatch, t_end=10.0, *, dt_out=1e-3, window=None, solver: SolverOptions | None = None,
               store: bool = False, store_from=0.0, on_error: str = "raise", metrics: bool = True):
    """Run a :class:`PackedBatch` through the kernel.

    Returns ``(acc, info, out, t_end, dt_out, k0)`` as arrays; see
    :func:`simulate_batch` for the arguments.
    """
    if on_error not in ("raise", "nan"):
        raise InputError(f"The parameter 'on_error' must be 'raise' or 'nan' (got {on_error!r}).")
    if not (metrics or store):
        raise InputError("The parameter 'metrics' can be False only with store=True (nothing would be computed).")
    solver = solver or SolverOptions()
    n = len(packed)
    t_end = _per_variant("t_end", t_end, n)
    dt_out = _per_variant("dt_out", dt_out, n)
    n_out = grid_points(t_end, dt_out, n, stored=np.zeros(n))
    if window is None:
        w0, w1 = np.zeros(n), t_end.copy()
    else:
        w = np.asarray(window, dtype=float)
        w = np.broadcast_to(w, (n, 2)) if w.shape in ((2,), (n, 2)) else None
        if w is None or not np.all(w[:, 1] > w[:, 0]):
            raise InputError("The parameter 'window' must be (t0, t1) with t1 > t0, or one such pair per variant.")
        w0, w1 = np.ascontiguousarray(w[:, 0]) - 1e-12, np.ascontiguousarray(w[:, 1]) + 1e-12
    sf = np.broadcast_to(np.asarray(store_from, dtype=float), (n,))
    k0 = np.clip(np.ceil(sf / dt_out - 1e-9), 0, n_out - 1).astype(np.int64)
    m = int((n_out - k0).max()) if store else 0
    grid_points(t_end, dt_out, n, stored=np.full(n, m))
    out = np.full((n, _ki.N_OUT, m), np.nan) if store else None
    acc = np.empty((n, N_ACC_ROWS, 4))
    info = np.zeros((n, _ki.N_INFO))
    # storing from the window's start or earlier: the metrics come from the histories, not a second run
    _, w_start, w_stop = _window_samples(t_end, dt_out, None if window is None else w)
    from_hist = store and metrics and bool(np.all(k0 <= w_start))
    model = (packed.car, packed.grav, packed.kind, None, packed.road, packed.breaks, packed.y0)
    tol = solver.kernel_args()
    for idx, lp in _layout_groups(packed):
        def rows(a):
            return a if idx is None else np.ascontiguousarray(a[idx])

        # the kernel's tuples (see kernels.integrator.integrate_batch)
        args = (tuple(lp if a is None else rows(a) for a in model), rows(packed.ny),
                (rows(t_end), rows(dt_out), rows(n_out), rows(k0)), tol, (rows(w0), rows(w1)))
        g_acc, g_info = (acc, info) if idx is None else (np.empty((idx.size,) + acc.shape[1:]), rows(info))
        g_out = out if idx is None or not store else rows(out)
        ng = n if idx is None else idx.size
        second = metrics and not from_hist
        m_group = int(rows(n_out).max())
        if second and not store and lp.ndim == 2 and _ki.N_OUT * 8 * m_group <= _STORE_CHUNK_BYTES \
                and _ki.all_deferring(rows(packed.car), rows(packed.kind), lp):
            _metrics_by_storing(args, ng, m_group, g_acc, g_info, rows(w_start), rows(w_stop), rows(dt_out))
        elif second:
            _run_blocks(args + (np.empty((ng, _ki.N_OUT, 0)), g_acc, g_info), ng)
        elif not metrics:
            g_acc[:] = np.nan
        if store:  # the histories: a run in the storing mode (the same steps as the metrics run)
            _run_blocks(args + (g_out, np.empty((ng, 0, 4)), np.zeros_like(g_info) if second else g_info), ng)
        if idx is not None:
            acc[idx], info[idx] = g_acc, g_info
            if store:
                out[idx] = g_out
    if from_hist:
        fold_stored(out, w_start - k0, w_stop - k0, dt_out, acc)
    _refuse_out_of_range(acc, info)
    failed = np.nonzero(info[:, _ki.INFO_STATUS] != _ki.STATUS_OK)[0]
    if failed.size and on_error == "raise":
        try:
            check_info(info[failed[0]])
        except SimulationError as e:
            raise SimulationError(f"Variant {failed[0]} ({failed.size} of {n} failed): {e}") from None
    acc[failed] = np.nan
    return acc, info, (out if store else None), t_end, dt_out, k0


def _refuse_out_of_range(acc: np.ndarray, info: np.ndarray) -> None:
    """Mark a variant failed (STATUS_DIVERGED) whose metrics are non-finite, a second
    guard behind the kernel's own bounds on every step."""
    ok = info[:, _ki.INFO_STATUS] == _ki.STATUS_OK
    cnt = acc[:, 0, 3]  # NaN where metrics=False left the metrics uncomputed
    finite = np.all(np.isfinite(acc[:, :, 2]), axis=1) & (
        (cnt == 0) | np.all(np.isfinite(acc[:, :, :2]), axis=(1, 2)))  # no sample: max/min stay at -inf/inf
    bad = ok & ~np.isnan(cnt) & ~finite
    info[bad, _ki.INFO_STATUS] = _ki.STATUS_DIVERGED
    info[bad, _ki.INFO_COMPONENT] = -1


def static_loads(packed: PackedBatch) -> np.ndarray:
    """Static wheel load ``(m_s + m_u) g`` of each variant, N: ``g`` its gravity, or
    9.80665 m/s^2 for a run without gravity (whose tyre force is then the dynamic part)."""
    return (packed.car[:, 0] + packed.car[:, 1]) * np.where(packed.grav > 0.0, packed.grav, STANDARD_GRAVITY)


def comfort_names(names, option: str = "metrics") -> tuple[str, ...]:
    """Check a sequence of metric column names (:data:`METRIC_COLUMNS` and :data:`COMFORT_COLUMNS`)."""
    if isinstance(names, str) or not hasattr(names, "__iter__"):
        raise InputError(f"The parameter '{option}' must be True, False or a list of metric column names.")
    out = tuple(names)
    allowed = METRIC_COLUMNS + COMFORT_COLUMNS
    bad = [n for n in out if n not in allowed]
    if bad or not out or len(set(out)) != len(out):
        raise InputError(f"The parameter '{option}' must list distinct metric columns: any of "
                         f"{', '.join(COMFORT_COLUMNS)} or the kernel's ({METRIC_COLUMNS[0]}, ...)"
                         + (f" (got {', '.join(map(repr, bad))})" if bad else "") + ".")
    return out


def _window_samples(t_end: np.ndarray, dt_out: np.ndarray, window) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Grid points per run and the evaluated samples ``start:stop`` of the metric window."""
    n_out = np.floor(t_end / dt_out + 1e-9).astype(np.int64) + 1
    if window is None:
        return n_out, np.zeros_like(n_out), n_out
    w = np.broadcast_to(np.asarray(window, dtype=float), (t_end.size, 2))
    # the samples t_k = k dt_out with w0 - 1e-12 <= t_k <= w1 + 1e-12, as the kernel's window
    start = np.maximum(np.ceil((w[:, 0] - 1e-12) / dt_out - 1e-9), 0).astype(np.int64)
    stop = np.minimum(np.floor((w[:, 1] + 1e-12) / dt_out + 1e-9).astype(np.int64) + 1, n_out)
    return n_out, start, stop


def check_comfort(t_end, dt_out, window=None, weighting: str = "Wk") -> None:
    """InputError if the comfort metrics do not apply to runs of ``t_end`` s on a ``dt_out`` s grid."""
    t_end, dt_out = np.atleast_1d(np.asarray(t_end, float)), np.atleast_1d(np.asarray(dt_out, float))
    t_end, dt_out = np.broadcast_arrays(t_end, dt_out)
    _, start, stop = _window_samples(t_end, dt_out, window)
    for dt, m in {(float(d), int(k)) for d, k in zip(dt_out, stop - start)}:
        reason = _comfort.not_applicable(1.0 / dt, m, weighting)
        if reason:
            raise InputError(f"The comfort metrics ({', '.join(COMFORT_COLUMNS)}) do not apply: {reason}.")


def run_comfort(packed: PackedBatch, t_end=10.0, *, dt_out=1e-3, window=None, solver: SolverOptions | None = None,
                on_error: str = "raise", weighting: str = "Wk", budget: int = HISTORY_BUDGET):
    """Kernel metrics and the comfort columns of a :class:`PackedBatch`, from one storing run per variant.

    The variants run in the storing mode in kernel calls of at most ``budget``
    bytes of histories each; each call's body acceleration, tyre force and
    suspension deflection are reduced at once, as blocks of equal-length runs,
    by :func:`quartercar.comfort.block_metrics` (no loop over variants), and the
    histories dropped. The kernel's own metric columns come from the same
    histories (max, min and sum of squares over the window: the samples the
    folding kernel visits, so equal to its numbers to rounding), so no variant
    runs twice.

    Returns
    -------
    (acc, comfort, info)
        ``acc`` (N, N_ACC_ROWS, 4) as :func:`run_packed` (for :func:`metrics_frame`),
        ``comfort`` (N, len(COMFORT_COLUMNS)) in the columns' order (dtl relative
        to :func:`static_loads`), ``info`` (N, N_INFO); NaN metrics for a failed variant.
    """
    n = len(packed)
    t_end = _per_variant("t_end", t_end, n)
    dt_out = _per_variant("dt_out", dt_out, n)
    check_comfort(t_end, dt_out, window, weighting)
    win = None if window is None else np.broadcast_to(np.asarray(window, dtype=float), (n, 2))
    n_out, start, stop = _window_samples(t_end, dt_out, win)
    loads = static_loads(packed)
    total = packed.grav > 0.0
    acc = np.full((n, N_ACC_ROWS, 4), np.nan)
    values = np.full((n, len(COMFORT_COLUMNS)), np.nan)
    info = np.zeros((n, _ki.N_INFO))
    rows_acc, rows_force, rows_defl = (RESULT_NAMES.index(q) for q in ("body_acc", "tyre_force", "susp_defl"))
    a = 0
    while a < n:
        per_run = _ki.N_OUT * 8 * int(n_out[a])
        b = min(n, a + max(1, int(budget) // per_run))
        sl = slice(a, b)
        _, info[sl], hist, *_ = run_packed(packed.take(sl), t_end[sl], dt_out=dt_out[sl], solver=solver, store=True,
                                           metrics=False, on_error=on_error)
        ok = info[sl, _ki.INFO_STATUS] == _ki.STATUS_OK
        # the kernel's metric columns from the same histories, every variant over its window (the
        # failed ones are set to NaN below)
        fold_stored(hist, start[sl], stop[sl], dt_out[sl], acc[sl])
        keys = np.stack([n_out[sl], start[sl], stop[sl], dt_out[sl].view(np.int64), total[sl]], axis=1)
        for key in np.unique(keys[ok], axis=0):  # one block per run length and window, not per variant
            rows = np.nonzero(ok & np.all(keys == key, axis=1))[0]
            m, k0, k1 = (int(v) for v in key[:3])
            block = hist if rows.size == hist.shape[0] else hist[rows]
            blk = _comfort.block_metrics(block[:, rows_acc, :m], 1.0 / dt_out[a + rows[0]],
                                         tyre_force=block[:, rows_force, :m], static_load=loads[a + rows],
                                         total=bool(key[4]), start=k0, stop=k1, weighting=weighting)
            values[a + rows] = np.column_stack([blk[c] for c in COMFORT_COLUMNS])
        del hist
        a = b
    _refuse_out_of_range(acc, info)
    failed = info[:, _ki.INFO_STATUS] != _ki.STATUS_OK
    acc[failed], values[failed] = np.nan, np.nan
    return acc, values, info


def failure_reasons(info: np.ndarray) -> list[str]:
    """One sentence per variant ("" where it succeeded), from a batch's ``info``."""
    return [failure_reason(row) for row in info]


def metrics_frame(acc: np.ndarray):
    """The metric columns (pandas DataFrame) from kernel accumulators (N, N_METRIC, 4)."""
    import pandas as pd

    cols = {}
    with np.errstate(invalid="ignore", divide="ignore"):
        cnt = acc[:, 0, 3]  # the sample count is kept once, in row 0
        for q in _metrics.QUANTITIES:
            i = _ki.METRIC_NAMES.index(q)  # the kernel's row of quantity q
            mx, mn, s2 = acc[:, i, 0], acc[:, i, 1], acc[:, i, 2]
            cols[f"peak_{q}"] = mx
            cols[f"peak_abs_{q}"] = np.maximum(mx, -mn)
            cols[f"rms_{q}"] = np.sqrt(s2 / cnt)
    for j, name in enumerate(_metrics.EVENT_METRICS):  # the events row (zeros for a car without lift-off/stops)
        cols[name] = acc[:, _ki.N_METRIC, j] if acc.shape[1] > _ki.N_METRIC else np.full(acc.shape[0], np.nan)
    return pd.DataFrame({c: cols[c] for c in METRIC_COLUMNS})


def simulate_batch(
    cars: QuarterCar | Sequence[QuarterCar],
    dampers: Damper | Sequence[Damper],
    roads: Road | Sequence[Road],
    t_end=10.0,
    *,
    dt_out=1e-3,
    window=None,
    initial: str = "rest",
    gravity: bool | float = False,
    solver: SolverOptions | None = None,
    store: bool = False,
    store_from=0.0,
    progress: bool = False,
    chunk_size: int = 4096,
    on_error: str = "raise",
    metrics=True,
    weighting: str = "Wk",
) -> BatchResult:
    """Simulate N variants with the compiled kernel, in parallel over cores.

    Parameters
    ----------
    cars, dampers, roads
        Each one object or a sequence of N (shared objects are broadcast).
    t_end, dt_out : float or (N,) array
        End time and output spacing per variant, s.
    window : (t0, t1) or (N, 2) array, optional
        Metric window, s (default: the whole run).
    initial, gravity, solver
        As in :func:`~quartercar.simulate.simulate`.
    store : bool
        Keep time histories (from ``store_from`` s on) in ``histories``.
    metrics : bool or sequence of str
        ``True`` (default): the columns :data:`METRIC_COLUMNS`, folded by the
        kernel. With ``store=True`` they come from the stored histories (one
        compiled pass, no second run) when those cover the window
        (``store_from`` at or before its start), else from a second,
        metrics-only run of every variant (the same steps); ``False`` skips
        them and leaves the metric columns NaN (only with ``store=True``). A
        list of names gives exactly those columns, in that order: any of
        :data:`METRIC_COLUMNS` and the comfort columns
        :data:`COMFORT_COLUMNS` (``a_w``, ``vdv``, ``mtvv``, ``crest_factor``
        by ISO 2631-1 and ``dtl``, as :meth:`SimulationResult.metrics`); with a
        comfort column the variants run in the storing mode in chunks of at
        most :data:`HISTORY_BUDGET` bytes (:func:`run_comfort`), and all columns
        come from those histories.
    weighting : str
        ISO 2631-1 weighting of ``a_w`` and the others (``"Wk"``); only with comfort columns.
    progress : bool
        Show a progress bar over chunks of ``chunk_size`` variants.
    on_error : {"raise", "nan"}
        A failed variant raises, or gives NaN metrics and a status in ``info``.

    Returns
    -------
    BatchResult
        ``metrics`` rows agree with :meth:`SimulationResult.metrics` of single
        runs (same kernel, same grid).
    """
    packed = pack(cars, dampers, roads, initial=initial, gravity=gravity)
    n = len(packed)
    columns = None if isinstance(metrics, (bool, np.bool_)) else comfort_names(metrics)
    with_comfort = columns is not None and any(c in COMFORT_COLUMNS for c in columns)
    if not with_comfort and weighting != "Wk":
        raise InputError("The parameter 'weighting' applies only with comfort columns in 'metrics' "
                         f"({', '.join(COMFORT_COLUMNS)}).")
    if not (isinstance(chunk_size, int) and chunk_size > 0):
        raise InputError(f"The parameter 'chunk_size' must be a positive integer (got {chunk_size!r}).")
    t_end_a = _per_variant("t_end", t_end, n)
    dt_a = _per_variant("dt_out", dt_out, n)
    n_out = grid_points(t_end_a, dt_a, n, stored=np.zeros(n))
    win = None if window is None else np.broadcast_to(np.asarray(window, dtype=float), (n, 2))
    sf = np.broadcast_to(np.asarray(store_from, dtype=float), (n,))
    if store:  # the histories of all chunks, NaN-padded to the longest
        k0 = np.clip(np.ceil(sf / dt_a - 1e-9), 0, n_out - 1)
        grid_points(t_end_a, dt_a, n, stored=np.full(n, int((n_out - k0).max())))
    parts = []
    bounds = list(range(0, n, chunk_size)) + [n]
    it = zip(bounds[:-1], bounds[1:])
    if progress:
        from tqdm.auto import tqdm

        it = tqdm(list(it), desc="variants", unit="chunk", disable=None)
    if with_comfort:
        check_comfort(t_end_a, dt_a, win, weighting)
    comfort_parts = []
    for a, b in it:
        w = None if win is None else win[a:b]
        if with_comfort:
            c_acc, c_val, c_info = run_comfort(packed.take(slice(a, b)), t_end_a[a:b], dt_out=dt_a[a:b], window=w,
                                               solver=solver, on_error=on_error, weighting=weighting)
            comfort_parts.append(c_val)
        if with_comfort and not store:
            parts.append((c_acc, c_info, None, None, None, np.zeros(b - a, dtype=np.int64)))
            continue
        part = run_packed(packed.take(slice(a, b)), t_end_a[a:b], dt_out=dt_a[a:b], window=w, solver=solver,
                          store=store, store_from=sf[a:b], on_error=on_error,
                          metrics=bool(metrics) and not with_comfort)
        parts.append((c_acc, c_info) + part[2:] if with_comfort else part)
    acc = np.concatenate([p[0] for p in parts])
    info = np.concatenate([p[1] for p in parts])
    hist = None
    if store and len(parts) == 1:  # one chunk: its histories as they are (a copy costs as much as the run)
        hist = parts[0][2]
    elif store:
        m = max(p[2].shape[2] for p in parts)
        hist = np.full((n, _ki.N_OUT, m), np.nan)
        row = 0
        for p in parts:
            hist[row: row + p[2].shape[0], :, : p[2].shape[2]] = p[2]
            row += p[2].shape[0]
    k0 = np.concatenate([p[5] for p in parts])
    frame = metrics_frame(acc)
    if columns is not None:
        if with_comfort:
            values = np.concatenate(comfort_parts)
            for j, c in enumerate(COMFORT_COLUMNS):
                frame[c] = values[:, j]
        frame = frame[list(columns)]
    return BatchResult(frame, hist, info, t_end_a, dt_a, k0, static_loads(packed), packed.grav.copy())


__all__ = ["simulate_batch", "pack", "run_packed", "run_comfort", "metrics_frame", "static_loads", "check_comfort",
           "comfort_names", "PackedBatch", "BatchResult", "METRIC_COLUMNS", "COMFORT_COLUMNS", "HISTORY_BUDGET",
           "RESULT_NAMES"]

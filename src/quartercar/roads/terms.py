"""One small class per kind of road term: its packing for the kernel, scaling and breakpoints.

A :class:`~quartercar.roads.Road` is a tuple of these terms. Each term maps an
independent variable ``t`` (s for a road in time, m for a
:class:`~quartercar.roads.Profile` in space) to a height (m) and knows

* ``row(offset)``: its row of :data:`~quartercar.kernels.roads.TERM_WIDTH` numbers
  in the packed array the kernel reads (columns named in :mod:`quartercar.kernels.roads`);
  ``data()``: the extra numbers stored after the rows (tables only);
* ``scaled(f)``: every height times ``f``;
* ``time_scaled(f)``: ``x(t) -> x(f t)`` (passed ``f`` times faster);
* ``shifted(dt)``: ``x(t) -> x(t - dt)`` (``dt`` later);
* ``breakpoints()``: where it or one of its derivatives is not smooth.

A new kind of term is one class here and its branch in each function of
:mod:`quartercar.kernels.roads`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Self

import numpy as np

from ..kernels import roads as _k


def _row(kind: int, **cols: float) -> list[float]:
    row = [0.0] * _k.TERM_WIDTH
    row[_k.KIND] = float(kind)
    for name, value in cols.items():
        row[getattr(_k, name)] = float(value)
    return row


class _Window:
    """Time handling of a term that acts between its ends ``t0`` and ``t1``: both move together."""

    def time_scaled(self, f: float) -> Self:
        return replace(self, t0=self.t0 / f, t1=self.t1 / f)

    def shifted(self, dt: float) -> Self:
        return replace(self, t0=self.t0 + dt, t1=self.t1 + dt)

    def breakpoints(self) -> list[float]:
        return [self.t0, self.t1]


@dataclass(frozen=True)
class CosBump(_Window):
    """``amp (1 - cos(2 pi (t - t0) / (t1 - t0))) / 2`` on ``[t0, t1)``, zero elsewhere."""

    t0: float
    t1: float
    amp: float

    def row(self, offset: int) -> list[float]:
        return _row(_k.COS_BUMP, BUMP_T0=self.t0, BUMP_T1=self.t1, BUMP_W=2.0 * math.pi / (self.t1 - self.t0),
                    BUMP_HALF=0.5 * self.amp)

    def scaled(self, f: float) -> "CosBump":
        return replace(self, amp=self.amp * f)


@dataclass(frozen=True)
class AdamsStep(_Window):
    """Adams ``STEP(t, t0, h0, t1, h1)``: ``h0`` before ``t0``, cubic blend, ``h1`` from ``t1``."""

    t0: float
    h0: float
    t1: float
    h1: float

    def row(self, offset: int) -> list[float]:
        return _row(_k.STEP, STEP_T0=self.t0, STEP_H0=self.h0, STEP_T1=self.t1, STEP_H1=self.h1)

    def scaled(self, f: float) -> "AdamsStep":
        return replace(self, h0=self.h0 * f, h1=self.h1 * f)


@dataclass(frozen=True)
class Jump:
    """Heaviside step: ``height`` from ``t0`` on (right-continuous), zero before.

    ``t0 = -inf`` makes a constant (:func:`constant`); it has no breakpoint.
    """

    t0: float
    height: float

    def row(self, offset: int) -> list[float]:
        return _row(_k.HEAVISIDE, JUMP_T0=self.t0, JUMP_H=self.height)

    def scaled(self, f: float) -> "Jump":
        return replace(self, height=self.height * f)

    def time_scaled(self, f: float) -> "Jump":
        return replace(self, t0=self.t0 / f)

    def shifted(self, dt: float) -> "Jump":
        return replace(self, t0=self.t0 + dt)

    def breakpoints(self) -> list[float]:
        return [self.t0] if math.isfinite(self.t0) else []


def constant(height: float) -> Jump:
    """A constant height (m) for all ``t``."""
    return Jump(-math.inf, height)


@dataclass(frozen=True)
class Sine:
    """``amp sin(2 pi freq (t - t_start) + phase)`` on ``[t_start, t_stop)``, zero elsewhere."""

    amp: float
    freq: float
    phase: float
    t_start: float
    t_stop: float

    def row(self, offset: int) -> list[float]:
        return _row(_k.SINE, SINE_AMP=self.amp, SINE_FREQ=self.freq, SINE_PHASE=self.phase,
                    SINE_START=self.t_start, SINE_STOP=self.t_stop)

    def scaled(self, f: float) -> "Sine":
        return replace(self, amp=self.amp * f)

    def time_scaled(self, f: float) -> "Sine":
        return replace(self, freq=self.freq * f, t_start=self.t_start / f, t_stop=self.t_stop / f)

    def shifted(self, dt: float) -> "Sine":
        return replace(self, t_start=self.t_start + dt, t_stop=self.t_stop + dt)

    def breakpoints(self) -> list[float]:
        return [v for v in (self.t_start, self.t_stop) if math.isfinite(v)]


@dataclass(frozen=True, eq=False)
class Table:
    """Samples ``(t_i, x_i)``, linear between them, the end values held outside.

    ``t`` and ``x`` are read-only float arrays (``t`` strictly increasing, at
    least two samples); every sample is a breakpoint.
    """

    t: np.ndarray
    x: np.ndarray

    def __post_init__(self):
        for name in ("t", "x"):
            a = np.array(getattr(self, name), dtype=float)
            a.flags.writeable = False
            object.__setattr__(self, name, a)

    def __eq__(self, other):
        return isinstance(other, Table) and np.array_equal(self.t, other.t) and np.array_equal(self.x, other.x)

    def __hash__(self):
        return hash((self.t.tobytes(), self.x.tobytes()))

    def row(self, offset: int) -> list[float]:
        return _row(_k.TABLE, TABLE_OFFSET=offset, TABLE_N=self.t.size,
                    TABLE_INV_H=(self.t.size - 1) / (self.t[-1] - self.t[0]))

    def data(self) -> np.ndarray:
        return np.concatenate([self.t, self.x])

    def scaled(self, f: float) -> "Table":
        return Table(self.t, self.x * f)

    def time_scaled(self, f: float) -> "Table":
        return Table(self.t / f, self.x)

    def shifted(self, dt: float) -> "Table":
        return Table(self.t + dt, self.x)

    def breakpoints(self) -> np.ndarray:
        return self.t


TERM_TYPES = (CosBump, AdamsStep, Jump, Sine, Table)


def pack(terms) -> np.ndarray:
    """The packed array of :mod:`quartercar.kernels.roads` for ``terms``."""
    offset = 1 + _k.TERM_WIDTH * len(terms)
    rows: list[float] = [float(len(terms))]
    data = []
    for term in terms:
        rows.extend(term.row(offset))
        if isinstance(term, Table):
            data.append(term.data())
            offset += data[-1].size
    return np.concatenate([np.array(rows, dtype=float), *data])


def breakpoints(terms) -> np.ndarray:
    """Sorted unique breakpoints of ``terms``."""
    parts = [np.asarray(term.breakpoints(), dtype=float) for term in terms]
    return np.unique(np.concatenate(parts)) if parts else np.empty(0)

"""Common interface of shock absorber laws.

Every law gives the compiled kernel a ``(kind, params)`` pair through
:meth:`Damper.kernel_spec`; the kernel dispatches on ``kind``
(:mod:`quartercar.kernels.laws`). Memoryless laws f(v) are all represented in
the kernel as *segments*: velocity bands ``[b_{i-1}, b_i)`` each with its own
polynomial in ``(v - v0_i)``. The kernel integrates every step inside one
segment and locates the crossing of a band edge exactly (event location), so
kinks and jumps of a law (Eq. 1-2) never sit inside a Runge-Kutta step.
Laws with internal state (hysteresis) declare ``n_states > 0``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from ..kernels.laws import KIND_SEGMENTS


class Damper(ABC):
    """A shock absorber law: force (N, positive in rebound) of the damper motion."""

    #: number of internal state variables the kernel integrates with the car
    n_states: int = 0
    #: short name used in tables and the CLI
    name: str = "damper"

    @abstractmethod
    def kernel_spec(self) -> tuple[int, np.ndarray]:
        """Return ``(kind, params)`` for the compiled kernel."""

    @staticmethod
    def schema():
        """The checker (:mod:`quartercar.inputs`) of this law's table in scenario and damper files,
        ``type`` apart; a law read from files declares it, and :data:`quartercar.dampers.TYPES` lists it."""
        raise NotImplementedError("this damper law is not read from input files")

    def initial_states(self) -> np.ndarray:
        """Initial values of the internal states (empty for memoryless laws)."""
        return np.zeros(self.n_states)

    def rest_force(self) -> float:
        """Force at rest (zero velocity, initial internal states), N; used for
        the static-equilibrium initial state."""
        return 0.0

    def kernel_column(self, key: str, index: int = -1) -> int | None:
        """Column of ``kernel_spec()[1]`` holding the parameter ``key`` of
        :meth:`to_dict` (entry ``index`` of a list), if it is exactly one kernel
        number, so that a variant may overwrite that column; None otherwise."""
        return None


class MemorylessDamper(Damper):
    """A law ``f(v)`` of the damper velocity ``v = x_s' - x_u'`` only (m/s -> N)."""

    @abstractmethod
    def segments(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Band representation of the law.

        Returns
        -------
        breakpoints : ndarray, shape (n - 1,)
            Strictly increasing band edges, m/s. Band ``i`` is
            ``breakpoints[i-1] <= v < breakpoints[i]``.
        origins : ndarray, shape (n,)
            Expansion point ``v0_i`` of each band's polynomial, m/s.
        coefficients : ndarray, shape (n, d + 1)
            Ascending coefficients: ``f = sum_k C[i, k] (v - v0_i)^k``.
        """

    def _cached_segments(self):
        # laws are not changed after construction: build the bands once
        seg = self.__dict__.get("_segments_cache")
        if seg is None:
            seg = self.__dict__["_segments_cache"] = self.segments()
        return seg

    def force(self, v: np.ndarray | float) -> np.ndarray:
        """Damper force at velocity ``v`` (m/s), N; vectorised."""
        bp, v0, c = self._cached_segments()
        v = np.asarray(v, dtype=float)
        seg = np.searchsorted(bp, v, side="right")
        x = v - v0[seg]
        out = np.zeros_like(x)
        for k in range(c.shape[1] - 1, -1, -1):  # Horner
            out = out * x + c[seg, k]
        return out

    def rest_force(self) -> float:
        return float(self.force(0.0))

    def __call__(self, v: np.ndarray | float) -> np.ndarray:
        return self.force(v)

    def kernel_spec(self) -> tuple[int, np.ndarray]:
        """Pack as ``[n, d, b_1..b_{n-1}, (v0_i, C_i0..C_id) for each band]`` (a new array each call)."""
        packed = self.__dict__.get("_spec_cache")  # laws are not changed after construction: pack once
        if packed is None:
            bp, v0, c = self._cached_segments()
            n, d1 = c.shape
            rows = np.column_stack([v0, c]).ravel()
            packed = self.__dict__["_spec_cache"] = np.concatenate([[n, d1 - 1], bp, rows]).astype(float)
        return KIND_SEGMENTS, packed.copy()

    def coefficient_column(self, band: int, power: int) -> int:
        """Column of ``C[band, power]`` in :meth:`kernel_spec`'s parameters."""
        _, _, c = self._cached_segments()
        n, d1 = c.shape
        return 2 + (n - 1) + band * (d1 + 1) + 1 + power

    @staticmethod
    def packed_coefficient_columns(params: np.ndarray) -> list[int]:
        """Columns of every force coefficient ``C_ik`` in packed parameters
        ``params`` (one row of :meth:`kernel_spec`'s layout)."""
        n, d = int(params[0]), int(params[1])
        return [2 + (n - 1) + i * (d + 2) + 1 + k for i in range(n) for k in range(d + 1)]

    @staticmethod
    def packed_force(params: np.ndarray, v: float = 0.0) -> np.ndarray:
        """Force (N) at velocity ``v`` (m/s) of each row of packed parameters
        ``params`` (N, P), all rows of the same band count and degree; as
        :meth:`force` of the laws they were packed from."""
        n, d = int(params[0, 0]), int(params[0, 1])
        seg = (params[:, 2: 2 + n - 1] <= v).sum(axis=1)
        first = 2 + (n - 1) + seg * (d + 2)
        rows = np.arange(params.shape[0])
        x = v - params[rows, first]
        out = np.zeros(params.shape[0])
        for k in range(d, -1, -1):  # Horner
            out = out * x + params[rows, first + 1 + k]
        return out

"""Road displacement inputs ``x_r(t)`` (m, positive up) for the tyre base.

A :class:`Road` is a sum of terms; each term is smooth between its
breakpoints, and the integrator never steps across a breakpoint
(:mod:`quartercar.kernels.integrator`). Build roads with the functions below
and add them with ``+``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from .errors import InputError, finite_array, non_negative, positive, real, strictly_increasing
from .kernels import roads as _k

# term kinds (Python side only; the kernel sees the packed interval table)
COS_BUMP, STEP, HEAVISIDE, SINE, TABLE = range(5)
MAX_SINUSOIDS = 2  # sinusoidal terms active at once (kernel row layout)


@dataclass(frozen=True)
class Road:
    """A road profile: a sum of bumps, steps, sines and sampled tables.

    Use :func:`paper_bump`, :func:`cosine_bumps`, :func:`adams_step_bump`,
    :func:`step`, :func:`sine` or :func:`sampled` to build one; add roads
    with ``+``.
    """

    terms: tuple = ()
    tables: tuple = field(default=(), repr=False)
    name: str = "road"

    def __add__(self, other: "Road") -> "Road":
        if not isinstance(other, Road):
            return NotImplemented
        shift = len(self.tables)
        terms = self.terms + tuple(
            (k, a + shift if k == TABLE else a, *rest) for (k, a, *rest) in other.terms
        )
        return Road(terms, self.tables + other.tables, f"{self.name}+{other.name}")

    def breakpoints(self) -> np.ndarray:
        """Sorted times (s) at which the profile or one of its derivatives is not smooth."""
        return self._breakpoints.copy()

    def kernel_params(self) -> np.ndarray:
        """The interval table of :mod:`quartercar.kernels.roads` (flattened rows)."""
        return self._packed.copy()

    @cached_property
    def _breakpoints(self) -> np.ndarray:
        pts: list[float] = []
        for kind, *vals in self.terms:
            if kind == COS_BUMP:
                pts += [vals[0], vals[1]]
            elif kind == STEP:
                pts += [vals[0], vals[2]]
            elif kind == HEAVISIDE:
                pts += [vals[0]]
            elif kind == SINE:
                pts += [v for v in (vals[3], vals[4]) if math.isfinite(v)]
            elif kind == TABLE:
                pts += list(self.tables[int(vals[0])][0])
        return np.unique(np.array(pts, dtype=float))

    @cached_property
    def _packed(self) -> np.ndarray:
        tb = self._breakpoints
        n = tb.size + 1
        lefts = np.concatenate([[tb[0] if tb.size else 0.0], tb])
        rows = np.zeros((n, _k.ROW))
        rows[:, 0] = lefts
        tables = [(np.asarray(t), np.asarray(x)) for t, x in self.tables]
        for i in range(n):
            o = lefts[i]
            # a point strictly inside interval i decides which branch of each term applies
            if tb.size == 0:
                probe = 0.0
            elif i == 0:
                probe = tb[0] - 1.0
            elif i == n - 1:
                probe = tb[-1] + 1.0
            else:
                probe = 0.5 * (tb[i - 1] + tb[i])
            poly = np.zeros(4)
            trig = []
            for kind, *v in self.terms:
                if kind == COS_BUMP:
                    t0, t1, a = v
                    if t0 <= probe < t1:
                        w = 2.0 * math.pi / (t1 - t0)
                        poly[0] += 0.5 * a
                        trig.append((0.5 * a, w, w * (o - t0) + math.pi))
                elif kind == STEP:
                    t0, h0, t1, h1 = v
                    if probe < t0:
                        poly[0] += h0
                    elif probe >= t1:
                        poly[0] += h1
                    else:  # h0 + (h1 - h0) u^2 (3 - 2u), u = (tau + o - t0) / L, expanded in tau
                        lam = 1.0 / (t1 - t0)
                        u = np.polynomial.Polynomial([(o - t0) * lam, lam])
                        p = h0 + (h1 - h0) * u * u * (3.0 - 2.0 * u)
                        poly[: p.coef.size] += p.coef
                elif kind == HEAVISIDE:
                    t0, h = v
                    if probe >= t0:
                        poly[0] += h
                elif kind == SINE:
                    a, f, ph, ts, te = v
                    if ts <= probe < te:
                        w = 2.0 * math.pi * f
                        trig.append((a, w, w * (o - ts) + ph - 0.5 * math.pi))
                else:  # TABLE, linear between samples, held outside
                    tt, xx = tables[int(v[0])]
                    if probe < tt[0]:
                        poly[0] += xx[0]
                    elif probe >= tt[-1]:
                        poly[0] += xx[-1]
                    else:
                        k = int(np.searchsorted(tt, probe, side="right")) - 1
                        slope = (xx[k + 1] - xx[k]) / (tt[k + 1] - tt[k])
                        poly[0] += xx[k] + slope * (o - tt[k])
                        poly[1] += slope
            if len(trig) > MAX_SINUSOIDS:
                raise InputError(
                    f"The road has {len(trig)} sinusoidal terms active at t = {probe:g} s; "
                    f"at most {MAX_SINUSOIDS} may overlap."
                )
            rows[i, 1:5] = poly
            for j, (a, w, ph) in enumerate(trig):
                rows[i, 5 + 3 * j: 8 + 3 * j] = (a, w, ph)
        return rows.ravel()

    def displacement(self, t) -> np.ndarray:
        """Road displacement ``x_r`` (m) at times ``t`` (s)."""
        return self._eval(t)[0]

    def velocity(self, t) -> np.ndarray:
        """Road velocity ``x_r'`` (m/s) at times ``t`` (s)."""
        return self._eval(t)[1]

    def _eval(self, t):
        t = np.atleast_1d(np.asarray(t, dtype=float)).ravel()
        return _k.road_eval_many(self._packed, self._breakpoints, t)


def cosine_bumps(bumps, name: str = "cosine-bumps") -> Road:
    """One-period cosine bumps (paper Eq. 11 generalised).

    Parameters
    ----------
    bumps : sequence of (start, end, amplitude)
        Each bump rises from 0 to ``amplitude`` (m) and back over
        ``[start, end]`` (s): ``x_r = a (1 - cos(2 pi (t - start)/(end - start))) / 2``.
    """
    terms = []
    for i, b in enumerate(bumps):
        try:
            t0, t1, a = b
        except (TypeError, ValueError):
            raise InputError(f"The parameter 'bumps[{i}]' must be (start, end, amplitude).") from None
        t0 = non_negative(f"bumps[{i}].start", t0)
        t1 = real(f"bumps[{i}].end", t1)
        if not t1 > t0:
            raise InputError(f"The parameter 'bumps[{i}].end' must be greater than its start ({t1:g} <= {t0:g}).")
        terms.append((COS_BUMP, t0, t1, real(f"bumps[{i}].amplitude", a)))
    if not terms:
        raise InputError("The parameter 'bumps' needs at least one bump.")
    return Road(tuple(terms), name=name)


def paper_bump() -> Road:
    """Eq. 11: 11 cm cosine bump over 0.50-0.75 s and 5.5 cm over 3.00-3.25 s.

    Eq. 11 writes ``a (1 - cos(8 pi t)) / 2`` in absolute time; both windows
    start on a whole period of ``cos(8 pi t)``, so it equals the local form.
    """
    return cosine_bumps([(0.50, 0.75, 0.11), (3.00, 3.25, 0.055)], name="paper-bump")


def adams_step(t0: float, h0: float, t1: float, h1: float) -> Road:
    """Adams ``STEP(time, t0, h0, t1, h1)``: cubic ``h0 + (h1-h0) u^2 (3 - 2u)``, ``u=(t-t0)/(t1-t0)``."""
    t0 = real("t0", t0)
    t1 = real("t1", t1)
    if not t1 > t0:
        raise InputError(f"The parameter 't1' must be greater than 't0' ({t1:g} <= {t0:g}).")
    return Road(((STEP, t0, real("h0", h0), t1, real("h1", h1)),), name="step-fn")


def adams_step_bump() -> Road:
    """The paper's Adams road: four STEP functions forming the two bumps.

    ``STEP(t,0.5,0,0.625,0.11) + STEP(t,0.625,0,0.75,-0.11) +
    STEP(t,3.0,0,3.125,0.055) + STEP(t,3.125,0,3.25,-0.055)``.
    """
    r = (
        adams_step(0.5, 0.0, 0.625, 0.11)
        + adams_step(0.625, 0.0, 0.75, -0.11)
        + adams_step(3.0, 0.0, 3.125, 0.055)
        + adams_step(3.125, 0.0, 3.25, -0.055)
    )
    return Road(r.terms, name="adams-step-bump")


def step(t0: float, height: float) -> Road:
    """Heaviside step of ``height`` (m) at ``t0`` (s)."""
    return Road(((HEAVISIDE, non_negative("t0", t0), real("height", height)),), name="step")


def sine(amplitude: float, frequency: float, phase: float = 0.0, t_start: float = 0.0,
         t_stop: float = math.inf) -> Road:
    """Sinusoid ``a sin(2 pi f (t - t_start) + phase)`` for ``t_start <= t < t_stop``.

    Parameters
    ----------
    amplitude : float
        m (> 0).
    frequency : float
        Hz (> 0).
    phase : float
        rad.
    t_start, t_stop : float
        s; zero outside.
    """
    a = positive("amplitude", amplitude)
    f = positive("frequency", frequency)
    t_start = non_negative("t_start", t_start)
    t_stop = float(t_stop)
    if not t_stop > t_start:
        raise InputError(f"The parameter 't_stop' must be greater than 't_start' ({t_stop:g} <= {t_start:g}).")
    return Road(((SINE, a, f, real("phase", phase), t_start, t_stop),), name="sine")


def sampled(t, x, name: str = "sampled") -> Road:
    """Sampled profile ``(t_i, x_i)`` (s, m), linear between samples, held outside."""
    t = strictly_increasing("t", t, 2)
    x = finite_array("x", x, 1, 2)
    if x.size != t.size:
        raise InputError(f"The parameter 'x' must have as many entries as 't' ({x.size} vs {t.size}).")
    return Road(((TABLE, 0.0),), tables=((tuple(t), tuple(x)),), name=name)


#: names accepted by the CLI and scenario files
BUILTIN = {"paper-bump": paper_bump, "adams-step-bump": adams_step_bump}


def from_dict(spec: dict) -> Road:
    """Build a road from a scenario table with a ``type`` key.

    Types: ``paper-bump``, ``adams-step-bump``, ``cosine-bumps`` (``bumps`` =
    list of ``{start, end, amplitude}``), ``step`` (``t0``, ``height``),
    ``sine`` (``amplitude``, ``frequency``, optional ``phase``, ``t_start``,
    ``t_stop``), ``sampled`` (``t``, ``x`` lists).
    """
    if not isinstance(spec, dict) or "type" not in spec:
        raise InputError("The parameter 'road' must be a table with a 'type' key.")
    kind = spec["type"]
    try:
        if kind in BUILTIN:
            return BUILTIN[kind]()
        if kind == "cosine-bumps":
            bumps = [
                (b["start"], b["end"], b["amplitude"]) if isinstance(b, dict) else tuple(b) for b in spec["bumps"]
            ]
            return cosine_bumps(bumps)
        if kind == "step":
            return step(spec["t0"], spec["height"])
        if kind == "sine":
            return sine(spec["amplitude"], spec["frequency"], spec.get("phase", 0.0), spec.get("t_start", 0.0),
                        spec.get("t_stop", math.inf))
        if kind == "sampled":
            return sampled(spec["t"], spec["x"])
    except KeyError as e:
        raise InputError(f"The road table of type {kind!r} is missing the key {e.args[0]!r}.") from None
    names = [*BUILTIN, "cosine-bumps", "step", "sine", "sampled"]
    raise InputError(f"The parameter 'road.type' must be one of {', '.join(names)} (got {kind!r}).")

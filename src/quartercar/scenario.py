"""Scenario files (TOML): a car, one or more damper laws, a road, run settings.

::

    [car]            # QuarterCar fields, SI units (defaults: Table 1)
    m_s = 476.0
    lift_off = true  # optional (needs gravity), and travel stops (m, N/m):
    bump_stop = {clearance = 0.05, stiffness = 2e5, exponent = 1.5}
    [road]
    type = "paper-bump"
    [simulation]
    t_end = 10.0     # s
    dt_out = 0.001   # s
    initial = "rest" # or "equilibrium"
    [dampers.linear] # one table per named law (or a single [damper] table)
    type = "linear"
    c = 3500.0

Roads in space take ``speed`` (m/s); the ``path`` of a ``profile-file``
road is relative to the scenario file (:func:`quartercar.roads.from_dict`).
The kernel never sees this file; it is turned into objects here.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from . import dampers as _dampers
from . import roads as _roads
from .errors import InputError
from .simulate import SolverOptions, simulate
from .vehicle import QuarterCar, Stop

_CAR_KEYS = ("m_s", "m_u", "k_s", "k_t", "c_t")


@dataclass
class Scenario:
    """A parsed scenario: ``car``, named ``dampers``, ``road`` and run settings."""

    car: QuarterCar
    dampers: dict
    road: _roads.Road
    t_end: float = 10.0
    dt_out: float = 1e-3
    initial: str = "rest"
    gravity: float | bool = False
    solver: SolverOptions = field(default_factory=SolverOptions)
    raw: dict = field(default_factory=dict, repr=False)

    def run(self, name: str | None = None, progress: bool = False):
        """Simulate one named damper (default: the first); ``progress`` as :func:`simulate`'s."""
        name = name or next(iter(self.dampers))
        return simulate(self.car, self.dampers[name], self.road, self.t_end, dt_out=self.dt_out,
                        initial=self.initial, gravity=self.gravity, solver=self.solver, label=name,
                        progress=progress)


def car_from_dict(spec: dict | None) -> QuarterCar:
    """QuarterCar from a table; missing fields take Table 1 values."""
    from .inputs import CAR_SCHEMA, check

    spec = check(CAR_SCHEMA, dict(spec or {}), "car")
    base = QuarterCar.paper()
    stops = {}
    for key in ("bump_stop", "rebound_stop"):
        if key in spec:
            try:
                stops[key] = Stop.from_dict(spec[key])
            except InputError as e:
                raise InputError(f"car.{key}: {e}") from None
    return QuarterCar(**{k: spec.get(k, getattr(base, k)) for k in _CAR_KEYS}, lift_off=spec.get("lift_off", False),
                      **stops)


def from_dict(data: dict) -> Scenario:
    """Build a :class:`Scenario` from a parsed TOML document.

    The document is checked against :func:`quartercar.inputs.scenario_schema`
    first: a wrong type, a missing or an unknown key anywhere raises InputError
    naming its key path (e.g. ``simulation.t_end: must be a number``).
    """
    from .inputs import check, scenario_schema

    check(scenario_schema(), data)
    car = car_from_dict(data.get("car"))
    if "damper" in data and "dampers" in data:
        raise InputError("A scenario has either a [damper] table or [dampers.<name>] tables, not both.")
    if "damper" in data:
        named = {data["damper"]["type"]: data["damper"]}
        prefix = "damper"
    else:
        named = data.get("dampers") or {}
        prefix = "dampers."
    if not named:
        raise InputError("A scenario needs a [damper] table or at least one [dampers.<name>] table.")
    laws = {name: _dampers.from_dict(spec, prefix if prefix == "damper" else prefix + name)
            for name, spec in named.items()}
    if "road" not in data:
        raise InputError("A scenario needs a [road] table.")
    try:
        road = _roads.from_dict(data["road"])
    except InputError as e:
        raise InputError(f"road: {e}") from None
    sim = dict(data.get("simulation") or {})
    initial = sim.get("initial", "rest")
    solver = SolverOptions(**{k: sim[k] for k in ("rtol", "atol", "max_step", "fixed_step") if k in sim})
    from .vehicle import gravity_value

    car.lift_off_check(gravity_value(sim.get("gravity", False)))
    return Scenario(car, laws, road, float(sim.get("t_end", 10.0)), float(sim.get("dt_out", 1e-3)), initial,
                    sim.get("gravity", False), solver, data)


def load(path: str | Path) -> Scenario:
    """Read a scenario TOML file (bounded read, checked against the scenario schema)."""
    from .inputs import read_toml

    data = read_toml(path, "scenario file")
    if "road" in data:  # a measured profile file named in the scenario is relative to it
        data["road"] = _roads.profile.resolve_path(data["road"], Path(path).parent)
    try:
        return from_dict(data)
    except InputError as e:
        raise InputError(f"The scenario file '{path}': {e}") from None


def builtin(name: str = "paper") -> Path:
    """Path of a scenario file shipped with the package (``paper`` first)."""
    p = resources.files("quartercar") / "scenarios" / f"{name}.toml"
    if not p.is_file():
        raise InputError(f"There is no built-in scenario {name!r}.")
    return Path(str(p))

"""Options shared by several sub-commands: the car, a damper law, a road."""

from __future__ import annotations

import argparse
import json
import tomllib
from pathlib import Path

from .. import dampers, roads
from ..errors import InputError
from ..vehicle import QuarterCar

DAMPER_CHOICES = ("linear", "piecewise", "polynomial")
ROAD_CHOICES = tuple(roads.BUILTIN)


def add_car_options(p: argparse.ArgumentParser) -> None:
    """``--m-s --m-u --k-s --k-t --c-t`` (defaults: Table 1)."""
    g = p.add_argument_group("quarter car (defaults: the paper's Table 1)")
    car = QuarterCar.paper()
    g.add_argument("--m-s", type=float, default=car.m_s, help="sprung mass, kg (%(default)s)")
    g.add_argument("--m-u", type=float, default=car.m_u, help="unsprung mass, kg (%(default)s)")
    g.add_argument("--k-s", type=float, default=car.k_s, help="suspension stiffness, N/m (%(default)s)")
    g.add_argument("--k-t", type=float, default=car.k_t, help="tyre stiffness, N/m (%(default)s)")
    g.add_argument("--c-t", type=float, default=car.c_t, help="tyre damping, N s/m (%(default)s)")


def car_from_args(a: argparse.Namespace) -> QuarterCar:
    return QuarterCar(a.m_s, a.m_u, a.k_s, a.k_t, a.c_t)


def add_damper_options(p: argparse.ArgumentParser, default: str | None = "linear") -> None:
    """``--damper NAME`` with the paper's coefficients, or ``--damper-file``."""
    g = p.add_argument_group("damper law (defaults: the paper's Table 1 / Eq. 5)")
    g.add_argument("--damper", default=default, help=f"one of {', '.join(DAMPER_CHOICES)} (%(default)s)")
    g.add_argument("--damper-file", type=Path, help="a damper law saved as JSON or TOML (e.g. by 'quartercar fit')")
    g.add_argument("--c-s", type=float, default=3500.0, help="linear damping, N s/m (%(default)s)")
    g.add_argument("--c-r1", type=float, default=2775.0, help="rebound, 0 <= v < 0.2 m/s, N s/m (%(default)s)")
    g.add_argument("--c-r2", type=float, default=1875.0, help="rebound, v >= 0.2 m/s, N s/m (%(default)s)")
    g.add_argument("--c-c1", type=float, default=1665.0, help="compression, -0.2 <= v < 0, N s/m (%(default)s)")
    g.add_argument("--c-c2", type=float, default=None,
                   help="compression, v < -0.2 m/s, N s/m (missing from Table 1; default: the value "
                        "identified by 'quartercar paper')")
    g.add_argument("--form", default="proportional", help="piecewise form: proportional | continuous")
    g.add_argument("--coefficients", default=None,
                   help="polynomial coefficients a0,a1,... (N, N s/m, ...; default Eq. 5)")


def load_damper_file(path: Path) -> dampers.Damper:
    try:
        text = path.read_text()
    except OSError as e:
        raise InputError(f"Cannot read the damper file '{path}': {e.strerror}.") from None
    try:
        spec = json.loads(text) if path.suffix == ".json" else tomllib.loads(text)
    except (json.JSONDecodeError, tomllib.TOMLDecodeError) as e:
        raise InputError(f"The damper file '{path}' is not valid {path.suffix.lstrip('.').upper()}: {e}.") from None
    spec = spec.get("damper", spec)
    return dampers.from_dict(spec)


def damper_from_args(a: argparse.Namespace) -> dampers.Damper:
    if a.damper_file is not None:
        return load_damper_file(a.damper_file)
    if a.damper == "linear":
        return dampers.Linear(a.c_s)
    if a.damper == "piecewise":
        from ..studies.paper_defaults import paper_c_c2

        c_c2 = a.c_c2 if a.c_c2 is not None else paper_c_c2(a.form)
        return dampers.Piecewise((a.c_r1, a.c_r2), (a.c_c1, c_c2), form=a.form)
    if a.damper == "polynomial":
        if a.coefficients is None:
            return dampers.Polynomial.paper()
        try:
            coef = [float(c) for c in a.coefficients.split(",")]
        except ValueError:
            raise InputError("The parameter '--coefficients' must be comma-separated numbers.") from None
        return dampers.Polynomial(coef)
    raise InputError(f"The parameter '--damper' must be one of {', '.join(DAMPER_CHOICES)} (got {a.damper!r}).")


def add_road_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--road", default="paper-bump", help=f"one of {', '.join(ROAD_CHOICES)} (%(default)s)")


def road_from_args(a: argparse.Namespace) -> roads.Road:
    if a.road not in roads.BUILTIN:
        raise InputError(f"The parameter '--road' must be one of {', '.join(ROAD_CHOICES)} (got {a.road!r}).")
    return roads.BUILTIN[a.road]()

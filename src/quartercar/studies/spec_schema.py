"""Types of the sweep and optimisation spec files, checked before any value is used.

The schema is written with the checkers of :mod:`quartercar.inputs` (the one
schema mechanism of the package) and worded the spec way: a wrong type
anywhere is refused in one line -- ``The parameter 'parameters.c_s.values[0]'
must be a number (got 'abc').`` -- as is a boolean where a number belongs, a
float where an integer belongs, and unknown keys. The tables handed on to the
scenario reader (``base.road``, ``base.damper``, ``base.dampers``) are only
required to be tables here; :mod:`quartercar.scenario` checks their content.
Numbers are not required to be finite here: the reader of each value refuses
NaN and infinities with its own rule.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import InputError
from ..inputs import CAR_SCHEMA, Any_, Bool, Either, Int, List, Map, Num, SchemaError, Str, Table, check, \
    fail, read_toml, simulation_schema

#: largest spec file read, bytes (a spec is a few hundred)
MAX_FILE_BYTES = 1 << 20


def read_spec(path: str | Path, what: str = "spec file") -> dict:
    """Parse a spec TOML file with :func:`quartercar.inputs.read_toml`, bounded to :data:`MAX_FILE_BYTES`."""
    return read_toml(path, what, MAX_FILE_BYTES)


def refuse_overwriting(option: str, outputs, inputs) -> None:
    """InputError if one of ``outputs`` is one of ``inputs`` (same resolved path
    or same file, hard links included): an output never replaces an input."""
    def same(a: Path, b: Path) -> bool:
        try:
            if a.resolve() == b.resolve():
                return True
            return a.exists() and b.exists() and os.path.samefile(a, b)
        except OSError:
            return False

    for o in outputs:
        for i in inputs:
            if same(Path(o), Path(i)):
                raise InputError(f"The parameter '{option}' would overwrite the input '{i}' (as '{o}'); "
                                 "choose another output path.")


# --------------------------------------------------------------------------- the specs
def _got(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, dict):
        return "a table"
    if isinstance(v, list):
        return "a list"
    return repr(v)


def message(e: SchemaError) -> str:
    """A schema violation worded the spec way (``The parameter '<path>' ...``, ``Unknown key(s) in [<table>]``)."""
    if e.unknown:
        allowed = ", ".join(sorted(e.allowed))
        if not e.table:
            return f"Unknown table(s) in the spec: {', '.join(e.unknown)} (allowed: {allowed})."
        return f"Unknown key(s) in [{e.table}]: {', '.join(e.unknown)} (allowed: {allowed})."
    got = "" if e.value is ... else f" (got {_got(e.value)})"
    return f"The parameter '{e.path}' {e.rule}{got}."


_NUM, _INT, _STR = Num(finite=False), Int(), Str()
_TABLE = Map(Any_())  # a table whose content another reader checks
WINDOW = List(_NUM, length=2)
BASE = Table({
    "scenario": _STR,
    "damper": Either("must be a damper name or a [base.damper] table",
                     (lambda v: isinstance(v, str), _STR), (lambda v: isinstance(v, dict), _TABLE)),
    "car": CAR_SCHEMA,  # the scenario's [car] keys, travel stops and lift-off included
    "road": _TABLE,
    "dampers": Map(_TABLE),
    "simulation": Table({**simulation_schema().fields, "window": WINDOW}),
})
PARAMETER = Table({"values": List(_NUM, min_len=1), "min": _NUM, "max": _NUM, "count": _INT, "log": Bool()})
#: ``[parameters.road_class]``: a list of ISO 8608 class letters (their rule is the sweep's)
CLASS_PARAMETER = Table({"values": List(_STR, min_len=1)})


class _Parameters(Map):
    """``[parameters.<name>]`` tables: numbers, except the letters of ``road_class``."""

    def __init__(self) -> None:
        super().__init__(PARAMETER)

    def __call__(self, value, path: str) -> None:
        if not isinstance(value, dict):
            fail(path, "must be a table", value)
        for key, v in value.items():
            (CLASS_PARAMETER if key == "road_class" else PARAMETER)(v, f"{path}.{key}")


SWEEP = Table({"samples": _INT, "seed": _INT, "chunk_size": _INT, "window": WINDOW, "settle": _NUM,
               "metrics": List(_STR, min_len=1), "weighting": _STR})
OPTIMISE = Table({"objective": _STR, "seed": _INT, "popsize": _INT, "maxiter": _INT, "tol": _NUM,
                  "limits": Map(_NUM)})
PARETO = Table({"samples": _INT, "seed": _INT, "chunk_size": _INT, "x": _STR, "y": _STR})
SECTIONS = {"base": BASE, "sweep": SWEEP, "parameters": _Parameters(), "optimise": OPTIMISE, "pareto": PARETO}


def check_spec(data: dict, sections) -> None:
    """Check the types of a parsed spec with the tables ``sections`` (names of
    :data:`SECTIONS`); unknown tables and keys are refused."""
    check(Table({k: SECTIONS[k] for k in SECTIONS if k in sections}), data, message=message)


def check_base(spec) -> None:
    """Check the types of a ``[base]`` table."""
    check(BASE, spec, "base", message=message)


__all__ = ["check_spec", "check_base", "read_spec", "refuse_overwriting", "message", "SECTIONS", "MAX_FILE_BYTES"]

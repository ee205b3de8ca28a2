"""Shock absorber laws: one module per family.

Memoryless laws ``f(v)`` (N of m/s, positive in rebound):
:class:`Linear`, :class:`Piecewise`, :class:`Polynomial`, :class:`Lookup`.
Controlled laws (:mod:`.controlled`): :class:`Skyhook`, :class:`Groundhook`,
:class:`HybridHook`, :class:`ADD`, :class:`IdealSkyhook`, :class:`ActiveForce`
(the semi-active ones between ``c_min`` and ``c_max`` or two measured curves, :mod:`.curves`);
the MR damper (:mod:`.mr`): :class:`MRDamper`.

Every law round-trips through a plain dict (``law.to_dict()``,
:func:`from_dict`), which is what scenario files and saved fits hold.
"""

from __future__ import annotations

from ..errors import InputError
from .base import Damper, MemorylessDamper
from .controlled import ADD, ActiveForce, Groundhook, HybridHook, IdealSkyhook, SemiActive, Skyhook
from .hysteresis import BoucWen, HysteresisTable, Maxwell
from .linear import Linear
from .mr import MRDamper
from .lookup import Lookup
from .piecewise import Piecewise
from .polynomial import Polynomial

#: ``type`` names of scenario files and the CLI -> class
TYPES: dict[str, type] = {
    "linear": Linear,
    "piecewise": Piecewise,
    "polynomial": Polynomial,
    "lookup": Lookup,
    "maxwell": Maxwell,
    "bouc-wen": BoucWen,
    "hysteresis-table": HysteresisTable,
    "skyhook": Skyhook,
    "groundhook": Groundhook,
    "hybrid-hook": HybridHook,
    "add": ADD,
    "ideal-skyhook": IdealSkyhook,
    "active-force": ActiveForce,
    "mr": MRDamper,
}


def from_dict(spec: dict, path: str = "damper") -> Damper:
    """Build a damper law from a dict with a ``type`` key (see each law's ``to_dict``).

    The table is checked against :func:`quartercar.inputs.damper_schema` first: a wrong
    type, a missing or an unknown key raises InputError naming ``path`` and the key.
    """
    from ..inputs import check, damper_schema

    check(damper_schema(), spec, path)
    try:
        return TYPES[spec["type"]].from_dict(spec)
    except InputError as e:
        raise InputError(f"{path}: {e}") from None


__all__ = ["Damper", "MemorylessDamper", "Linear", "Piecewise", "Polynomial", "Lookup", "Maxwell", "BoucWen", "HysteresisTable",
           "SemiActive", "Skyhook", "Groundhook", "HybridHook", "ADD", "IdealSkyhook", "ActiveForce", "MRDamper", "TYPES", "from_dict"]

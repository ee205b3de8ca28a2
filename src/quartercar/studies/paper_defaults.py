"""Values the paper scenario needs that the paper itself lost.

``c_c2`` (compression, v < -0.2 m/s) is missing from Table 1. The value used
by default is the one identified from Table 3 by ``quartercar paper``
(:mod:`quartercar.studies.paper`); it is read from the shipped scenario file
so that there is one place that holds it.
"""

from __future__ import annotations

import tomllib

from ..errors import InputError


def paper_c_c2(form: str = "proportional") -> float:
    """Identified c_c2 (N s/m) for the given piecewise form, from the paper scenario."""
    from ..scenario import builtin

    data = tomllib.loads(builtin("paper").read_text())
    try:
        return float(data["identified"]["c_c2"][form])
    except KeyError:
        raise InputError(f"The paper scenario has no identified c_c2 for the form {form!r}.") from None

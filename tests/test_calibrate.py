"""calibrate(): explicit starting points (used by the paper study's c_c2 identification)."""

import pytest

from quartercar.calibrate import calibrate
from quartercar.errors import InputError


def _model(x):
    # relative residual r = m - 1 has a local minimum near x = 1 and the global one (r = 0) at x = 4
    return {"m": 1.0 + (x - 1.0) ** 2 * (x - 4.0) ** 2 + 0.1 * (x - 4.0) ** 2}


def test_explicit_starts_find_the_global_minimum():
    local = calibrate(_model, {"x": (0.0, -2.0, 6.0)}, {"m": 1.0})
    assert local.parameters["x"] == pytest.approx(1.0, abs=0.2) and local.rms_residual > 0.1
    best = calibrate(_model, {"x": (0.0, -2.0, 6.0)}, {"m": 1.0}, starts=[5.0])
    assert best.parameters["x"] == pytest.approx(4.0, abs=1e-3) and best.rms_residual < 1e-5


def test_explicit_starts_are_checked():
    with pytest.raises(InputError, match="starts\\[0\\]"):
        calibrate(_model, {"x": (0.0, -2.0, 6.0)}, {"m": 1.0}, starts=[7.0])
    with pytest.raises(InputError, match="starts\\[0\\]"):
        calibrate(_model, {"x": (0.0, -2.0, 6.0)}, {"m": 1.0}, starts=[[1.0, 2.0]])

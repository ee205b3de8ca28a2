"""The term classes: the packed layout the kernel reads, and shifting/scaling against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

import quartercar as qc
from quartercar.roads import terms as T

R = qc.roads


def test_packed_layout_is_the_documented_one():
    # [n_terms, (kind, c1..c5) per term, table data]: kinds 0 bump (t0, t1, 2 pi/(t1 - t0), amp/2), 1 STEP,
    # 2 jump, 3 sine, 4 table
    road = (R.paper_bump() + R.adams_step(1.0, 0.0, 1.5, 0.02) + R.step(2.0, 0.01) + R.sine(0.01, 2.0, 0.3, 4.0, 5.0)
            + R.sampled([6.0, 6.5, 7.5], [0.0, 0.01, 0.0]))
    off = 1 + 6 * 6
    expected = [6,
                0, 0.5, 0.75, 2 * math.pi / 0.25, 0.055, 0,
                0, 3.0, 3.25, 2 * math.pi / 0.25, 0.0275, 0,
                1, 1.0, 0.0, 1.5, 0.02, 0,
                2, 2.0, 0.01, 0, 0, 0,
                3, 0.01, 2.0, 0.3, 4.0, 5.0,
                4, off, 3, 2 / 1.5, 0, 0,
                6.0, 6.5, 7.5, 0.0, 0.01, 0.0]
    np.testing.assert_array_equal(road.kernel_params(), expected)
    np.testing.assert_array_equal(road.breakpoints(), [0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 3.25, 4.0, 5.0, 6.0, 6.5, 7.5])


@pytest.mark.parametrize("term", [T.CosBump(0.5, 1.0, 0.03), T.AdamsStep(0.2, 0.01, 0.9, -0.02), T.Jump(0.7, 0.02),
                                  T.Sine(0.01, 1.5, 0.4, 0.3, 2.0), T.Table([0.1, 0.6, 0.8, 1.9], [0.0, 0.02, -0.01, 0.0]),
                                  T.constant(0.015)])
def test_each_term_shifts_and_scales(term):
    road = qc.roads.Road((term,))
    t = np.linspace(-1.0, 4.0, 5001)
    x = road.displacement(t)
    moved = qc.roads.Road((term.shifted(0.35),))
    np.testing.assert_allclose(moved.displacement(t + 0.35), x, atol=1e-15)
    np.testing.assert_allclose(qc.roads.Road((term.scaled(-2.0),)).displacement(t), -2.0 * x, atol=1e-16)
    fast = qc.roads.Road((term.time_scaled(2.5),))
    np.testing.assert_allclose(fast.displacement(t / 2.5), x, atol=1e-15)
    bp = np.asarray(term.breakpoints(), dtype=float)
    np.testing.assert_allclose(np.asarray(term.shifted(0.35).breakpoints(), dtype=float), bp + 0.35, rtol=1e-15)
    assert all(math.isfinite(b) for b in bp)

"""The test references themselves agree with each other (so a kernel error cannot hide in them)."""

import numpy as np

import quartercar as qc

from conftest import exact_linear_bump, reference_solve_ivp


def test_exact_and_solve_ivp_references_agree(car):
    road = qc.roads.paper_bump()
    t = np.arange(0, 4.001, 0.01)
    bumps = [(0.5, 0.75, 0.11), (3.0, 3.25, 0.055)]
    ex = exact_linear_bump(car, 3500.0, bumps, t)
    ref = reference_solve_ivp(car, qc.dampers.Linear(3500.0), road, 4.0, t)
    scale = np.abs(ex).max(axis=1, keepdims=True)
    assert np.abs(ref - ex).max() / scale.min() < 1e-8

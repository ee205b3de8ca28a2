"""Output at given times (``simulate(..., t_eval=...)``), evaluated in the kernel from the
dense output of each step or from the exact solution of a linear stretch."""

import numpy as np
import pytest
from conftest import exact_linear_bump, reference_solve_ivp

import quartercar as qc
from quartercar.errors import InputError
from quartercar.kernels.integrator import OUTPUT_NAMES

T_END = 4.0


def _states(r):
    return np.vstack([r.body_disp, r.body_vel, r.wheel_disp, r.wheel_vel])


@pytest.fixture(scope="module")
def times():
    """Uneven times in [0, T_END] with both ends, points inside both bumps and on a bump edge."""
    rng = np.random.default_rng(7)
    return np.unique(np.concatenate([[0.0, 0.5, 0.61, 3.0, T_END], rng.uniform(0.0, T_END, 60)]))


def test_stepped_law_at_grid_times_equals_the_grid(car, road):
    """Same steps, same dense output: at the grid's own times the values are the grid's, bit for
    bit, but for the road and what it enters (the grid's by rotation, kernels.roads.road_grid)."""
    law = qc.dampers.Polynomial.paper()
    grid = qc.simulate(car, law, road, T_END)
    k = np.array([0, 1, 37, 500, 610, 3001, 3999, 4000])
    at = qc.simulate(car, law, road, T_END, t_eval=grid.t[k])
    by_road = [OUTPUT_NAMES.index(n) for n in ("road", "wheel_acc", "tyre_force")]
    rest = [i for i in range(at.data.shape[0]) if i not in by_road]
    np.testing.assert_array_equal(at.data[rest], grid.data[rest][:, k])
    # measured: 1.9e-15, 2.0e-14 and 1.3e-14 of each row's largest magnitude
    scale = np.abs(grid.data[by_road]).max(axis=1, keepdims=True)
    assert (np.abs(at.data[by_road] - grid.data[by_road][:, k]) <= 5e-14 * scale).all()


@pytest.mark.parametrize("name, tol", [("polynomial", 1e-9), ("piecewise", 3e-8)])  # ~5x what is reached
def test_uneven_times_agree_with_solve_ivp(car, road, times, name, tol):
    law = qc.dampers.Polynomial.paper() if name == "polynomial" else qc.dampers.Piecewise.paper(643.0)
    r = qc.simulate(car, law, road, T_END, t_eval=times, solver=qc.SolverOptions(rtol=1e-10, atol=1e-13))
    np.testing.assert_array_equal(r.t, times)
    ref = reference_solve_ivp(car, law, road, T_END, times)
    scale = np.abs(ref).max(axis=1, keepdims=True)
    err = np.abs(_states(r) - ref) / scale
    assert err.max() < tol, err.max()
    # the derived rows are those of the states
    np.testing.assert_allclose(r.damper_force, law.force(r.damper_vel), rtol=1e-13, atol=1e-12)


def test_exact_linear_stretches_at_uneven_times(car, road, times):
    """The linear law crosses the road with the exact solution: each point against the matrix exponential."""
    c = 3500.0
    r = qc.simulate(car, qc.dampers.Linear(c), road, T_END, t_eval=times)
    assert r.stats["accepted_steps"] == 0  # every stretch crossed exactly
    ref = exact_linear_bump(car, c, ((0.5, 0.75, 0.11), (3.0, 3.25, 0.055)), times)
    err = np.abs(_states(r) - ref) / np.abs(ref).max(axis=1, keepdims=True)
    assert err.max() < 1e-12, err.max()
    stepped = qc.simulate(car, qc.dampers.Linear(c), road, T_END, t_eval=times,
                          solver=qc.SolverOptions(exact_linear=False))
    assert stepped.stats["accepted_steps"] > 0
    err = np.abs(_states(stepped) - ref) / np.abs(ref).max(axis=1, keepdims=True)
    assert err.max() < 2e-7, err.max()


def test_exact_path_on_a_sine_road_at_uneven_times(car, times):
    """Sinusoidal road (the forced exact path) against the stepped run at tight tolerance."""
    road = qc.roads.sine(0.01, 2.0)
    law = qc.dampers.Linear(3000.0)
    exact = qc.simulate(car, law, road, T_END, t_eval=times)
    stepped = qc.simulate(car, law, road, T_END, t_eval=times,
                          solver=qc.SolverOptions(rtol=1e-11, atol=1e-14, exact_linear=False))
    assert exact.stats["accepted_steps"] == 0
    # the contact and stop-force rows (no lift-off, no stops) are constant: equal, not scaled
    assert np.array_equal(exact.data[12:], stepped.data[12:])
    err = np.abs(exact.data[:12] - stepped.data[:12]) / np.abs(stepped.data[:12]).max(axis=1, keepdims=True)
    assert err.max() < 1e-10, err.max(axis=1)


@pytest.mark.parametrize("kwargs, words", [
    ({"t_eval": [0.0, 0.2, 0.1]}, "strictly increasing"),
    ({"t_eval": [0.0, 5.0]}, "within [0, t_end]"),
    ({"t_eval": [-0.1, 0.5]}, "within [0, t_end]"),
    ({"t_eval": []}, "non-empty"),
    ({"t_eval": [[0.0, 1.0]]}, "1-D"),
    ({"t_eval": [0.0, np.nan]}, "finite"),
    ({"t_eval": 0.5}, "1-D"),
    ({"t_eval": [0.0, 1.0], "dt_out": 1e-2}, "'dt_out' does not apply with t_eval"),
    ({"t_eval": [0.0, 1.0], "output": "final"}, "'t_eval' does not apply with output='final'"),
])
def test_bad_output_times_are_refused(car, road, kwargs, words):
    with pytest.raises(InputError, match="t_eval|dt_out") as e:
        qc.simulate(car, qc.dampers.Linear(1000.0), road, 4.0, **kwargs)
    assert words in str(e.value) and "\n" not in str(e.value)

"""Damper laws and roads against their closed forms and SciPy."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator

import quartercar as qc
from quartercar.errors import InputError

V = np.linspace(-2.0, 2.0, 4001)


def test_piecewise_paper_is_eq_1_2():
    d = qc.dampers.Piecewise.paper(643.0)
    expected = np.select([V >= 0.2, V >= 0.0, V >= -0.2], [1875 * V, 2775 * V, 1665 * V], 643.0 * V)
    assert np.array_equal(d.force(V), expected)
    assert d.force(0.2) == pytest.approx(375.0) and d.force(0.19999) == pytest.approx(2775 * 0.19999)


def test_piecewise_continuous_starts_each_band_at_the_previous_end():
    d = qc.dampers.Piecewise.paper(643.0, form="continuous")
    f = d.force(V)
    assert np.abs(np.diff(f)).max() < 3000 * (V[1] - V[0]) * 1.01  # no jump anywhere
    assert d.force(0.2) == pytest.approx(555.0) and d.force(1.2) == pytest.approx(555.0 + 1875.0)
    assert d.force(-0.2) == pytest.approx(-333.0) and d.force(-1.2) == pytest.approx(-333.0 - 643.0)


def test_polynomial_is_eq_5():
    d = qc.dampers.Polynomial.paper()
    assert np.allclose(d.force(V), 124.5 + 956.7 * V + 342.7 * V**2 + 23.14 * V**3 - 77.14 * V**4, rtol=1e-14)


@pytest.mark.parametrize("method", ["linear", "pchip"])
def test_lookup_matches_scipy_inside_and_extrapolates_linearly(method):
    v = np.array([-1.5, -0.5, -0.2, 0.0, 0.2, 0.6, 1.5])
    f = np.array([-1500.0, -700, -333, 0, 555, 1300, 2900])
    d = qc.dampers.Lookup(v, f, method=method)
    inside = V[(V >= -1.5) & (V <= 1.5)]
    ref = np.interp(inside, v, f) if method == "linear" else PchipInterpolator(v, f)(inside)
    assert np.allclose(d.force(inside), ref, rtol=1e-12, atol=1e-9)
    slope = (f[-1] - f[-2]) / (v[-1] - v[-2]) if method == "linear" else PchipInterpolator(v, f).derivative()(1.5)
    assert d.force(2.0) == pytest.approx(2900 + 0.5 * slope)
    held = qc.dampers.Lookup(v, f, method=method, extrapolation="constant")
    assert held.force(-3.0) == -1500.0 and held.force(3.0) == 2900.0


@pytest.mark.parametrize("law", [qc.dampers.Linear(1200.0), qc.dampers.Piecewise.paper(643.0, "continuous"),
                                 qc.dampers.Polynomial.paper(),
                                 qc.dampers.Lookup([-1, 0, 1], [-900, 0, 1500], method="linear")])
def test_dict_round_trip(law):
    again = qc.dampers.from_dict(law.to_dict())
    assert np.array_equal(again.force(V), law.force(V))


def test_paper_bump_is_eq_11():
    t = np.linspace(0, 4, 8001)
    ex = np.where((t >= 0.5) & (t <= 0.75), 0.11 * (1 - np.cos(8 * np.pi * t)) / 2, 0.0)
    ex += np.where((t >= 3.0) & (t <= 3.25), 0.055 * (1 - np.cos(8 * np.pi * t)) / 2, 0.0)
    r = qc.roads.paper_bump()
    assert np.abs(r.displacement(t) - ex).max() < 1e-15
    v_ex = np.where((t >= 0.5) & (t < 0.75), 0.11 * 4 * np.pi * np.sin(8 * np.pi * t), 0.0)
    v_ex += np.where((t >= 3.0) & (t < 3.25), 0.055 * 4 * np.pi * np.sin(8 * np.pi * t), 0.0)
    assert np.abs(r.velocity(t) - v_ex).max() < 1e-12


def test_adams_step_road_is_the_papers_step_composition():
    def step(t, t0, h0, t1, h1):
        u = np.clip((t - t0) / (t1 - t0), 0, 1)
        return h0 + (h1 - h0) * u * u * (3 - 2 * u)

    t = np.linspace(0, 4, 8001)
    ex = (step(t, 0.5, 0, 0.625, 0.11) + step(t, 0.625, 0, 0.75, -0.11)
          + step(t, 3.0, 0, 3.125, 0.055) + step(t, 3.125, 0, 3.25, -0.055))
    assert np.abs(qc.roads.adams_step_bump().displacement(t) - ex).max() < 1e-15


def test_sine_step_table_and_sums():
    t = np.linspace(0, 4, 8001)
    s = qc.roads.sine(0.01, 2.0, 0.3, 1.0, 3.0)
    on = (t >= 1) & (t < 3)
    assert np.abs(s.displacement(t) - np.where(on, 0.01 * np.sin(4 * np.pi * (t - 1) + 0.3), 0)).max() < 1e-15
    assert np.abs(s.velocity(t) - np.where(on, 0.04 * np.pi * np.cos(4 * np.pi * (t - 1) + 0.3), 0)).max() < 1e-13
    tt = np.linspace(0.2, 3.5, 40)
    xx = np.sin(3 * tt)
    tab = qc.roads.sampled(tt, xx)
    assert np.abs(tab.displacement(t) - np.interp(t, tt, xx)).max() < 1e-14
    st = qc.roads.step(1.0, 0.02)
    assert np.array_equal(st.displacement(t), np.where(t >= 1.0, 0.02, 0.0))
    both = qc.roads.paper_bump() + s + tab
    assert np.abs(both.displacement(t) - (qc.roads.paper_bump().displacement(t) + s.displacement(t)
                                          + tab.displacement(t))).max() < 1e-15
    triple = s + s + s
    assert np.abs(triple.displacement(t) - 3 * s.displacement(t)).max() < 1e-15


def test_batch_rows_equal_single_runs():
    car, road = qc.QuarterCar.paper(), qc.roads.paper_bump()
    laws = [qc.dampers.Linear(c) for c in (800.0, 2500.0, 6000.0)] + [qc.dampers.Piecewise.paper(643.0),
                                                                      qc.dampers.Polynomial.paper()]
    b = qc.batch.simulate_batch(car, laws, road, window=(0.0, 6.0))
    for i, law in enumerate(laws):
        m = qc.simulate(car, law, road).metrics(window=(0.0, 6.0))
        for col in b.metrics.columns:
            assert b.metrics[col].iloc[i] == pytest.approx(m[col], rel=1e-12), (i, col)
    h = qc.batch.simulate_batch(car, laws[:2], road, store=True, store_from=2.0)
    ref = qc.simulate(car, laws[1], road)
    assert np.array_equal(h.result(1).body_acc, ref.body_acc[2000:])


def test_storing_batch_has_the_same_metrics():
    """store=True keeps the histories and gives the same metrics as store=False
    (they were once -inf: the storing kernel folds no metrics)."""
    car, road = qc.QuarterCar.paper(), qc.roads.paper_bump()
    laws = [qc.dampers.Linear(1000.0), qc.dampers.Piecewise.paper(643.0)]
    a = qc.batch.simulate_batch(car, laws, road, 4.0, window=(0.5, 3.5), store=True, store_from=1.0)
    b = qc.batch.simulate_batch(car, laws, road, 4.0, window=(0.5, 3.5))
    assert a.metrics.to_numpy().tobytes() == b.metrics.to_numpy().tobytes()
    assert np.all(np.isfinite(a.metrics.to_numpy()))
    for i, law in enumerate(laws):
        m = qc.simulate(car, law, road, 4.0).metrics(window=(0.5, 3.5))
        for col in a.metrics.columns:
            assert a.metrics[col].iloc[i] == pytest.approx(m[col], rel=1e-9, abs=1e-12), (i, col)
        assert np.array_equal(a.result(i).wheel_acc, qc.simulate(car, law, road, 4.0).wheel_acc[1000:])
    # histories only: the same histories and step counts, NaN metrics
    h = qc.batch.simulate_batch(car, laws, road, 4.0, store=True, store_from=1.0, metrics=False)
    assert h.histories.tobytes() == a.histories.tobytes() and h.info.tobytes() == a.info.tobytes()
    assert np.isnan(h.metrics.to_numpy()).all()
    with pytest.raises(InputError, match="'metrics' can be False only with store=True"):
        qc.batch.simulate_batch(car, laws, road, 4.0, metrics=False)


def test_batch_mixing_memoryless_and_hysteretic_laws():
    """A batch of memoryless laws and laws with a state gives every row its single
    run (the memoryless rows once came out non-finite: the batch was packed in the
    layout that compiles only the hysteretic laws)."""
    car, road = qc.QuarterCar.paper(), qc.roads.paper_bump()
    laws = [qc.dampers.Maxwell.paper(2e5), qc.dampers.Linear(1500.0), qc.dampers.BoucWen([0.0, 1200.0], 50.0, 0.5, 0.5),
            qc.dampers.Polynomial.paper(), qc.dampers.Piecewise.paper(643.0)]
    b = qc.batch.simulate_batch(car, laws, road, 2.0, store=True, store_from=0.4)
    assert np.all(b.info[:, 0] == 0) and np.all(np.isfinite(b.metrics.to_numpy()))
    for i, law in enumerate(laws):
        ref = qc.simulate(car, law, road, 2.0)
        m = ref.metrics()
        for col in b.metrics.columns:
            assert b.metrics[col].iloc[i] == pytest.approx(m[col], rel=1e-9, abs=1e-12), (i, col)
        assert np.array_equal(b.result(i).damper_force, ref.damper_force[400:]), i


def test_memoryless_kernel_spec_is_a_new_array_each_call():
    # the packed parameters are built once per law: a caller that overwrites a column (a sweep's
    # variant) must not change the law or what the next call returns
    law = qc.dampers.Piecewise.paper(643.0)
    _, first = law.kernel_spec()
    bp, v0, c = law.segments()
    expected = np.concatenate([[c.shape[0], c.shape[1] - 1], bp, np.column_stack([v0, c]).ravel()])
    np.testing.assert_array_equal(first, expected)
    first[:] = -1.0
    _, second = law.kernel_spec()
    np.testing.assert_array_equal(second, expected)
    assert second is not first

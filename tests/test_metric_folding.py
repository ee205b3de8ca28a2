"""The kernel's per-step metric folding (affine steps) against point-by-point evaluation.

With ``store=False`` the kernel folds the metrics of an affine step (force linear
in v in the segment, road flat over the step) from the metric quantities'
polynomials in theta: sums of squares from power sums, peaks only where a bound
says the step can beat the running value. With ``store=True`` it evaluates the
right-hand side at every grid point. Both must give the same max, min and sum of
squares of every metric quantity.
"""

from __future__ import annotations

import numpy as np
import pytest

import quartercar as qc
from quartercar.batch import pack, run_packed
from quartercar.kernels import integrator as ki

# rows of the stored histories (RESULT_NAMES order) for the kernel's METRIC_NAMES
_ROW = {name: ki.OUTPUT_NAMES.index(name) for name in ki.METRIC_NAMES}


def _laws():
    return {
        "linear": qc.dampers.Linear(3500.0),
        "linear-light": qc.dampers.Linear(600.0),
        "piecewise": qc.dampers.Piecewise.paper(643.0),
        "piecewise-continuous": qc.dampers.Piecewise.paper(643.0, form="continuous"),
        "lookup-linear": qc.dampers.Lookup([-1.0, -0.2, 0.0, 0.3, 1.0], [-1500.0, -600.0, 0.0, 900.0, 2400.0],
                                           method="linear"),
        "polynomial": qc.dampers.Polynomial.paper(),  # not affine: the point-by-point path in both modes
    }


def _roads():
    t = np.linspace(1.0, 2.0, 11)
    return {
        "paper-bump": qc.roads.paper_bump(),
        "mixed": (qc.roads.paper_bump() + qc.roads.step(4.0, 0.02) + qc.roads.sine(0.01, 3.0, 0.0, 5.0, 6.0)
                  + qc.roads.sampled(t, 0.01 * np.sin(t)) + qc.roads.adams_step(6.5, 0.0, 6.6, -0.03)),
    }


@pytest.mark.parametrize("exact", [False, True])
@pytest.mark.parametrize("road_name", ["paper-bump", "mixed"])
@pytest.mark.parametrize("law_name", list(_laws()))
def test_folded_metrics_equal_point_by_point(law_name, road_name, exact):
    """With ``exact=False`` every stretch steps (the folding of affine steps); with the
    default ``exact=True`` the linear stretches are crossed exactly (see test_exact_linear)."""
    car = qc.QuarterCar(290.0, 59.0, 16812.0, 190000.0, c_t=150.0)
    law, road = _laws()[law_name], _roads()[road_name]
    p = pack([car], [law], road, initial="equilibrium", gravity=True)
    solver = qc.SolverOptions(exact_linear=exact)
    for window in (None, (0.7, 7.3)):
        acc, info, _, t_end, dt_out, _ = run_packed(p, 8.0, dt_out=2e-3, window=window, store=False, solver=solver)
        _, info_s, out, *_ = run_packed(p, 8.0, dt_out=2e-3, store=True, solver=solver)
        assert np.array_equal(info[:, ki.INFO_ACCEPTED], info_s[:, ki.INFO_ACCEPTED])  # same steps
        t = out[0, 0]
        mask = np.ones(t.size, bool) if window is None else (t >= window[0] - 1e-12) & (t <= window[1] + 1e-12)
        assert acc[0, 0, 3] == mask.sum()
        for q, name in enumerate(ki.METRIC_NAMES):
            x = out[0, _ROW[name], mask]
            scale = np.abs(x).max()
            assert acc[0, q, 0] == pytest.approx(x.max(), abs=1e-12 * scale), (name, "max")
            assert acc[0, q, 1] == pytest.approx(x.min(), abs=1e-12 * scale), (name, "min")
            assert acc[0, q, 2] == pytest.approx((x * x).sum(), rel=1e-12), (name, "sum of squares")


def test_affine_steps_are_taken():
    """The folding applies where it should: linear law, flat road after the bumps
    (otherwise the test above would only compare the point-by-point path with itself)."""
    car, road = qc.QuarterCar.paper(), qc.roads.paper_bump()
    lp = qc.dampers.Linear(3500.0)
    ok, c0, c1 = ki.law_affine.py_func(0, pack([car], [lp], road).law[0], 0)
    assert ok and c0 == 0.0 and c1 == 3500.0
    ok_poly, _, _ = ki.law_affine.py_func(0, pack([car], [qc.dampers.Polynomial.paper()], road).law[0], 0)
    assert not ok_poly
    lk = pack([car], [_laws()["lookup-linear"]], road).law[0]  # linear tables pack at degree 1
    ok_lk, c0_lk, c1_lk = ki.law_affine.py_func(0, lk, 3)  # segment [0, 0.3): 3000 v
    assert ok_lk and c0_lk == 0.0 and c1_lk == pytest.approx(3000.0)
    rp = pack([car], [lp], road).road[0]
    assert ki.road_const.py_func(rp, 2.0) == (True, 0.0)  # between the bumps
    assert not ki.road_const.py_func(rp, 0.6)[0]  # on the first bump


@pytest.mark.parametrize("store_from, runs", [(0.2, 1), (1.0, 2)])
def test_storing_batch_folds_its_histories(monkeypatch, store_from, runs):
    """With ``store=True`` the metrics come from the stored histories (one kernel run) when they
    cover the window, and from a second, metrics-only run when they start after it; either way
    the metrics-only batch's numbers, to rounding."""
    import quartercar.batch as qb

    car, road = qc.QuarterCar.paper(), qc.roads.paper_bump()
    laws = [qc.dampers.Linear(1500.0), qc.dampers.Piecewise.paper(643.0), qc.dampers.Polynomial.paper(),
            qc.dampers.Maxwell.paper(k_h=2e5)]
    window = (0.5, 3.0)
    ref = qc.simulate_batch(car, laws, road, 4.0, window=window).metrics
    calls = []
    real = qb._run_blocks
    monkeypatch.setattr(qb, "_run_blocks", lambda args, n: (calls.append(args[-3].shape), real(args, n))[1])
    got = qc.simulate_batch(car, laws, road, 4.0, window=window, store=True, store_from=store_from).metrics
    assert len(calls) == runs * 2  # a kernel call per parameter layout (memoryless and stateful laws) and run
    for c in ref.columns:
        scale = np.abs(ref[c]).max()
        assert np.allclose(got[c], ref[c], rtol=1e-12, atol=1e-12 * scale), c


def test_metrics_of_a_deferring_group_by_storing_and_folding(monkeypatch):
    """A metrics-only batch whose variants all defer their rows when storing (memoryless one-segment
    laws that step) stores them in chunks of variants and folds them (batch._metrics_by_storing):
    against the kernel's metrics-only mode, with a window, per-variant end times, three chunks and
    a variant that fails (NaN metrics, its status kept)."""
    import quartercar.batch as qb

    car, road = qc.QuarterCar.paper(), qc.roads.paper_bump()
    laws = [qc.dampers.Polynomial.paper(), qc.dampers.Polynomial([0.0, 1200.0, 300.0]), qc.dampers.Polynomial.paper(),
            qc.dampers.Polynomial([0.0, 900.0, 0.0, 2000.0]), qc.dampers.Polynomial.paper()]
    packed = pack(car, laws, road)
    t_end = np.array([4.0, 3.5, 4.0, 2.0, 4.0])
    solver = qc.SolverOptions(max_steps=900)  # variants 0, 2 and 4 need 1,139 steps: they fail
    kw = dict(window=(0.5, 3.0), solver=solver, on_error="nan")
    chunks = []
    real = qb._metrics_by_storing
    monkeypatch.setattr(qb, "_STORE_CHUNK_BYTES", 2 * ki.N_OUT * 8 * 4001)  # two variants a chunk
    monkeypatch.setattr(qb, "_metrics_by_storing", lambda *a: (chunks.append(a[1]), real(*a))[1])
    acc, info, *_ = run_packed(packed, t_end, **kw)
    monkeypatch.setattr(ki, "all_deferring", lambda *a: False)  # the kernel's metrics-only mode
    ref_acc, ref_info, *_ = run_packed(packed, t_end, **kw)
    assert chunks == [5]
    np.testing.assert_array_equal(info[:, ki.INFO_STATUS], ref_info[:, ki.INFO_STATUS])
    failed = info[:, ki.INFO_STATUS] != ki.STATUS_OK
    assert failed.tolist() == [True, False, True, False, True]
    assert np.isnan(acc[failed]).all()
    ok = ~failed
    np.testing.assert_array_equal(acc[ok][:, 0, 3], ref_acc[ok][:, 0, 3])  # the sample count
    scale = np.abs(ref_acc[ok][:, :, :3]).max(axis=0, keepdims=True)
    assert (np.abs(acc[ok][:, :, :3] - ref_acc[ok][:, :, :3]) <= 2e-14 * scale).all()  # measured 3.8e-15


@pytest.mark.parametrize("values", [
    [0.0, -0.0], [-0.0], [-1e-300, -5.0, 3.0], [np.inf, -np.inf, 1.0], [5e-324, -5e-324], [-2.0, -1.0],
    list(np.random.default_rng(7).standard_normal(1001) * 10.0 ** np.random.default_rng(8).integers(-150, 150, 1001)),
])
def test_fold_of_histories_is_numpys_max_min_and_sum_of_squares(values):
    """The fold of stored rows (max/min through the doubles' integer order, sums in eight chains)
    against NumPy on signed zeros, subnormals, infinities and 300 decades of magnitude."""
    from quartercar.kernels.folding import fold_histories

    x = np.array(values)
    hist = np.zeros((1, ki.N_OUT, x.size))
    hist[0, _ROW["body_acc"]] = x
    hist[0, ki.OUTPUT_NAMES.index("contact")] = 1.0
    acc = np.empty((1, ki.N_METRIC + 1, 4))
    rows = np.array([_ROW[n] for n in ki.METRIC_NAMES])
    fold_histories(hist, rows, ki.OUTPUT_NAMES.index("contact"), ki.OUTPUT_NAMES.index("stop_force"),
                   np.array([0]), np.array([x.size]), np.array([1e-3]), np.empty(0), acc)
    q = ki.METRIC_NAMES.index("body_acc")
    assert (acc[0, q, 0], acc[0, q, 1], acc[0, q, 3]) == (x.max(), x.min(), x.size)
    assert acc[0, q, 2] == pytest.approx(np.sum(x * x), rel=1e-15, abs=0.0)

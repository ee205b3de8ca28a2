"""``SimulationResult.metrics()`` (one compiled pass over the stored rows) equals the definitions
of :mod:`quartercar.metrics` applied quantity by quantity: the peaks and the settling time to the
bit, the RMS to rounding (its sum of squares runs in eight interleaved partial sums, NumPy's pairwise)."""

import numpy as np
import pytest

import quartercar as qc
from quartercar import metrics as M


@pytest.mark.parametrize("window", [None, (0.29, 3.33), (0.0, 4.0), (3.9995, 4.0)])
def test_metrics_equal_the_definitions(car, road, window):
    r = qc.simulate(car, qc.dampers.Polynomial.paper(), road, 4.0)
    m = r.metrics(window)
    mask = M.window_mask(r.t, window)
    for q in M.QUANTITIES:
        x = getattr(r, q)[mask]
        assert (m[f"peak_{q}"], m[f"peak_abs_{q}"]) == (M.peak(x), M.peak_abs(x)), q
        assert m[f"rms_{q}"] == pytest.approx(M.rms(x), rel=2e-15, abs=0.0), q  # 5.8e-16 reached
    assert m["settling_time_body_disp"] == M.settling_time(r.t[mask], r.body_disp[mask])


def test_metrics_at_given_times(car, road):
    """On a t_eval result the window selects by the given times."""
    times = np.array([0.0, 0.55, 0.6, 0.7, 2.0, 3.1])
    r = qc.simulate(car, qc.dampers.Linear(3500.0), road, 4.0, t_eval=times)
    m = r.metrics((0.5, 0.75))
    assert m["peak_body_disp"] == r.body_disp[1:4].max()
    # RMS over time: each point weighted by half the intervals beside it (0.35, 0.075, 0.7 s)
    x = r.susp_defl[1:4]
    w = np.array([(0.6 - 0.0) / 2, (0.7 - 0.55) / 2, (2.0 - 0.6) / 2])
    assert m["rms_susp_defl"] == pytest.approx(np.sqrt(np.sum(w * x * x) / np.sum(w)), rel=1e-14)
    assert m["rms_susp_defl"] != pytest.approx(M.rms(x), rel=1e-3)  # the sample RMS weighs them alike


def _settling_loop(t, x, band):
    """The definition walked backwards: the sample after the last one outside the band."""
    dev = [abs(v - x[-1]) for v in x]
    lim = band * max(dev)
    for k in range(len(x) - 1, -1, -1):
        if dev[k] > lim:
            return float(t[min(k + 1, len(t) - 1)])
    return float(t[0])


@pytest.mark.parametrize("x", [
    [0.0, 1.0, -0.5, 0.2, 0.01, 0.0],  # settles before the end
    [1.0, 1.0, 1.0],  # never leaves the band
    [0.0, 0.0, 0.0, 1.0],  # only the last sample moves: everything before it is outside
    [3.0, -2.0, 1.0, 0.5, 0.7, -0.3],  # outside up to the second-last sample
])
@pytest.mark.parametrize("band", [0.02, 0.5, 0.99])
def test_settling_time_equals_the_definition(x, band):
    t = 0.1 * np.arange(len(x))
    assert M.settling_time(t, np.array(x), band) == _settling_loop(t, x, band)


def test_last_outside_is_the_backward_search():
    """The blocked search (16 samples a test) against the plain backward loop: every length
    around the block size, the last sample outside at every position, NaN never outside."""
    from quartercar.kernels.folding import last_outside

    def plain(x, ref, lim):
        return next((i for i in range(len(x) - 1, -1, -1) if abs(x[i] - ref) > lim), -1)

    for n in list(range(0, 50)) + [63, 64, 65, 1000]:
        for k in [-1] + list(range(n)):
            x = np.full(n, 0.5)
            x[:k + 1:3] = 2.0  # outside up to and including sample k (and some before it)
            if k >= 0:
                x[k] = -1.0
            if n > 2:
                x[-1] = np.nan if k < n - 1 else x[-1]
            got = last_outside(x, 0.5, 1.0)
            assert got == plain(x, 0.5, 1.0) == k, (n, k)


@pytest.mark.parametrize("t_end, dt_out", [(4.0, 1e-3), (1.0, 0.3), (2.0, 0.7e-3)])
def test_grid_results_are_known_uniform(car, road, t_end, dt_out):
    """simulate() and a batch result mark their grid uniform without checking it: the check
    of a result built from the same data agrees."""
    r = qc.simulate(car, qc.dampers.Linear(1500.0), road, t_end, dt_out=dt_out)
    assert "_uniform" in vars(r) and r._uniform is True
    assert qc.SimulationResult(r.data)._uniform is True
    b = qc.simulate_batch(car, [qc.dampers.Linear(1500.0)], road, t_end, dt_out=dt_out, store=True).result(0)
    assert b._uniform is True and qc.SimulationResult(b.data)._uniform is True
    given = qc.simulate(car, qc.dampers.Linear(1500.0), road, 1.0, t_eval=[0.0, 0.1, 0.5])
    assert "_uniform" not in vars(given) and given._uniform is False


def test_metrics_count_events_only_where_the_car_can_have_them(road):
    """A car without lift-off and stops counts no events without reading the rows; the same
    data in a result that reads them gives the same zeros, and a car with a stop counts."""
    plain = qc.simulate(qc.QuarterCar.paper(), qc.dampers.Linear(1500.0), road, 2.0)
    assert plain._events is False
    keys = ("airborne_time", "liftoff_count", "stop_contacts")
    assert [plain.metrics()[k] for k in keys] == [qc.SimulationResult(plain.data).metrics()[k] for k in keys] \
        == [0.0, 0, 0]
    car = qc.QuarterCar(476.0, 50.0, 26400.0, 220000.0, bump_stop=qc.Stop(0.002, 1e5))
    stopped = qc.simulate(car, qc.dampers.Linear(1500.0), road, 2.0)
    assert stopped._events is True
    engaged = stopped.stop_force != 0.0
    assert stopped.metrics()["stop_contacts"] == np.count_nonzero(~engaged[:-1] & engaged[1:]) > 0


@pytest.mark.parametrize("contact, stop", [
    ([1, 1, 1, 1], [0, 0, 0, 0]),  # no event: the counts without a pass over the pairs
    ([1, 0, 0, 1, 0, 1], [0, 1, 1, 0, 1, 1]),
    ([0, 0, 1, 1], [1, 0, 0, 0]),  # starts airborne and on a stop: no event at the first point
])
def test_contact_events_equal_the_definition(contact, stop):
    from quartercar.kernels.folding import fold_histories

    c = np.array(contact, dtype=bool)
    s = np.array(stop, dtype=bool)
    pairs = range(len(c) - 1)
    hist = np.zeros((1, 3, c.size))
    hist[0, 1], hist[0, 2] = c, 900.0 * s
    w = np.linspace(1e-3, 2e-3, c.size)  # the times points stand for with given output times
    for dt, weights, air in [(1e-3, np.empty(0), sum(not v for v in c) * 1e-3),
                             (0.0, w, sum(wi for wi, v in zip(w, c) if not v))]:
        acc = np.empty((1, 2, 4))
        fold_histories(hist, np.array([0]), 1, 2, np.array([0]), np.array([c.size]), np.array([dt]), weights, acc)
        assert acc[0, 1, 0] == pytest.approx(air, rel=1e-15, abs=0.0)
        assert acc[0, 1, 1] == sum(bool(c[i] and not c[i + 1]) for i in pairs)  # lift-offs
        assert acc[0, 1, 2] == sum(bool(not s[i] and s[i + 1]) for i in pairs)  # stop contacts


@pytest.mark.parametrize("band", [0.0, 1.0, -0.1, "0.02", True, float("nan")])
def test_settling_band_outside_zero_one_is_refused(car, road, band):
    r = qc.simulate(car, qc.dampers.Linear(1500.0), road, 1.0)
    with pytest.raises(qc.InputError, match=r"'settling_band' must be between 0 and 1"):
        r.metrics(settling_band=band)


@pytest.mark.parametrize("band", [0.02, 0.3])
def test_metrics_settling_time_is_the_definition_on_given_times(car, road, band):
    times = np.sort(np.random.default_rng(3).uniform(0.0, 4.0, 400))
    r = qc.simulate(car, qc.dampers.Polynomial.paper(), road, 4.0, t_eval=times)
    for window in (None, (0.5, 3.5)):
        mask = M.window_mask(r.t, window)
        assert r.metrics(window, band)["settling_time_body_disp"] == _settling_loop(r.t[mask], r.body_disp[mask], band)

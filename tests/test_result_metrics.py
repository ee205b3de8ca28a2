"""``SimulationResult.metrics()`` (all quantities reduced at once) equals the definitions of
:mod:`quartercar.metrics` applied quantity by quantity, to the bit."""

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
        assert (m[f"peak_{q}"], m[f"peak_abs_{q}"], m[f"rms_{q}"]) == (M.peak(x), M.peak_abs(x), M.rms(x)), q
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


@pytest.mark.parametrize("contact, stop", [
    ([1, 1, 1, 1], [0, 0, 0, 0]),  # no event: the counts without a pass over the pairs
    ([1, 0, 0, 1, 0, 1], [0, 1, 1, 0, 1, 1]),
    ([0, 0, 1, 1], [1, 0, 0, 0]),  # starts airborne and on a stop: no event at the first point
])
def test_contact_events_equal_the_definition(contact, stop):
    c = np.array(contact, dtype=bool)
    s = np.array(stop, dtype=bool)
    pairs = range(len(c) - 1)
    assert M.contact_events(1e-3, c, s) == {
        "airborne_time": sum(not v for v in c) * 1e-3,
        "liftoff_count": sum(bool(c[i] and not c[i + 1]) for i in pairs),
        "stop_contacts": sum(bool(not s[i] and s[i + 1]) for i in pairs)}

"""The grid rows that a stepped memoryless one-segment law (the polynomial law) derives after
the step loop (kernels.flow.finish_rows) against Eq. 6-7 evaluated here with NumPy from the
stored states and the road, also for the stored columns of a run that fails; and the road
such a run takes on the grid at the end (kernels.roads.road_grid)."""

import numpy as np

import quartercar as qc
from quartercar import dampers
from quartercar.batch import pack, run_packed
from quartercar.kernels import integrator as ki
from quartercar.kernels import roads as kr

ROW = {name: i for i, name in enumerate(ki.OUTPUT_NAMES)}


def _eq67(car, coeffs, road, out):
    """Rows body_acc, wheel_acc, susp_defl, damper_vel, damper_force, tyre_force from the
    states, the law (NumPy's polyval: Horner, not the kernel's Estrin) and the road."""
    ms, mu, ks, kt, ct = car.as_array()
    t = out[ROW["t"]]
    xs, vs, xu, vu = (out[ROW[k]] for k in ("body_disp", "body_vel", "wheel_disp", "wheel_vel"))
    d, v = xs - xu, vs - vu
    f = np.polynomial.polynomial.polyval(v, coeffs)
    tyre = kt * (road.displacement(t) - xu) + ct * (road.velocity(t) - vu)
    return {"body_acc": (-ks * d - f) / ms, "wheel_acc": (ks * d + tyre + f) / mu, "susp_defl": d,
            "damper_vel": v, "damper_force": f, "tyre_force": tyre}


def _check(out, expected):
    for name, want in expected.items():
        got = out[ROW[name]]
        scale = np.abs(want).max()
        assert np.abs(got - want).max() <= 1e-12 * scale, name
    assert np.all(out[ROW["contact"]] == 1.0) and np.all(out[ROW["stop_force"]] == 0.0)


def test_polynomial_grid_rows_follow_eq_6_7():
    car, road, law = qc.QuarterCar.paper(), qc.roads.paper_bump(), dampers.Polynomial.paper()
    res = qc.simulate(car, law, road, t_end=4.0)
    out = np.vstack([getattr(res, name) for name in ki.OUTPUT_NAMES[:12]]
                    + [np.ones_like(res.t), np.zeros_like(res.t)])
    _check(out, _eq67(car, law.coefficients, road, out))
    assert np.allclose(out[ROW["road"]], road.displacement(res.t), rtol=0, atol=1e-15)


def test_a_failed_runs_stored_columns_are_complete():
    car, road, law = qc.QuarterCar.paper(), qc.roads.paper_bump(), dampers.Polynomial.paper()
    solver = qc.SolverOptions(max_steps=300)  # fails part-way (about 1,500 steps needed)
    _, info, out, *_ = run_packed(pack(car, [law], road), 10.0, solver=solver, store=True, on_error="nan")
    assert info[0, ki.INFO_STATUS] == ki.STATUS_MAXSTEPS
    written = np.isfinite(out[0, ROW["t"]])
    n = int(written.sum())
    assert 100 < n < out.shape[2] and written[:n].all()  # the columns before the failure only
    part = out[0, :, :n]
    assert np.isfinite(part).all()
    _check(part, _eq67(car, law.coefficients, road, part))


def test_the_grid_range_search_equals_a_scan_of_every_point():
    # kernels.lti._first_k (a step's grid points in the integrator and on exact stretches): from an
    # estimate onto the exact test; here against testing every k, at times on and next to grid points
    from numba import njit

    from quartercar.kernels import lti

    @njit(cache=False)
    def first(k_lo, k_hi, dt, t, after):
        return lti._first_k(k_lo, k_hi, dt, t, after)

    rng = np.random.default_rng(5)
    for _ in range(3000):
        dt = float(rng.choice([1e-3, 0.1, 1 / 3, 7e-4])) * (1.0 + rng.integers(0, 2) * rng.random())
        k_lo = int(rng.integers(0, 50))
        k_hi = k_lo + int(rng.integers(0, 80))
        k_t = int(rng.integers(0, k_hi + 5))
        t = k_t * dt + float(rng.choice([0.0, 0.0, 1e-15, -1e-15, 0.5 * dt, -0.5 * dt, -3 * dt]))
        for after in (False, True):
            ks = [k for k in range(k_lo, k_hi) if (k * dt > t if after else k * dt >= t)]
            assert first(k_lo, k_hi, dt, t, after) == (ks[0] if ks else k_hi)


def test_the_grid_road_is_road_eval_to_rounding():
    # road_grid rotates a bump's or sine's phase from point to point (re-anchored every ANCHOR points);
    # road_eval evaluates libm at each rounded time k dt, whose rounding alone moves the phase by up
    # to w ulp(t): bump edges on grid points (0.5, 0.75, 1.3) and between (1.0005), a long sine window
    # (over 180 anchors), a step, windows that begin before the first point k0
    road = (qc.roads.cosine_bumps([(0.5, 0.75, 0.11), (1.0005, 1.3, -0.04)]) + qc.roads.step(0.9, 0.02)
            + qc.roads.sine(0.01, 7.0, 0.3, 1.2, 4.2))
    rp = road.kernel_params()
    for dt, k0, k1 in [(1e-3, 0, 5000), (1e-3, 620, 4500), (7e-4, 11, 7000)]:
        x, xd = np.empty(k1 - k0), np.empty(k1 - k0)
        kr.road_grid(rp, dt, k0, k1, x, xd)
        t = np.arange(k0, k1) * dt
        x_ref, xd_ref = kr.road_eval_many(rp, t)
        # measured at most 4.9e-16 m (heights to 0.2 m) and 2.0e-14 m/s (the terms' a w sum to 2.2 m/s)
        assert np.abs(x - x_ref).max() <= 1e-15
        assert np.abs(xd - xd_ref).max() <= 4e-14
        level = ~(((t >= 0.5) & (t < 0.75)) | ((t >= 1.0005) & (t < 1.3)) | ((t >= 1.2) & (t < 4.2)))
        assert level.sum() > 100
        np.testing.assert_array_equal(x[level], x_ref[level])  # the step's level alone: to the bit
        np.testing.assert_array_equal(xd[level], xd_ref[level])


def test_the_end_point_takes_the_last_steps_road():
    # a run's end on a road breakpoint (a jump at t_end): the end point belongs to the last step, and
    # its road is the one before the jump, as at every other point of a step (and as with t_eval)
    car, law, road = qc.QuarterCar.paper(), dampers.Polynomial.paper(), qc.roads.step(1.0, 0.01)
    res = qc.simulate(car, law, road, t_end=1.0)
    at = qc.simulate(car, law, road, t_end=1.0, t_eval=res.t[-2:])
    assert res.road[-1] == 0.0 and at.road[-1] == 0.0
    assert res.tyre_force[-1] == at.tyre_force[-1]

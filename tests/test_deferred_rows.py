"""The grid rows that a stepped memoryless one-segment law (the polynomial law) derives after
the step loop (kernels.flow.finish_rows) against Eq. 6-7 evaluated here with NumPy from the
stored states and the road, also for the stored columns of a run that fails."""

import numpy as np

import quartercar as qc
from quartercar import dampers
from quartercar.batch import pack, run_packed
from quartercar.kernels import integrator as ki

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

"""The kernels' arithmetic (quartercar.kernels.arith) and the law polynomial (Estrin's scheme in
fused multiply-adds), each against exact rational arithmetic or the standard library."""

from fractions import Fraction

import numpy as np
import pytest
from numba import njit

import quartercar as qc
from quartercar.kernels import arith
from quartercar.kernels import laws as kl


@njit(cache=False)
def _fma_many(a, b, c):
    out = np.empty(a.size)
    for i in range(a.size):
        out[i] = arith.fma(a[i], b[i], c[i])
    return out


@njit(cache=False)
def _each(f, x):
    out = np.empty(x.size)
    for i in range(x.size):
        out[i] = f(x[i])
    return out


@njit(cache=False)
def _poly_many(p, base, d, x):  # one signature per parameter layout (1-D, 2-D)
    out = np.empty(x.size)
    for i in range(x.size):
        out[i] = kl._poly(p, base, d, x[i])
    return out


def test_fma_rounds_once_as_exact_rational_arithmetic_says():
    rng = np.random.default_rng(3)
    a, b, c = (rng.standard_normal(2000) * 10.0 ** rng.integers(-8, 8, 2000) for _ in range(3))
    # cases where a * b + c cancels: the separately rounded product loses the low bits
    a[:500] = 1.0 + rng.random(500) * 2.0 ** -30
    b[:500] = 1.0 - rng.random(500) * 2.0 ** -30
    c[:500] = -(a[:500] * b[:500])
    got = _fma_many(a, b, c)
    exact = np.array([float(Fraction(x) * Fraction(y) + Fraction(z)) for x, y, z in zip(a, b, c)])
    assert np.array_equal(got, exact)  # correctly rounded: to the bit
    assert not np.array_equal(got[:500], a[:500] * b[:500] + c[:500])  # and not the two-rounding result


def test_log2_approx_is_within_its_stated_error_of_log2():
    x = np.geomspace(1e-300, 1e300, 200_001)
    err = np.abs(_each(arith.log2_approx, x) - np.log2(x))
    assert err.max() <= 5.1e-6
    assert err.max() > 1e-7  # an approximation, not libm: the bound is the one it reaches
    assert _each(arith.log2_approx, np.array([0.0]))[0] < -1022.0  # zero: below every normal number's


def test_exp2_approx_is_within_its_stated_error_of_exp2():
    z = np.linspace(-30.0, 30.0, 200_001)
    rel = np.abs(_each(arith.exp2_approx, z) / np.exp2(z) - 1.0)
    assert rel.max() <= 2.31e-7
    assert rel.max() > 1e-8


def test_the_step_size_factor_is_within_1e_6_of_the_exact_pi_controller():
    # the integrator's factor 0.9 * err^-0.17 * err_old^0.04 (clipped to [0.2, 5]) from the approximations,
    # as the integrator forms it: from the sum of squares of ny = 4 or 5 scaled errors, the safety
    # factor 0.9 in the exponent
    err = np.geomspace(1e-12, 1.0, 2001)
    old = np.geomspace(1e-4, 1.0, 2001)[::-1]
    exact = np.clip(0.9 * err ** -0.17 * old ** 0.04, 0.2, 5.0)
    for ny in (4, 5):
        l2, lo = _each(arith.log2_approx, ny * err * err), _each(arith.log2_approx, old)
        z = np.clip(-0.085 * l2 + (0.04 * lo + (np.log2(0.9) + 0.085 * np.log2(ny))), -8.0, 8.0)
        fac = np.clip(_each(arith.exp2_approx, z), 0.2, 5.0)
        assert np.max(np.abs(fac / exact - 1.0)) < 1e-6


@pytest.mark.parametrize("rtol", [1e-6, 1e-7, 1e-9])
def test_the_step_sequence_is_that_of_hairers_dopri5(rtol):
    # the integrator's error norm and PI control against Hairer's own DOPRI5 code (scipy's "dopri5",
    # with the kernel's first step and factor bounds) on a smooth free decay of the polynomial law:
    # as many accepted steps, but for the last one (the codes clip the step onto the end differently)
    from scipy.integrate import ode

    co = [0.0, 956.7, 342.7, 23.14, -77.14]
    car = qc.QuarterCar.paper()
    ms, mu, ks, kt = car.m_s, car.m_u, car.k_s, car.k_t

    def f(t, y):
        v = y[1] - y[3]
        fd = co[0] + v * (co[1] + v * (co[2] + v * (co[3] + v * co[4])))
        fs = ks * (y[0] - y[2])
        return [y[1], (-fs - fd) / ms, y[3], (fs - kt * y[2] + fd) / mu]

    y0 = [0.05, 0.0, 0.0, 0.0]
    res = qc.simulate(car, qc.dampers.Polynomial(co), qc.roads.step(100.0, 0.0), 3.0, y0=y0,
                      solver=qc.SolverOptions(rtol=rtol, atol=1e-3 * rtol))
    times = []
    ref = ode(f).set_integrator("dopri5", rtol=rtol, atol=1e-3 * rtol, first_step=1e-3, ifactor=5.0, dfactor=0.2,
                                beta=0.04, safety=0.9, nsteps=10**6)
    ref.set_solout(lambda t, y: times.append(t))
    ref.set_initial_value(y0, 0.0).integrate(3.0)
    assert ref.successful()
    n_ref = len(times) - 1  # solout is called at the start too
    assert n_ref > 300
    assert 0 <= res.stats["accepted_steps"] - n_ref <= 1


@pytest.mark.parametrize("degree", range(0, 9))
def test_law_polynomial_agrees_with_exact_rational_evaluation(degree):
    rng = np.random.default_rng(degree)
    coef = rng.standard_normal(degree + 1) * 10.0 ** rng.integers(-2, 4, degree + 1)
    x = np.concatenate([np.linspace(-2.0, 2.0, 401), rng.standard_normal(200)])
    base = 3  # the coefficients inside a longer parameter row, as the kernels pack them
    row = np.concatenate([rng.standard_normal(base), coef, rng.standard_normal(2)])
    exact = np.array([float(sum(Fraction(c) * Fraction(v) ** k for k, c in enumerate(coef))) for v in x])
    scale = np.array([float(sum(abs(Fraction(c)) * abs(Fraction(v)) ** k for k, c in enumerate(coef))) for v in x])
    for got in (_poly_many(row, base, degree, x), _poly_many(row.reshape(1, -1), base, degree, x)):
        # the evaluation's rounding bound, a few units of the sum of the terms' magnitudes
        assert np.all(np.abs(got - exact) <= 4 * degree * np.finfo(float).eps * scale + 1e-300)


def test_paper_polynomial_force_in_a_run_is_the_formula_at_the_damper_velocity():
    law = qc.dampers.Polynomial.paper()
    res = qc.simulate(qc.QuarterCar.paper(), law, qc.roads.paper_bump(), t_end=4.0)
    v = res.damper_vel
    exact = np.array([float(sum(Fraction(c) * Fraction(x) ** k for k, c in enumerate(law.coefficients))) for x in v])
    assert np.max(np.abs(res.damper_force - exact)) <= 8 * np.finfo(float).eps * np.max(np.abs(exact))

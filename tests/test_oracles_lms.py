"""Oracle for the LMS kernel (kernels.lms.lms_rows through paper1.estimator.lms, issue
24): a plain Python for-loop of eq. (31), written here in the paper's form,

    y_k = x_k - 2 lambda_k x_{k-1} + x_{k-2},  lambda_{k+1} = lambda_k + (mu/2) y_k x_{k-1},

over a grid of step sizes (as fractions of Theorem 1's 1/gamma, gamma = max x^2),
record lengths (3 samples, the shortest, up to 20,000), batch sizes, memory orders,
decimations and initial values.  tests/test_estimator.py holds the same kernel to a
plain loop on one tone signal; this grid is what it does not reach.

Tolerance.  The kernel evaluates lambda (1 - mu x1^2) + (mu/2) x1 (x0 + x2) with fused
multiply-adds; each step rounds differently from the plain form by at most a few eps
times the step's largest term, s = max(abs(lambda), (mu/2) abs(x1) (abs(x0) + abs(x2))),
and for mu < 1/gamma no step amplifies an earlier difference (abs(1 - mu x1^2) <= 1).
So after n steps the difference is below 8 eps n s_max: the bound asserted (1e-11 at
20,000 steps); the measured differences are below 1e-14.
"""

import warnings

import numpy as np
import pytest

from adaptive_servo import estimator as est
from adaptive_servo.base.checks import StepSizeWarning

EPS = np.finfo(float).eps


def plain_31(x, mu, lam0):
    lam = lam0
    out = [lam0] * min(2, len(x))
    for k in range(2, len(x)):
        y = x[k] - 2 * lam * x[k - 1] + x[k - 2]
        lam = lam + mu / 2 * y * x[k - 1]
        out.append(lam)
    return np.array(out)


def signal_rows(rows, n, seed):
    """Tones near a mode plus noise, one realisation per row, amplitudes 0.1-10."""
    rng = np.random.default_rng(seed)
    k = np.arange(n)
    x = np.zeros((rows, n))
    for r in range(rows):
        for _ in range(3):
            x[r] += rng.uniform(0.1, 3) * np.cos(rng.uniform(0.5, 2.5) * k + rng.uniform(0, 6.3))
        x[r] += rng.uniform(0.01, 1) * rng.standard_normal(n)
    return x * 10 ** rng.uniform(-1, 1, (rows, 1))


def bound(x, mu, n):
    x1 = np.abs(x[:, 1:-1])
    step = mu / 2 * x1 * (np.abs(x[:, 2:]) + np.abs(x[:, :-2]))
    return 8 * EPS * n * max(1.0, float(step.max(initial=0.0)))


@pytest.mark.parametrize("n", [3, 4, 5, 1000, 20000])
@pytest.mark.parametrize("fraction", [1e-3, 0.1, 0.5, 0.99])
def test_lms_equals_a_plain_loop_of_31(n, fraction):
    x = signal_rows(1, n, seed=n)[0]
    mu = fraction / np.max(x * x)
    for lam0 in (0.0, 0.7, -1.0):
        with warnings.catch_warnings():
            warnings.simplefilter("error", StepSizeWarning)      # below 1/gamma: none
            got = est.lms(x, mu, lam0)
        ref = plain_31(x, mu, lam0)
        assert got.shape == ref.shape
        assert np.max(np.abs(got - ref)) <= bound(x[None], mu, n)
        assert est.lms(x, mu, lam0, final_only=True) == got[-1]


@pytest.mark.parametrize("rows, n", [(1, 7), (2, 3), (7, 1500), (16, 300)])
@pytest.mark.parametrize("order", ["C", "F"])
@pytest.mark.parametrize("every", [1, 2, 7, 400])
def test_batched_and_decimated_lms_equal_the_plain_loop_row_by_row(rows, n, order, every):
    x = np.asarray(signal_rows(rows, n, seed=rows * n), order=order)
    mu = 0.5 / np.max(x * x)
    got = est.lms(x, mu, 0.2, every=every)
    final = est.lms(x, mu, 0.2, final_only=True)
    assert got.shape == (rows, n // every) and final.shape == (rows,)
    tol = bound(x, mu, n)
    for r in range(rows):
        ref = plain_31(x[r], mu, 0.2)
        assert np.max(np.abs(got[r] - ref[every - 1::every][: n // every]), initial=0) <= tol
        assert abs(final[r] - ref[-1]) <= tol


def test_the_warning_threshold_is_one_over_the_largest_square():
    """gamma, the kernel's running max x^2, equals numpy's max over the whole record
    (its ends included): mu one ulp below 1/gamma passes, 1/gamma warns."""
    x = signal_rows(3, 501, seed=9)
    for where in (0, 250, 500):
        y = x.copy()
        y[1, where] = 1.5 * np.max(np.abs(x))              # the peak at an end or inside
        limit = 1.0 / np.max(y * y)
        with warnings.catch_warnings():
            warnings.simplefilter("error", StepSizeWarning)
            est.lms(y, np.nextafter(limit, 0), final_only=True)
        with pytest.warns(StepSizeWarning):
            est.lms(y, limit, final_only=True)

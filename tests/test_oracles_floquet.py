"""Oracles for fxlms.floquet (issue 24): floquet_radius and exact_mu_limit against a
monodromy matrix built here with numpy alone, scanned finely in mu, and against the
decay rate of a direct simulation of the adaptive loop written here as a plain loop.

The homogeneous FXLMS loop with taps error e = W^ - W and plant state xp: with
xi(k) = [d_k, d_{k-1}], x(k) = [v_k, v_{k-1}], g = mu (or mu / x^T x normalised),
    y(k) = C xp(k) + D xi^T e(k),  e(k+1) = e(k) - g x(k) y(k),
    xp(k+1) = A xp(k) + B xi^T e(k)                                (update after u)
or, updating first (D = 0), u(k) = xi^T e(k+1).  d is a unit tone, v its steady
response through Gu_hat (python-control's evalfr).  One period's product of the
per-sample matrices is the monodromy matrix; its spectral radius to the power
1/period is the per-sample radius.

Tolerances.  Radii: both sides multiply the same 5 x 5 matrices over one period (20-25
here) and take LAPACK's eigenvalues; the products differ by rounding order only, a few
eps times period times the matrices' norms (<= 3): 1e-12 relative.  The limit: the
oracle scans mu on a log grid of 0.1 % spacing from 1e-4 to 1e2 (exact_mu_limit's own
scan is 4.7 %) and bisects to 1e-13; the package's limit must be the first crossing,
equal to the oracle's to 1e-9 relative (the radius's slope there, measured in the
test, turns the 1e-12 radius difference into less than 1e-10 in mu).
"""

import control
import numpy as np
import pytest

from adaptive_servo import fxlms, paper

TS = 1.0 / paper.FX_SAMPLING_HZ
F = paper.FX_DISTURBANCE_HZ
PHASE = 0.3


def _arrays(sys):
    s = control.ss(sys)
    return (np.asarray(s.A, float), np.asarray(s.B, float)[:, 0],
            np.asarray(s.C, float)[0], float(np.asarray(s.D)[0, 0]))


def tone_signals(Gu_hat, f_hz, period):
    k = np.arange(-1, period)
    w = 2 * np.pi * f_hz * TS
    G = complex(control.evalfr(Gu_hat, np.exp(1j * w)))
    return np.cos(w * k + PHASE), abs(G) * np.cos(w * k + PHASE + np.angle(G))


def monodromy_radius(Gu, Gu_hat, f_hz, period, mus, *, normalised=False, update_first=False):
    """Per-sample radius for each mu (an array), every mu at once."""
    A, B, C, D = _arrays(Gu)
    d, v = tone_signals(Gu_hat, f_hz, period)
    mus = np.atleast_1d(np.asarray(mus, float))
    m = A.shape[0] + 2
    Phi = np.broadcast_to(np.eye(m), (mus.size, m, m)).copy()
    for k in range(1, period + 1):
        xi, x = np.array([d[k], d[k - 1]]), np.array([v[k], v[k - 1]])
        g = mus / (x @ x) if normalised else mus
        M = np.zeros((mus.size, m, m))
        if update_first:
            # e' = e - g x C xp;  xp' = A xp + B xi^T e' = (A - g (xi.x) B C) xp + B xi^T e
            M[:, :2, :2] = np.eye(2)
            M[:, :2, 2:] = -g[:, None, None] * np.outer(x, C)
            M[:, 2:, :2] = np.outer(B, xi)
            M[:, 2:, 2:] = A - g[:, None, None] * (xi @ x) * np.outer(B, C)
        else:
            M[:, :2, :2] = np.eye(2) - g[:, None, None] * D * np.outer(x, xi)
            M[:, :2, 2:] = -g[:, None, None] * np.outer(x, C)
            M[:, 2:, :2] = np.outer(B, xi)
            M[:, 2:, 2:] = A
        Phi = M @ Phi
    return np.abs(np.linalg.eigvals(Phi)).max(axis=1) ** (1.0 / period)


def first_crossing(radius):
    """First mu in [1e-4, 1e2] where radius(mu) >= 1: a 0.1 % log scan, then bisection."""
    grid = np.geomspace(1e-4, 1e2, int(np.log(1e6) / np.log(1.001)) + 1)
    r = radius(grid)
    bad = np.nonzero(r >= 1)[0]
    assert bad.size and bad[0] > 0
    a, b = grid[bad[0] - 1], grid[bad[0]]
    while b - a > 1e-13 * b:
        mid = 0.5 * (a + b)
        a, b = (a, mid) if radius(mid)[0] >= 1 else (mid, b)
    return b, grid


@pytest.fixture(scope="module")
def plants():
    Gu, Gd = fxlms.plant()
    return Gu, Gd


def _cases(Gu):
    return {
        "case A": (fxlms.filter_model(0.1, 100.0), F, {}),
        "case B": (fxlms.filter_model(0.5, 40.0), F, {}),
        "P = 1.5 at 60 deg": (fxlms.ratio_model(Gu, 1.5 * np.exp(1j * np.pi / 3), F), F, {}),
        "case B at 30 Hz": (fxlms.filter_model(0.5, 40.0), 30.0, {}),
        "normalised, 45 deg": (fxlms.ratio_model(Gu, np.exp(1j * np.pi / 4), F), F,
                               {"normalised": True}),
        "case B, update first": (fxlms.filter_model(0.5, 40.0), F, {"update_first": True}),
    }


NAMES = ["case A", "case B", "P = 1.5 at 60 deg", "case B at 30 Hz", "normalised, 45 deg",
         "case B, update first"]


@pytest.mark.parametrize("name", NAMES)
def test_floquet_radius_equals_a_numpy_monodromy_matrix(plants, name):
    Gu = plants[0]
    G, f, kw = _cases(Gu)[name]
    period = fxlms.tone_period(f, TS)
    mus = np.array([1e-3, 0.05, 0.3, 1.0, 3.0])
    ours = monodromy_radius(Gu, G, f, period, mus, **kw)
    got = np.array([fxlms.floquet_radius(Gu, G, f, mu=m, **kw) for m in mus])
    assert np.allclose(got, ours, rtol=1e-12, atol=0)


@pytest.mark.parametrize("name", NAMES)
def test_exact_mu_limit_is_the_first_crossing_of_a_fine_scan(plants, name):
    Gu = plants[0]
    G, f, kw = _cases(Gu)[name]
    period = fxlms.tone_period(f, TS)
    radius = lambda mu: monodromy_radius(Gu, G, f, period, mu, **kw)
    want, grid = first_crossing(radius)
    got = fxlms.exact_mu_limit(Gu, G, f, **kw)
    slope = (radius(want * (1 + 1e-6))[0] - radius(want * (1 - 1e-6))[0]) / (2e-6 * want)
    assert slope * want > 1e-3                     # a clean crossing, not a tangency
    assert got == pytest.approx(want, rel=1e-9)
    below = grid[grid < got * (1 - 1e-9)]
    assert np.all(radius(below) < 1)               # nothing unstable before it


@pytest.mark.parametrize("name, mu, periods", [("case B", 0.3, (40, 80)),
                                               ("case B", 0.08, (40, 80)),
                                               ("P = 1.5 at 60 deg", 0.3, (24, 48))])
def test_floquet_radius_is_the_decay_rate_of_a_direct_simulation(plants, name, mu, periods):
    """The full loop (disturbance through Gd, plant from rest, u = W^T xi, update (5)
    with this book's sign), simulated sample by sample here: after the plant's
    transients, abs(W^ - W) shrinks by the Floquet radius per sample.  The rate is read
    as (abs(e(k2)) / abs(e(k1)))^(1/(k2 - k1)) over whole periods, which needs a real
    dominant multiplier (case A's is a complex pair at every mu: its abs(e) beats); the
    next multiplier's share decays like (rho2/rho)^k1, below 1e-8 at the k1 chosen per
    case (rho2/rho: 0.85, 0.96, 0.97 per sample), while abs(e) stays above 1e-12 up to
    k2; so the rates agree to 1e-6 relative."""
    Gu, Gd = plants
    G, f, _ = _cases(Gu)[name]
    period = fxlms.tone_period(f, TS)
    Au, Bu, Cu, Du = _arrays(Gu)
    Ad, Bd, Cd, Dd = _arrays(Gd)
    w = 2 * np.pi * f * TS
    H = -complex(control.evalfr(Gd, np.exp(1j * w))) / complex(control.evalfr(Gu, np.exp(1j * w)))
    w1 = -H.imag / np.sin(w)
    W = np.array([H.real - w1 * np.cos(w), w1])    # w0 + w1 e^{-jw} = -Gd/Gu
    Gh = complex(control.evalfr(G, np.exp(1j * w)))
    n = periods[1] * period + 1
    k = np.arange(-1, n)
    d = np.cos(w * k + 1.1)
    v = abs(Gh) * np.cos(w * k + 1.1 + np.angle(Gh))
    xu, xd, What = np.zeros(Au.shape[0]), np.zeros(Ad.shape[0]), np.zeros(2)
    err = []
    for i in range(1, n + 1):
        xi, x = d[[i, i - 1]], v[[i, i - 1]]
        u = What @ xi
        y = Cd @ xd + Dd * d[i] + Cu @ xu + Du * u
        What = What - mu * x * y
        xu, xd = Au @ xu + Bu * u, Ad @ xd + Bd * d[i]
        err.append(np.linalg.norm(What - W))
    k1, k2 = periods[0] * period, periods[1] * period
    rate = (err[k2 - 1] / err[k1 - 1]) ** (1 / (k2 - k1))
    rho = fxlms.floquet_radius(Gu, G, f, mu=mu)
    assert rho < 1 and err[k2 - 1] > 1e-12                  # decaying, still resolved
    assert rate == pytest.approx(rho, rel=1e-6)

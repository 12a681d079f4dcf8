"""Oracles for paper1.notch (issue 24): eqs. (6)-(9), (60)-(61) against scipy.signal.

design (9) is the bilinear transform of the continuous notch (6) prewarped to the
centre, so scipy.signal.bilinear / bilinear_zpk of (6) at the prewarped frequency
(2/Ts) tan(w Ts/2) rebuild its coefficients; (60)-(61) are the same notch written in
lambda* = cos(w Ts).  The centre, depth and band edges the docstrings state are read off
scipy.signal.freqz on fine grids.

Tolerances.  Coefficients: the two routes round differently, a few operations on
numbers of order 1 with Omega = tan(pi f Ts) in [0.01, 6.4] here, so the differences
are a few 1e-16 times the largest term (Omega^2 / D <= 1): 1e-13 absolute.
Responses: freqz and filter_response evaluate the same ratio of polynomials in
z^-1 of degree 2, each to a few eps times its condition number (stated in the test).  Frequencies read off a grid: the crossing lies in
the grid's bracket (abs(G) is monotone within it), so the error is at most one
spacing, stated per test.
"""

import numpy as np
import pytest
from scipy import signal

from adaptive_servo import lti, notch, paper

TS = paper.TS
FS = 1.0 / TS
FN = 0.5 / TS

CASES = [(f, d, xi) for f in (80.0, 1200.0, 7400.0, 10050.0) for d in (-40.0, -20.0, -6.0)
         for xi in (0.05, 0.3, 1.0)]


def prototype(f_hz, depth_db, xi):
    """(6) in s, written out here: (s^2 + 2 xi a w s + w^2) / (s^2 + 2 xi w s + w^2)."""
    a, w = 10 ** (depth_db / 20), 2 * np.pi * f_hz
    return np.array([1.0, 2 * xi * a * w, w * w]), np.array([1.0, 2 * xi * w, w * w])


def prewarped_hz(f_hz):
    return np.tan(np.pi * f_hz * TS) / (np.pi * TS)


@pytest.mark.parametrize("f_hz, depth_db, xi", CASES)
def test_design_is_scipys_bilinear_transform_of_the_prewarped_prototype(f_hz, depth_db, xi):
    b, a = notch.design(f_hz, TS, depth_db, xi)
    bs, as_ = signal.bilinear(*prototype(prewarped_hz(f_hz), depth_db, xi), fs=FS)
    assert np.max(np.abs(b - bs / as_[0])) < 1e-13
    assert np.max(np.abs(a - as_ / as_[0])) < 1e-13
    # the same through zeros and poles
    bz, az = prototype(prewarped_hz(f_hz), depth_db, xi)
    z, p, k = signal.bilinear_zpk(np.roots(bz), np.roots(az), 1.0, fs=FS)
    bb, aa = signal.zpk2tf(z, p, k)
    assert np.max(np.abs(b - bb.real)) < 1e-12 and np.max(np.abs(a - aa.real)) < 1e-12


@pytest.mark.parametrize("f_hz, depth_db, xi", CASES)
def test_from_lambda_61_is_the_same_bilinear_notch(f_hz, depth_db, xi):
    lam = np.cos(2 * np.pi * f_hz * TS)
    b, a = notch.from_lambda(lam, TS, depth_db, xi)
    bs, as_ = signal.bilinear(*prototype(prewarped_hz(f_hz), depth_db, xi), fs=FS)
    assert np.max(np.abs(b - bs / as_[0])) < 1e-12
    assert np.max(np.abs(a - as_ / as_[0])) < 1e-12
    # coefficients_61 on an array of lambdas, entry by entry
    (b0, b1, b2), (a1, a2) = notch.coefficients_61(np.array([lam, 0.0]), 10 ** (depth_db / 20), xi)
    assert np.allclose([b0[0], b1[0], b2[0], a1[0], a2[0]], [*b, *a[1:]], rtol=0, atol=1e-15)


@pytest.mark.parametrize("f_hz, depth_db, xi", CASES[::4])
def test_filter_response_equals_freqz(f_hz, depth_db, xi):
    b, a = notch.design(f_hz, TS, depth_db, xi)
    f = np.linspace(0.0, FN, 5001)
    _, H = signal.freqz(b, a, worN=f, fs=FS)
    ours = lti.filter_response(b, a, f, Ts=TS)
    # evaluating a polynomial near its roots loses digits: the relative error of
    # B(z)/A(z) is below (a few) eps times kappa = sum abs(b_k) / abs(B) + the same for A
    # (2.8e-11 measured at the deep narrow notch at 80 Hz, where kappa is 1e5)
    zinv = np.exp(-2j * np.pi * f * TS)[:, None] ** np.arange(3)
    kappa = np.abs(b).sum() / np.abs(zinv @ b) + np.abs(a).sum() / np.abs(zinv @ a)
    assert np.all(np.abs(ours / H - 1) <= 16 * np.finfo(float).eps * kappa)
    assert notch.phase_loss_deg(b, a, 1200.0, Ts=TS) == pytest.approx(
        -np.degrees(np.angle(signal.freqz(b, a, worN=[1200.0], fs=FS)[1][0])), abs=1e-10)


@pytest.mark.parametrize("f_hz, depth_db, xi", CASES)
def test_centre_depth_and_unit_gain_read_off_freqz(f_hz, depth_db, xi):
    """The gain is smallest at f_hz (on a grid of 1e-3 Hz over +-1 Hz, and over the whole
    band at 0.57 Hz), equal to depth_db there, and 1 at DC and at Nyquist."""
    b, a = notch.design(f_hz, TS, depth_db, xi)
    f = np.linspace(f_hz - 1.0, f_hz + 1.0, 2001)
    _, H = signal.freqz(b, a, worN=f, fs=FS)
    assert abs(f[np.argmin(np.abs(H))] - f_hz) <= 1e-3
    f = np.linspace(0.0, FN, 20001)
    assert abs(f[np.argmin(np.abs(signal.freqz(b, a, worN=f, fs=FS)[1]))] - f_hz) <= FN / 20000
    _, Hc = signal.freqz(b, a, worN=[0.0, f_hz, FN], fs=FS)
    assert 20 * np.log10(abs(Hc[1])) == pytest.approx(depth_db, abs=1e-9)
    assert np.allclose(np.abs(Hc[[0, 2]]), 1.0, rtol=0, atol=1e-12)


@pytest.mark.parametrize("f_hz, depth_db, xi", CASES)
def test_band_edges_and_width_read_off_freqz(f_hz, depth_db, xi):
    """band_edges_hz's two frequencies lie in the brackets where freqz's gain crosses
    level_db: found on a 20,001-point grid over [0, Nyquist] (spacing 0.57 Hz), each
    refined by 1,001 points (spacing 0.57 mHz).  width_hz (its own 20,001 points) is
    within two of its spacings of their difference."""
    b, a = notch.design(f_hz, TS, depth_db, xi)
    level = max(-3.0, depth_db / 2)
    below = lambda f: 20 * np.log10(np.abs(signal.freqz(b, a, worN=f, fs=FS)[1])) < level
    coarse = np.linspace(0.0, FN, 20001)
    c = below(coarse)
    cells = np.nonzero(c[:-1] != c[1:])[0]
    assert cells.size == 2
    edges = []
    for i in cells:
        f = np.linspace(coarse[i], coarse[i + 1], 1001)
        g = below(f)
        j = np.nonzero(g[:-1] != g[1:])[0]
        assert j.size == 1
        edges.append((f[j[0]], f[j[0] + 1]))
    lo, hi = notch.band_edges_hz(f_hz, TS, depth_db, xi=xi, level_db=level)
    assert edges[0][0] <= lo <= edges[0][1] and edges[1][0] <= hi <= edges[1][1]
    spacing = FN / 20000
    assert abs(notch.width_hz(b, a, TS, level_db=level) - (hi - lo)) <= 2 * spacing


@pytest.mark.parametrize("f_hz, depth_db", [(7400.0, -20.0), (10050.0, -40.0), (1200.0, -10.0)])
def test_xi_to_cover_is_the_smallest_damping_read_off_freqz(f_hz, depth_db):
    f_lo, f_hi, level = 0.95 * f_hz, 1.04 * f_hz, -6.0
    xi = notch.xi_to_cover(f_hz, TS, depth_db, f_lo_hz=f_lo, f_hi_hz=f_hi, level_db=level)
    band = np.linspace(f_lo, f_hi, 20001)
    peak = lambda x: 20 * np.log10(np.max(np.abs(
        signal.freqz(*notch.design(f_hz, TS, depth_db, x), worN=band, fs=FS)[1])))
    assert peak(xi) == pytest.approx(level, abs=1e-9)       # binding at a band end
    assert peak(xi * (1 + 1e-6)) < level < peak(xi * (1 - 1e-6))

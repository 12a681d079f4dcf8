"""The fast paths of the FXLMS package against the plain ones they replace: runs
sharing a signal advanced side by side, and Floquet verdicts from a compiled QR."""

import warnings

import numpy as np
import pytest
from scipy import signal

from adaptive_servo import fxlms, paper
from adaptive_servo.fxlms import _transitions, floquet, simulation
from adaptive_servo.lti import ss_arrays

T = 1.0 / paper.FX_SAMPLING_HZ
F = paper.FX_DISTURBANCE_HZ
FIELDS = ("final_error", "max_error", "max_growth", "energy")


@pytest.fixture(scope="module")
def plant():
    return fxlms.plant()


def _kernel_inputs(plant, index, noisy, rng, n=400):
    """Arguments of simulation._fxlms_kernel for runs on shared rows: step sizes from
    converging to diverging (inf and nan), random initial taps, 3 signals."""
    Gu, Gd = plant
    d = np.vstack([fxlms.tone(F, T, n, phase=p) for p in (0.1, 1.0, 2.5)])
    d[2] += 0.3 * rng.standard_normal(n)
    G = fxlms.model_for_ratio(Gu, 0.8 * np.exp(0.9j), F)
    v = np.vstack([np.convolve(row, G)[:n] for row in d])
    sig = np.asarray(index, dtype=np.int64)
    batch = sig.size
    yd = fxlms.disturbance_output(Gd, d)
    ysig = sig
    if noisy:           # one yd row per run: every run its own group
        yd = yd[sig] + 0.01 * rng.standard_normal((batch, n))
        ysig = np.arange(batch, dtype=np.int64)
    mu = np.geomspace(1e-3, 40.0, batch)
    rng.shuffle(mu)
    w0 = rng.standard_normal((batch, 2))
    wt = np.broadcast_to(np.array(fxlms.ideal_compensator(Gu, Gd, F)), (batch, 2)).copy()
    wt[0] = w0[0]                        # abs(eps(0)) = 0: the growth's 0/0 case
    Au, Bu, Cu, Du = ss_arrays(Gu)
    return (Au, Bu, Cu, Du, d, v, yd, sig, ysig, mu, w0, wt)


@pytest.mark.parametrize("normalised", [False, True])
@pytest.mark.parametrize("update_first", [False, True])
@pytest.mark.parametrize("noisy", [False, True])
def test_runs_side_by_side_equal_runs_one_by_one(plant, normalised, update_first, noisy):
    """Groups of 1 to 17 runs on one signal: every statistic and every kept sample is
    the one of the scalar loop, bit for bit (inf and nan where it overflows)."""
    rng = np.random.default_rng(7)
    index = np.repeat([0, 2, 1, 1, 0, 2, 1], [17, 1, 3, 4, 5, 9, 6])
    args = _kernel_inputs(plant, index, noisy, rng)
    batch, n, every = index.size, args[4].shape[1], 3
    out = {}
    for name, kernel, extra in (("lanes", simulation._fxlms_kernel, ()),
                                ("plain", simulation._fxlms_runs, (0, batch))):
        w = np.full((batch, n // every, 2), -7.0)
        y = np.full((batch, n // every), -7.0)
        stats = np.full((batch, 4), -7.0)
        with np.errstate(all="ignore"):
            kernel(*args, 50, -1.0, normalised, update_first, every, w, y, stats, *extra)
        out[name] = (w, y, stats)
    lanes, plain = out["lanes"], out["plain"]
    final = plain[2][:, 0]               # the batch holds converging and overflowing runs
    assert (final < 0.1).any() and not np.isfinite(final).all()
    for a, b in zip(lanes, plain):
        assert np.array_equal(a, b, equal_nan=True)


def test_a_map_equals_its_runs_one_at_a_time(plant):
    """convergence_map (40 step sizes a signal: side by side) against simulate on each
    (angle, seed, step size) run alone."""
    Gu, Gd = plant
    phases, mus = np.array([-60.0, 30.0]), np.geomspace(0.01, 3.0, 6)
    m = fxlms.convergence_map(Gu, Gd, F, phases, mus, seeds=2, n=300, start=20)
    rng = np.random.default_rng(0)       # the map's draws, in its order
    W = np.array(fxlms.ideal_compensator(Gu, Gd, F))
    for i, ang in enumerate(phases):
        g = fxlms.model_for_ratio(Gu, np.exp(1j * np.radians(ang)), F)
        for s in range(2):
            d = fxlms.tone(F, T, 300, phase=rng.uniform(0, 2 * np.pi))
            v = signal.lfilter(g, [1.0], d)
            a0 = rng.uniform(0, 2 * np.pi)
            for j, mu in enumerate(mus / m.V**2):
                with warnings.catch_warnings():      # the largest steps diverge
                    warnings.simplefilter("ignore", fxlms.StepSizeWarning)
                    run = fxlms.simulate(Gu, Gd, d, v, mu, start=20, w_true=W, keep=False,
                                         w_init=W - [np.cos(a0), np.sin(a0)])
                for field in FIELDS:
                    assert np.array_equal(getattr(m, field)[i, j, s], getattr(run, field),
                                          equal_nan=True), (field, i, j, s)


@pytest.mark.parametrize("normalised", [False, True])
@pytest.mark.parametrize("update_first", [False, True])
def test_exact_mu_limit_equals_the_lapack_scan_and_bisection(plant, normalised,
                                                             update_first):
    """The limit from QR verdicts (LAPACK near 1) is the one of _first_unstable with
    LAPACK's radius at every point, to the last bit, on angles across the sector."""
    Gu, _ = plant
    for ang in (-85.0, -40.0, 0.0, 45.0, 80.0):
        G = fxlms.ratio_model(Gu, 1.3 * np.exp(1j * np.radians(ang)), F)
        setup = floquet._floquet_tone(Gu, G, F)
        unstable = lambda mu: floquet._floquet_rho(setup, mu, normalised, -1,
                                                   update_first) >= 1.0
        for scan in ({}, {"lo": 0.01, "hi": 10.0, "points_per_decade": 1}):
            want = floquet._first_unstable(unstable, scan.get("lo", 1e-5),
                                           scan.get("hi", 1e3),
                                           scan.get("points_per_decade", 50), 50)
            got = fxlms.exact_mu_limit(Gu, G, F, normalised=normalised,
                                       update_first=update_first, **scan)
            assert got == want and 0 < got < 1e3


def test_exact_mu_limit_ends_of_the_scan(plant):
    """lo already unstable gives 0.0, no unstable point up to hi gives hi, as before."""
    Gu, _ = plant
    G = fxlms.ratio_model(Gu, 1.0, F)
    mu_star = fxlms.exact_mu_limit(Gu, G, F)
    assert fxlms.exact_mu_limit(Gu, G, F, lo=2 * mu_star, hi=10 * mu_star) == 0.0
    assert fxlms.exact_mu_limit(Gu, G, F, lo=1e-3 * mu_star, hi=0.5 * mu_star) == \
        0.5 * mu_star


def test_qr_verdict_hands_the_band_around_one_to_lapack(plant):
    """Far from 1 QR decides (and agrees with LAPACK); within the band it does not."""
    Gu, _ = plant
    setup = floquet._floquet_tone(Gu, fxlms.ratio_model(Gu, 1.0, F), F)
    (Au, Bu, Cu, Du), d, v, period = setup
    mu_star = fxlms.exact_mu_limit(Gu, fxlms.ratio_model(Gu, 1.0, F), F)
    for mu, want in ((0.5 * mu_star, 0), (2 * mu_star, 1), (mu_star, -1)):
        Phi, verdict = _transitions._qr_verdict(Au, Bu, Cu, Du, d, v, mu, False, -1.0,
                                                False, floquet._LAPACK_BAND)
        assert verdict == want
        rho = np.abs(np.linalg.eigvals(Phi)).max()
        assert want < 0 or (rho > 1) == bool(want)
        assert want >= 0 or abs(rho - 1) < floquet._LAPACK_BAND


def _model13_one_k_at_a_time(P, f_hz, mu, V, normalised, phase=0.3):
    """The per-sample matrices (13) built and multiplied one k at a time."""
    c0, c1 = fxlms.two_tap(P, f_hz, T)
    period = floquet._tone_period(f_hz, T)
    v = V * np.cos(2 * np.pi * f_hz * T * np.arange(-2, period) + phase)
    Phi = np.eye(2)
    for k in range(2, period + 2):
        x, x1 = v[[k, k - 1]], v[[k - 1, k - 2]]
        g = mu / (x @ x) if normalised else mu
        Phi = (np.eye(2) - g * np.outer(x, c0 * x + c1 * x1)) @ Phi
    return float(np.max(np.abs(np.linalg.eigvals(Phi))) ** (1.0 / period))


def test_model13_radii_equal_the_matrices_one_k_at_a_time():
    """eq9/eq28 radii (all R(k) built at once) equal the loop over k to the last bit,
    across P, step sizes and two tone periods (25 and 600 samples)."""
    rng = np.random.default_rng(4)
    for f_hz in (F, 13.0):
        for _ in range(60):
            P = rng.uniform(0.3, 3) * np.exp(1j * rng.uniform(-np.pi, np.pi))
            mu, V = 10 ** rng.uniform(-3, 0.3), rng.uniform(0.5, 2)
            assert fxlms.eq9_floquet_radius(P, f_hz, T, mu, V) == \
                _model13_one_k_at_a_time(P, f_hz, mu, V, False)
            assert fxlms.eq28_floquet_radius(P, f_hz, T, mu / 4) == \
                _model13_one_k_at_a_time(P, f_hz, mu / 4, 1.0, True)


def test_ratio_model_is_the_realisation_control_gives_the_fir(plant):
    """ratio_model builds (g0 z + g1) / z directly: the same A, B, C, D (bits, sign of
    A's zero included) and dt as converting the transfer function with control."""
    import control
    Gu, _ = plant
    rng = np.random.default_rng(5)
    for _ in range(200):
        P = 10 ** rng.uniform(-2, 2) * np.exp(1j * rng.uniform(-np.pi, np.pi))
        got = fxlms.ratio_model(Gu, P, F)
        want = control.ss(control.tf(list(fxlms.model_for_ratio(Gu, P, F)), [1.0, 0.0],
                                     Gu.dt))
        for m in "ABCD":
            assert getattr(got, m).tobytes() == getattr(want, m).tobytes()
            assert getattr(got, m).shape == getattr(want, m).shape
        assert got.dt == want.dt and abs(fxlms.ratio(Gu, got, F) - P) < 1e-12 * abs(P)


def test_transitions_side_by_side_equal_one_at_a_time(plant):
    """_transition_lanes (the scan's step sizes together) against _transition_kernel
    for each step size, to the last bit, periods 25 and 600, both algorithms and
    timings, 1 to 8 step sizes, from stable to overflowing."""
    Gu, _ = plant
    rng = np.random.default_rng(6)
    for f_hz in (F, 7.0):
        G = fxlms.ratio_model(Gu, 1.7 * np.exp(1j * rng.uniform(-3, 3)), f_hz)
        (Au, Bu, Cu, Du), d, v, _ = floquet._floquet_tone(Gu, G, f_hz)
        for normalised in (False, True):
            for update_first in (False, True):
                for size in (1, 3, 8):
                    mus = 10 ** rng.uniform(-5, 1.5, size)
                    with np.errstate(all="ignore"):
                        got = _transitions._transition_lanes(
                            Au, Bu, Cu, Du, d, v, mus, normalised, -1.0, update_first)
                        want = [_transitions._transition_kernel(
                            Au, Bu, Cu, Du, d, v, mu, normalised, -1.0, update_first)
                            for mu in mus]
                    assert got.tobytes() == np.array(want).tobytes()

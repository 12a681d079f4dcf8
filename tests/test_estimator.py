"""Estimation filter and LMS recursion, eqs. (10)-(31) of Kang & Kim."""

import warnings

import numpy as np
import pytest
from scipy import signal

from adaptive_servo import lti
from adaptive_servo import estimator as est
from adaptive_servo import paper

TS = paper.TS


def lms_reference(x, mu, lam0=0.0):
    """Plain-Python oracle of (31): lambda after each sample.

    The kernels evaluate (31) in its FMA form, which rounds differently: each step
    adds a few 1e-16 and no step amplifies earlier differences (|1 - mu x^2| <= 1 below
    Theorem 1's limit), so the 1e-12 of the tests holds for their few thousand steps
    (measured: below 1e-15)."""
    lam = lam0
    out = []
    for k in range(len(x)):
        if k >= 2:
            y = x[k] - 2 * lam * x[k - 1] + x[k - 2]
            lam = lam + 0.5 * mu * y * x[k - 1]
        out.append(lam)
    return np.array(out)


@pytest.fixture(scope="module")
def tones_signal():
    rng = np.random.default_rng(3)
    x = 10 * est.excitation(paper.TONES_MODE1_HZ, TS, 3000, phases=rng.uniform(0, 2 * np.pi, 21)) / 21
    return x + 0.1 * rng.standard_normal(x.size)


def test_lms_equals_plain_loop(tones_signal):
    got = est.lms(tones_signal, 1e-4, lam0=0.2)
    assert np.max(np.abs(got - lms_reference(tones_signal, 1e-4, 0.2))) < 1e-12


def test_lms_batch_equals_single_runs(tones_signal):
    rng = np.random.default_rng(4)
    batch = tones_signal[None, :] + 0.5 * rng.standard_normal((5, tones_signal.size))
    got = est.lms(batch, 5e-5)
    for row, out in zip(batch, got):
        assert np.max(np.abs(out - est.lms(row, 5e-5))) < 1e-12
        assert np.max(np.abs(out - lms_reference(row, 5e-5))) < 1e-12


@pytest.mark.parametrize("rows", [8, 13, 16, 21, 37])
def test_lms_row_major_batch_equals_plain_loop(rows):
    """A C-ordered batch runs row by row; no state may leak from one row to the next."""
    rng = np.random.default_rng(rows)
    x = rng.standard_normal((rows, 1300))
    got = est.lms(x, 2e-3, lam0=-0.3)
    final = est.lms(x, 2e-3, lam0=-0.3, final_only=True)
    for b in range(rows):
        ref = lms_reference(x[b], 2e-3, -0.3)
        assert np.max(np.abs(got[b] - ref)) < 1e-12
        assert abs(final[b] - ref[-1]) < 1e-12


@pytest.mark.parametrize("every", [2, 3, 7, 499, 500, 501, 900])
def test_lms_row_major_decimation_equals_plain_loop(every):
    """Kept values fall on samples every-1, 2 every-1, ...: the first ones on samples 0
    and 1 (lam0), a last stretch shorter than `every`, or none at all (every > n)."""
    x = np.random.default_rng(every).standard_normal((2, 500))
    got = est.lms(x, 5e-3, lam0=0.1, every=every)
    assert got.shape == (2, 500 // every)
    for b in range(2):
        ref = lms_reference(x[b], 5e-3, 0.1)
        assert np.max(np.abs(got[b] - ref[every - 1::every][: got.shape[1]]), initial=0) < 1e-12



@pytest.mark.parametrize("rows", [2, 9, 40])
@pytest.mark.parametrize("every", [1, 3, 7, 1300, 2000])
def test_lms_fortran_ordered_batch_equals_plain_loop(rows, every):
    """A Fortran-ordered batch (realisations interleaved) gives each row's own run."""
    rng = np.random.default_rng(rows + every)
    x = rng.standard_normal((1300, rows)).T          # F-contiguous (rows, 1300)
    assert x.flags.f_contiguous and not x.flags.c_contiguous
    got = est.lms(x, 2e-3, lam0=0.4, every=every)
    final = est.lms(x, 2e-3, lam0=0.4, final_only=True)
    assert got.shape == (rows, 1300 // every)
    for b in range(rows):
        ref = lms_reference(x[b], 2e-3, 0.4)
        assert np.max(np.abs(got[b] - ref[every - 1::every][: got.shape[1]]), initial=0) < 1e-12
        assert abs(final[b] - ref[-1]) < 1e-12


def test_lms_out_argument_is_filled_in_row_order():
    x = np.random.default_rng(5).standard_normal((400, 12)).T
    out = np.empty((12, 400))
    got = est.lms(x, 1e-3, out=out)
    assert np.shares_memory(got, out)
    assert np.max(np.abs(out - est.lms(np.ascontiguousarray(x), 1e-3))) < 1e-12
    with pytest.raises(ValueError, match="out must be a C-contiguous float64 array of shape"):
        est.lms(x, 1e-3, out=np.empty((12, 400), order="F"))


def test_divergent_run_warns_and_is_not_mistaken_for_bad_input():
    """lambda overflowing to inf (mu far beyond 1/gamma) is not a NaN in x."""
    x = 100 * np.random.default_rng(6).standard_normal((9, 2000))
    for layout in (x, np.asfortranarray(x), x[0]):
        with pytest.warns(est.StepSizeWarning):
            final = est.lms(layout, 1.0, final_only=True)
        assert not np.all(np.isfinite(final))

def test_lms_decimated_and_final_only_views(tones_signal):
    full = est.lms(tones_signal, 1e-4)
    every = est.lms(tones_signal, 1e-4, every=7)
    assert np.array_equal(every, full[6::7][: len(every)])
    assert est.lms(tones_signal, 1e-4, final_only=True) == full[-1]
    assert est.lms(np.vstack([tones_signal] * 3), 1e-4, final_only=True).shape == (3,)


def test_lms_converges_to_lambda_star_of_a_single_tone():
    x = 5 * np.cos(2 * np.pi * 7400 * TS * np.arange(20000) + 0.3)
    lam = est.lms(x, 1e-3)
    assert lam[-1] == pytest.approx(np.cos(2 * np.pi * 7400 * TS), abs=1e-6)
    assert est.frequency_hz(lam[-1], TS) == pytest.approx(7400, abs=0.1)


def test_lambda_star_minimises_cost_from_autocorrelation(tones_signal):
    R = est.autocorrelation(tones_signal, 2)
    lam_star = est.lambda_star(tones_signal)
    grid = np.linspace(-1, 1, 4001)
    assert grid[np.argmin(est.cost(grid, R))] == pytest.approx(lam_star, abs=1e-3)
    # J(lambda) from (20) is the mean square of the FIR output (15) up to end effects
    y = est.fir_output(tones_signal, 0.3)
    assert est.cost(0.3, R) == pytest.approx(np.mean(y**2), rel=2e-3)


def test_lambda_star_of_tones_closed_form_matches_long_signal():
    tones = np.array([7000.0, 7400.0, 7800.0])
    amps = np.array([0.3, 1.0, 0.5])
    rng = np.random.default_rng(5)
    k = np.arange(400000)
    x = sum(a * np.cos(2 * np.pi * f * TS * k + rng.uniform(0, 6.3)) for a, f in zip(amps, tones))
    assert est.lambda_star(x) == pytest.approx(est.lambda_star_from_tones(amps, tones, TS), abs=1e-4)


def test_fir_response_zero_and_gain_formula():
    lam = est.lambda_of(8000.0, TS)
    f = np.linspace(0, 0.5 / TS, 50)
    H = lti.filter_response(*est.fir_filter(lam), f, Ts=TS)
    assert np.allclose(np.abs(H), 2 * np.abs(np.cos(2 * np.pi * f * TS) - lam), atol=1e-12)  # (14)
    assert abs(lti.filter_response(*est.fir_filter(lam), 8000.0, Ts=TS)) < 1e-12


def test_bandpass_unit_gain_at_fc_and_matches_printed_64():
    b, a = est.bandpass(7800.0, 0.6, TS)
    _, h = signal.freqz(b, a, worN=[7800.0], fs=1 / TS)
    assert abs(h[0]) == pytest.approx(1.0, abs=1e-12)
    assert b[0] == pytest.approx(paper.BPF_MODE1["K"], abs=5e-5)
    assert a[1] == pytest.approx(paper.BPF_MODE1["a"][1], abs=1e-3)


def test_frequency_and_lambda_are_inverse():
    f = np.array([100.0, 7400.0, 11000.0])
    assert np.allclose(est.frequency_hz(est.lambda_of(f, TS), TS), f, rtol=1e-12)


def test_warning_when_mu_exceeds_theorem_bound(tones_signal):
    limit = est.theorem1_step_limit(tones_signal)
    with pytest.warns(est.StepSizeWarning, match="Theorem 1"):
        est.lms(tones_signal, 1.5 * limit)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        est.lms(tones_signal, 0.5 * limit)


@pytest.mark.parametrize("call, fragment", [
    (lambda: est.lms(np.ones(10), 0.0), "mu must be > 0"),
    (lambda: est.lms(np.ones(10), -1e-5), "mu must be > 0"),
    (lambda: est.lms(np.ones(10), 1e-5, lam0=1.5), "lam0 must lie in \\[-1, 1\\]"),
    (lambda: est.lms(np.array([1.0, np.nan, 2.0]), 1e-5), "x must contain only finite"),
    (lambda: est.lms(np.ones((2, 2, 2)), 1e-5), "x must have ndim"),
    (lambda: est.lms(np.ones(10), 1e-5, every=0), r"every must be an integer in \[1, 100000000\]"),
    (lambda: est.bandpass(7800, 1.0, TS), "r must lie in \\(0, 1\\)"),
    (lambda: est.bandpass(7800, 0.0, TS), "r must lie in \\(0, 1\\)"),
    (lambda: est.bandpass(12000, 0.6, TS), "fc_hz must lie in"),
    (lambda: est.frequency_hz(1.01, TS), "lam must lie in \\[-1, 1\\]"),
    (lambda: lti.filter_response(*est.fir_filter(-1.2), 100.0, Ts=TS), "lam must lie in \\[-1, 1\\]"),
    (lambda: est.excitation([7000.0, 12000.0], TS, 10), "tones_hz\\[1\\] must lie in"),
])
def test_bad_input_raises(call, fragment):
    with pytest.raises(ValueError, match=fragment):
        call()


def test_lms_rejects_non_numeric():
    with pytest.raises(TypeError, match="x must be a real numeric array"):
        est.lms(np.array(["a", "b", "c"]), 1e-5)


def test_lms_out_argument_is_filled_and_checked(tones_signal):
    out = np.empty(tones_signal.size)
    got = est.lms(tones_signal, 1e-4, out=out)
    assert np.array_equal(out, est.lms(tones_signal, 1e-4)) and np.shares_memory(got, out)
    with pytest.raises(ValueError, match="out must be a C-contiguous float64 array of shape"):
        est.lms(tones_signal, 1e-4, out=np.empty(5))


def test_lms_out_the_kernel_cannot_write_is_rejected(tones_signal):
    """Read-only, strided, overlapping or unused out: rejected before the kernel runs,
    and a rejected out is left as it was."""
    n = tones_signal.size
    ro = np.zeros(n)
    ro.flags.writeable = False
    strided = np.zeros(2 * n)[::2]
    x2 = np.vstack([tones_signal, tones_signal])
    cases = [(ro, {}, "out must be writeable"),
             (strided, {}, "out must be a C-contiguous"),
             (np.zeros(n, np.float32), {}, "out must be a C-contiguous float64"),
             (np.zeros(n), dict(final_only=True), "out must be None when final_only")]
    for out, extra, fragment in cases:
        with pytest.raises(ValueError, match=fragment):
            est.lms(tones_signal, 1e-4, out=out, **extra)
        assert not out.any()
    with pytest.raises(ValueError, match="out must not share memory with x"):
        est.lms(x2, 1e-4, out=x2)
    with pytest.raises(TypeError, match="out must be a numpy array"):
        est.lms(tones_signal, 1e-4, out=[0.0] * n)
    with pytest.raises(TypeError, match="final_only must be True or False"):
        est.lms(tones_signal, 1e-4, final_only="yes")


@pytest.mark.parametrize("layout", ["single", "rows", "interleaved"])
@pytest.mark.parametrize("where", [0, 1, 5, -2, -1])
def test_non_finite_sample_anywhere_is_rejected(layout, where):
    """Every kernel lets a NaN or inf reach lambda; first, second, middle and last samples."""
    rows = {"single": 1, "rows": 9, "interleaved": 9}[layout]
    x = np.ones((rows, 50))
    x[-1, where] = np.nan if where % 2 else np.inf
    if layout == "interleaved":
        x = np.asfortranarray(x)
    with pytest.raises(ValueError, match="x must contain only finite values"):
        est.lms(x if rows > 1 else x[0], 1e-5)


@pytest.mark.parametrize("layout", ["single", "rows", "interleaved"])
@pytest.mark.parametrize("where", [0, 1, -1])
@pytest.mark.parametrize("final_only", [False, True])
def test_warning_uses_the_largest_sample_including_the_ends(layout, where, final_only):
    """gamma is gathered inside each kernel's loop (trajectory and final-only loops)."""
    rows = 1 if layout == "single" else 9
    x = np.ones((rows, 50))
    x[-1, where] = 100.0            # gamma = 1e4 sits in the first, second or last sample
    if layout == "interleaved":
        x = np.asfortranarray(x)
    with pytest.warns(est.StepSizeWarning):
        est.lms(x if rows > 1 else x[0], 2e-4, final_only=final_only)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        est.lms(x if rows > 1 else x[0], 0.9e-4, final_only=final_only)


def test_bandpass_gain_against_the_response_at_fc():
    for fc, r in ((7800.0, 0.6), (10500.0, 0.7), (3000.0, 0.95)):
        K = est.bandpass_gain(fc, r, TS)
        w = 2 * np.pi * fc * TS
        z = np.exp(1j * w)
        assert K * abs(z * z - 1) / abs(z * z - 2 * r * np.cos(w) * z + r * r) == pytest.approx(1.0, abs=1e-12)


def test_excitation_with_one_amplitude_per_tone():
    tones = np.array([7000.0, 7050.0])
    x = est.excitation(tones, TS, 50, amplitude=[2.0, 0.5], phases=[0.3, 1.0])
    k = np.arange(50)
    manual = (2.0 * np.cos(2 * np.pi * 7000 * TS * k + 0.3)
              + 0.5 * np.cos(2 * np.pi * 7050 * TS * k + 1.0))
    assert np.allclose(x, manual, rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="amplitude must be a scalar or have the shape"):
        est.excitation(tones, TS, 50, amplitude=[1.0, 2.0, 3.0])


def test_excitation_is_a_fresh_array_each_call():
    # one tone set's cosines are computed once; a caller that writes into its
    # excitation must not change what the next caller gets
    tones = np.array([7000.0, 7050.0])
    first = est.excitation(tones, TS, 40, amplitude=[2.0, 0.5])
    first[:] = 0.0
    again = est.excitation(tones, TS, 40, amplitude=[2.0, 0.5])
    k = np.arange(40)
    manual = (2.0 * np.cos(2 * np.pi * 7000 * TS * k)
              + 0.5 * np.cos(2 * np.pi * 7050 * TS * k))
    assert np.allclose(again, manual, rtol=0, atol=1e-12)
    assert np.allclose(est.excitation(tones, TS, 40), np.cos(2 * np.pi * 7000 * TS * k)
                       + np.cos(2 * np.pi * 7050 * TS * k), rtol=0, atol=1e-12)

"""fixed_point (the compiled Q15/Q31/float32 model) against the plain-Python integer
reference tests/fixed_point_reference.py: every sample, every format and rounding
mode, with saturation and the Q31 accumulator's wrap hit on purpose."""

import numpy as np
import pytest
from scipy import signal

import fixed_point_reference as ref
from adaptive_servo import estimator, experiment, fixed_point as fp, notch
from adaptive_servo.kernels import fixed_point as kernel

ROUNDINGS = ("truncate", "round")
WORD = {"q15": 16, "q31": 32}


def _words(rng, n, data, scale):
    lo, hi = (fp.Q15 if data == "q15" else fp.Q31).limits
    return np.clip(np.round(rng.standard_normal(n) * scale * hi), lo, hi).astype(np.int64)


def test_quantize_rounds_to_nearest_ties_away_and_saturates():
    fmt = fp.QFormat(16, 14)
    ties = (np.arange(-8, 8) + 0.5) * fmt.lsb
    values = np.concatenate([ties, [-3.0, 2.5, 1.99999, -2.0],
                             np.random.default_rng(1).uniform(-2.2, 2.2, 200)])
    got = fp.quantize(values, fmt)
    assert got.tolist() == [ref.quantize(v, 16, 14) for v in values]
    assert got[:16].tolist() == [-8, -7, -6, -5, -4, -3, -2, -1, 1, 2, 3, 4, 5, 6, 7, 8]
    assert got[16:20].tolist() == [-32768, 32767, 32767, -32768]


@pytest.mark.parametrize("data", ["q15", "q31"])
@pytest.mark.parametrize("rounding", ROUNDINGS)
@pytest.mark.parametrize("overflow", ["saturate", "wrap"])
@pytest.mark.parametrize("post_shift", [0, 1, 2])
def test_biquad_matches_the_reference_sample_by_sample(data, rounding, overflow,
                                                       post_shift):
    rng = np.random.default_rng(post_shift + 10 * len(data))
    b = rng.uniform(-1, 1, 3) * 2 ** post_shift
    a = np.array([1.0, *rng.uniform(-1, 1, 2) * 2 ** post_shift])
    sec = fp.section(b, a, data=data, post_shift=post_shift)
    x = _words(rng, 600, data, 0.6)          # loud enough to overflow the output
    got = fp.biquad(x, sec, rounding=rounding, overflow=overflow)
    want = ref.biquad(x, sec.coeffs, WORD[data], post_shift, rounding, overflow)
    assert got.tolist() == want
    lo, hi = (fp.Q15 if data == "q15" else fp.Q31).limits
    if overflow == "saturate":
        assert np.sum((got == lo) | (got == hi)) > 5       # saturation was hit


def test_q31_accumulator_wraps_modulo_2_64_as_cmsis():
    sec = fp.section([1.0, 1.0, 1.0], [1.0, -1.0, -1.0], data="q31", post_shift=0)
    assert sec.coeffs == (2**31 - 1,) * 5
    x = np.full(8, 2**31 - 1, dtype=np.int64)
    for rounding in ROUNDINGS:
        got = fp.biquad(x, sec, rounding=rounding)
        assert got.tolist() == ref.biquad(x, sec.coeffs, 32, 0, rounding, "wrap")
    # the exact 2.62 sum exceeds 2^63 at the third sample: it did wrap
    y1, y2 = got[1], got[0]
    exact = (2**31 - 1) * (3 * (2**31 - 1) + int(y1) + int(y2))
    assert exact >= 2**63


def test_float32_biquad_rounds_every_operation_to_float32():
    rng = np.random.default_rng(3)
    b, a = estimator.bandpass(7800.0, 0.6, 44.1e-6)
    sec = fp.section(b, a, data="float32")
    x = rng.standard_normal(500) * 30
    got = fp.biquad(x, sec)
    assert got.dtype == np.float32
    assert got.tolist() == [float(v) for v in ref.biquad_f32(x, sec.coeffs)]
    assert np.max(np.abs(got - signal.lfilter(b, a, x))) > 0     # it is not float64


def test_section_layout_signs_and_post_shift():
    assert fp.section(*experiment.MODE1.bpf).post_shift == 0    # abs(c) < 1
    s15 = fp.section(*experiment.MODE2.bpf)                     # a[1] = 1.3623
    assert s15.post_shift == 1
    assert s15.cmsis.dtype == np.int16 and s15.cmsis[1] == 0
    assert s15.cmsis.tolist() == [s15.coeffs[0], 0, *s15.coeffs[1:]]
    assert s15.coeffs[3] == ref.quantize(-1.3623, 16, 14)      # a1 = -a[1]
    nb, na = notch.from_lambda(-0.937, 44.1e-6, -20.0, 0.3)    # beta1 = 1.70
    s31 = fp.section(nb, na, data="q31")
    assert s31.post_shift == 1 and s31.cmsis.dtype == np.int32 and s31.cmsis.size == 5
    qb, qa = s31.ba
    assert np.max(np.abs(np.concatenate([qb - nb, qa - na]))) <= 2.0 ** -31


def test_mul_shift_is_exact_over_its_range():
    rng = np.random.default_rng(4)
    edges = [0, 1, -1, 2**62, -2**62, 2**47, -2**47, 2**47 + 1, -2**47 - 1]
    ps = edges + [int(v) for v in rng.integers(-2**62, 2**62, 300)] + \
        [int(v) for v in rng.integers(-2**20, 2**20, 300)]
    for i, p in enumerate(ps):
        m = int(rng.integers(1, 2**15))
        s = int(rng.integers(-62, 63))
        lim = 2 ** int(rng.integers(8, 33))
        for rnd in (False, True):
            want = max(-lim, min(lim, ref.rshift(m * p, s, "round" if rnd else "truncate")))
            assert kernel.mul_shift(m, p, s, rnd, lim) == want, (m, p, s, rnd, lim)


@pytest.mark.parametrize("data", ["q15", "q31"])
@pytest.mark.parametrize("rounding", ROUNDINGS)
@pytest.mark.parametrize("lam_bits", [8, 12, 16, 24, 31, 32])
def test_lms_matches_the_reference(data, rounding, lam_bits):
    rng = np.random.default_rng(lam_bits)
    x = _words(rng, 800, data, 0.01)
    for mu in (fp.StepSize(100, 23), fp.StepSize(100, 12 if data == "q15" else 40),
               fp.StepSize(3, 0 if data == "q15" else 28)):
        lam0 = -0.3
        L0 = ref.quantize(lam0, lam_bits, lam_bits - 1)
        lam, y = fp.lms(x, mu, data=data, lam_bits=lam_bits, lam0=lam0,
                        rounding=rounding, outputs=True)
        Ls, ys = ref.lms(x, mu.mantissa, mu.shift, lam_bits, WORD[data], L0, rounding)
        assert (lam * 2.0 ** (lam_bits - 1)).tolist() == Ls
        assert y.tolist() == ys


@pytest.mark.parametrize("data", ["q15", "q31"])
def test_lms_saturates_y_and_lambda_when_pushed(data):
    rng = np.random.default_rng(7)
    x = _words(rng, 300, data, 0.7)
    mu = fp.StepSize(1, 10 if data == "q15" else 40)
    for rounding in ROUNDINGS:
        lam, y = fp.lms(x, mu, data=data, lam_bits=16, lam0=0.9, rounding=rounding,
                        outputs=True)
        Ls, ys = ref.lms(x, 1, mu.shift, 16, WORD[data], ref.quantize(0.9, 16, 15),
                         rounding)
        assert (lam * 2.0**15).tolist() == Ls and y.tolist() == ys
        lo, hi = (fp.Q15 if data == "q15" else fp.Q31).limits
        assert np.any((y == lo) | (y == hi))                     # y saturated
        assert np.any(np.isin(Ls, [-2**15, 2**15 - 1]))           # lambda saturated


def test_float32_lms_matches_the_reference():
    x = np.random.default_rng(5).standard_normal(1500) * 10
    lam, y = fp.lms(x, fp.PAPER_STEPS[2], data="float32", lam0=0.2, outputs=True)
    lams, ys = ref.lms_f32(x, fp.PAPER_STEPS[2].value, 0.2)
    assert lam.tolist() == [float(v) for v in lams]
    assert y.tolist() == [float(v) for v in ys]


@pytest.fixture(scope="module")
def run():
    return experiment.simulate(experiment.MODE1, n=3000, seed=2, settle=500)


@pytest.mark.parametrize("data, shift", [("q15", 0), ("q15", 4), ("q31", 16)])
@pytest.mark.parametrize("rounding", ROUNDINGS)
def test_chain_on_the_papers_scenario_matches_the_reference(run, data, shift, rounding):
    ar = fp.Arithmetic(data=data, lam_bits=20, lms_rounding=rounding,
                       biquad_rounding=rounding, input_shift=shift)
    mu = fp.PAPER_STEPS[1]
    got = fp.estimate_lambda(run.pes, experiment.MODE1.bpf, mu, arithmetic=ar,
                             settle=run.settle)
    word = WORD[data]
    words = [ref.quantize(v * 2.0**shift, word, 0) for v in run.pes]
    assert got.words.tolist() == words
    sec = fp.section(*experiment.MODE1.bpf, data=data)
    x = ref.biquad(words, sec.coeffs, word, sec.post_shift, rounding,
                   "saturate" if data == "q15" else "wrap")[run.settle:]
    assert got.x.tolist() == x
    Ls, _ = ref.lms(x, mu.mantissa, mu.shift + 2 * shift, 20, word, 0, rounding)
    assert (got.lam * 2.0**19).tolist() == Ls


def test_float32_chain_and_wide_words_track_the_float64_estimator(run):
    lam64 = estimator.lms(run.x, fp.PAPER_STEPS[2].value)
    for ar in (fp.Arithmetic(data="float32"), fp.Arithmetic(data="q31", lam_bits=32)):
        got = fp.estimate_lambda(run.pes, experiment.MODE1.bpf, fp.PAPER_STEPS[2],
                                 arithmetic=ar, settle=run.settle)
        assert abs(got.final - lam64[-1]) < 2e-5
    q15 = fp.estimate_lambda(run.pes, experiment.MODE1.bpf, fp.PAPER_STEPS[2],
                             settle=run.settle)
    assert abs(q15.final - lam64[-1]) > 1e-4        # one count per LSB is coarse


@pytest.mark.parametrize("data, lam_bits", [("q15", 10), ("q15", 16), ("q31", 24),
                                            ("q31", 32)])
def test_notch_section_quantises_lambda_then_the_coefficients(data, lam_bits):
    for lam in (-0.937, -0.461, 0.123456789):
        got = fp.notch_section(lam, depth_db=-20.0, xi=0.3, data=data, lam_bits=lam_bits)
        lq = ref.quantize(lam, lam_bits, lam_bits - 1) * 2.0 ** (1 - lam_bits)
        b, a = ref.notch_61(lq, 0.1, 0.3)
        ps = 1 if abs(a[1]) >= 1 - 2.0 ** -(WORD[data] - 1) / 2 else 0
        assert got.post_shift == ps
        assert list(got.coeffs) == ref.section(b, a, WORD[data], ps)


@pytest.mark.parametrize("call, fragment", [
    (lambda: fp.QFormat(33, 3), "word must be an integer in"),
    (lambda: fp.StepSize(0, 23), "mantissa must be an integer in"),
    (lambda: fp.section([1, 0, 1], [1, 0, 0], data="q7"), "data must be one of"),
    (lambda: fp.section([1, 0, 1], [2, 0, 0]), "a\\[0\\] = 1"),
    (lambda: fp.biquad(np.array([40000]), fp.section([1, 0, 0], [1, 0, 0])),
     "x must hold q15 words"),
    (lambda: fp.biquad(np.array([1.5]), fp.section([1, 0, 0], [1, 0, 0])),
     "x must be a 1-D integer array"),
    (lambda: fp.lms(np.arange(5), fp.PAPER_STEPS[0], lam_bits=40), "lam_bits must be"),
    (lambda: fp.lms(np.arange(5), fp.StepSize(1, 90), lam_bits=8),
     "must lie in \\[-62, 62\\]"),
    (lambda: fp.Arithmetic(lms_rounding="up"), "lms_rounding must be one of"),
    (lambda: fp.notch_section(1.0, depth_db=-20, xi=0.3), "lam must lie in"),
])
def test_bad_input_names_the_argument(call, fragment):
    with pytest.raises(ValueError, match=fragment):
        call()


def test_quantized_notch_is_the_sections_filter():
    for lam in (-0.937, -0.461):
        sec = fp.notch_section(lam, depth_db=-20.0, xi=0.3, lam_bits=16)
        b, a = fp.quantized_notch(lam, 44.1e-6, depth_db=-20.0, xi=0.3, lam_bits=16,
                                  coeff_bits=16)
        qb, qa = sec.ba
        assert b.tolist() == qb.tolist() and a.tolist() == qa.tolist()
        exact = fp.quantized_notch(lam, 44.1e-6, depth_db=-20.0, xi=0.3)
        assert np.array_equal(exact[0], notch.from_lambda(lam, 44.1e-6, -20.0, 0.3)[0])


def test_centre_hz_finds_the_design_frequency():
    for f in (7000.0, 10050.0):
        b, a = notch.design(f, 44.1e-6, -20.0, 0.3)
        assert abs(fp.centre_hz(b, a, 44.1e-6, near_hz=f + 300.0) - f) < 1e-3


def test_peak_gain_is_the_l1_norm():
    assert abs(fp.peak_gain([1.0], [1.0, -0.5]) - 2.0) < 1e-12
    assert abs(fp.peak_gain([1.0], [1.0, 0.5]) - 2.0) < 1e-12


@pytest.mark.parametrize("rounding", ROUNDINGS)
def test_zero_input_tail_is_the_peak_of_the_reference_tail(rounding):
    for a1 in (0.9, -0.95):
        sec = fp.section([1.0, 0.0, 0.0], [1.0, -a1, 0.0])
        x = np.array([300, -7, 41], dtype=np.int64)
        y = ref.biquad(list(x) + [0] * 40, sec.coeffs, 16, sec.post_shift, rounding,
                       "saturate")
        assert fp.zero_input_tail(x, sec, rounding=rounding, tail=40) == \
            max(abs(v) for v in y[-20:])
    # a pole at 0.9 holds a dead band when rounding, dies out when truncating
    sec = fp.section([1.0, 0.0, 0.0], [1.0, -0.9, 0.0])
    x = np.array([300], dtype=np.int64)
    assert (fp.zero_input_tail(x, sec, rounding=rounding) > 0) == (rounding == "round")

"""The package's fixed-point biquads against ARM's CMSIS-DSP, bit for bit.

CMSIS-DSP (the ``cmsisdsp`` Python package, the optional ``[firmware]`` extra; ``make
firmware`` installs it and runs this file, CI runs ``make firmware``) is the library
firmware engineers link.  The same quantised coefficients and the same input words go
to ``arm_biquad_cascade_df1_q15`` / ``_q31`` / ``_f32`` (after their ``_init``
functions) and to :func:`adaptive_servo.fixed_point.biquad`, for the paper's notch (61)
at 7-10 kHz and its band-pass filters (12), on the paper's scenario signals (the PES of
both estimation experiments, the tone set (63) scaled to full scale) and on inputs that
drive the output into saturation (q15) or wrap-around (q31).

What is compared is the generic C build of CMSIS-DSP, the one pip compiles on x86 and
the one a Cortex-M3/M4/M7 runs (its DSP-extension path computes the same words:
16x16 products summed in 64 bits, an arithmetic shift, ``__SSAT``).  Its Helium (MVE)
q15 path (not compiled here) shifts the sum left with 48-bit saturation
(``sqrshrl_sat48`` by a negative amount) and keeps the high word: the same floor and
the same saturation.  Its Helium q31 path sums with ``vrmlaldavh``, which rounds away
the low 8 bits of the 2.62 sum before the truncating shift, and can differ from the C
build in the last bit.  The model's ``rounding="round"`` (nearest at the final
shift) is neither; its difference from the truncating build is shown and bounded by
the last test here.  Without cmsisdsp the module is skipped,
except under ``make firmware`` (ADAPTIVE_SERVO_REQUIRE_CMSIS=1), where a missing
cmsisdsp is an error, so CI cannot pass by skipping it.
"""

import os

import numpy as np
import pytest
from scipy import signal

from adaptive_servo import estimator, experiment, fixed_point as fx, paper

if os.environ.get("ADAPTIVE_SERVO_REQUIRE_CMSIS"):      # `make firmware`: never skip
    import cmsisdsp as dsp
else:
    dsp = pytest.importorskip(
        "cmsisdsp", reason="CMSIS-DSP oracle needs the optional [firmware] extra "
        "(`make firmware` installs it: pip builds it from source, about 3 minutes)")

TS = paper.TS
NOTCH_HZ = (7000.0, 7400.0, 8000.0, 9000.0, 10000.0, 10050.0)
# the band-pass filters as printed, (64) and (67), and (12) designed from fc and r
BPFS = {
    "bpf64": experiment.MODE1.bpf,
    "bpf67": experiment.MODE2.bpf,
    "bpf12_7800": estimator.bandpass(7800.0, 0.6, TS),
    "bpf12_10500": estimator.bandpass(10500.0, 0.7, TS),
}
FILTERS = [f"notch_{f:.0f}" for f in NOTCH_HZ] + list(BPFS)
WORDS = {"q15": (16, np.int16), "q31": (32, np.int32)}


def quantised(name, data):
    """The model's Section: the notch through fixed_point.notch_section (lambda
    quantised to 16 bits, then (61)), a band-pass through fixed_point.section."""
    if name.startswith("notch_"):
        lam = float(estimator.lambda_of(float(name[6:]), TS))
        return fx.notch_section(lam, depth_db=paper.NOTCH_DEPTH_DB, xi=paper.NOTCH_XI,
                                data=data)
    return fx.section(*BPFS[name], data=data)


def cmsis(sec, x):
    """Run CMSIS-DSP's DF1 biquad (one stage, zero state) on x; int64 or float32."""
    if sec.data == "float32":
        inst = dsp.arm_biquad_casd_df1_inst_f32()
        dsp.arm_biquad_cascade_df1_init_f32(inst, 1, sec.cmsis, np.zeros(4, np.float32))
        return dsp.arm_biquad_cascade_df1_f32(inst, np.asarray(x, np.float32))
    word, dtype = WORDS[sec.data]
    inst = getattr(dsp, f"arm_biquad_casd_df1_inst_{sec.data}")()
    getattr(dsp, f"arm_biquad_cascade_df1_init_{sec.data}")(
        inst, 1, sec.cmsis, np.zeros(4, dtype), sec.post_shift)
    out = getattr(dsp, f"arm_biquad_cascade_df1_{sec.data}")(inst, x.astype(dtype))
    assert out.dtype == dtype and out.size == x.size
    return out.astype(np.int64)


@pytest.fixture(scope="module")
def scenario():
    """PES of both experiments (counts, noise as in the book) and the tone set (63)."""
    pes1 = experiment.simulate(experiment.MODE1, n=8000, seed=0).pes
    pes2 = experiment.simulate(experiment.MODE2, n=8000, seed=1).pes
    tones = estimator.excitation(paper.TONES_MODE1_HZ, TS, 8000)
    return {"pes_mode1": pes1, "pes_mode2": pes2, "pes8_mode1": pes1,
            "tones63": tones / np.abs(tones).max()}


def words_of(name, values, data):
    """Input words: PES counts as the model's chain makes them (q15: one count per LSB,
    q31: 2^16 LSB per count; "pes8": 2^8 more, the fixed-point chapter's recommended
    q15 scaling), the tones at 0.9 of full scale."""
    fmt = fx.Q15 if data == "q15" else fx.Q31
    if name.startswith("pes"):
        shift = fx.Arithmetic(data=data).shift + (8 if name.startswith("pes8") else 0)
        return fx.quantize(values * 2.0 ** (shift - fmt.frac), fmt)
    return fx.quantize(0.9 * values, fmt)


def worst_case(sec, n=3000):
    """Full-scale input of the signs that maximise the output at the end of each
    period: x = sign of the quantised filter's impulse response, reversed, repeated.
    Its output reaches the filter's l1 gain (> 1 for each filter here) times full
    scale, so q15 saturates and q31 wraps."""
    b, a = sec.ba
    h = signal.lfilter(b, a, np.r_[1.0, np.zeros(199)])
    assert np.abs(h).sum() > 1.05
    lo, hi = (fx.Q15 if sec.data == "q15" else fx.Q31).limits
    period = np.where(h[::-1] >= 0, hi, lo)
    return np.resize(period, n).astype(np.int64)


@pytest.mark.parametrize("data", ["q15", "q31"])
@pytest.mark.parametrize("name", FILTERS)
def test_scenario_signals_bit_exact(scenario, name, data):
    sec = quantised(name, data)
    for sig, values in scenario.items():
        x = words_of(sig, values, data)
        model = fx.biquad(x, sec)                       # truncating, CMSIS's overflow
        np.testing.assert_array_equal(model, cmsis(sec, x), err_msg=f"{name} {data} {sig}")
        # the record is not trivially small: the filter output moves by many LSBs
        assert np.ptp(model) > 20, (name, sig)


@pytest.mark.parametrize("name", FILTERS)
def test_saturating_input_bit_exact_q15(name):
    sec = quantised(name, "q15")
    x = worst_case(sec)
    model = fx.biquad(x, sec)
    np.testing.assert_array_equal(model, cmsis(sec, x))
    lo, hi = fx.Q15.limits
    saturated = np.sum((model == hi) | (model == lo))
    assert saturated > 10, f"{name}: the output saturated {saturated} times"
    # saturation changes the words: the wrapping model would have differed
    assert not np.array_equal(model, fx.biquad(x, sec, overflow="wrap"))


@pytest.mark.parametrize("name", FILTERS)
def test_wrapping_input_bit_exact_q31(name):
    sec = quantised(name, "q31")
    x = worst_case(sec)
    model = fx.biquad(x, sec)                           # wraps, as CMSIS's q31 does
    np.testing.assert_array_equal(model, cmsis(sec, x))
    assert not np.array_equal(model, fx.biquad(x, sec, overflow="saturate")), \
        f"{name}: the worst-case input did not wrap the q31 output"


@pytest.mark.parametrize("name", FILTERS)
def test_float32_within_reassociation_bound(scenario, name):
    """float32 is not bit-exact with the pip build, for a stated reason: cmsisdsp's
    setup.py compiles CMSIS-DSP with ``-O3 -ffast-math`` (and LOOPUNROLL), which lets
    the compiler reassociate the five-term sum.  (The same source built with -O2, or
    -O2 -DARM_MATH_LOOPUNROLL, without -ffast-math, gives the model's words exactly:
    checked by hand with gcc 12; firmware is not normally built with -ffast-math.)
    Any order of a float32 sum of five terms t_i is within 4 u sum abs(t_i) of the exact
    sum (u = 2^-24), so the two outputs differ per sample by at most 8 u sum abs(t_i),
    and through the recursion by ||g||_1 times that, g the impulse response of 1/A(z)
    (10 % added for the second-order terms of the differing feedback)."""
    sec = quantised(name, "float32")
    b0, b1, b2, a1, a2 = np.float64(sec.coeffs)
    g = signal.lfilter([1.0], [1.0, -a1, -a2], np.r_[1.0, np.zeros(4999)])
    u = 2.0 ** -24
    for sig, values in scenario.items():
        x = np.float32(values if sig.startswith("pes") else 0.9 * values)
        y = fx.biquad(x, sec)
        e = np.float64(cmsis(sec, x)) - y
        xs = np.float64(np.r_[0.0, 0.0, x])
        ys = np.float64(np.r_[0.0, 0.0, y])
        terms = (abs(b0) * np.abs(xs[2:]) + abs(b1) * np.abs(xs[1:-1])
                 + abs(b2) * np.abs(xs[:-2]) + abs(a1) * np.abs(ys[1:-1])
                 + abs(a2) * np.abs(ys[:-2]))
        bound = 1.1 * np.abs(g).sum() * 8 * u * terms.max()
        assert np.abs(e).max() <= bound, (sig, np.abs(e).max(), bound)


@pytest.mark.parametrize("name", FILTERS)
def test_rounding_mode_differs_from_cmsis_within_bound(scenario, name):
    """The model's rounding="round" (a DSP MAC's rounding, CMSIS's Helium build) is not
    the C build's truncation.  Without saturation the difference e = y_round - y_trunc
    obeys e = (a1 e1 + a2 e2) + d with d in (-1/2, 3/2) LSB, so abs(e) <= 3/2 ||g||_1
    LSB, g the impulse response of 1/A(z) of the quantised section; its mean is about
    1/2 G(1) LSB (truncation's bias of -1/2 LSB through the recursion)."""
    sec = quantised(name, "q15")
    x = words_of("pes_mode1", scenario["pes_mode1"], "q15")
    e = fx.biquad(x, sec, rounding="round") - cmsis(sec, x)
    _, a = sec.ba
    g = signal.lfilter([1.0], a, np.r_[1.0, np.zeros(4999)])
    bound = 1.5 * np.abs(g).sum()
    assert 0 < np.abs(e).max() <= bound, (np.abs(e).max(), bound)
    assert abs(e.mean() - 0.5 / np.sum(a)) < 0.25 / np.sum(a) + 0.05, e.mean()

"""The C firmware (firmware/adaptive_notch.c) against the fixed-point model, bit for bit.

The firmware is compiled here with the system C compiler (``cc``, as C99 with every
warning an error) into a shared library together with tests/firmware_driver.c, which
runs its one-sample functions over whole records; ctypes calls it.  On the paper's
scenario (the PES of both estimation experiments, noise as in the book) the C chain
band-pass (12) -> (13) -> (31) gives the words of
:func:`adaptive_servo.fixed_point.estimate_lambda` at every sample, for the three
step sizes, lambda in 16, 24 and 32 bits, both roundings, and the PES at one count
per LSB or shifted 8 bits up; the notch (61) redesigned
in integers gives :func:`~adaptive_servo.fixed_point.notch_section`'s words for every
16-bit lambda of 7-10.5 kHz, and filters as :func:`~adaptive_servo.fixed_point.biquad`
does.  A second build with the undefined-behaviour sanitizer runs the same scenario.
Skipped only where no C compiler exists.
"""

import ctypes
import pathlib
import shutil
import subprocess

import numpy as np
import pytest
from scipy import signal

from adaptive_servo import estimator, experiment, fixed_point as fx, paper

ROOT = pathlib.Path(__file__).resolve().parents[1]
SOURCES = [ROOT / "firmware" / "adaptive_notch.c", ROOT / "tests" / "firmware_driver.c"]
CC = shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")
pytestmark = pytest.mark.skipif(CC is None, reason="no C compiler (cc, gcc or clang) "
                                "on PATH: the firmware cannot be compiled here")
FLAGS = ["-std=c99", "-pedantic", "-Wall", "-Wextra", "-Werror", "-shared", "-fPIC"]
XI_Q30 = round(paper.NOTCH_XI * 2**30)
DEPTH = 10.0 ** (paper.NOTCH_DEPTH_DB / 20.0)
XIA_Q30 = round(paper.NOTCH_XI * DEPTH * 2**30)
I16, I32 = ctypes.POINTER(ctypes.c_int16), ctypes.POINTER(ctypes.c_int32)
L, I = ctypes.c_long, ctypes.c_int
SIGNATURES = {
    "drv_biquad": [I16, L, I16, I, I, I16],
    "drv_estimator": [I16, L, I16, I, I, L, ctypes.c_int32, I, I, I, I, I32, I16],
    "drv_notch_coefficients": [I32, L, I, ctypes.c_int32, ctypes.c_int32, I, I16],
    "drv_notch_retuned": [I16, L, ctypes.c_int32, ctypes.c_int32, L, I, ctypes.c_int32,
                          ctypes.c_int32, I, I, I16],
    "drv_frequency": [I32, L, I, ctypes.c_int32, I32],
}


def build(folder, extra):
    out = folder / "libadaptive_notch.so"
    done = subprocess.run([CC, *FLAGS, *extra, "-I", str(ROOT / "firmware"),
                           *map(str, SOURCES), "-o", str(out)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    lib = ctypes.CDLL(str(out))
    for name, args in SIGNATURES.items():
        getattr(lib, name).argtypes = args
    return lib


@pytest.fixture(scope="module")
def lib(tmp_path_factory):
    return build(tmp_path_factory.mktemp("fw_O2"), ["-O2"])


def arr(a, dtype):
    a = np.ascontiguousarray(a, dtype=dtype)
    return a, a.ctypes.data_as(I16 if dtype == np.int16 else I32)


@pytest.fixture(scope="module")
def scenario():
    """The PES of both experiments (20,000 samples, settle 2000), in counts."""
    return {m: experiment.simulate(s, n=20000, seed=i).pes
            for i, (m, s) in enumerate((("mode1", experiment.MODE1),
                                        ("mode2", experiment.MODE2)))}


def c_estimator(lib, words, bpf_sec, rounding_bpf, settle, mu, lam_bits, rounding):
    """lambda's words and y of the C chain after `settle` samples."""
    w, wp = arr(words, np.int16)
    c, cp = arr(bpf_sec.coeffs, np.int16)
    n = w.size - settle
    Lw, Lp = arr(np.zeros(n), np.int32)
    yw, yp = arr(np.zeros(n), np.int16)
    frac = lam_bits - 1
    lib.drv_estimator(wp, w.size, cp, 15 - bpf_sec.post_shift, rounding_bpf == "round",
                      settle, 0, mu.mantissa, mu.shift + 1 - frac, lam_bits,
                      rounding == "round", Lp, yp)
    return Lw.astype(np.int64), yw.astype(np.int64)


MODES = {"mode1": experiment.MODE1, "mode2": experiment.MODE2}


@pytest.mark.parametrize("input_shift", [0, 8])
@pytest.mark.parametrize("lam_bits", [16, 24, 32])
@pytest.mark.parametrize("step", range(3))
@pytest.mark.parametrize("mode", ["mode1", "mode2"])
def test_estimator_chain_bit_exact(lib, scenario, mode, step, lam_bits, input_shift):
    """input_shift 0: one PES count per LSB; 8: the PES shifted 8 bits up, the
    fixed-point chapter's recommendation (the step size rescaled exactly to words)."""
    mu, settle = fx.PAPER_STEPS[step], 2000
    mu_words = fx.StepSize(mu.mantissa, mu.shift + 2 * input_shift)
    for lms_rnd, bpf_rnd in (("round", "truncate"), ("truncate", "round")):
        ar = fx.Arithmetic(lam_bits=lam_bits, lms_rounding=lms_rnd,
                           biquad_rounding=bpf_rnd, input_shift=input_shift)
        run = fx.estimate_lambda(scenario[mode], MODES[mode].bpf, mu, arithmetic=ar,
                                 settle=settle)
        _, ys = fx.lms(run.x, mu_words, lam_bits=lam_bits, rounding=lms_rnd,
                       outputs=True)
        sec = fx.section(*MODES[mode].bpf)
        Lc, yc = c_estimator(lib, run.words, sec, bpf_rnd, settle, mu_words, lam_bits,
                             lms_rnd)
        L_model = run.lam * 2.0 ** (lam_bits - 1)
        assert np.array_equal(L_model, np.round(L_model))      # exact words
        np.testing.assert_array_equal(Lc, L_model.astype(np.int64), err_msg=lms_rnd)
        np.testing.assert_array_equal(yc, ys, err_msg=lms_rnd)
        # lambda moved away from 0 towards the mode: the recursion was exercised
        assert run.final < -0.3, run.final


def notch_words(lib, L, frac, post_shift=-1):
    Lw, Lp = arr(L, np.int32)
    out, op = arr(np.zeros(6 * Lw.size), np.int16)
    lib.drv_notch_coefficients(Lp, Lw.size, frac, XI_Q30, XIA_Q30, post_shift, op)
    return out.reshape(-1, 6).astype(np.int64)


def test_notch_redesign_bit_exact_for_every_16_bit_lambda(lib):
    """Every lambda word of a 16-bit estimator between 7 and 10.5 kHz (20,076 words)."""
    lo, hi = (int(np.ceil(estimator.lambda_of(f, paper.TS) * 2**15)) for f in (10500, 7000))
    L = np.arange(lo, hi + 1)
    assert L.size > 15000
    c = notch_words(lib, L, 15)
    model = np.array([(*s.coeffs, s.post_shift) for s in (
        fx.notch_section(l / 2**15, depth_db=paper.NOTCH_DEPTH_DB, xi=paper.NOTCH_XI)
        for l in L)])
    np.testing.assert_array_equal(c, model)
    assert set(model[:, 5]) == {0, 1}           # both coefficient formats occur


@pytest.mark.parametrize("lam_bits", [24, 32])
def test_notch_redesign_bit_exact_wide_lambda(lib, lam_bits):
    """lambda in 24 and 32 bits: 4000 words spread over 7-10.5 kHz, q15 coefficients
    in each post_shift the model would pick and in a forced Q13 (post_shift 2)."""
    f = np.linspace(7000.0, 10500.0, 4000)
    frac = lam_bits - 1
    L = fx.quantize(estimator.lambda_of(f, paper.TS), fx.QFormat(lam_bits, frac))
    for post_shift in (None, 2):
        c = notch_words(lib, L, frac, -1 if post_shift is None else post_shift)
        model = np.array([(*s.coeffs, s.post_shift) for s in (
            fx.notch_section(l * 2.0**-frac, depth_db=paper.NOTCH_DEPTH_DB,
                             xi=paper.NOTCH_XI, lam_bits=lam_bits, post_shift=post_shift)
            for l in L)])
        np.testing.assert_array_equal(c, model, err_msg=str(post_shift))


@pytest.mark.parametrize("rounding", ["truncate", "round"])
def test_adaptive_notch_filters_bit_exact(lib, scenario, rounding):
    """The notch designed at the mode-1 estimate of the paper, retuned mid-record to
    the mode-2 one without clearing its history, on the PES of both experiments, the
    tones (63) at 0.9 of full scale and a full-scale input of the signs of the notch's
    reversed impulse response (its output exceeds full scale: saturation)."""
    La, Lb = (int(fx.quantize(lam, fx.Q15)) for lam in
              (paper.LAMBDA_STAR_MODE1, paper.LAMBDA_STAR_MODE2))
    tones = estimator.excitation(paper.TONES_MODE1_HZ, paper.TS, 20000)
    records = [fx.quantize(scenario["mode1"], fx.QFormat(16, 0)),
               fx.quantize(scenario["mode2"], fx.QFormat(16, 0)),
               fx.quantize(0.9 * tones / np.abs(tones).max(), fx.Q15)]
    retune = 9000
    sa, sb = (fx.notch_section(l / 2**15, depth_db=paper.NOTCH_DEPTH_DB,
                               xi=paper.NOTCH_XI, post_shift=1) for l in (La, Lb))
    h = signal.lfilter(*sa.ba, np.r_[1.0, np.zeros(99)])
    records.append(np.resize(np.where(h[::-1] >= 0, 32767, -32768), 20000))
    saturated = 0
    for x in records:
        xw, xp = arr(x, np.int16)
        y, yp = arr(np.zeros(x.size), np.int16)
        lib.drv_notch_retuned(xp, x.size, La, Lb, retune, 15, XI_Q30, XIA_Q30, 1,
                              rounding == "round", yp)
        model = model_retuned(x, sa, sb, retune, rounding)
        np.testing.assert_array_equal(y.astype(np.int64), model)
        saturated += np.sum(np.abs(model) >= 32767)
    assert saturated > 0


def model_retuned(x, sa, sb, retune, rounding):
    """The model's notch with its coefficients swapped at sample `retune`, history
    kept.  fixed_point.biquad always starts from a zero state, so the second part runs
    the model's DF1 recursion written out (df1_from_state) from the history the first
    part left (a DF1 section's state is its last two inputs and outputs); that
    transcription is held to fixed_point.biquad from a zero state first."""
    ya = fx.biquad(x[:retune], sa, rounding=rounding)
    zero = np.zeros(2, dtype=np.int64)
    np.testing.assert_array_equal(df1_from_state(x[:retune], sa, zero, zero, rounding), ya)
    return np.r_[ya, df1_from_state(x[retune:], sb, x[retune - 2:retune],
                                    ya[-2:], rounding)]


def df1_from_state(x, sec, x_hist, y_hist, rounding):
    """Plain-integer DF1 of the model's spec (fixed_point docstring) from a given
    history, q15 saturating."""
    b0, b1, b2, a1, a2 = sec.coeffs
    shift = 15 - sec.post_shift
    x2, x1 = (int(v) for v in x_hist)
    y2, y1 = (int(v) for v in y_hist)
    out = []
    for x0 in (int(v) for v in x):
        acc = b0 * x0 + b1 * x1 + b2 * x2 + a1 * y1 + a2 * y2
        if rounding == "round":
            acc += 1 << (shift - 1)
        y0 = min(max(acc >> shift, -32768), 32767)
        out.append(y0)
        x2, x1, y2, y1 = x1, x0, y1, y0
    return np.array(out, dtype=np.int64)


def test_frequency_without_libm(lib):
    """lambda -> Hz (22) by the integer acos: within 1e-4 Hz of float64 arccos over
    every 16-bit lambda word of 7-10.5 kHz and 4000 32-bit ones over [-1, 1]."""
    fs_q16 = round(2**16 / paper.TS)
    for L, frac in ((np.arange(-32000, -15000), 15),
                    (np.linspace(-2**31, 2**31 - 1, 4000).astype(np.int64), 31)):
        Lw, Lp = arr(L, np.int32)
        f, fp = arr(np.zeros(L.size), np.int32)
        lib.drv_frequency(Lp, L.size, frac, fs_q16, fp)
        ref = estimator.frequency_hz(np.clip(L * 2.0**-frac, -1, 1), paper.TS)
        err = np.abs(f / 2**16 - ref * (fs_q16 / 2**16) * paper.TS)
        assert err.max() < 1e-4, err.max()


def test_undefined_behaviour_sanitizer(tmp_path, scenario):
    """The chain and the notch built with -fsanitize=undefined (signed overflow, shifts
    out of range, misaligned access abort the process) on the scenario at the
    extremes: 32-bit lambda (left-shifted update) and the largest step size."""
    probe = subprocess.run([CC, "-fsanitize=undefined", "-x", "c", "-", "-o",
                            str(tmp_path / "probe")], input="int main(void){return 0;}",
                           capture_output=True, text=True)
    if probe.returncode != 0:
        pytest.skip(f"{CC} has no -fsanitize=undefined here: {probe.stderr[:200]}")
    ub = build(tmp_path, ["-O1", "-fsanitize=undefined", "-fno-sanitize-recover=all"])
    for lam_bits, step in ((32, 2), (16, 0)):
        mu = fx.PAPER_STEPS[step]
        run = fx.estimate_lambda(scenario["mode2"], experiment.MODE2.bpf, mu,
                                 arithmetic=fx.Arithmetic(lam_bits=lam_bits), settle=2000)
        Lc, _ = c_estimator(ub, run.words, fx.section(*experiment.MODE2.bpf), "truncate",
                            2000, mu, lam_bits, "round")
        np.testing.assert_array_equal(Lc, (run.lam * 2.0 ** (lam_bits - 1)).astype(np.int64))
    c = notch_words(ub, np.arange(-2**15 + 1, 2**15, 7), 15)
    assert c.shape[1] == 6

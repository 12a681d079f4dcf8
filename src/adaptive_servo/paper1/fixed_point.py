"""Paper 1's estimator chain and notch in a DSP's arithmetic: Q15, Q31 and float32.

The float64 algorithms (:mod:`~adaptive_servo.paper1.estimator`,
:mod:`~adaptive_servo.paper1.notch`) stay the reference; this module is their
fixed-point form, bit-exact, and this docstring is the specification of its arithmetic
(the C firmware and the CMSIS-DSP comparison are held to it).

Words and formats
    A :class:`QFormat` ``(word, frac)`` is a signed two's-complement integer of ``word``
    bits (2..32) read as ``q * 2**-frac``.  ``Q15 = QFormat(16, 15)``,
    ``Q31 = QFormat(32, 31)``.  The data formats are ``"q15"`` (16-bit words, as on a
    16-bit DSP, with 32/64-bit accumulators), ``"q31"`` (32-bit words, 64-bit
    accumulators) and ``"float32"`` (IEEE single, every operation rounded to float32,
    no fused multiply-add).

Quantisation (:func:`quantize`)
    ``q = sat(round_half_away(value * 2**frac))``: round to nearest, ties away from zero
    (CMSIS-DSP's ``arm_float_to_q15`` with ``ARM_MATH_ROUNDING``), then saturate to
    ``[-2**(word-1), 2**(word-1) - 1]``.  The product ``value * 2**frac`` is exact in
    float64.  Coefficients, lambda's start value and the PES words are quantised so.

Shifts (rounding modes, ``"truncate"`` and ``"round"``)
    ``R(v, s)`` for an integer v and s > 0: ``"truncate"`` is ``v >> s`` (arithmetic
    shift, floor: what CMSIS-DSP's C code does, a bias of -1/2 LSB on average);
    ``"round"`` is ``(v + 2**(s-1)) >> s`` (nearest, ties to +inf, as a rounding MAC;
    CMSIS-DSP's Q15 biquads truncate on every build).  s <= 0 is ``v << -s``.

Biquad, Direct Form I (:func:`section`, :func:`biquad`), as ``arm_biquad_cascade_df1``
    From scipy's ``(b, a)`` (a[0] = 1) the section keeps b0, b1, b2 and the feedback
    coefficients **a1 = -a[1], a2 = -a[2]** (CMSIS's sign), each quantised in
    ``Q(word-1-post_shift)``; ``post_shift`` (default: the smallest that holds every
    coefficient, 0..3) scales them into the word.  Per sample, with state
    (x1, x2, y1, y2) starting at 0::

        acc = b0*x0 + b1*x1 + b2*x2 + a1*y1 + a2*y2          (exact products)
        y0  = out(R(acc, word - 1 - post_shift))

    q15: products 2.30, summed exactly in 64 bits (abs(acc) < 5*2**30, no overflow);
    ``out`` saturates to 16 bits (``__SSAT(.., 16)``).  (A 16-bit DSP's 32-bit Q31
    accumulator wraps in between but gives the same word whenever the output does not
    saturate; a 40-bit one is identical.)  q31: products 2.62 summed in a
    64-bit accumulator that **wraps** modulo 2**64 (CMSIS: "if the accumulator result
    overflows it wraps around rather than clip"), shifted by 31 - post_shift, and
    ``out`` keeps the low 32 bits (the ``(q31_t)`` cast: wrap), unless
    ``overflow="saturate"``.  float32: ``acc = (((b0 x0 + b1 x1) + b2 x2) + a1 y1) +
    a2 y2`` in float32, as ``arm_biquad_cascade_df1_f32``.  :attr:`Section.cmsis` is
    the ``pCoeffs`` array: q15 ``{b0, 0, b1, b2, a1, a2}`` (int16), q31
    ``{b0, b1, b2, a1, a2}`` (int32), float32 ``{b0, b1, b2, a1, a2}``.
    ``rounding="truncate"`` with the default overflow is bit-exact with
    ``arm_biquad_cascade_df1_q15`` / ``_q31`` (C and DSP-extension builds).

Estimation filter (13) and LMS update (31) (:func:`lms`)
    lambda is the integer L of a ``lam_bits``-bit word (8..32), ``lambda = L *
    2**-F`` with F = lam_bits - 1 (range [-1, 1)); the step size is :class:`StepSize`
    ``(mantissa, shift)``, mu = mantissa * 2**-shift **exactly** (the paper's
    100*2^-23 is ``StepSize(100, 23)``; 0 < mantissa < 2**15), for the data words
    the LMS sees.  Per sample k >= 2, with x0, x1, x2 = x_k, x_{k-1}, x_{k-2}::

        y  = sat_data(x0 + x2 + R_y(-L*x1, F - 1))   # x0 - 2 lambda x1 + x2
        dL = R_u(mantissa * y * x1, shift + 1 - F)   # (mu/2) y x1, lambda LSBs
        L  = sat_lam(L + dL)

    The first line is one MAC into a wide accumulator ((x0 + x2) 2^(F-1) - L x1, then
    one shift); the second is exact (the product m*y*x1 may exceed 64 bits for q31 data
    and is formed exactly, dL clipped to +-2**lam_bits first, which does not change
    the saturated L).  ``R_y``/``R_u`` use ``rounding`` (default ``"round"``).  The
    update stalls when abs(mu/2 * y * x1) < 1/2 LSB of lambda (rounding) -- the
    question of the fixed-point chapter.  Bounds: abs(L*x1) <= 2**62, abs(y*x1) <=
    2**62, all sums below 2**63.  float32: ``y = (x0 - (2 lam) x1) + x2``,
    ``lam = lam + ((mu/2) y) x1``, float32 throughout, mu/2 exact in float32.

The chain (:func:`estimate_lambda`)
    PES [counts, :data:`~adaptive_servo.paper1.experiment.PES_COUNTS_PER_UNIT` per
    unit] -> data words ``quantize(pes * 2**input_shift)`` (``input_shift`` our
    choice: default 0 for q15, one count per LSB; 16 for q31; 0 for float32) ->
    band-pass (12) as a :func:`section` -> LMS on the words after ``settle``, with the
    paper's mu (for counts) rescaled exactly to words: shift + 2*input_shift.

Notch (61) (:func:`notch_section`)
    From the quantised lambda, (61) in IEEE float64, in this order of operations
    (:func:`notch.coefficients_61 <adaptive_servo.paper1.notch.coefficients_61>`):
    s = sqrt(1 - lam*lam), den = 1 + xi*s, alpha0 = (1 + (xi*depth)*s)/den,
    alpha1 = beta1 = (-2*lam)/den, alpha2 = (1 - (xi*depth)*s)/den, beta2 =
    (1 - xi*s)/den, with depth = 10**(depth_db/20) (0.1 for -20 dB); then
    :func:`section` of b = (alpha0, alpha1, alpha2), a = (1, beta1, beta2), so the
    section holds a1 = -beta1, a2 = -beta2: each coefficient is quantised once.
    (float32: lambda is rounded to float32, (61) still in float64, the section float32.)
    Nothing keeps state between calls; every recursion starts from a zero state.
"""

from dataclasses import dataclass

import numpy as np
from scipy import optimize, signal

from ..base.checks import (MAX_SIZE, as_array, below_nyquist, count, filter_pair, finite_array,
                           flag, in_range, instance, positive)
from ..core.lti import filter_response
from ..kernels import fixed_point as _k
from . import notch

__all__ = [
    "QFormat", "Q15", "Q31", "DATA_FORMATS", "ROUNDINGS", "StepSize", "PAPER_STEPS",
    "quantize", "dequantize", "Section", "section", "biquad", "lms", "Arithmetic",
    "FixedRun", "estimate_lambda", "notch_section", "quantized_notch", "centre_hz",
    "zero_input_tail", "peak_gain"]

DATA_FORMATS = ("q15", "q31", "float32")
"""The data formats: 16-bit and 32-bit fixed-point words, IEEE single precision."""
ROUNDINGS = ("truncate", "round")
"""Right shifts: floor (arithmetic shift) or nearest with ties towards +inf."""


@dataclass(frozen=True)
class QFormat:
    """A signed fixed-point word: ``word`` bits (2..32), value = q 2^-frac."""

    word: int
    frac: int

    def __post_init__(self):
        count("word", self.word, 2, high=32)
        count("frac", self.frac, 0, high=62)

    @property
    def lsb(self):
        """The value of one least significant bit, 2^-frac."""
        return 2.0 ** -self.frac

    @property
    def limits(self):
        """(min, max) of the integer word."""
        return -(1 << (self.word - 1)), (1 << (self.word - 1)) - 1


Q15 = QFormat(16, 15)
Q31 = QFormat(32, 31)


@dataclass(frozen=True)
class StepSize:
    """mu = mantissa 2^-shift exactly (0 < mantissa < 2^15, -32 <= shift <= 96)."""

    mantissa: int
    shift: int

    def __post_init__(self):
        count("mantissa", self.mantissa, 1, high=(1 << 15) - 1)
        count("shift", self.shift, -32, high=96)

    @property
    def value(self):
        """mu as a float (exact)."""
        return self.mantissa * 2.0 ** -self.shift


PAPER_STEPS = (StepSize(100, 23), StepSize(100, 22), StepSize(100, 20))
"""The paper's step sizes 100 2^-23, 100 2^-22 (= 200 2^-23), 100 2^-20 (= 800 2^-23)."""


def _choice(name, value, options):
    if value not in options:
        raise ValueError(f"{name} must be one of {options}, got {value!r}")
    return value


def quantize(value, fmt):
    """Round to nearest (ties away from zero) in ``fmt`` and saturate: int64 array."""
    instance("fmt", fmt, QFormat)
    v = finite_array("value", value) * 2.0 ** fmt.frac
    q = np.sign(v) * np.floor(np.abs(v) + 0.5)
    lo, hi = fmt.limits
    return np.clip(q, lo, hi).astype(np.int64)


def dequantize(q, fmt):
    """The value of integer words ``q`` in ``fmt`` (exact in float64)."""
    instance("fmt", fmt, QFormat)
    q = as_array("q", q)
    if q.dtype.kind not in "iu":
        raise ValueError(f"q must hold integer words, got dtype {q.dtype}")
    return q.astype(np.int64) * fmt.lsb


@dataclass(frozen=True)
class Section:
    """A quantised biquad: ``coeffs`` (b0, b1, b2, a1, a2) with CMSIS's signs
    (a1 = -a[1], a2 = -a[2]), integers in Q(word-1-post_shift) or float32 values."""

    data: str
    coeffs: tuple
    post_shift: int

    @property
    def fmt(self):
        """The coefficients' QFormat (None for float32)."""
        word = {"q15": 16, "q31": 32}.get(self.data)
        return None if word is None else QFormat(word, word - 1 - self.post_shift)

    @property
    def cmsis(self):
        """The ``pCoeffs`` array CMSIS-DSP's ``arm_biquad_cascade_df1_*`` takes."""
        b0, b1, b2, a1, a2 = self.coeffs
        if self.data == "q15":
            return np.array([b0, 0, b1, b2, a1, a2], dtype=np.int16)
        dtype = np.int32 if self.data == "q31" else np.float32
        return np.array(self.coeffs, dtype=dtype)

    @property
    def ba(self):
        """The quantised filter as scipy's float64 ``(b, a)`` (a[0] = 1)."""
        c = np.array(self.coeffs, dtype=float)
        if self.fmt is not None:
            c = c * self.fmt.lsb
        return c[:3].copy(), np.array([1.0, -c[3], -c[4]])


def _fits(values, fmt):
    """Whether every value rounds into ``fmt`` without saturating."""
    v = np.abs(values) * 2.0 ** fmt.frac
    return bool(np.all(np.floor(v + 0.5) <= fmt.limits[1]))


def _coefficient_format(c, word, post_shift=None):
    """Q(word-1-post_shift) for coefficients c; post_shift None: the smallest that fits."""
    if post_shift is None:
        post_shift = next((p for p in range(4) if _fits(c, QFormat(word, word - 1 - p))), 3)
    return QFormat(word, word - 1 - count("post_shift", post_shift, 0, high=3))


def _rounded_lam(lam, lam_bits):
    """lambda rounded to a lam_bits-bit word (8..32), as a float."""
    fmt = QFormat(count("lam_bits", lam_bits, 8, high=32), lam_bits - 1)
    return float(dequantize(quantize(lam, fmt), fmt))


def section(b, a, *, data="q15", post_shift=None):
    """Quantise scipy's ``(b, a)`` of one second-order section (a[0] = 1) for ``data``.

    ``post_shift`` (0..3, fixed point only; None: the smallest whose format holds
    every coefficient without saturating).
    """
    _choice("data", data, DATA_FORMATS)
    b = finite_array("b", b, ndim=1)
    a = finite_array("a", a, ndim=1)
    if b.size != 3 or a.size != 3 or a[0] != 1:
        raise ValueError(f"(b, a) must be 3 coefficients each with a[0] = 1, got {b!r}, {a!r}")
    c = np.array([b[0], b[1], b[2], -a[1], -a[2]])
    if data == "float32":
        return Section(data, tuple(np.float32(c).tolist()), 0)
    word = 16 if data == "q15" else 32
    fmt = _coefficient_format(c, word, post_shift)
    return Section(data, tuple(int(v) for v in quantize(c, fmt)), word - 1 - fmt.frac)


def _words(name, x, data):
    """Integer words (int64, inside the data word) or float32 samples."""
    if data == "float32":
        return np.ascontiguousarray(finite_array(name, x, ndim=1), dtype=np.float32)
    arr = as_array(name, x)
    if arr.ndim != 1 or arr.dtype.kind not in "iu":
        raise ValueError(f"{name} must be a 1-D integer array, got {arr.dtype} {arr.shape}")
    lo, hi = (Q15 if data == "q15" else Q31).limits
    if arr.size and (arr.min() < lo or arr.max() > hi):
        raise ValueError(f"{name} must hold {data} words in [{lo}, {hi}], got values "
                         f"from {arr.min()} to {arr.max()}")
    return np.ascontiguousarray(arr, dtype=np.int64)


def biquad(x, sec, *, rounding="truncate", overflow=None):
    """Run the DF1 section ``sec`` over words ``x`` from a zero state (module docstring).

    ``x``: int words of the section's format (or float samples for float32);
    ``overflow``: "saturate" or "wrap" (None: CMSIS's, saturate for q15, wrap for q31).
    Returns int64 words, or float32 samples.
    """
    instance("sec", sec, Section)
    _choice("rounding", rounding, ROUNDINGS)
    x = _words("x", x, sec.data)
    if sec.data == "float32":
        out = np.empty(x.size, dtype=np.float32)
        _k.biquad_f32(x, np.array(sec.coeffs, dtype=np.float32),
                      np.zeros(4, dtype=np.float32), out)
        return out
    if overflow is None:
        overflow = "saturate" if sec.data == "q15" else "wrap"
    _choice("overflow", overflow, ("saturate", "wrap"))
    fmt = sec.fmt
    out = np.empty(x.size, dtype=np.int64)
    _k.biquad_int(x, np.array(sec.coeffs, dtype=np.int64), fmt.frac, sec.data == "q31",
                  rounding == "round", overflow == "saturate", fmt.word,
                  np.zeros(4, dtype=np.int64), out)
    return out


def lms(x, mu, *, data="q15", lam_bits=16, lam0=0.0, rounding="round", outputs=False):
    """The estimation filter (13) tuned by the LMS (31) in the module's arithmetic.

    ``x``: data words (int, or float for float32); ``mu``: a :class:`StepSize` for
    those words; ``lam_bits``: lambda's word (8..32, fixed point only); ``lam0`` is
    quantised to it.  Returns lambda after each sample as float64 (exact: L 2^-F or
    the float32 value); with ``outputs`` also y_k (int64 or float32).
    """
    _choice("data", data, DATA_FORMATS)
    instance("mu", mu, StepSize)
    _choice("rounding", rounding, ROUNDINGS)
    outputs, x = flag("outputs", outputs), _words("x", x, data)
    lam0 = in_range("lam0", lam0, -1.0, high=1.0)
    out = np.empty(x.size, np.float32 if data == "float32" else np.int64)
    ys = np.empty_like(out)
    if data == "float32":
        _k.lms_f32(x, np.float32(mu.value / 2), np.float32(lam0), out, ys)
    else:
        lam_bits = count("lam_bits", lam_bits, 8, high=32)
        frac = lam_bits - 1
        shift = mu.shift + 1 - frac
        if not -62 <= shift <= 62:
            raise ValueError(f"mu.shift + 2 - lam_bits must lie in [-62, 62], got {shift}")
        L0, rnd = int(quantize(lam0, QFormat(lam_bits, frac))), rounding == "round"
        _k.lms_int(x, mu.mantissa, shift, frac, lam_bits, 16 if data == "q15" else 32,
                   L0, rnd, rnd, out, ys)
        out = out * 2.0 ** -frac
    out = out.astype(float)
    return (out, ys) if outputs else out


@dataclass(frozen=True)
class Arithmetic:
    """One DSP arithmetic for the chain: data format, lambda's word, roundings of the
    biquads and of the LMS, and the PES scaling (``input_shift``: words = counts
    2^input_shift; None: 0 for q15 and float32, 16 for q31)."""

    data: str = "q15"
    lam_bits: int = 16
    lms_rounding: str = "round"
    biquad_rounding: str = "truncate"
    input_shift: int = None

    def __post_init__(self):
        _choice("data", self.data, DATA_FORMATS)
        count("lam_bits", self.lam_bits, 8, high=32)
        _choice("lms_rounding", self.lms_rounding, ROUNDINGS)
        _choice("biquad_rounding", self.biquad_rounding, ROUNDINGS)
        if self.input_shift is not None:
            count("input_shift", self.input_shift, -15, high=30)

    @property
    def shift(self):
        """The PES scaling actually used (input_shift, or its default)."""
        default = 16 if self.data == "q31" else 0
        return default if self.input_shift is None else self.input_shift


@dataclass(frozen=True)
class FixedRun:
    """One run of the chain: ``words`` (PES as data words), ``x`` (band-passed, after
    ``settle``), ``lam`` (lambda after each sample of x, float64, exact)."""

    words: np.ndarray
    x: np.ndarray
    lam: np.ndarray

    @property
    def final(self):
        """The last lambda."""
        return float(self.lam[-1])


def estimate_lambda(pes, bpf, mu, *, arithmetic=Arithmetic(), settle=0, lam0=0.0):
    """Band-pass (12) and LMS (31) in ``arithmetic`` on a PES record in counts.

    ``bpf``: scipy ``(b, a)``; ``mu``: a :class:`StepSize` for counts (the paper's,
    e.g. ``PAPER_STEPS[0]``), rescaled exactly to the words.
    """
    instance("arithmetic", arithmetic, Arithmetic)
    instance("mu", mu, StepSize)
    pes = finite_array("pes", pes, ndim=1)
    settle = count("settle", settle, 0, high=max(pes.size - 3, 0))
    ar, s = arithmetic, arithmetic.shift
    if ar.data == "float32":
        words = (pes * 2.0 ** s).astype(np.float32)
    else:
        fmt = Q15 if ar.data == "q15" else Q31
        words = quantize(pes * 2.0 ** (s - fmt.frac), fmt)    # one count = 2^s LSBs
    x = biquad(words, section(*filter_pair("bpf", bpf), data=ar.data),
               rounding=ar.biquad_rounding)[settle:]
    mu_words = StepSize(mu.mantissa, mu.shift + 2 * s)
    lam = lms(x, mu_words, data=ar.data, lam_bits=ar.lam_bits, lam0=lam0,
              rounding=ar.lms_rounding)
    return FixedRun(words, x, lam)


def notch_section(lam, *, depth_db, xi, data="q15", lam_bits=16, post_shift=None):
    """The notch (61) at lambda quantised to ``lam_bits`` (fixed point), as a Section.

    (61) is evaluated in float64 from the quantised lambda, then each coefficient is
    quantised once (:func:`section`).
    """
    _choice("data", data, DATA_FORMATS)
    lam = in_range("lam", lam, -1.0, high=1.0, low_open=True, high_open=True)
    lam = float(np.float32(lam)) if data == "float32" else _rounded_lam(lam, lam_bits)
    (b0, b1, b2), (a1, a2) = notch.coefficients_61(lam, notch.depth_factor(depth_db), xi)
    return section([b0, b1, b2], [1.0, a1, a2], data=data, post_shift=post_shift)


def quantized_notch(lam, Ts, *, depth_db, xi, lam_bits=None, coeff_bits=None):
    """(b, a) of the notch (61) for the loop, float64, with lambda rounded to a
    ``lam_bits`` word and each coefficient to a ``coeff_bits`` word (8..32, post_shift
    the smallest that holds them, as :func:`section`); None leaves either exact."""
    lam = in_range("lam", lam, -1.0, high=1.0, low_open=True, high_open=True)
    positive("Ts", Ts)
    if lam_bits is not None:
        lam = _rounded_lam(lam, lam_bits)
    b, a = notch.from_lambda(lam, Ts, depth_db, xi)
    if coeff_bits is None:
        return b, a
    c = np.concatenate([b, -a[1:]])
    fmt = _coefficient_format(c, count("coeff_bits", coeff_bits, 8, high=32))
    q = dequantize(quantize(c, fmt), fmt)
    return q[:3], np.array([1.0, -q[3], -q[4]])


def centre_hz(b, a, Ts, *, near_hz, span_hz=1000.0):
    """Frequency of the smallest gain of the filter (b, a) within near_hz +- span_hz
    (bounded scalar minimisation, to 1e-6 Hz): where a quantised notch sits."""
    near_hz = below_nyquist("near_hz", near_hz, positive("Ts", Ts))
    lo = max(near_hz - positive("span_hz", span_hz), 1e-3)
    hi = min(near_hz + span_hz, 0.5 / Ts - 1e-3)
    res = optimize.minimize_scalar(lambda f: abs(filter_response(b, a, f, Ts=Ts)),
                                   bounds=(lo, hi), method="bounded",
                                   options={"xatol": 1e-6})
    return float(res.x)


def zero_input_tail(x, sec, *, rounding="truncate", tail=2000):
    """Peak abs(output) [LSB] over the second half of ``tail`` zero input samples after
    ``x``: a zero-input limit cycle's amplitude (0 when the section's output dies out)."""
    tail = count("tail", tail, 2, high=MAX_SIZE)
    x = _words("x", x, instance("sec", sec, Section).data)
    y = biquad(np.concatenate([x, np.zeros(tail, dtype=x.dtype)]), sec, rounding=rounding)
    return float(np.max(np.abs(y[-(tail // 2):])))


def peak_gain(b, a, *, n=4096):
    """sum abs(h_k) over the first ``n`` samples of the impulse response of (b, a): the
    largest output peak per unit input peak, so an input below full scale / peak_gain
    cannot overflow the output."""
    imp = np.eye(1, count("n", n, 1, high=MAX_SIZE))[0]
    return float(np.sum(np.abs(signal.lfilter(finite_array("b", b, ndim=1),
                                              finite_array("a", a, ndim=1), imp))))

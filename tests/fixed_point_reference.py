"""A plain-Python reference of the arithmetic that adaptive_servo.paper1.fixed_point
specifies in its docstring, written from that text alone: Python ints (no overflow,
no numpy in the integer paths), exact fractions for quantisation, numpy float32
scalars for the float32 paths.  tests/test_fixed_point.py holds the compiled model to
it sample by sample."""

import math
from fractions import Fraction

import numpy as np


def rshift(v, s, mode):
    """v 2^-s: floor ("truncate") or floor(v 2^-s + 1/2) ("round"); s <= 0 exact."""
    if s <= 0:
        return v * 2 ** (-s)
    q = Fraction(v, 2 ** s)
    if mode == "round":
        q += Fraction(1, 2)
    return math.floor(q)


def saturate(v, bits):
    hi = 2 ** (bits - 1) - 1
    return max(-hi - 1, min(hi, v))


def wrap(v, bits):
    v %= 2 ** bits
    return v - 2 ** bits if v >= 2 ** (bits - 1) else v


def quantize(value, word, frac):
    """Nearest, ties away from zero, saturated."""
    v = Fraction(value) * 2 ** frac
    r = math.floor(abs(v) + Fraction(1, 2))
    return saturate(r if v >= 0 else -r, word)


def section(b, a, word, post_shift):
    """(b0, b1, b2, -a1, -a2) in Q(word - 1 - post_shift)."""
    frac = word - 1 - post_shift
    return [quantize(float(v), word, frac) for v in (b[0], b[1], b[2], -a[1], -a[2])]


def biquad(x, c, word, post_shift, mode, overflow):
    """DF1 over Python ints; q31 sums in a 64-bit register that wraps."""
    x1 = x2 = y1 = y2 = 0
    shift = word - 1 - post_shift
    out = []
    for x0 in (int(v) for v in x):
        acc = c[0] * x0 + c[1] * x1 + c[2] * x2 + c[3] * y1 + c[4] * y2
        if word == 32:
            acc = wrap(acc, 64)
            if mode == "round":
                acc = wrap(acc + 2 ** (shift - 1), 64)
            v = acc >> shift
        else:
            v = rshift(acc, shift, mode)
        y0 = saturate(v, word) if overflow == "saturate" else wrap(v, word)
        out.append(y0)
        x2, x1, y2, y1 = x1, x0, y1, y0
    return out


def biquad_f32(x, c):
    f = np.float32
    b0, b1, b2, a1, a2 = (f(v) for v in c)
    x1 = x2 = y1 = y2 = f(0)
    out = []
    for x0 in (f(v) for v in x):
        y0 = f(f(f(f(f(b0 * x0) + f(b1 * x1)) + f(b2 * x2)) + f(a1 * y1)) + f(a2 * y2))
        out.append(y0)
        x2, x1, y2, y1 = x1, x0, y1, y0
    return out


def lms(x, mantissa, shift, lam_bits, word, L0, mode):
    """(13)/(31): returns the list of L after each sample and the list of y."""
    F = lam_bits - 1
    L, Ls, ys = L0, [L0, L0], [0, 0]
    x = [int(v) for v in x]
    for k in range(2, len(x)):
        y = saturate(x[k] + x[k - 2] + rshift(-L * x[k - 1], F - 1, mode), word)
        L = saturate(L + rshift(mantissa * y * x[k - 1], shift + 1 - F, mode), lam_bits)
        Ls.append(L)
        ys.append(y)
    return Ls[:len(x)], ys[:len(x)]


def lms_f32(x, mu, lam0):
    f = np.float32
    h, lam = f(mu / 2), f(lam0)
    x = [f(v) for v in x]
    lams, ys = [lam, lam], [f(0), f(0)]
    for k in range(2, len(x)):
        y = f(f(x[k] - f(f(f(2) * lam) * x[k - 1])) + x[k - 2])
        lam = f(lam + f(f(h * y) * x[k - 1]))
        lams.append(lam)
        ys.append(y)
    return lams[:len(x)], ys[:len(x)]


def notch_61(lam, depth, xi):
    """(61) with math's float64, from lambda already quantised."""
    s = math.sqrt(1 - lam * lam)
    den = 1 + xi * s
    return ([(1 + xi * depth * s) / den, -2 * lam / den, (1 - xi * depth * s) / den],
            [1.0, -2 * lam / den, (1 - xi * s) / den])

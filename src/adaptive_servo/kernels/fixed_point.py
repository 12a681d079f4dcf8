"""The fixed-point and float32 recursions of :mod:`adaptive_servo.paper1.fixed_point`,
compiled: a Direct Form I biquad and the LMS estimator (13)/(31), sample by sample.

Integers are int64 throughout; every intermediate is bounded below 2^63 in magnitude
for the formats ``paper1.fixed_point`` admits (its docstring holds the bounds), except
the Q31 biquad's 2.62 accumulator, which wraps modulo 2^64 as CMSIS-DSP's does and is
therefore summed in uint64 (well-defined wrap-around).  ``fixed_point`` is the checked
front door; ``tests/fixed_point_reference.py`` (plain Python ints) is their plain form.
"""

import numpy as np
from numba import njit

__all__ = ["shift_round", "saturate", "wrap", "mul_shift", "biquad_int", "biquad_f32",
           "lms_int", "lms_f32"]


@njit(cache=True)
def shift_round(v, s, rnd):
    """v * 2^-s: floor (rnd False, an arithmetic shift right) or nearest with ties up
    (rnd True: add 2^(s-1), then floor); s <= 0 shifts left (exact)."""
    if s <= 0:
        return v << (-s)
    if rnd:
        v = v + (np.int64(1) << (s - 1))
    return v >> s


@njit(cache=True)
def saturate(v, bits):
    """v clipped to the signed range of a ``bits``-bit word."""
    hi = (np.int64(1) << (bits - 1)) - 1
    lo = -hi - 1
    return hi if v > hi else (lo if v < lo else v)


@njit(cache=True)
def wrap(v, bits):
    """v reduced to a signed ``bits``-bit word (two's complement wrap-around)."""
    half = np.int64(1) << (bits - 1)
    return ((v + half) & ((half << 1) - 1)) - half


@njit(cache=True)
def mul_shift(m, p, s, rnd, lim):
    """floor((m p + c) / 2^s) exactly, c = 2^(s-1) if rnd and s > 0 else 0, clipped to
    [-lim, lim]; 0 < m < 2^15, abs(p) <= 2^62, -62 <= s <= 62, lim <= 2^32."""
    big = np.int64(1) << 47
    if s < 16 and (p > big or p < -big):
        # abs(m p 2^-s) >= abs(p) 2^-15 > 2^32 >= lim: the result clips
        return lim if p > 0 else -lim
    if s < 16:
        v = m * p                          # abs < 2^62
        if s <= 0:
            t = lim >> (-s)
            if v > t:
                return lim
            if v < -t:
                return -lim
            return v << (-s)
        r = shift_round(v, s, rnd)
    else:
        # m p + c = hi 2^16 + (t mod 2^16): split p = ph 2^16 + pl, 0 <= pl < 2^16
        ph = p >> 16
        pl = p & 0xFFFF
        c = (np.int64(1) << (s - 1)) if rnd else np.int64(0)
        t = m * pl + (c & 0xFFFF)
        hi = m * ph + (c >> 16) + (t >> 16)
        r = hi >> (s - 16)
    return lim if r > lim else (-lim if r < -lim else r)


@njit(cache=True)
def biquad_int(x, c, shift, wide, rnd, sat, bits, state, out):
    """DF1 biquad on integer words: acc = b0 x0 + b1 x1 + b2 x2 + a1 y1 + a2 y2
    (c = (b0, b1, b2, a1, a2), CMSIS signs), y0 = sat or wrap of shift_round(acc, shift)
    to ``bits`` bits.  ``wide``: sum in uint64 (the Q31 2.62 accumulator wraps modulo
    2^64).  state = (x1, x2, y1, y2) is updated in place."""
    x1, x2, y1, y2 = state[0], state[1], state[2], state[3]
    for k in range(x.shape[0]):
        x0 = x[k]
        if wide:
            u = (np.uint64(c[0] * x0) + np.uint64(c[1] * x1) + np.uint64(c[2] * x2)
                 + np.uint64(c[3] * y1) + np.uint64(c[4] * y2))
            if rnd and shift > 0:
                u = u + np.uint64(np.int64(1) << (shift - 1))
            acc = np.int64(u) >> shift
        else:
            acc = c[0] * x0 + c[1] * x1 + c[2] * x2 + c[3] * y1 + c[4] * y2
            acc = shift_round(acc, shift, rnd)
        y0 = saturate(acc, bits) if sat else wrap(acc, bits)
        out[k] = y0
        x2 = x1
        x1 = x0
        y2 = y1
        y1 = y0
    state[0], state[1], state[2], state[3] = x1, x2, y1, y2


@njit(cache=True)
def biquad_f32(x, c, state, out):
    """DF1 biquad in float32: acc = (((b0 x0 + b1 x1) + b2 x2) + a1 y1) + a2 y2,
    every product and sum rounded to float32 (no fused multiply-add)."""
    x1, x2, y1, y2 = state[0], state[1], state[2], state[3]
    for k in range(x.shape[0]):
        x0 = x[k]
        y0 = c[0] * x0 + c[1] * x1 + c[2] * x2 + c[3] * y1 + c[4] * y2
        out[k] = y0
        x2 = x1
        x1 = x0
        y2 = y1
        y1 = y0
    state[0], state[1], state[2], state[3] = x1, x2, y1, y2


@njit(cache=True)
def lms_int(x, m, s, frac, lam_bits, bits, lam0, rnd_y, rnd_u, out, ys):
    """(13)/(31) on integer words; lambda = L 2^-frac in a lam_bits-bit word.

    y = sat_bits(x0 + x2 + shift_round(-L x1, frac - 1)),
    L <- sat_lam_bits(L + mul_shift(m, y x1, s)).  out[k] = L after sample k (entries
    0, 1 are lam0), ys[k] = y_k (entries 0, 1 are 0)."""
    L = lam0
    lim = np.int64(1) << lam_bits
    n = x.shape[0]
    for k in range(min(2, n)):
        out[k] = L
        ys[k] = 0
    for k in range(2, n):
        x1 = x[k - 1]
        y = saturate(x[k] + x[k - 2] + shift_round(-L * x1, frac - 1, rnd_y), bits)
        L = saturate(L + mul_shift(m, y * x1, s, rnd_u, lim), lam_bits)
        out[k] = L
        ys[k] = y
    return L


@njit(cache=True)
def lms_f32(x, h, lam0, out, ys):
    """(13)/(31) in float32: y = (x0 - (2 lam) x1) + x2, lam <- lam + (h y) x1 with
    h = mu/2, each operation rounded to float32."""
    lam = lam0
    two = np.float32(2.0)
    n = x.shape[0]
    for k in range(min(2, n)):
        out[k] = lam
        ys[k] = np.float32(0.0)
    for k in range(2, n):
        x1 = x[k - 1]
        y = (x[k] - (two * lam) * x1) + x[k - 2]
        lam = lam + (h * y) * x1
        out[k] = lam
        ys[k] = y
    return lam

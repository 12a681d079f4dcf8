"""Input validation shared by every public function.

Each check raises ``ValueError`` whose message names the argument, the value received
and the valid range, so a reader who passes a bad number learns what to change.
"""

import math

import numpy as np


class StepSizeWarning(UserWarning):
    """A step size outside the range where the paper's bound guarantees convergence:
    Theorem 1's (38) for the LMS estimator, (21) with a perfect model for FXLMS."""


def finite(name, value):
    """Return ``value`` as float, or raise if it is not a finite real number."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a real number, got {value!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return x


def positive(name, value):
    """Finite and > 0."""
    x = finite(name, value)
    if x <= 0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return x


def positive_array(name, values):
    """Float array whose every entry is finite and > 0 (a scalar or a batch of step sizes)."""
    arr = np.asarray(values, float)
    if np.any(~np.isfinite(arr)) or np.any(arr <= 0):
        raise ValueError(f"{name} must be > 0, got {values!r}")
    return arr


def in_range(name, value, low, high, *, low_open=False, high_open=False):
    """Finite and inside [low, high] (either end open on request)."""
    x = finite(name, value)
    below = x <= low if low_open else x < low
    above = x >= high if high_open else x > high
    if below or above:
        lb = "(" if low_open else "["
        hb = ")" if high_open else "]"
        raise ValueError(f"{name} must lie in {lb}{low:g}, {high:g}{hb}, got {value!r}")
    return x


def below_nyquist(name, f_hz, Ts):
    """A frequency in Hz strictly between 0 and the Nyquist frequency 1/(2 Ts)."""
    nyquist = 0.5 / Ts
    return in_range(name, f_hz, 0.0, nyquist, low_open=True, high_open=True)


def finite_array(name, values, *, ndim=None, check_finite=True):
    """Float array with no NaN/inf; optionally of a given number of dimensions.

    ``check_finite=False`` leaves the NaN/inf scan to the caller (the compiled kernels
    let a non-finite sample reach their result and the caller checks that).  The
    memory layout of ``values`` is kept.
    """
    arr = np.asarray(values)
    if arr.dtype.kind not in "biuf":
        raise TypeError(f"{name} must be a real numeric array, got dtype {arr.dtype}")
    arr = arr.astype(float, copy=False)
    if ndim is not None and arr.ndim not in np.atleast_1d(ndim):
        raise ValueError(f"{name} must have ndim in {tuple(np.atleast_1d(ndim))}, "
                         f"got shape {arr.shape}")
    if check_finite and not np.isfinite(arr).all():
        raise ValueError(f"{name} must contain only finite values (no NaN or inf)")
    return arr

"""Input validation shared by every public function.

Each check raises ``ValueError`` whose message names the argument, the value received
and the valid range, so a reader who passes a bad number learns what to change.
"""

import math

import control
import numpy as np

__all__ = [
    "StepSizeWarning", "finite", "positive", "positive_array", "in_range",
    "below_nyquist", "finite_array", "count", "finite_complex", "complex_array",
    "system", "filter_pair", "finite_vector", "notch_list", "instance", "check_modes",
    "MAX_SIZE", "flag", "generator", "text", "as_array", "sequence"
]

MAX_SIZE = 10**8
"""The largest count of samples, points or iterations a call takes (10^8 float64 are
800 MB): a larger one is a ValueError, not a MemoryError or an hour of work."""


class StepSizeWarning(UserWarning):
    """A step size outside the range where the paper's bound guarantees convergence:
    Theorem 1's (38) for the LMS estimator, (21) with a perfect model for FXLMS."""


def finite(name, value):
    """Return ``value`` as float, or raise if it is not a finite real number."""
    if isinstance(value, (str, bytes)):
        # float("19008") would succeed: a number typed as text is a mistake upstream
        raise TypeError(f"{name} must be a real number, got the string {value!r}")
    if isinstance(value, (bool, np.bool_)):
        # float(True) is 1.0: a flag passed for a number is a mistake upstream too
        raise TypeError(f"{name} must be a real number, got the bool {value!r}")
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
    arr = finite_array(name, values, check_finite=False)
    if np.any(~np.isfinite(arr)) or np.any(arr <= 0):
        raise ValueError(f"{name} must be > 0, got {values!r}")
    return arr


def in_range(name, value, low, *, high, low_open=False, high_open=False):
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
    nyquist = 0.5 / positive("Ts", Ts)
    return in_range(name, f_hz, 0.0, high=nyquist, low_open=True, high_open=True)


def finite_array(name, values, *, ndim=None, check_finite=True):
    """Float array with no NaN/inf; optionally of a given number of dimensions.

    ``check_finite=False`` leaves the NaN/inf scan to the caller (the compiled kernels
    let a non-finite sample reach their result and the caller checks that).  The
    memory layout of ``values`` is kept.
    """
    return _numeric_array(name, values, float, ndim, check_finite)


def as_array(name, values):
    """``np.asarray(values)``; a ragged list (rows of different lengths) is a ValueError
    naming the argument, not numpy's "inhomogeneous shape"."""
    try:
        return np.asarray(values)
    except ValueError:
        raise ValueError(f"{name} must be a rectangular array (rows of one length), got "
                         f"{values!r:.60}") from None


def _numeric_array(name, values, dtype, ndim, check_finite):
    """The shared body of :func:`finite_array` (float) and :func:`complex_array`."""
    arr = as_array(name, values)
    # no bool: True is a flag, not the number 1 (a mask is no array of numbers either)
    kinds, what = ("iufc", "a numeric") if dtype is complex else ("iuf", "a real numeric")
    if arr.dtype.kind not in kinds:
        raise TypeError(f"{name} must be {what} array, got dtype {arr.dtype}")
    arr = arr.astype(dtype, copy=False)
    if ndim is not None and arr.ndim not in np.atleast_1d(ndim):
        raise ValueError(f"{name} must have ndim in {tuple(np.atleast_1d(ndim))}, "
                         f"got shape {arr.shape}")
    if check_finite and not np.isfinite(arr).all():
        first = int(np.flatnonzero(~np.isfinite(arr))[0])
        where = f" at index {np.unravel_index(first, arr.shape)}" if arr.ndim > 1 else \
            f" at index {first}" if arr.ndim == 1 else ""
        raise ValueError(f"{name} must contain only finite values (no NaN or inf), got "
                         f"{arr.flat[first]}{where}")
    return arr


def count(name, value, low=0, *, high=None):
    """An integer in [low, high] (high None: no upper end); 2.5, inf or "3" are errors,
    not silently truncated."""
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
        value = value.item()               # a 0-d array holds one number: take it
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer, float,
                                                                      np.floating)):
        raise TypeError(f"{name} must be an integer, got {value!r}")
    span = f">= {low}" if high is None else f"in [{low}, {high}]"
    if not (math.isfinite(value) and float(value).is_integer()):
        raise ValueError(f"{name} must be an integer {span}, got {value!r}")
    n = int(value)
    if n < low or (high is not None and n > high):
        raise ValueError(f"{name} must be an integer {span}, got {value!r}")
    return n


def flag(name, value):
    """``value`` as a bool if it is one (``bool`` or ``numpy.bool_``): 0, 1, None or a
    string such as 'no' is a TypeError, never truth-tested."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, got {value!r:.60}")
    return bool(value)


def generator(name, rng):
    """A ``numpy.random.Generator`` (a seed or a legacy RandomState is a TypeError:
    make one with ``numpy.random.default_rng(seed)``)."""
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"{name} must be a numpy.random.Generator (numpy.random."
                        f"default_rng(seed)), got {type(rng).__name__}")
    return rng


def sequence(name, value):
    """``value`` as a tuple: a list, tuple, array or other iterable (a string or a
    scalar is a TypeError)."""
    if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
        raise TypeError(f"{name} must be a sequence, got {value!r:.60}")
    return tuple(value)


def text(name, value):
    """A string (a label, a name, a source)."""
    if not isinstance(value, str):
        raise TypeError(f"{name} must be a string, got {value!r:.60}")
    return value


def finite_complex(name, value, *, nonzero=False):
    """A finite complex number (a real one is accepted); nonzero on request."""
    if isinstance(value, (str, bytes)) or not np.isscalar(value) and np.ndim(value) != 0:
        raise TypeError(f"{name} must be a complex number, got {value!r}")
    try:
        z = complex(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a complex number, got {value!r}") from None
    if not (math.isfinite(z.real) and math.isfinite(z.imag)) or (nonzero and z == 0):
        what = "a finite nonzero" if nonzero else "a finite"
        raise ValueError(f"{name} must be {what} complex number, got {value!r}")
    return z


def complex_array(name, values, *, ndim=None):
    """Complex array with no NaN/inf (real input accepted)."""
    return _numeric_array(name, values, complex, ndim, True)


def system(name, sys, Ts=None, *, siso=True):
    """A discrete control.StateSpace or TransferFunction (SISO unless told), at Ts when
    Ts is given; returns its sampling period."""
    if not isinstance(sys, (control.StateSpace, control.TransferFunction)):
        raise TypeError(f"{name} must be a discrete control.StateSpace or TransferFunction, "
                        f"got {type(sys).__name__}")
    dt = sys.dt
    if not dt or dt is True:
        raise ValueError(f"{name} must be discrete with a numeric dt, got dt={dt!r}")
    if siso and (sys.ninputs != 1 or sys.noutputs != 1):
        raise ValueError(f"{name} must be SISO, got {sys.ninputs} inputs and "
                         f"{sys.noutputs} outputs")
    _finite_system(name, sys)
    if Ts is not None and not np.isclose(float(dt), Ts, rtol=1e-9, atol=0.0):
        raise ValueError(f"{name}.dt must equal Ts = {Ts!r}, got {dt!r}")
    return float(dt)


def _finite_system(name, sys):
    """NaN or inf in a system's matrices (or its coefficients) is refused: every
    response, margin and pole computed from it would be NaN or a LinAlgError."""
    if isinstance(sys, control.StateSpace):
        parts = (("A", sys.A), ("B", sys.B), ("C", sys.C), ("D", sys.D))
    else:
        parts = (("num", np.concatenate([np.ravel(c) for row in sys.num for c in row])),
                 ("den", np.concatenate([np.ravel(c) for row in sys.den for c in row])))
    for label, m in parts:
        m = np.asarray(m)
        if m.dtype.kind not in "biufc" or not np.isfinite(m).all():
            raise ValueError(f"{name} must have finite matrices (no NaN or inf), got "
                             f"non-finite entries in {name}.{label}")


def filter_pair(name, pair):
    """A filter (b, a) in powers of z^-1: two finite 1-D coefficient arrays, a[0] != 0."""
    if isinstance(pair, (str, bytes)) or not hasattr(pair, "__len__"):
        raise TypeError(f"{name} must be a pair (b, a) of coefficient arrays, got {pair!r:.60}")
    try:
        b, a = pair
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair (b, a) of coefficient arrays, "
                         f"got {pair!r:.60}") from None
    b, a = finite_array(f"{name} b", b, ndim=1), finite_array(f"{name} a", a, ndim=1)
    if b.size == 0 or a.size == 0 or a[0] == 0:
        raise ValueError(f"{name} must have nonempty b and a with a[0] != 0, got {pair!r:.60}")
    return b, a


def finite_vector(name, values, size):
    """A finite 1-D array of exactly ``size`` values (gains, a (low, high) range)."""
    v = finite_array(name, values, ndim=1)
    if v.shape != (size,):
        raise ValueError(f"{name} must hold {size} values, got shape {v.shape}")
    return v


def notch_list(name, notches, *, batched=False):
    """A sequence of filters (b, a) in powers of z^-1, as a tuple of (b, a) arrays.

    Each b and a is finite and 1-D, or with ``batched`` also (drives, k), one row per
    drive; a[..., 0] != 0.  Errors name the entry, e.g. ``notches[1] a``."""
    if isinstance(notches, (str, bytes)) or not hasattr(notches, "__iter__"):
        raise TypeError(f"{name} must be a sequence of (b, a) pairs, got {notches!r:.60}")
    pairs = []
    for i, pair in enumerate(notches):
        where = f"{name}[{i}]"
        if isinstance(pair, (str, bytes)) or not hasattr(pair, "__len__") or len(pair) != 2:
            raise ValueError(f"{where} must be a (b, a) pair of coefficient arrays, got "
                             f"{pair!r:.60} (a single notch goes in a list: [(b, a)])")
        b, a = (finite_array(f"{where} {label}", x) for label, x in zip("ba", pair))
        for label, x in (("b", b), ("a", a)):
            if x.ndim not in ((1, 2) if batched else (1,)) or x.shape[-1] == 0:
                raise ValueError(f"{where} {label} must be a nonempty "
                                 f"{'(k,) or (drives, k)' if batched else '1-D'} array, "
                                 f"got shape {x.shape}")
        if np.any(a[..., 0] == 0):
            raise ValueError(f"{where} a[0] must be nonzero (powers of z^-1), got {a!r:.60}")
        pairs.append((b, a))
    return tuple(pairs)


def instance(name, value, cls):
    """``value`` itself if it is a ``cls``; TypeError naming the argument otherwise."""
    if not isinstance(value, cls):
        raise TypeError(f"{name} must be a {cls.__module__.split('.')[-1]}.{cls.__name__}, "
                        f"got {type(value).__name__}")
    return value


def check_modes(modes, Ts=None):
    """Modes as a tuple of (frequency_hz, damping) pairs, each frequency > 0 (below
    Nyquist when ``Ts`` is given) and each damping > 0."""
    try:
        modes = list(modes)
    except TypeError:
        raise ValueError(f"modes must be a sequence of (frequency_hz, damping) pairs, "
                         f"got {modes!r}") from None
    checked = []
    for i, mode in enumerate(modes):
        try:
            f_hz, damping = mode
        except (TypeError, ValueError):
            raise ValueError(f"modes[{i}] must be a (frequency_hz, damping) pair, "
                             f"got {mode!r}") from None
        name = f"modes[{i}] frequency_hz"
        f_hz = positive(name, f_hz) if Ts is None else below_nyquist(name, f_hz, Ts)
        damping = positive(f"modes[{i}] damping", damping)
        checked.append((f_hz, damping))
    return tuple(checked)

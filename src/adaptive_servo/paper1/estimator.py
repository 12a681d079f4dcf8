"""Resonance-frequency estimation of Kang & Kim (2003), eqs. (10)-(31).

The estimator excites the servo loop with a multi-tone signal (10), band-passes the
PES (12), and tunes the zero of the 2-tap FIR filter y_k = x_k - 2 lambda x_{k-1} + x_{k-2}
(13) by LMS (31) until lambda settles at lambda* = R(1)/R(0) (21) ~ cos(w_r Ts) (22).

The LMS recursion runs in compiled kernels (numba): row by row for a single run or a
row-major batch, across the realisations for an interleaved (Fortran-ordered) one; a
batch is axis 0 of the input.
"""

import warnings

import numpy as np

from ..base import cache
from ..kernels.lms import lms_rows
from ..base.checks import (MAX_SIZE, StepSizeWarning, as_array, below_nyquist, count,
                           finite_array, in_range, positive, positive_array)

__all__ = [
    "excitation", "bandpass_gain", "bandpass", "fir_filter", "fir_output",
    "frequency_hz", "lambda_of", "autocorrelation", "cost", "lambda_star",
    "lambda_star_from_tones", "theorem1_step_limit", "lms"
]


def _record(name, x):
    """One finite record of at least 3 samples (the filter (13) needs x_k, x_{k-1}, x_{k-2})."""
    x = finite_array(name, x, ndim=1)
    if x.size < 3:
        raise ValueError(f"{name} must hold at least 3 samples, got {x.size}")
    return x


def _span(values):
    """A short description of an array argument for an error message."""
    return f"{values!r}" if np.ndim(values) == 0 else f"values from {values.min():g} to {values.max():g}"


# --- excitation and filters ---------------------------------------------------------

def excitation(tones_hz, Ts, n, *, amplitude=1.0, phases=None):
    """Multi-tone excitation, eq. (10): sum_i a_i cos(2 pi f_i Ts k + phase_i).

    ``tones_hz`` below Nyquist, ``n >= 1`` samples (an integer), ``phases`` in rad
    (default zero, as in (63)/(66)); ``amplitude`` > 0 is one a for every tone (the
    paper's unit tones) or one a_i per tone (a sum of tones as the band-passed PES
    carries them, (11)); a sign belongs in the phase.  Returns an array of shape (n,).
    """
    Ts = positive("Ts", Ts)
    tones = np.atleast_1d(finite_array("tones_hz", tones_hz, ndim=1))
    for i, f in enumerate(tones):
        below_nyquist(f"tones_hz[{i}]", f, Ts)
    n = count("n", n, 1, high=MAX_SIZE)
    phases = np.zeros_like(tones) if phases is None else finite_array("phases", phases, ndim=1)
    if phases.shape != tones.shape:
        raise ValueError(f"phases must have the shape of tones_hz {tones.shape}, got {phases.shape}")
    amplitude = positive_array("amplitude", amplitude)
    if amplitude.ndim > 1:
        raise ValueError(f"amplitude must be a scalar or 1-D, got shape {amplitude.shape}")
    if amplitude.ndim == 1 and amplitude.shape != tones.shape:
        raise ValueError(f"amplitude must be a scalar or have the shape of tones_hz {tones.shape}, "
                         f"got {amplitude.shape}")
    return _excitation_of(tuple(tones.tolist()), Ts, n, tuple(amplitude.ravel().tolist()),
                          amplitude.ndim, tuple(phases.tolist())).copy()


@cache.read_only(8)
def _excitation_of(tones, Ts, n, amplitude, amplitude_ndim, phases):
    # a chapter excites many loops (seeds, modes, noise levels) with one tone set: the
    # n x tones cosines were a third of a 20,000-sample experiment
    tones, phases = np.array(tones), np.array(phases)
    amplitude = np.array(amplitude).reshape((-1,) * amplitude_ndim)
    k = np.arange(n)
    out = (amplitude * np.cos(2 * np.pi * np.outer(k, tones) * Ts + phases)).sum(axis=1)
    out.flags.writeable = False
    return out


def bandpass_gain(fc_hz, r, Ts):
    """K of eq. (12b): the gain that makes abs(H_BPF) = 1 at w_c.

    K = (1 - r) sqrt(r^2 - 2 r cos(2 w_c) + 1) / sqrt(2 (1 - cos 2 w_c)), w_c = 2 pi fc Ts.
    (The extracted print places the '+1' outside the root; only the form above gives
    unit gain at w_c.)
    """
    Ts = positive("Ts", Ts)
    fc_hz = below_nyquist("fc_hz", fc_hz, Ts)
    r = in_range("r", r, 0.0, high=1.0, low_open=True, high_open=True)
    w = 2 * np.pi * fc_hz * Ts
    return float((1 - r) * np.sqrt(r * r - 2 * r * np.cos(2 * w) + 1)
                 / np.sqrt(2 * (1 - np.cos(2 * w))))


def bandpass(fc_hz, r, Ts):
    """Band-pass filter of eq. (12): K (z^2 - 1)/(z^2 - 2 r cos(w_c) z + r^2), K of (12b).

    Returns ``(b, a)`` in powers of z^-1 with a[0] = 1.
    """
    K = bandpass_gain(fc_hz, r, Ts)
    w = 2 * np.pi * fc_hz * Ts
    if not np.isfinite(K):                 # fc_hz near 0 or Nyquist: (12b) divides by ~0
        raise ValueError(f"fc_hz = {fc_hz!r} is too close to 0 or Nyquist for (12b): its "
                         f"gain K is {K!r}")
    return K * np.array([1.0, 0.0, -1.0]), np.array([1.0, -2 * r * np.cos(w), r * r])


def fir_filter(lam):
    """The estimation filter (13), y = x - 2 lam x1 + x2, as (b, a) in powers of z^-1.

    Its response (14) is ``lti.filter_response(*fir_filter(lam), f_hz, Ts)``, with gain
    2 abs(cos(w Ts) - lam) and a zero at cos(w0 Ts) = lam.
    """
    lam = in_range("lam", lam, -1.0, high=1.0)
    return np.array([1.0, -2.0 * lam, 1.0]), np.array([1.0])


def fir_output(x, lam):
    """y_k = x_k - 2 lam x_{k-1} + x_{k-2}, eq. (13), for k >= 2 (length n - 2).

    ``x`` is one record, shape (n,) with n >= 3; ``lam`` in [-1, 1].
    """
    x = _record("x", x)
    lam = in_range("lam", lam, -1.0, high=1.0)
    return x[..., 2:] - 2 * lam * x[..., 1:-1] + x[..., :-2]


# --- lambda, frequency and the cost --------------------------------------------------

def frequency_hz(lam, Ts):
    """Frequency whose zero the filter (13) places at lambda: arccos(lambda)/(2 pi Ts), (22)."""
    lam_arr = finite_array("lam", lam, check_finite=False)
    if np.any(~np.isfinite(lam_arr)) or np.any(np.abs(lam_arr) > 1):
        raise ValueError(f"lam must lie in [-1, 1], got {lam!r}")
    return np.arccos(lam_arr) / (2 * np.pi * positive("Ts", Ts))


def lambda_of(f_hz, Ts):
    """lambda = cos(2 pi f Ts), eq. (22), the coefficient that nulls f_hz."""
    Ts = positive("Ts", Ts)
    f = finite_array("f_hz", f_hz, ndim=(0, 1))
    if np.any(f < 0) or np.any(f > 0.5 / Ts):       # above Nyquist: an aliased lambda
        raise ValueError(f"f_hz must lie in [0, {0.5 / Ts:g}] Hz (Nyquist), got {f_hz!r:.60}")
    return np.cos(2 * np.pi * f * Ts)


def autocorrelation(x, max_lag=2):
    """Biased sample autocorrelation R(l) = (1/n) sum_k x_k x_{k-l}, l = 0..max_lag (19)."""
    x = finite_array("x", x, ndim=1)
    n = x.size
    if n == 0:
        raise ValueError("x must hold at least one sample, got an empty array")
    max_lag = count("max_lag", max_lag, 0, high=n - 1)
    return np.array([np.dot(x[l:], x[:n - l]) / n for l in range(max_lag + 1)])


def cost(lam, R):
    """J(lambda) = 4 lam^2 R(0) - 8 lam R(1) + 2 R(0) + 2 R(2), eq. (20).

    ``lam`` (a scalar or 1-D grid) must lie in [-1, 1], the range of the filter
    coefficient cos(w Ts) (22) and of every chapter's grid; beyond it J has no meaning
    for the filter and grows as lam^2 up to overflow.
    """
    lam = finite_array("lam", lam, ndim=(0, 1))
    if np.any(np.abs(lam) > 1):
        raise ValueError(f"lam must lie in [-1, 1], got {_span(lam)}")
    R = finite_array("R", R, ndim=1)
    if R.size < 3:
        raise ValueError(f"R must hold R(0), R(1), R(2), got {R.size} values")
    return 4 * lam**2 * R[0] - 8 * lam * R[1] + 2 * R[0] + 2 * R[2]


def lambda_star(x):
    """Optimum lambda* = R(1)/R(0) of a signal, eq. (21)."""
    R = autocorrelation(x, 1)
    if R[0] <= 0:
        raise ValueError("x must not be identically zero")
    return float(R[1] / R[0])


def lambda_star_from_tones(amplitudes, tones_hz, Ts):
    """Optimum lambda* of a sum of tones, eq. (21): sum a_i^2 cos(w_i Ts) / sum a_i^2."""
    a2, Ts = finite_array("amplitudes", amplitudes, ndim=1) ** 2, positive("Ts", Ts)
    tones = finite_array("tones_hz", tones_hz, ndim=1)
    for i, f in enumerate(tones):
        below_nyquist(f"tones_hz[{i}]", f, Ts)
    c = lambda_of(tones, Ts)
    if a2.shape != c.shape:
        raise ValueError(f"amplitudes and tones_hz must have one shape, got {a2.shape} and {c.shape}")
    return float(np.sum(a2 * c) / np.sum(a2))


# --- the LMS recursion (31): compiled in kernels.lms --------------------------------


def theorem1_step_limit(x):
    """1/gamma with gamma = max abs(x_k)^2, eq. (35): Theorem 1 needs 0 < mu < 1/gamma (38).

    ``x`` is one record, shape (n,) with n >= 3 (the recursion's shortest input).
    """
    x = _record("x", x)
    peak = np.max(x * x)
    if peak == 0:
        raise ValueError("x must not be identically zero (gamma = 0)")
    if not np.isfinite(peak):
        raise ValueError(f"x must satisfy max x^2 < {np.finfo(float).max:.3g}, got max "
                         f"abs(x) = {np.max(np.abs(x)):.3g}")
    return 1.0 / peak


def _checked_out(out, want, x):
    """``out`` as the kernel writes it: C-contiguous float64 of shape ``want``, writeable
    and not overlapping the input."""
    if not isinstance(out, np.ndarray):
        raise TypeError(f"out must be a numpy array or None, got {type(out).__name__}")
    if out.shape != want or out.dtype != np.float64 or not out.flags.c_contiguous:
        raise ValueError(f"out must be a C-contiguous float64 array of shape {want}, "
                         f"got {out.dtype} {out.shape}"
                         + ("" if out.flags.c_contiguous else " in the other memory order"))
    if not out.flags.writeable:
        raise ValueError("out must be writeable, got a read-only array")
    if np.may_share_memory(out, x):
        raise ValueError("out must not share memory with x")
    return out


def lms(x, mu, lam0=0.0, *, every=1, final_only=False, out=None):
    """Tune the estimation filter (13) by the LMS update (31).

    lambda_{k+1} = lambda_k + (mu/2) y_k x_{k-1},  y_k = x_k - 2 lambda_k x_{k-1} + x_{k-2}.

    Parameters
    ----------
    x : array, shape (n,) or (batch, n)
        Band-passed PES; a 2-D input holds one realisation per row (any memory
        layout; a Fortran-ordered batch is copied to rows first).
    mu : float > 0
        Step size.  A ``StepSizeWarning`` is issued when mu >= 1/gamma of the signal
        (Theorem 1, eq. (38)).
    lam0 : float in [-1, 1]
        Initial coefficient.
    every : int >= 1
        Keep every ``every``-th value of the trajectory (an integer: 2.5 is an error).
    final_only : bool
        Return only the final lambda (shape () or (batch,)), allocating nothing else.
    out : array, optional
        Preallocated writeable float64 array for the trajectory (shape of the result),
        reused across calls in long studies to avoid allocating it each time;
        C-contiguous, not overlapping x, and None with ``final_only``.

    Returns
    -------
    numpy array
        lambda after each sample k (shape like ``x``; entries k < 2 equal ``lam0``),
        every ``every``-th of them, or only the final value.
    """
    x = finite_array("x", x, ndim=(1, 2), check_finite=False)
    if np.ndim(as_array("mu", mu)) != 0 or np.asarray(mu).dtype.kind not in "biuf":
        # float() would take a 0-d string array or a 1-element list as a step size
        raise TypeError(f"mu must be one real number, got {mu!r:.60}")
    mu = positive("mu", mu)
    lam0 = in_range("lam0", lam0, -1.0, high=1.0)
    every = count("every", every, 1, high=MAX_SIZE)     # every > n: an empty record
    if not isinstance(final_only, (bool, np.bool_)):
        raise TypeError(f"final_only must be True or False, got {final_only!r:.60}")
    if out is not None and final_only:
        raise ValueError("out must be None when final_only is True (nothing is stored in it)")
    if x.shape[-1] < 3:
        raise ValueError(f"x must hold at least 3 samples along its last axis, got {x.shape}")
    x2 = np.ascontiguousarray(np.atleast_2d(x))
    batch, n = x2.shape
    n_out = 0 if final_only else n // every
    if out is None or final_only:
        out = np.empty((batch, n_out))
    else:
        out = _checked_out(out, (batch, n_out) if x.ndim == 2 else (n_out,), x)
        out = out.reshape((batch, n_out))
    final = np.empty(batch)
    gamma = lms_rows(x2, mu, lam0, every, out, final)
    # A NaN or inf anywhere in x reaches lambda (every sample enters (31) and
    # non-finite values never become finite again), so the kernels need no check of
    # their own; a non-finite final lambda is either that or overflow of a divergent run.
    if not np.all(np.isfinite(final)) and not np.all(np.isfinite(x2)):
        raise ValueError("x must contain only finite values (no NaN or inf)")
    limit = 1.0 / gamma if gamma > 0 else np.inf
    if mu >= limit:
        warnings.warn(f"mu = {mu:g} is not below 1/gamma = {limit:g} of this signal; "
                      "Theorem 1 (38) does not guarantee convergence", StepSizeWarning,
                      stacklevel=2)
    if final_only:
        return final if x.ndim == 2 else final[0]
    return out if x.ndim == 2 else out[0]

"""Theorem 1 of Kang & Kim (2003): the LMS estimate is ultimately bounded, eqs. (32)-(46).

With e_k = lambda_k - lambda*, the update (31) gives the scalar time-varying system
e_{k+1} = (1 - mu x_{k-1}^2) e_k + mu q_k (32), q_k = x_{k-1} y*_k / 2 (33).  Under
gamma = max x_k^2 (35), sum_{i=k+1}^{k+h} x_i^2 >= delta for all k (36) and abs(q_k) <= M
(37), every 0 < mu < 1/gamma (38) gives lim abs(e_k) <= N(mu) = M mu e^{delta mu} /
(1 - e^{-delta mu / h}) (39).
"""

import math
import warnings
from dataclasses import dataclass

import numpy as np

from ..base.checks import StepSizeWarning, below_nyquist, count, finite, finite_array, in_range, positive, positive_array
from .estimator import fir_output, lambda_star as optimum_lambda, lms

__all__ = [
    "q", "excitation_level", "Assumptions", "measure", "bound", "bound_derivative",
    "bound_limit", "m_bound", "y_star_bound", "y_star_bound_exact", "error_recursion",
    "window_assumptions", "best_h", "bound_infimum", "contraction_exponent",
    "transient_gain", "ultimate_error", "excursion_threshold"
]


def q(x, lam_star):
    """q_k = x_{k-1} (x_k - 2 lambda* x_{k-1} + x_{k-2}) / 2, eq. (33), for k >= 2."""
    x = finite_array("x", x, ndim=1)
    return 0.5 * x[1:-1] * fir_output(x, in_range("lam_star", lam_star, -1.0, high=1.0))


def excitation_level(x, h):
    """delta(h) = min_k sum_{i=k+1}^{k+h} x_i^2, eq. (36), over the record."""
    x = finite_array("x", x, ndim=1)
    return _excitation_levels(x, [count("h", h, 1, high=x.size)])[0]


def _excitation_levels(x, h_values):
    """delta(h) of (36) for each h of ``h_values`` (each in [1, x.size]): one running sum
    of x^2 serves every window (the callers try up to 200 windows on one record)."""
    c = np.concatenate([[0.0], np.cumsum(x * x)])
    return [float(np.min(c[h:] - c[:-h])) for h in h_values]


@dataclass(frozen=True)
class Assumptions:
    """The constants of (35)-(37) measured from a signal, for one window length h."""

    gamma: float
    h: int
    delta: float
    M: float
    lam_star: float


def measure(x, h, lam_star=None):
    """gamma (35), delta for window h (36) and M (37) of a signal; lambda* defaults to (21)."""
    x = finite_array("x", x, ndim=1)
    if lam_star is None:
        lam_star = optimum_lambda(x)
    qk, delta = q(x, lam_star), excitation_level(x, h)
    return Assumptions(gamma=float(np.max(x * x)), h=int(h), delta=delta,
                       M=float(np.max(np.abs(qk))), lam_star=float(lam_star))


def _bound_arguments(mu, M, delta, h):
    """Validated (mu array, M, delta, h) of (39)/(40)."""
    mu = positive_array("mu", mu)
    M = finite("M", M)
    if M < 0:
        raise ValueError(f"M must be >= 0, got {M!r}")
    return mu, M, positive("delta", delta), positive("h", h)


def bound(mu, M, delta, h):
    """Ultimate bound N(mu) = M mu e^{delta mu} / (1 - e^{-delta mu / h}), eq. (39)."""
    mu, M, delta, h = _bound_arguments(mu, M, delta, h)
    return M * mu * np.exp(delta * mu) / (-np.expm1(-delta * mu / h))


def bound_derivative(mu, M, delta, h):
    """dN/dmu of eq. (40): M (1 - e^{-d mu/h})^-2 e^{d mu} {(d mu + 1)(1 - e^{-d mu/h}) - (d mu/h) e^{-d mu/h}}.

    Evaluated as M e^{d mu} (h r + s) / r^2 with u = d mu / h, r = (1 - e^{-u})/u and
    s = (1 - (1 + u) e^{-u})/u^2: the printed braces cancel to O(u^2), so at small
    step sizes they lost every digit (838 instead of 10.5 at mu = 1e-9) and (1 - e^{-u})^2
    underflowed; s comes from its Taylor series while u < 1.
    """
    mu, M, delta, h = _bound_arguments(mu, M, delta, h)
    u = delta * mu / h
    r = -np.expm1(-u) / u
    return M * np.exp(delta * mu) * (h * r + _tail_over_u2(u)) / r**2


def _tail_over_u2(u):
    """(1 - (1 + u) e^{-u}) / u^2 = e^{-u} sum_k u^k / (k + 2)!, without cancellation."""
    u = np.asarray(u, float)
    series = np.zeros_like(u)
    for k in range(24, -1, -1):             # Horner; u < 1 keeps the omitted terms < 1e-27
        series = series * u + 1.0 / math.factorial(k + 2)
    small = u < 1.0
    safe = np.where(small, 1.0, u)
    direct = (-np.expm1(-safe) - safe * np.exp(-safe)) / safe**2
    return np.where(small, np.exp(-u) * series, direct)


def bound_limit(M, delta, h):
    """lim_{mu -> 0+} N(mu) = M h / delta (text after (40))."""
    return positive("M", M) * positive("h", h) / positive("delta", delta)


def m_bound(x, lam_star):
    """Right side of (41): sqrt(gamma) max_k abs(y*_k) / 2, with y* of (42)."""
    x = finite_array("x", x, ndim=1)
    y_star = fir_output(x, in_range("lam_star", lam_star, -1.0, high=1.0))
    return 0.5 * np.sqrt(np.max(x * x)) * np.max(np.abs(y_star))


def y_star_bound(amplitudes, tones_hz, f_r_hz, *, Ts):
    """Right side of (46): sum_i 2 abs(a_i) abs(cos(w_i Ts) - cos(w_r Ts))."""
    lam_r = np.cos(2 * np.pi * below_nyquist("f_r_hz", f_r_hz, positive("Ts", Ts)) * Ts)
    return y_star_bound_exact(amplitudes, tones_hz, lam_r, Ts=Ts)


def y_star_bound_exact(amplitudes, tones_hz, lam_star, *, Ts):
    """(46) with lambda* itself in place of cos(w_r Ts): sum 2abs(a_i)abs(cos(w_i Ts) - lambda*)."""
    a, Ts = finite_array("amplitudes", amplitudes, ndim=1), positive("Ts", Ts)
    tones = finite_array("tones_hz", tones_hz, ndim=1)
    if tones.shape != a.shape:
        raise ValueError(f"amplitudes and tones_hz must have one shape, got {a.shape} and "
                         f"{tones.shape}")
    for i, f in enumerate(tones):
        below_nyquist(f"tones_hz[{i}]", f, Ts)
    w = 2 * np.pi * tones * Ts
    lam_star = in_range("lam_star", lam_star, -1.0, high=1.0)
    return float(np.sum(2 * np.abs(a) * np.abs(np.cos(w) - lam_star)))


def _step_in_range(mu, x):
    """mu itself; a StepSizeWarning when it leaves (38), 0 < mu < 1/gamma, where (39) and
    the recursion's contraction are no longer guaranteed."""
    gamma = float(np.max(x * x)) if x.size else 0.0
    if gamma > 0 and mu * gamma >= 1:
        warnings.warn(f"mu = {mu:g} is outside Theorem 1's range (38), 0 < mu < 1/gamma = "
                      f"{1 / gamma:g}", StepSizeWarning, stacklevel=3)
    return mu


def error_recursion(x, mu, e0, *, lam_star):
    """Iterate (32) directly: e_{k+1} = (1 - mu x_{k-1}^2) e_k + mu q_k, from e_2 = e0.

    Returns e_k after each sample k >= 2, aligned with :func:`adaptive_servo.paper1.estimator.lms` output[2:].
    """
    x = finite_array("x", x, ndim=1)
    mu = _step_in_range(positive("mu", mu), x)
    qk = q(x, lam_star)
    e = finite("e0", e0)
    out = np.empty(qk.size)
    for i in range(qk.size):
        e = (1 - mu * x[i + 1] ** 2) * e + mu * qk[i]
        out[i] = e
    return out


def window_assumptions(x, lam_star=None, h_values=None):
    """:func:`measure` of x at each window h that :func:`best_h` tries (default: 60
    log-spaced from 2 to n/4, at most 20000), keeping those with delta > 0.

    None of it depends on mu, so a caller bounding one signal at many step sizes can
    measure once: min over the list of :func:`bound` is the bound at :func:`best_h`.
    """
    x = finite_array("x", x, ndim=1)
    if lam_star is None:
        lam_star = optimum_lambda(x)
    if h_values is None:
        h_values = np.unique(np.geomspace(2, min(x.size // 4, 20000), 60).astype(int))
    gamma, M = float(np.max(x * x)), float(np.max(np.abs(q(x, lam_star))))  # as measure
    h_values = [count("h", h, 1, high=x.size) for h in h_values]
    found = (Assumptions(gamma=gamma, h=int(h), delta=delta, M=M, lam_star=float(lam_star))
             for h, delta in zip(h_values, _excitation_levels(x, h_values)))
    return [a for a in found if a.delta > 0]


def best_h(x, mu, lam_star=None, *, h_values=None):
    """The window h of (36) giving the tightest bound N(mu) for this signal and mu."""
    x = finite_array("x", x, ndim=1)
    mu = positive("mu", mu)      # no warning: theorem1 maps N(mu) up to and past 1/gamma
    best = None
    for a in window_assumptions(x, lam_star, h_values):
        N = float(bound(mu, a.M, a.delta, a.h))
        if best is None or N < best[0]:
            best = (N, a)
    if best is None:
        raise ValueError("no window h gives delta > 0: the signal is not persistently exciting")
    return best[1]


def _window_grid(n):
    """Default windows h of (36) for a record of n samples (log-spaced)."""
    return np.unique(np.geomspace(2, max(2, min(n // 4, 20000)), 200).astype(int))


def bound_infimum(x, lam_star=None, h_values=None):
    """The smallest value Theorem 1's bound (39) can take for this signal.

    N(mu) increases with mu (40) and tends to M h / delta(h) as mu -> 0 (text after
    (40)), so its infimum over 0 < mu < 1/gamma and over the windows h is
    min_h M h / delta(h).  Returns (value, Assumptions at the best h).
    """
    x = finite_array("x", x, ndim=1)
    if lam_star is None:
        lam_star = optimum_lambda(x)
    h_values = _window_grid(x.size) if h_values is None else np.asarray(h_values, int)
    M = float(np.max(np.abs(q(x, lam_star))))
    best = None
    deltas = _excitation_levels(x, [count("h", h, 1, high=x.size) for h in h_values])
    for h, delta in zip(h_values, deltas):
        if delta > 0 and (best is None or M * h / delta < best[0]):
            best = (M * h / delta, int(h), delta)
    if best is None:
        raise ValueError("no window h gives delta > 0: the signal is not persistently exciting")
    value, h, delta = best
    return value, Assumptions(gamma=float(np.max(x * x)), h=h, delta=delta, M=M,
                              lam_star=float(lam_star))


def _factors(x, mu):
    """abs(1 - mu x_{k-1}^2) of (32), one per update k >= 2."""
    x = finite_array("x", x, ndim=1)
    mu = positive("mu", mu)
    if x.size < 3:
        raise ValueError(f"x must hold at least 3 samples, got {x.size}")
    return np.abs(1.0 - mu * x[1:-1] ** 2)


def contraction_exponent(x, mu):
    """Average growth rate of the homogeneous part of (32): mean_k log abs(1 - mu x_{k-1}^2).

    Negative: e_{k+1} = (1 - mu x_{k-1}^2) e_k decays on average (by that many nepers per
    sample), whether or not every factor lies in [0, 1] as the proof's (52) asks.
    """
    with np.errstate(divide="ignore"):
        return float(np.mean(np.log(_factors(x, mu))))


def transient_gain(x, mu):
    """Largest gain of the transition of (32) over any interval of the record.

    max over l <= k of prod_{i=l}^{k} abs(1 - mu x_{i-1}^2) (at least 1, the empty
    product).  Under (38) every factor lies in [0, 1] and the gain is 1, the bound
    abs(Phi) <= 1 of (52)-(53); beyond (38) the factors above 1 inside the excitation
    pulses multiply.  Maximum-subarray sum of the logarithms (Kadane).
    """
    with np.errstate(divide="ignore"):
        logs = np.log(_factors(x, mu))
    best = run = 0.0
    for v in logs:
        run = max(0.0, run + v)
        best = max(best, run)
    return float(np.exp(best))


def ultimate_error(x, mu, lam_star=None, *, lam0=0.0, every=1):
    """Observed ultimate error of LMS (31): max abs(lambda_k - lambda*) over the second
    half of the record (each row of a batch against its own lambda*).

    A step size beyond 1/gamma is run on purpose (no StepSizeWarning); an overflowing
    run gives inf.
    """
    x = finite_array("x", x, ndim=(1, 2))
    rows = np.atleast_2d(x)
    if lam_star is None:
        lam_star = [optimum_lambda(r) for r in rows]
    lam_star = finite_array("lam_star", lam_star, ndim=(0, 1))
    if np.any(np.abs(lam_star) > 1) or lam_star.size not in (1, rows.shape[0]):
        raise ValueError(f"lam_star must lie in [-1, 1], one per row of x, got {lam_star!r:.60}")
    lam_star = np.broadcast_to(lam_star, rows.shape[:1])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", StepSizeWarning)
        with np.errstate(over="ignore", invalid="ignore"):
            traj = np.atleast_2d(lms(rows, mu, lam0, every=count("every", every, 1,
                                                                   high=rows.shape[-1])))
            err = np.abs(traj[:, traj.shape[1] // 2:] - lam_star[:, None]).max(axis=1)
    err = np.where(np.isfinite(err), err, np.inf)
    return err if x.ndim == 2 else float(err[0])


def excursion_threshold(x, mus, lam_star=None, *, limit=1.0):
    """Smallest step size of the increasing grid ``mus`` whose ultimate error
    (:func:`ultimate_error`) exceeds ``limit`` (default 1: the estimate has left any
    useful range); NaN when none does."""
    mus = positive_array("mus", mus)
    if mus.ndim != 1 or mus.size == 0 or np.any(np.diff(mus) <= 0):
        raise ValueError(f"mus must be a strictly increasing 1-D grid, got {mus!r}")
    limit = positive("limit", limit)
    if lam_star is not None:
        lam_star = in_range("lam_star", lam_star, -1.0, high=1.0)
    for mu in mus:
        if ultimate_error(x, mu, lam_star) > limit:
            return float(mu)
    return float("nan")

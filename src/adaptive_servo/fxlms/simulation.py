"""FXLMS (5) and normalised FXLMS (28) with the plant (the compiled loop is
:func:`adaptive_servo.kernels.fxlms.fxlms_runs`), and the checks of the flags that
choose the algorithm, shared by every FXLMS function.

Sign convention of this book (the paper's (5) and (8) disagree by a sign): see the
package docstring.  Two update timings are causal for a plant without direct term
(:data:`TIMINGS`).
"""

import warnings
from dataclasses import dataclass

import numbers

import numpy as np

from ..base.checks import StepSizeWarning, count, finite_array, in_range, positive, positive_array
from ..core.lti import shared_dt, ss_arrays
from ..kernels.fxlms import fxlms_runs
from .models import disturbance_output

__all__ = ["Trajectory", "TIMINGS", "check_flag", "check_update_sign", "check_timing", "simulate",
           "convergence_time_s", "growth_steps", "CONVERGES_MONOTONICALLY",
           "CONVERGES_WITH_GROWTH", "UNDECIDED", "DIVERGES", "classify"]


@dataclass(frozen=True)
class Trajectory:
    """Result of :func:`simulate`: trajectories and per-run statistics.

    ``w`` (..., n_out, 2) taps and ``y`` (..., n_out) plant output, every ``every``-th
    sample (empty with ``keep=False``); per run: ``final_error`` and ``max_error``
    (abs(eps) = abs(W - W^) at the end and its largest value), ``max_growth`` (largest
    one-step relative growth of abs(eps) after ``start``, while abs(eps) is above 1e-9 of
    its first value) and ``energy`` (sum of y^2 after ``start``).  A single run has
    scalar statistics; a batch has one per run.
    """

    w: np.ndarray
    y: np.ndarray
    final_error: np.ndarray
    max_error: np.ndarray
    max_growth: np.ndarray
    energy: np.ndarray

    @property
    def w_final(self):
        """Taps after the last kept sample (None when nothing was kept)."""
        return self.w[..., -1, :] if self.w.shape[-2] else None


TIMINGS = {False: "u(k) = W(k)ᵀξ(k), then update", True: "update, then u(k) = W(k+1)ᵀξ(k)"}
"""The two causal update timings (``update_first`` False/True) and how the book labels them."""


def check_flag(name, value):
    """``value`` as a bool if it is one (``bool`` or ``numpy.bool_``); anything else,
    0 and 1 and strings such as 'no' included, raises ValueError naming ``name``."""
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def check_update_sign(update_sign):
    """The update sign as a float: an integer -1 (this book's) or +1 (the printed one);
    True, 1.0 or 'minus' raise ValueError naming ``update_sign``."""
    if (isinstance(update_sign, (bool, np.bool_))
            or not isinstance(update_sign, numbers.Integral) or update_sign not in (-1, 1)):
        raise ValueError(f"update_sign must be the integer -1 or +1, got {update_sign!r}")
    return float(update_sign)


def _direct_term(Gu):
    try:
        return ss_arrays(Gu)[3]
    except (TypeError, ValueError) as err:      # name the plant, not lti's "sys"
        raise type(err)(str(err).replace("sys", "Gu")) from None


def check_timing(Gu, update_first):
    """``update_first`` as a bool (see :func:`check_flag`), refused (ValueError) for a
    plant Gu with a direct term, where u(k) would depend on itself."""
    update_first, D = check_flag("update_first", update_first), _direct_term(Gu)
    if update_first and D != 0:
        raise ValueError("update_first=True needs a plant Gu without direct term (D = 0): "
                         f"got D = {D:g}, so u(k) would depend on itself")
    return update_first


def simulate(Gu, Gd, d, *, v, mu, w_init=(0.0, 0.0), w_true=(0.0, 0.0), start=0,
             normalised=False, update_sign=-1, update_first=False, noise=None, every=1,
             keep=True, signal_index=None):
    """Run FXLMS (5) or normalised FXLMS (28) on the plant (1) with u = W^T xi.

    Parameters
    ----------
    Gu, Gd : discrete ``control.StateSpace``
        Plant from u and from d to y (same dt).
    d : array (n,) or (batch, n)
        Measured disturbance (the reference xi of Fig. 1).
    v : array like ``d``
        The reference filtered by G^u, v = G^u d (computed once, outside the loop).
    mu : float or array (batch,)
        Step size(s), > 0.
    w_init, w_true : (2,) or (batch, 2)
        Initial taps and the taps W of (4) against which eps = W - W^ is measured.
    start : int
        Adaptation starts at this sample (let the filters reach steady state first).
    normalised : bool
        The normalised update (28), g = mu / x^T x, instead of (5).
    update_sign : int, -1 or +1
        -1 is this book's convention (see the module docstring); +1 the printed one.
        Only the integers: True or 1.0 raise ValueError (:func:`check_update_sign`).
    update_first : bool
        Update timing.  False (the book's default): u(k) = W^(k)^T xi(k), then the
        update with y(k).  True: y(k) is read, W^(k+1) computed, and u(k) = W^(k+1)^T xi(k)
        applied.  Both are causal because the ZOH plant has no direct term (Du = 0,
        checked); the paper's equations do not fix the choice (see :data:`TIMINGS`).
    noise : array like ``d`` or None
        Added to y (measurement noise).
    every : int
        Keep every ``every``-th sample of the trajectories.
    keep : bool
        If False, return only the final taps and the statistics.  The flags
        ``normalised``, ``update_first`` and ``keep`` must be bools (:func:`check_flag`).
    signal_index : int array (runs,), optional
        Run b uses row ``signal_index[b]`` of ``d`` and ``v``, so that many runs (step
        sizes, initial taps) share one reference without copies; ``mu``, ``w_init``,
        ``w_true`` and ``noise`` then count runs.  Default: one run per row.

    Returns
    -------
    :class:`Trajectory` (trajectories, final and largest abs(eps), largest one-step growth of
    abs(eps), energy of y after ``start``).
    """
    d = finite_array("d", d, ndim=(1, 2))
    v = finite_array("v", v, ndim=(1, 2))
    if v.shape != d.shape:
        raise ValueError(f"v must have the shape of d {d.shape}, got {v.shape}")
    single = d.ndim == 1 and signal_index is None
    d2, v2 = np.atleast_2d(d), np.atleast_2d(v)
    n_signals, n = d2.shape
    if signal_index is None:
        sig = np.arange(n_signals)
    else:
        sig = np.asarray(signal_index)
        if (sig.ndim != 1 or sig.dtype.kind not in "iu" or sig.size == 0
                or sig.min() < 0 or sig.max() >= n_signals):
            raise ValueError(f"signal_index must be a 1-D integer array with entries in "
                             f"[0, {n_signals - 1}], got {signal_index!r}")
    batch = sig.size
    mu_arr = np.broadcast_to(positive_array("mu", mu), (batch,)).copy()
    sign = check_update_sign(update_sign)
    normalised, keep = check_flag("normalised", normalised), check_flag("keep", keep)
    shared_dt(Gu=Gu, Gd=Gd)
    update_first = check_timing(Gu, update_first)
    every, start = count("every", every, 1, high=max(n, 1)), count("start", start, 0, high=max(n - 1, 0))
    # (21): with a perfect model (P = 1) the mean converges only for mu V^2 < 2, and the
    # normalised update (28) only for mu < 2 (29 with X = 1, doubled); beyond, no bound holds.
    V2 = np.max(v2 * v2, axis=1)[sig]
    excess = mu_arr >= 2.0 if normalised else mu_arr * V2 >= 2.0
    if np.any(excess):
        warnings.warn(f"{int(excess.sum())} run(s) have a step size beyond (21) even for a perfect "
                      "model (mu V^2 >= 2, or mu >= 2 normalised); expect divergence",
                      StepSizeWarning, stacklevel=2)
    yd = disturbance_output(Gd, d2)
    ysig = sig
    if noise is not None:
        noise = finite_array("noise", noise, ndim=(1, 2))
        want = d.shape if signal_index is None else (batch, n)
        if noise.shape != want:
            raise ValueError(f"noise must have the shape of d (one row per run) {want}, "
                             f"got {noise.shape}")
        yd = yd[sig] + np.atleast_2d(noise)       # noise is per run: one yd row each
        ysig = np.arange(batch)
    w0, wt = (_taps(name, w, batch) for name, w in (("w_init", w_init), ("w_true", w_true)))
    out_w, out_y, stats = fxlms_runs(
        ss_arrays(Gu), d2, v2, yd=yd, sig=sig, ysig=ysig, mu=mu_arr, w_init=w0, w_true=wt,
        start=start, sign=sign, normalised=normalised, update_first=update_first,
        every=every, n_out=n // every if keep else 0)
    pick = (lambda a: a[0]) if single else (lambda a: a)
    return Trajectory(w=pick(out_w), y=pick(out_y), final_error=pick(stats[:, 0]),
               max_error=pick(stats[:, 1]), max_growth=pick(stats[:, 2]), energy=pick(stats[:, 3]))


def convergence_time_s(eps_norm, Ts, level=0.02):
    """Time [s] after which abs(eps) stays at or below ``level`` times its first value."""
    eps_norm = finite_array("eps_norm", eps_norm, ndim=1)
    if eps_norm.size == 0:
        raise ValueError("eps_norm must hold at least one sample")
    level = in_range("level", level, 0.0, high=1.0, low_open=True, high_open=True)
    above = np.nonzero(eps_norm > level * eps_norm[0])[0]
    return (above[-1] + 1) * positive("Ts", Ts) if above.size else 0.0


def growth_steps(eps_norm, tol=1e-3, floor=1e-6):
    """Number of samples at which abs(eps) grew by more than ``tol`` (relative), counting
    only while abs(eps) is above ``floor`` (below it, rounding noise)."""
    eps_norm = finite_array("eps_norm", eps_norm, ndim=1)
    tol, floor = in_range("tol", tol, 0.0, high=np.inf), in_range("floor", floor, 0.0, high=np.inf)
    rel = np.diff(eps_norm) / eps_norm[:-1]
    return int(np.sum((rel > tol) & (eps_norm[:-1] > floor)))


def _taps(name, w, batch):
    """Two taps per run, (2,) or (batch, 2), as a contiguous (batch, 2) array."""
    w = finite_array(name, w, ndim=(1, 2))
    if w.shape not in ((2,), (batch, 2)):
        raise ValueError(f"{name} must have shape (2,) or ({batch}, 2), got {w.shape}")
    return np.ascontiguousarray(np.broadcast_to(w, (batch, 2)))


CONVERGES_MONOTONICALLY, CONVERGES_WITH_GROWTH, UNDECIDED, DIVERGES = 0, 1, 2, 3
"""Classes of a simulated run used by :func:`~adaptive_servo.fxlms.maps.convergence_map`."""


def classify(final_error, max_growth, growth_tol=1e-3, *, converged=0.1):
    """Class of each run from its :class:`Trajectory` statistics, relative to abs(eps(0)) = 1.

    Converged: final abs(eps) < ``converged``; monotone if no step grew abs(eps) by more than
    ``growth_tol`` (relative).  Diverged: final abs(eps) > 1 or not finite.  Otherwise
    undecided (too slow to tell within the record).
    """
    # a diverged run's final error is inf or NaN: only the type is checked
    final = finite_array("final_error", final_error, check_finite=False)
    growth = finite_array("max_growth", max_growth, check_finite=False)
    growth_tol = in_range("growth_tol", growth_tol, 0.0, high=np.inf)
    converged = positive("converged", converged)
    if final.shape != growth.shape:
        raise ValueError(f"final_error and max_growth must have one shape, got {final.shape} "
                         f"and {growth.shape}")
    out = np.full(final.shape, UNDECIDED)
    conv = np.isfinite(final) & (final < converged)
    out[conv & (growth <= growth_tol)] = CONVERGES_MONOTONICALLY
    out[conv & (growth > growth_tol)] = CONVERGES_WITH_GROWTH
    out[~np.isfinite(final) | (final > 1.0)] = DIVERGES
    return out

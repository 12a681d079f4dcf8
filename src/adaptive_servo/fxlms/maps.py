"""Convergence maps: FXLMS simulated over a grid of angle P and step size, with the
exact Floquet radius at every grid point."""

import warnings
from dataclasses import dataclass

import numpy as np
from scipy import signal

from ..base.checks import MAX_SIZE, StepSizeWarning, count, finite_array, positive
from ..core.lti import response_hz, shared_dt
from .floquet import floquet_radii
from .models import ideal_compensator, model_for_ratio, ratio_model
from .signals import tone
from .simulation import check_flag, check_timing, classify, simulate

__all__ = ["ConvergenceMap", "convergence_map"]


@dataclass(frozen=True)
class ConvergenceMap:
    """Result of :func:`convergence_map`, on the grid (phases_deg, mu_v2).

    ``classes``, ``final_error``, ``max_error``, ``max_growth`` and ``energy`` have shape
    (n_phase, n_mu, seeds) (see :class:`~adaptive_servo.fxlms.simulation.Trajectory` and
    :func:`~adaptive_servo.fxlms.simulation.classify`); ``rho`` (n_phase, n_mu) is the
    exact per-sample Floquet radius; ``V`` the amplitude of the filtered reference and
    ``W`` the true taps of (4).
    """

    classes: np.ndarray
    final_error: np.ndarray
    max_error: np.ndarray
    max_growth: np.ndarray
    energy: np.ndarray
    rho: np.ndarray
    phases_deg: np.ndarray
    mu_v2: np.ndarray
    V: float
    W: np.ndarray


def convergence_map(Gu, Gd, f_hz, *, phases_deg, mu_v2, magnitude=1.0, seeds=8,
                    n=2000, start=200, normalised=False, update_first=False):
    """Simulate FXLMS over a grid of angle P (deg) and mu V^2, several seeds each.

    Each seed draws the disturbance phase and the direction of the initial error
    (abs(eps(0)) = 1).  Returns a :class:`ConvergenceMap` (classes and statistics per
    grid point and seed, the exact per-sample Floquet radius per grid point).
    For ``normalised=True`` the step size axis is mu itself (28) rather than mu V^2.
    """
    phases = finite_array("phases_deg", phases_deg, ndim=1)
    mus = finite_array("mu_v2", mu_v2, ndim=1)
    if mus.size == 0 or np.any(mus <= 0):
        raise ValueError(f"mu_v2 must hold step sizes > 0 (at least one), got {mu_v2!r:.60}")
    seeds, n = count("seeds", seeds, 1, high=10**6), count("n", n, 1, high=MAX_SIZE)
    start, magnitude = count("start", start, 0, high=n - 1), positive("magnitude", magnitude)
    Ts = shared_dt(Gu=Gu, Gd=Gd)
    normalised = check_flag("normalised", normalised)
    update_first = check_timing(Gu, update_first)
    rng = np.random.default_rng(0)
    W = np.array(ideal_compensator(Gu, Gd, f_hz))
    V = float(magnitude and abs(response_hz(Gu, f_hz)) / magnitude)
    mu_sim = mus if normalised else mus / V**2        # the step sizes simulate() takes
    rows_d, rows_v, rows_w0 = [], [], []             # one signal per (angle, seed)
    rho = np.empty((phases.size, mus.size))
    for i, ang in enumerate(phases):
        P = magnitude * np.exp(1j * np.radians(ang))
        g = model_for_ratio(Gu, P, f_hz)
        rho[i] = floquet_radii(Gu, ratio_model(Gu, P, f_hz), f_hz, mus=mu_sim,
                               normalised=normalised, update_first=update_first)
        for _ in range(seeds):
            d = tone(f_hz, Ts, n, phase=rng.uniform(0, 2 * np.pi))
            rows_d.append(d)
            rows_v.append(signal.lfilter(g, [1.0], d))
            ang0 = rng.uniform(0, 2 * np.pi)
            rows_w0.append(W - np.array([np.cos(ang0), np.sin(ang0)]))
    # every signal runs with every step size: run (signal j, mu m) is j * n_mu + m
    index = np.repeat(np.arange(len(rows_d)), mus.size)
    with warnings.catch_warnings():       # a map crosses the bounds on purpose
        warnings.simplefilter("ignore", StepSizeWarning)
        res = simulate(Gu, Gd, np.array(rows_d), v=np.array(rows_v),
                       mu=np.tile(mu_sim, len(rows_d)),
                       w_init=np.repeat(rows_w0, mus.size, axis=0), w_true=W, start=start,
                       normalised=normalised, update_first=update_first, keep=False,
                       signal_index=index)
    grid = lambda a: a.reshape(phases.size, seeds, mus.size).transpose(0, 2, 1)
    final, growth = grid(res.final_error), grid(res.max_growth)
    return ConvergenceMap(classes=classify(final, growth), final_error=final,
                          max_error=grid(res.max_error), max_growth=growth,
                          energy=grid(res.energy), rho=rho, phases_deg=phases, mu_v2=mus, V=V, W=W)

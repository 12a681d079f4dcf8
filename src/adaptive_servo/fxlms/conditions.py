"""The paper's convergence conditions (14)-(29): mean (averaged) and absolute."""

import numpy as np

from ..base.checks import finite, finite_array, finite_complex, positive, positive_array
from .floquet import spectral_radius
from .models import omega_T, two_tap
from .simulation import check_flag

__all__ = ["mean_matrix", "mean_spectral_radius", "characteristic_coefficients",
           "mean_condition_exact", "mu_limit_mean_exact", "mean_condition", "mu_max_mean",
           "absolute_phase_condition", "mu_max_absolute", "mu_max_normalised", "q2"]


def mean_matrix(P, f_hz, Ts, *, mu, V):
    """The averaged error matrix of (14): E[eps(k+1)] = E_mat E[eps(k)].

    Entries 1 - mu V^2/2 {c0 + c1 cos wT}, -mu V^2/2 {c0 cos wT + c1 cos 2wT},
    -mu V^2/2 {c0 cos wT + c1}, with (c0, c1) of P (11)-(12) and V the amplitude of v^.
    """
    f_hz = finite("f_hz", f_hz)                # one frequency: the paper's tone
    P = finite_complex("P", P)
    mu, V = positive("mu", mu), positive("V", V)
    c0, c1 = two_tap(P, f_hz, Ts)
    wT = omega_T(f_hz, Ts)
    g = mu * V * V / 2
    c, c2 = np.cos(wT), np.cos(2 * wT)
    return np.array([[1 - g * (c0 + c1 * c), -g * (c0 * c + c1 * c2)],
                     [-g * (c0 * c + c1), 1 - g * (c0 + c1 * c)]])


def mean_spectral_radius(P, f_hz, Ts, *, mu, V):
    """Largest abs(eigenvalue) of the averaged system (14): < 1 means mean convergence."""
    P = finite_complex("P", P)
    return float(spectral_radius(mean_matrix(P, f_hz, Ts, mu=mu, V=V)))


def characteristic_coefficients(P, f_hz, Ts, *, mu, V, printed=False):
    """(a1, a2) of the characteristic equation q^2 + a1 q + a2 = 0 of (14), eq. (15).

    a1 = -2 + mu V^2 X and a2 = 1 - mu V^2 X + (mu^2 V^4 / 4) sin^2(wT) abs(P)^2, using
    c0 + c1 cos wT = X and c0^2 + 2 c0 c1 cos wT + c1^2 = abs(P)^2.  The printed (15) lacks
    the factor sin^2(wT) in a2 (``printed=True`` returns that form); (16)-(17) have it.
    """
    f_hz = finite("f_hz", f_hz)                # one frequency: the paper's tone
    P = finite_complex("P", P)
    mu, V = positive("mu", mu), positive("V", V)
    wT = omega_T(f_hz, Ts)
    X = float(np.real(P))
    s2 = 1.0 if check_flag("printed", printed) else np.sin(wT) ** 2
    m = np.float64(mu * V * V)             # numpy: an overflow is inf, not an exception
    with np.errstate(over="ignore", invalid="ignore"):
        a1, a2 = float(-2 + m * X), float(1 - m * X + m * m / 4 * s2 * abs(P) ** 2)
    if not (np.isfinite(a1) and np.isfinite(a2)):
        raise ValueError(f"mu V^2 = {mu * V * V!r} overflows (15): mu and V must keep it finite")
    return a1, a2


def mean_condition_exact(P, f_hz, Ts, *, mu, V):
    """Jury conditions of the averaged system (14) kept in full, (16) and (17).

    A(-1) > 0 is (16); abs(a2) < 1 gives 0 < mu V^2 X and mu V^2 sin^2(wT)abs(P)^2 / 4 < X.  The
    paper keeps only mu V^2 X / 2 < 1 (18); this function keeps every term.
    """
    P = finite_complex("P", P)
    a1, a2 = characteristic_coefficients(P, f_hz, Ts, mu=mu, V=V)
    return bool(1 + a1 + a2 > 0 and 1 - a1 + a2 > 0 and abs(a2) < 1)


def mu_limit_mean_exact(P, f_hz, Ts, *, V):
    """Largest mu for which the averaged system (14) is stable (from (16)-(17)), or 0."""
    f_hz = finite("f_hz", f_hz)                # one frequency: the paper's tone
    P = finite_complex("P", P)
    V = positive("V", V)
    X = float(np.real(P))
    if X <= 0:
        return 0.0
    s2P2 = np.sin(omega_T(f_hz, Ts)) ** 2 * abs(P) ** 2
    limit = 4 * X / (V * V * s2P2)                     # |a2| < 1
    disc = X * X - s2P2
    if disc > 0:                                      # (16) fails between its two roots
        limit = min(limit, 4 * (X - np.sqrt(disc)) / (V * V * s2P2))
    return float(limit)


def mean_condition(P, mu, V):
    """The paper's mean-convergence conditions (19)-(20): X = Re P > 0, 0 < mu < 2/(X V^2).

    These drop a term of (17); see :func:`mean_condition_exact` for the full conditions.
    """
    P = finite_complex("P", P)
    mu, V = positive("mu", mu), positive("V", V)
    X = np.real(P)
    return bool(X > 0 and 0 < mu < 2 / (X * V * V))


def mu_max_mean(P, V):
    """Upper step-size limit of (20), 2/(X V^2) (inf-free: raises if X <= 0)."""
    P = finite_complex("P", P)
    V = positive("V", V)
    X = float(np.real(P))
    if X <= 0:
        raise ValueError(f"Re P must be > 0 for (20) to give a limit, got {X:g}")
    XV2 = X * V * V
    if not XV2 > 2 / np.finfo(float).max:          # else 2 / XV2 overflows
        raise ValueError(f"V = {V!r} makes the limit 2/(X V^2) of (20) overflow "
                         f"(X V^2 = {XV2:g})")
    return 2 / XV2


def absolute_phase_condition(P, f_hz, Ts):
    """The paper's absolute-convergence phase condition (26): -wT < angle P < wT."""
    f_hz = finite("f_hz", f_hz)                # one frequency: the paper's tone
    P = finite_complex("P", P)
    return bool(abs(np.angle(P)) < omega_T(f_hz, Ts))


def mu_max_absolute(P, V):
    """Upper step-size limit of (27), 1/(2 X V^2)."""
    P = finite_complex("P", P)
    return mu_max_mean(P, V) / 4


def mu_max_normalised(P):
    """Upper step-size limit (29) of the normalised algorithm (28), 1/X."""
    P = finite_complex("P", P)
    X = float(np.real(P))
    if X <= 0:
        raise ValueError(f"Re P must be > 0 for (29) to give a limit, got {X:g}")
    return 1 / X


def q2(v, P, f_hz, *, Ts, mu):
    """Non-unit eigenvalue q2 of I - mu x {P x^T} along a filtered reference v (22).

    q2(k) = 1 - mu [c0 (v_k^2 + v_{k-1}^2) + c1 (v_k v_{k-1} + v_{k-1} v_{k-2})], k >= 2.
    The paper calls q1 = 1 and q2 'singular values'; they are the eigenvalues of the
    rank-one update.  For the normalised algorithm pass mu / (v_k^2 + v_{k-1}^2).
    """
    v = finite_array("v", v, ndim=1)
    c0, c1 = two_tap(finite_complex("P", P), finite("f_hz", f_hz), Ts)
    mu = positive_array("mu", mu)
    if mu.ndim and mu.shape != v.shape:
        raise ValueError(f"mu must be a scalar or have the shape of v {v.shape}, got {mu.shape}")
    if mu.ndim:
        mu = mu[2:]
    return 1 - mu * (c0 * (v[2:] ** 2 + v[1:-1] ** 2) + c1 * (v[2:] * v[1:-1] + v[1:-1] * v[:-2]))

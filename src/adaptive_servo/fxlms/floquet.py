"""Exact stability of the FXLMS loop for a tone: the one-period transition matrix
(Floquet / monodromy) of the taps and the plant state, and the step-size limits from it."""

from fractions import Fraction

import numpy as np

from ..base.checks import count, finite, finite_array, finite_complex, positive, positive_array, system
from ..core.lti import response_hz, shared_dt, ss_arrays
from ..kernels.fxlms import transition_products
from .models import omega_T, two_tap
from .simulation import check_flag, check_timing, check_update_sign

__all__ = ["FLOQUET_PHASE", "MAX_PERIOD", "spectral_radius", "tone_period",
           "transition_matrix", "floquet_radius", "floquet_radii", "exact_mu_limit",
           "eq9_floquet_radius", "eq28_floquet_radius", "eq9_mu_limit"]

FLOQUET_PHASE = 0.3
"""Reference phase [rad] of the tone behind the Floquet radius, shared by
:func:`floquet_radius`, :func:`floquet_radii`, :func:`exact_mu_limit` and
:func:`~adaptive_servo.fxlms.maps.convergence_map`."""

MAX_PERIOD = 600
"""Longest tone period [samples] the Floquet functions accept: f_hz Ts must be p/q with
q <= MAX_PERIOD (to 1e-12 relative), or they raise ValueError."""


def spectral_radius(M):
    """Largest abs(eigenvalue) of a real square matrix, or of each of a stack
    (..., m, m), from LAPACK (numpy.linalg.eigvals).

    Every stability verdict of the FXLMS package goes through this function: the
    averaged system (14), the paper's products (13) and the exact loop's one-period
    transitions are stable when their radius is < 1, unstable when it is >= 1.
    """
    M = finite_array("M", M)
    if M.ndim < 2 or M.shape[-1] != M.shape[-2] or M.shape[-1] == 0:
        raise ValueError(f"M must be a square matrix or a stack of them, got shape {M.shape}")
    return np.abs(np.linalg.eigvals(M)).max(axis=-1)


def tone_period(f_hz, Ts):
    """Samples in one period of a tone at f_hz: q of f_hz Ts = p/q in lowest terms.

    Raises ValueError naming ``f_hz`` when the tone has no period of at most
    :data:`MAX_PERIOD` samples (f_hz Ts irrational, or with a larger denominator).
    """
    f_hz = finite("f_hz", f_hz)                  # one tone: a scalar frequency
    omega_T(f_hz, Ts)
    ratio = f_hz * float(Ts)
    frac = Fraction(ratio).limit_denominator(MAX_PERIOD)
    if abs(ratio - frac.numerator / frac.denominator) > 1e-12 * ratio:
        raise ValueError(f"f_hz must be a tone with a period of at most {MAX_PERIOD} "
                         f"samples (f_hz Ts = p/q, q <= {MAX_PERIOD}), got f_hz = {f_hz!r}"
                         f" with Ts = {float(Ts)!r} (f_hz Ts = {ratio!r})")
    return frac.denominator


def transition_matrix(Gu, d, v, *, mu, normalised=False, update_sign=-1,
                      update_first=False):
    """Exact one-pass transition of the homogeneous FXLMS loop along given d and v.

    With z = [W^, Gu state], one sample maps z(k+1) = M(k) z(k),
    M(k) = [[I + s g x Du xi^T, s g x Cu], [Bu xi^T, Au]] with xi = [d_k, d_{k-1}],
    x = [v_k, v_{k-1}], g = mu (or mu / x^T x).  Over one period of a periodic
    reference the product's spectral radius decides stability exactly (Floquet), no
    averaging involved.  ``d`` and ``v`` must include one sample before the window.
    With ``update_first`` (Du = 0) the lower-right block is Au + s g (xi^T x) Bu Cu.
    Compiled (:func:`~adaptive_servo.kernels.fxlms.transition_products`).
    """
    d = finite_array("d", d, ndim=1)
    v = finite_array("v", v, ndim=1)
    if v.shape != d.shape:
        raise ValueError(f"v must have the shape of d {d.shape}, got {v.shape}")
    mu = positive("mu", mu)
    sign = check_update_sign(update_sign)
    normalised = check_flag("normalised", normalised)
    system("Gu", Gu)
    update_first = check_timing(Gu, update_first)
    return transition_products(ss_arrays(Gu), d, v, mus=[mu], normalised=normalised,
                               sign=sign, update_first=update_first)[0]


def _floquet_tone(Gu, Gu_hat, f_hz, phase=FLOQUET_PHASE):
    """What the Floquet radius of a tone needs and does not depend on mu: the plant
    arrays, one period of d and v (with one sample before it), and the period."""
    Ts = shared_dt(Gu=Gu, Gu_hat=Gu_hat)
    period = tone_period(f_hz, Ts)
    k = np.arange(-1, period)
    d = np.cos(2 * np.pi * f_hz * Ts * k + phase)
    G = response_hz(Gu_hat, f_hz)
    v = np.abs(G) * np.cos(2 * np.pi * f_hz * Ts * k + phase + np.angle(G))
    return ss_arrays(Gu), d, v, period


def _radii(tone_setup, mus, normalised, sign, update_first):
    """Per-sample radii (a list of floats) of the one-period transitions of a tone for
    the step sizes ``mus``: the transitions formed side by side, LAPACK's eigenvalues
    of the stack in one call (the same routine on each matrix as one at a time, so
    the same values), and each radius taken to the power 1/period as a scalar.  A
    transition that overflowed (entries beyond 1e308) gets radius inf."""
    arrays, d, v, period = tone_setup
    Phis = transition_products(arrays, d, v, mus=mus, normalised=normalised, sign=sign,
                               update_first=update_first)
    ok = np.isfinite(Phis).all(axis=(1, 2))   # an overflowed product: unstable, rho inf
    rho = np.full(len(Phis), np.inf)
    if ok.any():
        rho[ok] = spectral_radius(Phis[ok])
    return [float(m ** (1.0 / period)) for m in rho]


def floquet_radius(Gu, Gu_hat, f_hz, *, mu, normalised=False, update_sign=-1,
                   update_first=False, phase=FLOQUET_PHASE):
    """Per-sample spectral radius of the exact FXLMS loop for a tone at f_hz.

    Requires f_hz Ts rational with a period of at most :data:`MAX_PERIOD` (600)
    samples (else ValueError); the reference and its filtered version are taken in
    steady state; Ts is the systems' common dt.  < 1 means the adaptation converges
    (exactly, for the noise-free tone), > 1 that it diverges.
    """
    phase = finite("phase", phase)
    mu = positive("mu", mu)
    sign = check_update_sign(update_sign)
    normalised = check_flag("normalised", normalised)
    update_first = check_timing(Gu, update_first)
    return _radii(_floquet_tone(Gu, Gu_hat, f_hz, phase), [mu], normalised, sign,
                  update_first)[0]


def floquet_radii(Gu, Gu_hat, f_hz, *, mus, normalised=False, update_first=False):
    """:func:`floquet_radius` for many step sizes at once (the tone set up once).

    Returns an array of per-sample radii of the exact loop, one per entry of ``mus``.
    """
    mus = positive_array("mus", mus)
    normalised = check_flag("normalised", normalised)
    update_first = check_timing(Gu, update_first)
    setup = _floquet_tone(Gu, Gu_hat, f_hz)
    return np.array(_radii(setup, np.ravel(mus), normalised, -1.0, update_first)
                    ).reshape(np.shape(mus))


def _scan_grid(lo, hi, points_per_decade, iterations):
    """The log grid of the scan of :func:`_first_unstable` and the checked iterations."""
    lo, hi = positive("lo", lo), positive("hi", hi)
    if hi <= lo:
        raise ValueError(f"hi must exceed lo, got lo={lo:g}, hi={hi:g}")
    try:
        points_per_decade = count("points_per_decade", points_per_decade, 1, high=10**4)
    except (TypeError, ValueError):
        raise ValueError(f"points_per_decade must be an integer in [1, 10000], got "
                         f"{points_per_decade!r}") from None
    grid = np.geomspace(lo, hi, max(2, int(np.ceil(np.log10(hi / lo) * points_per_decade)) + 1))
    return grid, count("iterations", iterations, 1, high=1000)      # bisection steps


def _first_unstable(unstable, lo, hi, points_per_decade, iterations):
    """First step size in [lo, hi] where ``unstable`` holds: a log scan, then bisection
    against the stable neighbour.  Returns 0.0 if lo is unstable, hi if no point is.

    The stable set in mu need not be an interval (a stable window above the first
    crossing, 're-entry', occurs for the normalised algorithm near 45 deg), so plain
    bisection between lo and hi can return a later crossing; an unstable window
    narrower than the scan's spacing can still be missed.
    """
    grid, iterations = _scan_grid(lo, hi, points_per_decade, iterations)
    bad = next((i for i, mu in enumerate(grid) if unstable(mu)), None)
    return _bisect(unstable, grid, bad, hi, iterations)


def _bisect(unstable, grid, bad, hi, iterations):
    """The end of :func:`_first_unstable` once the scan found grid[bad] unstable (bad
    None: nothing was): bisection in log mu against the stable neighbour."""
    if bad is None:
        return float(hi)
    if bad == 0:
        return 0.0
    a, b = grid[bad - 1], grid[bad]
    for _ in range(iterations):
        mid = np.sqrt(a * b)
        if mid == a or mid == b:  # a, b adjacent: every later step changes nothing
            break
        a, b = (a, mid) if unstable(mid) else (mid, b)
    return float(a)


_SCAN_CHUNK = 8
"""Step sizes of :func:`exact_mu_limit`'s scan whose transitions are formed together."""


def exact_mu_limit(Gu, Gu_hat, f_hz, *, normalised=False, update_first=False, lo=1e-5,
                   hi=1e3, points_per_decade=50, iterations=50):
    """The first step size at which the exact (Floquet) radius at f_hz reaches 1.

    Scanned in log mu (``points_per_decade``, spacing 4.7 % by default) and refined by
    bisection at the first unstable point (see ``_first_unstable``; the scan forms
    the transitions of 8 step sizes at a time).  Returns 0.0 if even ``lo`` is
    unstable, ``hi`` if no step up to ``hi`` is.  Units of mu are those of
    :func:`~adaptive_servo.fxlms.simulation.simulate` (normalised or not).  The tone
    needs a period of at most :data:`MAX_PERIOD` samples (else ValueError).
    """
    normalised = check_flag("normalised", normalised)
    update_first = check_timing(Gu, update_first)
    setup = _floquet_tone(Gu, Gu_hat, f_hz)
    grid, iterations = _scan_grid(lo, hi, points_per_decade, iterations)
    radii = lambda mus: _radii(setup, mus, normalised, -1.0, update_first)
    bad = None
    for j in range(0, grid.size, _SCAN_CHUNK):
        hit = [i for i, r in enumerate(radii(grid[j:j + _SCAN_CHUNK])) if r >= 1.0]
        if hit:
            bad = j + hit[0]
            break
    return _bisect(lambda mu: radii([mu])[0] >= 1.0, grid, bad, hi, iterations)


def _per_sample(Phi, period):
    """Per-sample radius of a one-period transition Phi (:func:`spectral_radius`)."""
    return float(spectral_radius(Phi) ** (1.0 / period))


def _model13_radius(P, f_hz, Ts, mu, V, normalised, phase):
    """Per-sample radius of the paper's per-sample matrices (13) over one tone period:
    R(k) = I - g(k) x(k) {c0 x(k) + c1 x(k-1)}^T, g = mu or mu / x^T x (28)."""
    P = finite_complex("P", P)
    c0, c1 = two_tap(P, f_hz, Ts)
    period = tone_period(f_hz, Ts)
    v = V * np.cos(omega_T(f_hz, Ts) * np.arange(-2, period) + float(phase))
    x = np.stack([v[2:], v[1:-1]], axis=1)          # x(k), k = 2 .. period + 1
    x1 = np.stack([v[1:-1], v[:-2]], axis=1)        # x(k - 1)
    # all R(k) at once: the same elementwise operations as one k at a time; x @ x
    # and the product stay the calls they were (BLAS may round them its own way)
    g = np.array([mu / (xk @ xk) for xk in x]) if normalised else mu
    R = np.eye(2) - np.reshape(g, (-1, 1, 1)) * (x[:, :, None] * (c0 * x + c1 * x1)[:, None, :])
    Phi = np.eye(2)
    for Rk in R:
        Phi = Rk @ Phi
    return _per_sample(Phi, period)


def eq9_floquet_radius(P, f_hz, Ts, *, mu, V=1.0, phase=FLOQUET_PHASE):
    """Per-sample spectral radius of the paper's error model (9)-(10), not averaged.

    eps(k+1) = [I - mu x(k) p(k)^T] eps(k) with p(k) = c0 x(k) + c1 x(k-1), (c0, c1) of
    P by (10)-(12), x(k) = [v_k, v_{k-1}] of a tone of amplitude V: the per-sample
    matrices of (13), multiplied over one period (Floquet).  P acts on x while eps is
    held (the step from (8) to (9)), so unlike :func:`floquet_radius` the plant has no
    memory; unlike the averaged (14) the variation within a period is kept.
    """
    phase = finite("phase", phase)
    f_hz = finite("f_hz", f_hz)                # one frequency: the paper's tone
    P = finite_complex("P", P)
    return _model13_radius(P, f_hz, Ts, positive("mu", mu), positive("V", V), False, phase)


def eq28_floquet_radius(P, f_hz, Ts, *, mu, phase=FLOQUET_PHASE):
    """Per-sample spectral radius of the paper's error model (13) with the normalised
    step of (28), g(k) = mu / x(k)^T x(k), multiplied over one period of a tone.

    The normalised counterpart of :func:`eq9_floquet_radius`: R(k) has the eigenvalues
    1 and q2(k) = 1 - mu (c0 + c1 alpha) of (22)-(23); the product over a period
    decides whether the model (13) itself converges.  The tone's amplitude cancels.
    """
    phase = finite("phase", phase)
    f_hz = finite("f_hz", f_hz)                # one frequency: the paper's tone
    P = finite_complex("P", P)
    return _model13_radius(P, f_hz, Ts, positive("mu", mu), 1.0, True, phase)


def eq9_mu_limit(P, f_hz, Ts, *, V=1.0, lo=1e-5, hi=1e3, points_per_decade=50,
                 iterations=50):
    """First mu with :func:`eq9_floquet_radius` at 1 (scanned as :func:`exact_mu_limit`):
    the step-size limit of (9)-(10) without averaging."""
    f_hz = finite("f_hz", f_hz)                # one frequency: the paper's tone
    P = finite_complex("P", P)
    return _first_unstable(lambda mu: eq9_floquet_radius(P, f_hz, Ts, mu=mu, V=V) >= 1.0,
                           lo, hi, points_per_decade, iterations)

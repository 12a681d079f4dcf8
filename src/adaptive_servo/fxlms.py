"""Disturbance compensation by filtered-x LMS, M. S. Kang (2003), eqs. (1)-(29).

The plant y = Gu u + Gd d (1) is fed forward u = D(q^-1) d (2) with a 2-tap compensator
D = d0 + d1 q^-1 (4) that, at one frequency w_i, equals the ideal -Gd/Gu (3).  Its taps
are adapted by FXLMS (5) with the reference filtered by a model G^u of Gu (Fig. 1).

Sign convention of this book (the paper's (5) and (8) disagree by a sign):
the control law is u(k) = W^(k)^T xi(k) with W^ estimating W = [d0, d1] of (4), so that
y = -Gu{xi^T eps} with eps = W - W^ (6); gradient descent on y^2 then needs

    W^(k+1) = W^(k) - mu x(k) y(k),                 (5, this book's sign)

which gives exactly the error dynamics (9) eps(k+1) = [I - mu x(k) {P x(k)^T}] eps(k).
The printed '+' belongs to the control law u = -W^T xi.  ``update_sign=+1`` runs the
printed sign with this control law, which diverges (the Part II set-up chapter shows it).

P = Gu/G^u (8) throughout; its angle is what the paper prints as the 'phase of G^u/Gu'.
"""

import warnings

import numpy as np
import control
from numba import njit
from scipy import signal

from . import notch, paper
from ._checks import below_nyquist, finite, finite_array, in_range, positive, positive_array
from .lti import frequency_response, ss_arrays, zoh

class StepSizeWarning(UserWarning):
    """A step size beyond every convergence bound of the paper, even for a perfect model."""


# --- plant models of section 4 ---------------------------------------------------------

def second_order(zeta, fn_hz):
    """wn^2 / (s^2 + 2 zeta wn s + wn^2), continuous, wn = 2 pi fn."""
    zeta = positive("zeta", zeta)
    w = 2 * np.pi * positive("fn_hz", fn_hz)
    return control.tf([w * w], [1.0, 2 * zeta * w, w * w])


def plant(zeta=paper.FX_ZETA, fn_hz=paper.FX_FN_HZ, tau=paper.FX_TAU, K=None,
          Ts=1.0 / paper.FX_SAMPLING_HZ):
    """(Gu, Gd) of section 4.1 sampled with ZOH: Y = Gu {U + K/(s + tau) Omega}.

    K is not given in the paper; the default K = tau gives the disturbance filter
    unit DC gain (this book's choice).  Gu and Gd are ``control.StateSpace`` with dt=Ts.
    """
    tau = positive("tau", tau)
    K = tau if K is None else finite("K", K)
    Gu_c = second_order(zeta, fn_hz)
    Gd_c = Gu_c * control.tf([K], [1.0, tau])
    return zoh(Gu_c, Ts), zoh(Gd_c, Ts)


def filter_model(zeta, fn_hz, Ts=1.0 / paper.FX_SAMPLING_HZ):
    """The model G^u of Gu used to filter the reference: a ZOH-sampled second-order system."""
    return zoh(second_order(zeta, fn_hz), Ts)


# --- two-tap representations (4), (10)-(12) ---------------------------------------------

def _omega_T(f_hz, Ts):
    Ts = positive("Ts", Ts)
    f = np.asarray(f_hz, float)
    for x in np.atleast_1d(f):
        below_nyquist("f_hz", x, Ts)
    return 2 * np.pi * f * Ts


def two_tap(H, f_hz, Ts):
    """(c0, c1) with c0 + c1 e^{-j w T} = H at w = 2 pi f_hz, eqs. (11)-(12).

    c0 = Re H + Im H / tan(wT), c1 = -Im H / sin(wT).
    """
    wT = _omega_T(f_hz, Ts)
    H = np.asarray(H, complex)
    return H.real + H.imag / np.tan(wT), -H.imag / np.sin(wT)


def ideal_compensator(Gu, Gd, f_hz, Ts):
    """(d0, d1) of the 2-tap compensator (4) equal to -Gd/Gu at f_hz."""
    H = -frequency_response(Gd, f_hz) / frequency_response(Gu, f_hz)
    return two_tap(H, f_hz, Ts)


def ratio(Gu, Gu_hat, f_hz):
    """P = Gu/G^u at f_hz (8), complex."""
    return frequency_response(Gu, f_hz) / frequency_response(Gu_hat, f_hz)


def phase_ratio_deg(Gu, Gu_hat, f_hz, Ts):
    """Angle of P = Gu/G^u [deg] at f_hz of the sampled (ZOH) models.

    This is the angle the paper prints for cases A and B (-79.5 deg, 23.5 deg), which
    its text calls the phase of G^u/Gu: the printed values belong to Gu/G^u.
    """
    _omega_T(f_hz, Ts)
    for name, sys in (("Gu", Gu), ("Gu_hat", Gu_hat)):
        if not np.isclose(float(sys.dt), Ts):
            raise ValueError(f"{name} must be sampled with Ts={Ts:g}, got dt={sys.dt!r}")
    return np.degrees(np.angle(ratio(Gu, Gu_hat, f_hz)))


# --- convergence conditions (14)-(29) ---------------------------------------------------

def mean_matrix(P, f_hz, Ts, mu, V):
    """The averaged error matrix of (14): E[eps(k+1)] = E_mat E[eps(k)].

    Entries 1 - mu V^2/2 {c0 + c1 cos wT}, -mu V^2/2 {c0 cos wT + c1 cos 2wT},
    -mu V^2/2 {c0 cos wT + c1}, with (c0, c1) of P (11)-(12) and V the amplitude of v^.
    """
    mu, V = positive("mu", mu), positive("V", V)
    c0, c1 = two_tap(P, f_hz, Ts)
    wT = _omega_T(f_hz, Ts)
    g = mu * V * V / 2
    c, c2 = np.cos(wT), np.cos(2 * wT)
    return np.array([[1 - g * (c0 + c1 * c), -g * (c0 * c + c1 * c2)],
                     [-g * (c0 * c + c1), 1 - g * (c0 + c1 * c)]])


def mean_spectral_radius(P, f_hz, Ts, mu, V):
    """Largest abs(eigenvalue) of the averaged system (14): < 1 means mean convergence."""
    return float(np.max(np.abs(np.linalg.eigvals(mean_matrix(P, f_hz, Ts, mu, V)))))


def characteristic_coefficients(P, f_hz, Ts, mu, V, printed=False):
    """(a1, a2) of the characteristic equation q^2 + a1 q + a2 = 0 of (14), eq. (15).

    a1 = -2 + mu V^2 X and a2 = 1 - mu V^2 X + (mu^2 V^4 / 4) sin^2(wT) abs(P)^2, using
    c0 + c1 cos wT = X and c0^2 + 2 c0 c1 cos wT + c1^2 = abs(P)^2.  The printed (15) lacks
    the factor sin^2(wT) in a2 (``printed=True`` returns that form); (16)-(17) have it.
    """
    mu, V = positive("mu", mu), positive("V", V)
    wT = _omega_T(f_hz, Ts)
    X = float(np.real(P))
    s2 = 1.0 if printed else np.sin(wT) ** 2
    return -2 + mu * V * V * X, 1 - mu * V * V * X + mu**2 * V**4 / 4 * s2 * abs(P) ** 2


def mean_condition_exact(P, f_hz, Ts, mu, V):
    """Jury conditions of the averaged system (14) kept in full, (16) and (17).

    A(-1) > 0 is (16); abs(a2) < 1 gives 0 < mu V^2 X and mu V^2 sin^2(wT)abs(P)^2 / 4 < X.  The
    paper keeps only mu V^2 X / 2 < 1 (18); this function keeps every term.
    """
    a1, a2 = characteristic_coefficients(P, f_hz, Ts, mu, V)
    return bool(1 + a1 + a2 > 0 and 1 - a1 + a2 > 0 and abs(a2) < 1)


def mu_limit_mean_exact(P, f_hz, Ts, V):
    """Largest mu for which the averaged system (14) is stable (from (16)-(17)), or 0."""
    V = positive("V", V)
    X = float(np.real(P))
    if X <= 0:
        return 0.0
    s2P2 = np.sin(_omega_T(f_hz, Ts)) ** 2 * abs(P) ** 2
    limit = 4 * X / (V * V * s2P2)                     # |a2| < 1
    disc = X * X - s2P2
    if disc > 0:                                      # (16) fails between its two roots
        limit = min(limit, 4 * (X - np.sqrt(disc)) / (V * V * s2P2))
    return float(limit)


def mean_condition(P, mu, V):
    """The paper's mean-convergence conditions (19)-(20): X = Re P > 0, 0 < mu < 2/(X V^2).

    These drop a term of (17); see :func:`mean_condition_exact` for the full conditions.
    """
    mu, V = positive("mu", mu), positive("V", V)
    X = np.real(P)
    return bool(X > 0 and 0 < mu < 2 / (X * V * V))


def mu_max_mean(P, V):
    """Upper step-size limit of (20), 2/(X V^2) (inf-free: raises if X <= 0)."""
    V = positive("V", V)
    X = float(np.real(P))
    if X <= 0:
        raise ValueError(f"Re P must be > 0 for (20) to give a limit, got {X:g}")
    return 2 / (X * V * V)


def absolute_phase_condition(P, f_hz, Ts):
    """The paper's absolute-convergence phase condition (26): -wT < angle P < wT."""
    return bool(abs(np.angle(P)) < _omega_T(f_hz, Ts))


def mu_max_absolute(P, V):
    """Upper step-size limit of (27), 1/(2 X V^2)."""
    return mu_max_mean(P, V) / 4


def mu_max_normalised(P):
    """Upper step-size limit (29) of the normalised algorithm (28), 1/X."""
    X = float(np.real(P))
    if X <= 0:
        raise ValueError(f"Re P must be > 0 for (29) to give a limit, got {X:g}")
    return 1 / X


def q2(v, P, f_hz, Ts, mu):
    """Non-unit eigenvalue q2 of I - mu x {P x^T} along a filtered reference v (22).

    q2(k) = 1 - mu [c0 (v_k^2 + v_{k-1}^2) + c1 (v_k v_{k-1} + v_{k-1} v_{k-2})], k >= 2.
    The paper calls q1 = 1 and q2 'singular values'; they are the eigenvalues of the
    rank-one update.  For the normalised algorithm pass mu / (v_k^2 + v_{k-1}^2).
    """
    v = finite_array("v", v, ndim=1)
    c0, c1 = two_tap(P, f_hz, Ts)
    mu = np.asarray(mu, float)
    if mu.ndim:
        mu = mu[2:]
    return 1 - mu * (c0 * (v[2:] ** 2 + v[1:-1] ** 2) + c1 * (v[2:] * v[1:-1] + v[1:-1] * v[:-2]))


# --- simulation: plant, compensator and update in one compiled loop ----------------------

TIMINGS = {False: "u(k) = W(k)ᵀξ(k), then update", True: "update, then u(k) = W(k+1)ᵀξ(k)"}
"""The two causal update timings (``update_first`` False/True) and how the book labels them."""


def _check_timing(Gu, update_first):
    if update_first not in (False, True):
        raise ValueError(f"update_first must be True or False, got {update_first!r}")
    if update_first and ss_arrays(Gu)[3] != 0:
        raise ValueError("update_first=True needs a plant Gu without direct term (D = 0): "
                         f"got D = {ss_arrays(Gu)[3]:g}, so u(k) would depend on itself")


@njit(cache=True)
def _fxlms_kernel(Au, Bu, Cu, Du, d, v, yd, sig, ysig, mu, w_init, w_true, start, sign,
                  normalised, update_first, every, out_w, out_y, stats):
    """One pass per run b: u = W^T [d_k, d_{k-1}], y = Gu u + yd, W += sign g x y, with
    d and v from row sig[b] and yd from row ysig[b] (runs may share their signals).
    With ``update_first`` (only for Du = 0) y(k) is read first, W updated, and then
    u(k) = W(k+1)^T xi(k) applied.

    stats[b] = (final abs(eps), max abs(eps), largest one-step relative growth of abs(eps) after
    start while abs(eps) > 1e-9 abs(eps_0), sum y^2 after start).
    """
    batch = sig.size
    n = d.shape[1]
    nu = Au.shape[0]
    n_out = out_w.shape[1]
    xu = np.empty(nu)
    xn = np.empty(nu)
    for b in range(batch):
        for i in range(nu):
            xu[i] = 0.0
        w0 = w_init[b, 0]
        w1 = w_init[b, 1]
        d_prev = 0.0
        v_prev = 0.0
        e0 = w_true[b, 0] - w0
        e1 = w_true[b, 1] - w1
        norm = np.sqrt(e0 * e0 + e1 * e1)
        floor = 1e-9 * norm      # below this |eps| is rounding noise, its growth meaningless
        max_norm = norm
        growth = -np.inf
        energy = 0.0
        j = 0
        s = sig[b]
        sy = ysig[b]
        for k in range(n):
            dk = d[s, k]
            vk = v[s, k]
            u = w0 * dk + w1 * d_prev
            y = yd[sy, k] if update_first else Du * u + yd[sy, k]
            for i in range(nu):
                y += Cu[i] * xu[i]
            if k >= start:
                g = mu[b]
                if normalised:
                    g = g / (vk * vk + v_prev * v_prev + 1e-300)
                w0 += sign * g * vk * y
                w1 += sign * g * v_prev * y
                e0 = w_true[b, 0] - w0
                e1 = w_true[b, 1] - w1
                new_norm = np.sqrt(e0 * e0 + e1 * e1)
                if norm > floor:
                    r = new_norm / norm - 1.0
                    if r > growth:
                        growth = r
                norm = new_norm
                if norm > max_norm:
                    max_norm = norm
                energy += y * y
            if update_first:
                u = w0 * dk + w1 * d_prev
            for i in range(nu):
                acc = Bu[i] * u
                for m in range(nu):
                    acc += Au[i, m] * xu[m]
                xn[i] = acc
            for i in range(nu):
                xu[i] = xn[i]
            d_prev = dk
            v_prev = vk
            if (k + 1) % every == 0 and j < n_out:
                out_w[b, j, 0] = w0
                out_w[b, j, 1] = w1
                out_y[b, j] = y
                j += 1
        stats[b, 0] = norm
        stats[b, 1] = max_norm
        stats[b, 2] = growth
        stats[b, 3] = energy


def simulate(Gu, Gd, d, v, mu, *, w_init=(0.0, 0.0), w_true=(0.0, 0.0), start=0,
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
    update_sign : -1 or +1
        -1 is this book's convention (see the module docstring); +1 the printed one.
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
        If False, return only the final taps and the statistics.
    signal_index : int array (runs,), optional
        Run b uses row ``signal_index[b]`` of ``d`` and ``v``, so that many runs (step
        sizes, initial taps) share one reference without copies; ``mu``, ``w_init``,
        ``w_true`` and ``noise`` then count runs.  Default: one run per row.

    Returns
    -------
    dict with 'w' (..., n_out, 2), 'y' (..., n_out), 'w_final' (..., 2) and 'stats'
    (..., 4): final abs(eps), max abs(eps), largest one-step relative growth of abs(eps),
    sum of y^2 after ``start``.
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
    if update_sign not in (-1, 1):
        raise ValueError(f"update_sign must be -1 or +1, got {update_sign!r}")
    _check_timing(Gu, update_first)
    every = int(every)
    if every < 1:
        raise ValueError(f"every must be an integer >= 1, got {every!r}")
    if not np.isclose(float(Gu.dt), float(Gd.dt)):
        raise ValueError(f"Gu and Gd must share one sampling period, got {Gu.dt} and {Gd.dt}")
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
    w0 = np.ascontiguousarray(np.broadcast_to(np.asarray(w_init, float), (batch, 2)))
    wt = np.ascontiguousarray(np.broadcast_to(np.asarray(w_true, float), (batch, 2)))
    Au, Bu, Cu, Du = ss_arrays(Gu)
    n_out = n // every if keep else 0
    out_w = np.empty((batch, n_out, 2))
    out_y = np.empty((batch, n_out))
    stats = np.empty((batch, 4))
    with np.errstate(over="ignore", invalid="ignore"):
        _fxlms_kernel(Au, Bu, Cu, Du, np.ascontiguousarray(d2), np.ascontiguousarray(v2),
                      np.ascontiguousarray(yd), sig.astype(np.int64), ysig.astype(np.int64),
                      mu_arr, w0, wt, int(start), float(update_sign), bool(normalised),
                      bool(update_first), every, out_w, out_y, stats)
    w_final = out_w[:, -1, :] if n_out else None
    result = {"w": out_w, "y": out_y, "stats": stats, "w_final": w_final}
    if single:
        result = {k: (None if val is None else val[0]) for k, val in result.items()}
    return result


def disturbance_output(Gd, d):
    """Gd d along the last axis (LTI, independent of the adaptation), from zero state."""
    b, a = tf_coefficients(Gd)
    return signal.lfilter(b, a, np.atleast_2d(finite_array("d", d, ndim=(1, 2))), axis=-1)


def filtered_reference(Gu_hat, d):
    """v^ = G^u d (Fig. 1), along the last axis, from zero state."""
    b, a = tf_coefficients(Gu_hat)
    out = signal.lfilter(b, a, np.atleast_2d(finite_array("d", d, ndim=(1, 2))), axis=-1)
    return out[0] if np.ndim(d) == 1 else out


def tf_coefficients(sys):
    """(b, a) of a discrete SISO system in powers of z^-1 (a[0] = 1, b padded to len(a))."""
    tf = control.tf(control.ss(sys))
    num = np.asarray(tf.num[0][0], float)
    den = np.asarray(tf.den[0][0], float)
    n = len(den)
    num = np.concatenate([np.zeros(n - len(num)), num])
    return num / den[0], den / den[0]


def ideal_filter(Gu, Gd):
    """The ideal compensator -Gd/Gu of (3) as (b, a) in powers of z^-1.

    Stable when Gu has no zeros outside the unit circle (true for the plant of section 4:
    its ZOH zero is at -0.78); the non-minimum-phase zero of Gd becomes a zero of the
    compensator, which is harmless.
    """
    b_u, a_u = tf_coefficients(Gu)
    b_d, a_d = tf_coefficients(Gd)
    num = -np.convolve(b_d, a_u)
    den = np.convolve(a_d, b_u)
    lead = 0
    while lead < len(den) - 1 and den[lead] == 0 and num[lead] == 0:
        lead += 1
    num, den = num[lead:], den[lead:]
    if np.any(np.abs(np.roots(den)) >= 1):
        raise ValueError("-Gd/Gu is unstable: Gu has a zero on or outside the unit circle")
    return num / den[0], den / den[0]


def tone(f_hz, Ts, n, phase=0.0, amplitude=1.0):
    """Harmonic disturbance d(k) = amplitude cos(2 pi f k Ts + phase)."""
    _omega_T(f_hz, Ts)
    return amplitude * np.cos(2 * np.pi * f_hz * Ts * np.arange(int(n)) + phase)


def chirp(f0_hz, f1_hz, duration_s, Ts):
    """Linear chirp cos(phase(t)) from f0 to f1 over duration_s, and its frequency track."""
    Ts = positive("Ts", Ts)
    duration_s = positive("duration_s", duration_s)
    below_nyquist("f0_hz", f0_hz, Ts)
    below_nyquist("f1_hz", f1_hz, Ts)
    t = np.arange(int(round(duration_s / Ts))) * Ts
    f = f0_hz + (f1_hz - f0_hz) * t / duration_s
    phase = 2 * np.pi * (f0_hz * t + 0.5 * (f1_hz - f0_hz) * t * t / duration_s)
    return np.cos(phase), f


@njit(cache=True)
def _transition_kernel(Au, Bu, Cu, Du, d, v, mu, normalised, sign, update_first=False):
    """Product M(n-1) ... M(1) of :func:`transition_matrix`, by explicit small loops
    (the matrices are 4 x 4 or 5 x 5, where a BLAS call costs more than the work)."""
    nu = Au.shape[0]
    m = 2 + nu
    Phi = np.eye(m)
    M = np.zeros((m, m))
    nxt = np.empty((m, m))
    for i in range(nu):
        for j in range(nu):
            M[2 + i, 2 + j] = Au[i, j]
    for k in range(1, d.size):
        x0, x1 = v[k], v[k - 1]
        g = mu / (x0 * x0 + x1 * x1) if normalised else mu
        sg = sign * g
        M[0, 0] = 1.0 + sg * Du * x0 * d[k]
        M[0, 1] = sg * Du * x0 * d[k - 1]
        M[1, 0] = sg * Du * x1 * d[k]
        M[1, 1] = 1.0 + sg * Du * x1 * d[k - 1]
        for j in range(nu):
            M[0, 2 + j] = sg * x0 * Cu[j]
            M[1, 2 + j] = sg * x1 * Cu[j]
            M[2 + j, 0] = Bu[j] * d[k]
            M[2 + j, 1] = Bu[j] * d[k - 1]
        if update_first:          # u(k) = W(k+1)^T xi adds s g (xi^T x) Bu Cu to Au (Du = 0)
            c = sg * (d[k] * x0 + d[k - 1] * x1)
            for i in range(nu):
                for j in range(nu):
                    M[2 + i, 2 + j] = Au[i, j] + c * Bu[i] * Cu[j]
        for i in range(m):
            for j in range(m):
                acc = 0.0
                for r in range(m):
                    acc += M[i, r] * Phi[r, j]
                nxt[i, j] = acc
        Phi, nxt = nxt, Phi
    return Phi


def transition_matrix(Gu, d, v, mu, *, normalised=False, update_sign=-1, update_first=False):
    """Exact one-pass transition of the homogeneous FXLMS loop along given d and v.

    With z = [W^, Gu state], one sample maps z(k+1) = M(k) z(k),
    M(k) = [[I + s g x Du xi^T, s g x Cu], [Bu xi^T, Au]] with xi = [d_k, d_{k-1}],
    x = [v_k, v_{k-1}], g = mu (or mu / x^T x).  Over one period of a periodic
    reference the product's spectral radius decides stability exactly (Floquet), no
    averaging involved.  ``d`` and ``v`` must include one sample before the window.
    With ``update_first`` (Du = 0) the lower-right block is Au + s g (xi^T x) Bu Cu.
    Compiled (numba); the plain matrix-product loop is the oracle in the tests.
    """
    d = finite_array("d", d, ndim=1)
    v = finite_array("v", v, ndim=1)
    if v.shape != d.shape:
        raise ValueError(f"v must have the shape of d {d.shape}, got {v.shape}")
    mu = positive("mu", mu)
    _check_timing(Gu, update_first)
    Au, Bu, Cu, Du = ss_arrays(Gu)
    return _transition_kernel(Au, Bu, Cu, Du, d, v, mu, bool(normalised), float(update_sign),
                              bool(update_first))


_FLOQUET_PHASE = 0.3
"""Reference phase [rad] of the tone behind the Floquet radius, shared by
:func:`floquet_radius`, :func:`exact_mu_limit` and :func:`convergence_map`."""


def _floquet_tone(Gu, Gu_hat, f_hz, Ts, phase=_FLOQUET_PHASE):
    """What the Floquet radius of a tone needs and does not depend on mu: the plant
    arrays, one period of d and v (with one sample before it), and the period."""
    from fractions import Fraction
    _omega_T(f_hz, Ts)
    period = Fraction(float(f_hz) * float(Ts)).limit_denominator(600).denominator
    k = np.arange(-1, period)
    d = np.cos(2 * np.pi * f_hz * Ts * k + phase)
    G = frequency_response(Gu_hat, f_hz)
    v = np.abs(G) * np.cos(2 * np.pi * f_hz * Ts * k + phase + np.angle(G))
    return ss_arrays(Gu), d, v, period


def _floquet_rho(tone_setup, mu, normalised, update_sign, update_first=False):
    (Au, Bu, Cu, Du), d, v, period = tone_setup
    Phi = _transition_kernel(Au, Bu, Cu, Du, d, v, mu, bool(normalised), float(update_sign),
                             bool(update_first))
    return float(np.max(np.abs(np.linalg.eigvals(Phi))) ** (1.0 / period))


def floquet_radius(Gu, Gu_hat, f_hz, Ts, mu, *, normalised=False, update_sign=-1,
                   update_first=False, phase=_FLOQUET_PHASE):
    """Per-sample spectral radius of the exact FXLMS loop for a tone at f_hz.

    Requires f_hz Ts rational with a period of at most 600 samples; the reference and
    its filtered version are taken in steady state.  < 1 means the adaptation
    converges (exactly, for the noise-free tone), > 1 that it diverges.
    """
    mu = positive("mu", mu)
    _check_timing(Gu, update_first)
    return _floquet_rho(_floquet_tone(Gu, Gu_hat, f_hz, Ts, phase), mu, normalised, update_sign,
                        update_first)


def eq28_floquet_radius(P, f_hz, Ts, mu, phase=_FLOQUET_PHASE):
    """Per-sample spectral radius of the paper's error model (13) with the normalised
    step of (28), g(k) = mu / x(k)^T x(k), multiplied over one period of a tone.

    The normalised counterpart of ``eq9_floquet_radius``: R(k) = I - g(k) x(k)
    {c0 x(k) + c1 x(k-1)}^T has the eigenvalues 1 and q2(k) = 1 - mu (c0 + c1 alpha)
    of (22)-(23); the product over a period decides whether the model (13) itself
    converges.  The tone's amplitude cancels, so it has none.
    """
    mu = positive("mu", mu)
    c0, c1 = two_tap(P, f_hz, Ts)
    from fractions import Fraction
    period = Fraction(float(f_hz) * float(Ts)).limit_denominator(600).denominator
    v = np.cos(_omega_T(f_hz, Ts) * np.arange(-2, period) + float(phase))
    Phi = np.eye(2)
    for k in range(2, period + 2):
        x, x1 = v[[k, k - 1]], v[[k - 1, k - 2]]
        Phi = (np.eye(2) - mu / (x @ x) * np.outer(x, c0 * x + c1 * x1)) @ Phi
    return float(np.max(np.abs(np.linalg.eigvals(Phi))) ** (1.0 / period))

def model_for_ratio(Gu, P, f_hz, Ts):
    """A 2-tap FIR model G^u = g0 + g1 q^-1 with Gu/G^u = P exactly at f_hz.

    Lets a study place P anywhere in the complex plane without designing a plant model;
    only the value at the excitation frequency matters for a pure tone.
    """
    P = complex(P)
    if not np.isfinite(P) or P == 0:
        raise ValueError(f"P must be a finite nonzero complex number, got {P!r}")
    return two_tap(frequency_response(Gu, f_hz) / P, f_hz, Ts)


def ratio_model(Gu, P, f_hz, Ts):
    """:func:`model_for_ratio` as a ``control.StateSpace`` (dt=Ts), ready for simulation."""
    g = model_for_ratio(Gu, P, f_hz, Ts)
    return control.ss(control.tf(list(g), [1.0, 0.0], Ts))


def exact_mu_limit(Gu, Gu_hat, f_hz, Ts, *, normalised=False, update_first=False, lo=1e-5,
                   hi=1e3, iterations=50):
    """Largest step size for which the exact (Floquet) radius at f_hz stays below 1.

    Bisection in log mu, assuming stability for small steps (returns 0.0 if even ``lo``
    is unstable, ``hi`` if ``hi`` is still stable).  Units of mu are those of
    :func:`simulate` (normalised or not).
    """
    lo, hi = positive("lo", lo), positive("hi", hi)
    if hi <= lo:
        raise ValueError(f"hi must exceed lo, got lo={lo:g}, hi={hi:g}")
    _check_timing(Gu, update_first)
    setup = _floquet_tone(Gu, Gu_hat, f_hz, Ts)

    def unstable(mu):
        return _floquet_rho(setup, mu, normalised, -1, update_first) >= 1.0
    if unstable(lo):
        return 0.0
    if not unstable(hi):
        return hi
    for _ in range(int(iterations)):
        mid = np.sqrt(lo * hi)
        if unstable(mid):
            hi = mid
        else:
            lo = mid
    return float(lo)


def eq9_floquet_radius(P, f_hz, Ts, mu, V=1.0, phase=_FLOQUET_PHASE):
    """Per-sample spectral radius of the paper's error model (9)-(10), not averaged.

    eps(k+1) = [I - mu x(k) p(k)^T] eps(k) with p(k) = c0 x(k) + c1 x(k-1), (c0, c1) of
    P by (10)-(12), x(k) = [v_k, v_{k-1}] of a tone of amplitude V: the per-sample
    matrices of (13), multiplied over one period (Floquet).  P acts on x while eps is
    held (the step from (8) to (9)), so unlike :func:`floquet_radius` the plant has no
    memory; unlike the averaged (14) the variation within a period is kept.
    """
    mu, V = positive("mu", mu), positive("V", V)
    c0, c1 = two_tap(P, f_hz, Ts)
    from fractions import Fraction
    period = Fraction(float(f_hz) * float(Ts)).limit_denominator(600).denominator
    v = V * np.cos(_omega_T(f_hz, Ts) * np.arange(-2, period) + phase)
    Phi = np.eye(2)
    for k in range(2, period + 2):
        x, x1 = v[[k, k - 1]], v[[k - 1, k - 2]]
        Phi = (np.eye(2) - mu * np.outer(x, c0 * x + c1 * x1)) @ Phi
    return float(np.max(np.abs(np.linalg.eigvals(Phi))) ** (1.0 / period))


def eq9_mu_limit(P, f_hz, Ts, V=1.0, lo=1e-5, hi=1e3, iterations=50):
    """Largest mu with :func:`eq9_floquet_radius` below 1 (bisection in log mu, as
    :func:`exact_mu_limit`): the step-size limit of (9)-(10) without averaging."""
    lo, hi = positive("lo", lo), positive("hi", hi)
    if hi <= lo:
        raise ValueError(f"hi must exceed lo, got lo={lo:g}, hi={hi:g}")
    unstable = lambda mu: eq9_floquet_radius(P, f_hz, Ts, mu, V) >= 1.0
    if unstable(lo):
        return 0.0
    if not unstable(hi):
        return hi
    for _ in range(int(iterations)):
        mid = np.sqrt(lo * hi)
        lo, hi = (lo, mid) if unstable(mid) else (mid, hi)
    return float(lo)


def floquet_radii(Gu, Gu_hat, f_hz, Ts, mus, *, normalised=False, update_first=False):
    """:func:`floquet_radius` for many step sizes at once (the tone set up once).

    Returns an array of per-sample radii of the exact loop, one per entry of ``mus``.
    """
    mus = positive_array("mus", mus)
    _check_timing(Gu, update_first)
    setup = _floquet_tone(Gu, Gu_hat, f_hz, Ts)
    return np.array([_floquet_rho(setup, float(m), normalised, -1, update_first)
                     for m in np.ravel(mus)]).reshape(np.shape(mus))


def exact_mu_limit_scan(Gu, Gu_hat, f_hz, Ts, *, normalised=False, update_first=False,
                        lo=1e-3, hi=1e2, points=400, iterations=40):
    """The first step size at which the exact (Floquet) radius at f_hz reaches 1.

    :func:`exact_mu_limit` bisects between ``lo`` and ``hi`` and so assumes a single
    crossing; the stable set in mu need not be an interval (a stable window above the
    first crossing, 're-entry').  Here the radius is evaluated at ``points`` log-spaced
    step sizes from lo to hi, and the first unstable one is refined by bisection against
    its stable neighbour.  Returns 0.0 if ``lo`` is unstable, ``hi`` if no grid point
    is.  An unstable window narrower than the grid spacing (2.9 % by default) can
    still be missed.
    """
    lo, hi = positive("lo", lo), positive("hi", hi)
    if hi <= lo:
        raise ValueError(f"hi must exceed lo, got lo={lo:g}, hi={hi:g}")
    if int(points) != points or points < 2:
        raise ValueError(f"points must be an integer >= 2, got {points!r}")
    _check_timing(Gu, update_first)
    setup = _floquet_tone(Gu, Gu_hat, f_hz, Ts)
    unstable = lambda mu: _floquet_rho(setup, mu, normalised, -1, update_first) >= 1.0
    grid = np.geomspace(lo, hi, int(points))
    bad = next((i for i, mu in enumerate(grid) if unstable(mu)), None)
    if bad is None:
        return float(hi)
    if bad == 0:
        return 0.0
    a, b = grid[bad - 1], grid[bad]
    for _ in range(int(iterations)):
        mid = np.sqrt(a * b)
        a, b = (a, mid) if unstable(mid) else (mid, b)
    return float(a)


def convergence_time_s(eps_norm, Ts, level=0.02):
    """Time [s] after which abs(eps) stays at or below ``level`` times its first value."""
    eps_norm = finite_array("eps_norm", eps_norm, ndim=1)
    level = in_range("level", level, 0.0, 1.0, low_open=True, high_open=True)
    above = np.nonzero(eps_norm > level * eps_norm[0])[0]
    return (above[-1] + 1) * positive("Ts", Ts) if above.size else 0.0


def growth_steps(eps_norm, tol=1e-3, floor=1e-6):
    """Number of samples at which abs(eps) grew by more than ``tol`` (relative), counting
    only while abs(eps) is above ``floor`` (below it, rounding noise)."""
    eps_norm = finite_array("eps_norm", eps_norm, ndim=1)
    tol = in_range("tol", tol, 0.0, np.inf)
    rel = np.diff(eps_norm) / eps_norm[:-1]
    return int(np.sum((rel > tol) & (eps_norm[:-1] > floor)))


CONVERGES_MONOTONICALLY, CONVERGES_WITH_GROWTH, UNDECIDED, DIVERGES = 0, 1, 2, 3
"""Classes of a simulated run used by :func:`convergence_map`."""


def classify(stats, growth_tol=1e-3, converged=0.1):
    """Class of each run from :func:`simulate` statistics, relative to abs(eps(0)) = 1.

    Converged: final abs(eps) < ``converged``; monotone if no step grew abs(eps) by more than
    ``growth_tol`` (relative).  Diverged: final abs(eps) > 1 or not finite.  Otherwise
    undecided (too slow to tell within the record).
    """
    final, growth = stats[..., 0], stats[..., 2]
    out = np.full(final.shape, UNDECIDED)
    conv = np.isfinite(final) & (final < converged)
    out[conv & (growth <= growth_tol)] = CONVERGES_MONOTONICALLY
    out[conv & (growth > growth_tol)] = CONVERGES_WITH_GROWTH
    out[~np.isfinite(final) | (final > 1.0)] = DIVERGES
    return out


def convergence_map(Gu, Gd, f_hz, Ts, phases_deg, mu_v2, *, magnitude=1.0, seeds=8,
                    n=2000, start=200, normalised=False, update_first=False):
    """Simulate FXLMS over a grid of angle P (deg) and mu V^2, several seeds each.

    Each seed draws the disturbance phase and the direction of the initial error
    (abs(eps(0)) = 1).  Returns a dict with 'cls' (n_phase, n_mu, seeds) classes,
    'stats', the grid, 'V' and the exact per-sample Floquet radius 'rho' (n_phase, n_mu).
    For ``normalised=True`` the step size axis is mu itself (28) rather than mu V^2.
    """
    phases = finite_array("phases_deg", phases_deg, ndim=1)
    mus = finite_array("mu_v2", mu_v2, ndim=1)
    if np.any(mus <= 0):
        raise ValueError("mu_v2 must contain only step sizes > 0")
    if int(seeds) < 1:
        raise ValueError(f"seeds must be an integer >= 1, got {seeds!r}")
    rng = np.random.default_rng(0)
    W = np.array(ideal_compensator(Gu, Gd, f_hz, Ts))
    V = float(magnitude and abs(frequency_response(Gu, f_hz)) / magnitude)
    mu_sim = mus if normalised else mus / V**2        # the step sizes simulate() takes
    rows_d, rows_v, rows_w0 = [], [], []             # one signal per (angle, seed)
    rho = np.empty((phases.size, mus.size))
    for i, ang in enumerate(phases):
        P = magnitude * np.exp(1j * np.radians(ang))
        g = model_for_ratio(Gu, P, f_hz, Ts)
        setup = _floquet_tone(Gu, ratio_model(Gu, P, f_hz, Ts), f_hz, Ts)
        rho[i] = [_floquet_rho(setup, mu, normalised, -1, update_first) for mu in mu_sim]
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
        res = simulate(Gu, Gd, np.array(rows_d), np.array(rows_v), np.tile(mu_sim, len(rows_d)),
                       w_init=np.repeat(rows_w0, mus.size, axis=0), w_true=W, start=start,
                       normalised=normalised, update_first=update_first, keep=False,
                       signal_index=index)
    stats = res["stats"].reshape(phases.size, seeds, mus.size, 4).transpose(0, 2, 1, 3)
    return {"cls": classify(stats), "stats": stats, "phases_deg": phases, "mu_v2": mus,
            "V": V, "rho": rho, "W": W}


# --- fitting a compensator to tracked frequency-response points --------------------------

def fit_fir(f_hz, H, order, Ts):
    """Least-squares FIR h_0..h_order with sum h_m e^{-j m w T} ~ H(f) (complex LS)."""
    wT = _omega_T(f_hz, Ts)
    order = int(order)
    if order < 0:
        raise ValueError(f"order must be >= 0, got {order}")
    if np.shape(H) != np.shape(wT):
        raise ValueError(f"H must have the shape of f_hz {np.shape(wT)}, got {np.shape(H)}")
    E = np.exp(-1j * np.outer(wT, np.arange(order + 1)))
    A = np.vstack([E.real, E.imag])
    rhs = np.concatenate([np.real(H), np.imag(H)])
    h, *_ = np.linalg.lstsq(A, rhs, rcond=None)
    return h


def fit_iir(f_hz, H, nb, na, Ts, iterations=10):
    """IIR B(z^-1)/A(z^-1) fitted to H(f) by iterated linearised least squares.

    Levy's linearisation B - H A ~ 0 with a[0] = 1, re-weighted by 1/abs(A) (Steiglitz-
    McBride style).  Returns (b, a) in powers of z^-1.
    """
    wT = _omega_T(f_hz, Ts)
    H = np.asarray(H, complex)
    if int(nb) < 0 or int(na) < 0:
        raise ValueError(f"nb and na must be integers >= 0, got nb={nb!r}, na={na!r}")
    if H.shape != np.shape(wT):
        raise ValueError(f"H must have the shape of f_hz {np.shape(wT)}, got {H.shape}")
    Eb = np.exp(-1j * np.outer(wT, np.arange(nb + 1)))
    Ea = np.exp(-1j * np.outer(wT, np.arange(1, na + 1)))
    weight = np.ones_like(wT)
    for _ in range(int(iterations)):
        M = np.hstack([Eb, -H[:, None] * Ea]) * weight[:, None]
        rhs = H * weight
        sol, *_ = np.linalg.lstsq(np.vstack([M.real, M.imag]),
                                  np.concatenate([rhs.real, rhs.imag]), rcond=None)
        b, a = sol[: nb + 1], np.concatenate([[1.0], sol[nb + 1:]])
        weight = 1 / np.abs(np.polyval(a[::-1], np.exp(-1j * wT)))
    return b, a


def response(b, a, f_hz, Ts):
    """Frequency response of (b, a) in powers of z^-1 at f_hz (below Nyquist)."""
    _omega_T(f_hz, Ts)
    return notch.response(b, a, f_hz, Ts)

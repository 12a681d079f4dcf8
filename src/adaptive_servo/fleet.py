"""Many drives at once: the loop of :mod:`adaptive_servo.hdd` vectorised over a fleet.

Every drive has its own pair of resonance modes; controller, sampling and delay are
shared.  Plant responses are computed exactly (ZOH with the computation delay) from a
partial-fraction expansion of model (5), so 10,000 drives cost a few array operations
instead of 10,000 state-space objects; closed-loop stability comes from the eigenvalues
of the assembled closed-loop matrices, batched.
"""

from dataclasses import dataclass

import numpy as np

from . import correction, hdd, notch, paper
from ._checks import finite, finite_array, in_range
from .lti import filter_response, response_hz


def _mode_arrays(f1_hz, f2_hz, xi1, xi2, Ts):
    """Validated (f1, f2) arrays of one length, below Nyquist, with positive dampings."""
    f1 = finite_array("f1_hz", f1_hz, ndim=1)
    f2 = finite_array("f2_hz", f2_hz, ndim=1)
    for name, arr in (("f2_hz", f2), ("xi1", np.broadcast_to(xi1, f1.shape)),
                      ("xi2", np.broadcast_to(xi2, f1.shape))):
        if np.shape(arr) != f1.shape:
            raise ValueError(f"{name} must have the shape of f1_hz {f1.shape}, got {np.shape(arr)}")
    nyq = 0.5 / Ts
    for name, arr in (("f1_hz", f1), ("f2_hz", f2)):
        if np.any(arr <= 0) or np.any(arr >= nyq):
            raise ValueError(f"{name} must lie in (0, {nyq:g}) Hz")
    for name, arr in (("xi1", xi1), ("xi2", xi2)):
        if np.any(~np.isfinite(np.asarray(arr, float))) or np.any(np.asarray(arr, float) <= 0):
            raise ValueError(f"{name} must be > 0 (mode damping)")
    return f1, f2


def plant_response(f1_hz, f2_hz, xi1, xi2, f_hz, Ka=paper.KA, Ts=paper.TS, Td=paper.TD):
    """P(e^{j w Ts}) of model (5) for many drives: arrays (drives,) -> (drives, len(f_hz)).

    P(s) = Ka/s^2 M1(s) M2(s) in partial fractions, each term sampled exactly with the
    ZOH and the delay Td (:func:`adaptive_servo.population.response`), so the result
    equals ``hdd.plant`` (tested).
    """
    from . import population
    f1_hz, f2_hz = _mode_arrays(f1_hz, f2_hz, xi1, xi2, Ts)
    damping = np.column_stack([np.broadcast_to(xi1, f1_hz.shape), np.broadcast_to(xi2, f1_hz.shape)])
    plants = population.from_product(np.column_stack([f1_hz, f2_hz]), damping, Ka, Ts, Td)
    return population.response(plants, finite_array("f_hz", f_hz, ndim=1))


def _continuous_actuator(f1_hz, f2_hz, xi1, xi2, Ka):
    """Batched continuous model (5): states (p2, p2', p1, p1', x, v), input u, output x."""
    n = len(f1_hz)
    w1, w2 = 2 * np.pi * np.asarray(f1_hz, float), 2 * np.pi * np.asarray(f2_hz, float)
    A = np.zeros((n, 6, 6))
    A[:, 0, 1] = 1
    A[:, 1, 0] = -w2**2
    A[:, 1, 1] = -2 * np.asarray(xi2) * w2
    A[:, 2, 3] = 1
    A[:, 3, 2] = -w1**2
    A[:, 3, 3] = -2 * np.asarray(xi1) * w1
    A[:, 3, 0] = w1**2
    A[:, 5, 2] = Ka
    A[:, 4, 5] = 1
    Bv = np.zeros((n, 6))
    Bv[:, 1] = w2**2
    return A, Bv


def _expm(M, order=18):
    """Matrix exponential of a batch of small matrices (n, m, m), vectorised.

    Scaling and squaring: M / 2^s has norm <= 1/2, where the Taylor series of the given
    order is exact to below double precision (0.5^19 / 19! ~ 2e-23), then s squarings.
    """
    norm = np.max(np.abs(M).sum(axis=-1), axis=-1).max(initial=0.0)
    s = max(0, int(np.ceil(np.log2(norm / 0.5)))) if norm > 0.5 else 0
    X = M / 2.0**s
    E = np.broadcast_to(np.eye(M.shape[-1]), M.shape).copy()
    term = E.copy()
    for k in range(1, order + 1):
        term = term @ X / k
        E += term
    for _ in range(s):
        E = E @ E
    return E


def _zoh_pairs(A, Bv, tau):
    n, m = A.shape[0], A.shape[1]
    M = np.zeros((n, m + 1, m + 1))
    M[:, :m, :m] = A * tau
    M[:, :m, m] = Bv * tau
    E = _expm(M)
    return E[:, :m, :m], E[:, :m, m]


def _notch_ss(b, a):
    """Controllable canonical form of a biquad in powers of z^-1 (batched over drives)."""
    b = np.asarray(b, float)
    a = np.asarray(a, float)
    n = b.shape[0]
    A = np.zeros((n, 2, 2))
    A[:, 0, :] = -a[:, 1:]
    A[:, 1, 0] = 1
    Bv = np.zeros((n, 2))
    Bv[:, 0] = 1
    Cv = b[:, 1:] - b[:, :1] * a[:, 1:]
    return A, Bv, Cv, b[:, 0]


def closed_loop_system(f1_hz, f2_hz, xi1, xi2, notches=(), Ka=paper.KA, Ts=paper.TS, Td=paper.TD,
                       estimator_model="derived"):
    """Closed-loop state-space matrices of each drive, batched.

    ``estimator_model`` selects the controller's form of eq. (2) (see
    :func:`adaptive_servo.hdd.controller`: "derived" or "printed").

    State: plant (6), previous plant input (1), controller (4), notch states (2 each).
    Inputs: excitation e added to the plant input after the notches, and output noise d
    added to the measured position.  Returns (M, Be, Bd, Cp, Dp) with
    z(k+1) = M z(k) + Be e(k) + Bd d(k) and PES(k) = Cp z(k) + Dp d(k).
    """
    f1_hz, f2_hz = _mode_arrays(f1_hz, f2_hz, xi1, xi2, Ts)
    return _assemble(_sampled_plant(f1_hz, f2_hz, xi1, xi2, Ka, Ts, Td), notches, Ka, Ts, Td,
                     estimator_model)


def _sampled_plant(f1_hz, f2_hz, xi1, xi2, Ka, Ts, Td):
    """(Phi, G0, G1) of each drive's plant (5) sampled with ZOH and delay Td, eq. (2)."""
    A, Bv = _continuous_actuator(f1_hz, f2_hz, xi1, xi2, Ka)
    Phi, _ = _zoh_pairs(A, Bv, Ts)
    Phi_rest, G0 = _zoh_pairs(A, Bv, Ts - Td)
    _, Gd = _zoh_pairs(A, Bv, Td)
    return Phi, G0, np.einsum("nij,nj->ni", Phi_rest, Gd)


def _assemble(sampled, notches, Ka, Ts, Td, estimator_model):
    """Closed-loop matrices (see :func:`closed_loop_system`) from the sampled plants."""
    Phi, G0, G1 = sampled
    n = Phi.shape[0]
    Cy = np.zeros(6)
    Cy[4] = 1.0
    ctrl = hdd.controller(Ts=Ts, Td=Td, Ka=Ka, estimator_model=estimator_model)
    Ac, Bc, Cc, Dc = (np.asarray(m, float) for m in (ctrl.A, ctrl.B, ctrl.C, ctrl.D))
    blocks = [_notch_ss(np.broadcast_to(b, (n, 3)), np.broadcast_to(a, (n, 3))) for b, a in notches]
    size = 11 + 2 * len(blocks)
    M = np.zeros((n, size, size))
    # u = U z + Ud d: controller output through the notch chain (pes = -Cy x - d)
    U = np.zeros((n, size))
    U[:, 7:11] = Cc[0]
    U[:, :6] = -Dc[0, 0] * Cy
    Ud = np.full(n, -Dc[0, 0])
    Bd = np.zeros((n, size))
    Bd[:, 7:11] = -Bc[:, 0]
    for k, (An, Bn, Cn, Dn) in enumerate(blocks):
        idx = slice(11 + 2 * k, 13 + 2 * k)
        M[:, idx, idx] = An
        M[:, idx, :] += Bn[:, :, None] * U[:, None, :]
        Bd[:, idx] += Bn * Ud[:, None]
        U = U * Dn[:, None]
        Ud = Ud * Dn
        U[:, idx] += Cn
    # plant with delay state s = u_{k-1} + e_{k-1}
    M[:, :6, :6] += Phi
    M[:, :6, 6] += G1
    M[:, :6, :] += G0[:, :, None] * U[:, None, :]
    M[:, 6, :] = U
    Be = np.zeros((n, size))
    Be[:, :6] = G0
    Be[:, 6] = 1.0
    Bd[:, :6] += G0 * Ud[:, None]
    Bd[:, 6] += Ud
    M[:, 7:11, 7:11] += Ac
    M[:, 7:11, :6] += -Bc[:, 0][None, :, None] * Cy[None, None, :]
    Cp = np.zeros((n, size))
    Cp[:, :6] = -Cy
    return M, Be, Bd, Cp, np.full(n, -1.0)


def closed_loop_radius(f1_hz, f2_hz, xi1, xi2, notches=(), Ka=paper.KA, Ts=paper.TS, Td=paper.TD,
                       estimator_model="derived"):
    """Spectral radius of the closed loop of each drive (< 1: stable).

    ``notches``: sequence of (b, a) pairs, each b and a of shape (drives, 3) or (3,);
    ``estimator_model``: the controller's form of eq. (2), "derived" or "printed".
    """
    M = closed_loop_system(f1_hz, f2_hz, xi1, xi2, notches, Ka, Ts, Td, estimator_model)[0]
    return _radius(M)


def _radius(M):
    return np.max(np.abs(np.linalg.eigvals(M)), axis=1)


def loop_metrics(L, f_hz):
    """Crossover [Hz], phase margin [deg] and gain margin above crossover [dB] of each row
    of sampled loop gains L (drives, len(f_hz)), by interpolation on the grid."""
    f = finite_array("f_hz", f_hz, ndim=1)
    L = np.asarray(L, complex)
    if L.ndim != 2 or L.shape[1] != f.size:
        raise ValueError(f"L must have shape (drives, {f.size}), got {L.shape}")
    mag = np.log(np.abs(L))
    n = L.shape[0]
    fc = np.full(n, np.nan)
    pm = np.full(n, np.nan)
    gm = np.full(n, np.inf)
    down = (mag[:, :-1] > 0) & (mag[:, 1:] <= 0)
    first = np.where(down.any(axis=1), down.argmax(axis=1), -1)
    rows = np.nonzero(first >= 0)[0]
    i = first[rows]
    t = mag[rows, i] / (mag[rows, i] - mag[rows, i + 1])
    fc[rows] = f[i] + t * (f[i + 1] - f[i])
    Lc = L[rows, i] + t * (L[rows, i + 1] - L[rows, i])
    pm[rows] = np.degrees(np.angle(-Lc))
    negL = -L
    im = np.imag(negL)
    cross = (np.sign(im[:, :-1]) != np.sign(im[:, 1:])) & (np.real(negL[:, :-1]) > 0)
    cross &= f[None, :-1] > fc[:, None]
    g = -20 * np.log10(np.abs(L[:, :-1]))
    g = np.where(cross, g, np.inf)
    gm = g.min(axis=1)
    return fc, pm, gm


def controller_response(f_hz, Ts=paper.TS, Td=paper.TD, estimator_model="derived"):
    """C(e^{j w Ts}) of the paper's controller (3)/(4) on a grid; ``estimator_model``
    is the form of eq. (2) its estimator uses ("derived" or "printed")."""
    return response_hz(hdd.controller(Ts=Ts, Td=Td, estimator_model=estimator_model), f_hz)


def notches_from_lambda(lam, depth_db=paper.NOTCH_DEPTH_DB, xi=paper.NOTCH_XI, Ts=paper.TS):
    """(b, a) arrays (drives, 3) of the notches (61) for an array of lambda*."""
    pairs = [notch.from_lambda(float(l), Ts, depth_db, xi) for l in np.atleast_1d(lam)]
    return np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])


# --- a drawn fleet and the notch strategies evaluated on it ------------------------------

@dataclass(frozen=True)
class Fleet:
    """A population of drives: each drive's two modes (frequency [Hz], damping) and its
    operating temperature [deg C].  Arrays of one length (the number of drives)."""

    f1_hz: np.ndarray
    f2_hz: np.ndarray
    xi1: np.ndarray
    xi2: np.ndarray
    temp_c: np.ndarray

    def __len__(self):
        return self.f1_hz.size

    def subset(self, n):
        """The first ``n`` drives (the draws are independent, so this is a smaller fleet)."""
        n = int(in_range("n", n, 1, len(self)))
        return Fleet(*(getattr(self, k)[:n] for k in ("f1_hz", "f2_hz", "xi1", "xi2", "temp_c")))

    @property
    def modes(self):
        """(f1_hz, f2_hz, xi1, xi2), the arguments of :func:`plant_response`."""
        return self.f1_hz, self.f2_hz, self.xi1, self.xi2


def draw(n, seed=0, spread=0.1, temp_range_c=(0.0, 60.0), temp_coeff=-0.001,
         damping=(0.015, 0.045), nominal_hz=(paper.MODE1_HZ_ESTIMATED, paper.MODE2_HZ_ESTIMATED),
         ref_temp_c=25.0):
    """Draw a fleet of model (5) drives (the Part III study's assumptions; the paper gives
    no spread).

    f_i = f_nom,i (1 + m_i)(1 + temp_coeff (T - ref_temp_c)) with m_i uniform in
    [-spread, spread], independent for the two modes; T uniform in ``temp_range_c``;
    dampings uniform in ``damping``.  Draw order: T, m_1, m_2, xi_1, xi_2 from
    ``numpy.random.default_rng(seed)``, so a fleet drawn with other spreads or dampings
    keeps the same random numbers.
    """
    n = int(in_range("n", n, 1, 10**7))
    spread = in_range("spread", spread, 0.0, 0.5)
    t_lo, t_hi = (finite(f"temp_range_c[{i}]", t) for i, t in enumerate(temp_range_c))
    d_lo, d_hi = (finite(f"damping[{i}]", d) for i, d in enumerate(damping))
    if not t_lo <= t_hi:
        raise ValueError(f"temp_range_c must be (low, high) with low <= high, got {temp_range_c!r}")
    if not 0 < d_lo <= d_hi < 1:
        raise ValueError(f"damping must be (low, high) with 0 < low <= high < 1, got {damping!r}")
    temp_coeff = in_range("temp_coeff", temp_coeff, -0.01, 0.01)
    rng = np.random.default_rng(seed)
    temp = rng.uniform(t_lo, t_hi, n)
    drift = 1 + temp_coeff * (temp - ref_temp_c)
    f1 = nominal_hz[0] * (1 + rng.uniform(-spread, spread, n)) * drift
    f2 = nominal_hz[1] * (1 + rng.uniform(-spread, spread, n)) * drift
    xi1 = rng.uniform(d_lo, d_hi, n)
    xi2 = rng.uniform(d_lo, d_hi, n)
    _mode_arrays(f1, f2, xi1, xi2, paper.TS)
    return Fleet(f1, f2, xi1, xi2, temp)


def tone_estimates(drives, tones_hz, bpf, estimator_model="derived", Ts=paper.TS):
    """Both estimators of each drive's mode from a noise-free closed-loop tone experiment.

    The paper's lambda* (21) weights the tones (10) by abs(P S)^2 abs(H_BPF)^2 (the
    steady state (11) through the band-pass filter (12)); the corrected estimator
    (:func:`adaptive_servo.correction.corrected_estimate_hz`, noise-free, so P is
    recovered exactly) locates the peak of abs(w^2 P) on the tone grid.  A peak at an end
    of the grid is no estimate; there the corrected estimator falls back to lambda*.

    Returns (lambda_star, corrected_hz, interior) arrays of shape (drives,).
    """
    from . import estimator
    tones = finite_array("tones_hz", tones_hz, ndim=1)
    P = plant_response(*drives.modes, tones, Ts=Ts)
    C = controller_response(tones, Ts=Ts, estimator_model=estimator_model)
    amp = np.abs(P / (1 + C * P)) * np.abs(filter_response(*bpf, tones, Ts))
    cosw = np.cos(2 * np.pi * tones * Ts)
    lam = (amp**2 @ cosw) / (amp**2).sum(axis=1)
    peak, interior = correction.parabolic_peak(tones, np.log(np.abs(P) * (2 * np.pi * tones) ** 2))
    peak = np.where(interior, peak, estimator.frequency_hz(lam, Ts))
    return lam, peak, interior


def fixed_notches(n, f_hz, xi, depth_db=paper.NOTCH_DEPTH_DB, Ts=paper.TS):
    """The same notch (9) for ``n`` drives: (b, a) arrays of shape (n, 3)."""
    b, a = notch.design(f_hz, Ts, depth_db, xi)
    n = int(in_range("n", n, 1, 10**7))
    return np.broadcast_to(b, (n, 3)), np.broadcast_to(a, (n, 3))


def evaluate(drives, strategies, f_hz, estimator_model="derived", chunk=1000, Ts=paper.TS):
    """Loop metrics of every drive under every notch strategy.

    ``strategies`` maps a name to a sequence of (b, a) notch arrays of shape (drives, 3).
    Each drive's plant response on the grid ``f_hz`` is computed once and shared by the
    strategies.  Returns {name: {"fc", "pm", "gm", "peak1", "peak2", "stable"}}: crossover
    [Hz], phase margin [deg], gain margin [dB] (:func:`loop_metrics`), the largest loop
    gain [dB] within 3 % of each mode, and closed-loop stability (:func:`closed_loop_radius`).
    """
    f = finite_array("f_hz", f_hz, ndim=1)
    chunk = int(in_range("chunk", chunk, 1, 10**6))
    n = len(drives)
    C = controller_response(f, Ts=Ts, estimator_model=estimator_model)
    keys = ("fc", "pm", "gm", "peak1", "peak2")
    out = {name: {k: np.empty(n) for k in keys} for name in strategies}
    for lo in range(0, n, chunk):
        sl = slice(lo, lo + chunk)
        f1, f2, xi1, xi2 = (m[sl] for m in drives.modes)
        PC = C * plant_response(f1, f2, xi1, xi2, f, Ts=Ts)
        near = [np.abs(f[None, :] / fm[:, None] - 1) < 0.03 for fm in (f1, f2)]
        for name, pairs in strategies.items():
            L = PC
            for b, a in pairs:
                L = L * filter_response(b[sl], a[sl], f, Ts)
            r = out[name]
            r["fc"][sl], r["pm"][sl], r["gm"][sl] = loop_metrics(L, f)
            g = 20 * np.log10(np.abs(L))
            r["peak1"][sl], r["peak2"][sl] = (np.where(m, g, -np.inf).max(axis=1) for m in near)
    sampled = _sampled_plant(*_mode_arrays(*drives.modes, Ts), drives.xi1, drives.xi2,
                             paper.KA, Ts, paper.TD)
    for name, pairs in strategies.items():
        M = _assemble(sampled, list(pairs), paper.KA, Ts, paper.TD, estimator_model)[0]
        out[name]["stable"] = _radius(M) < 1
    return out


def margin_loss(result, gm_min_db=3.0, pm_min_deg=30.0):
    """Drives that lose margin: unstable, or gain margin below ``gm_min_db``, or phase
    margin below ``pm_min_deg`` (boolean array; ``result`` is one entry of :func:`evaluate`)."""
    gm_min_db = finite("gm_min_db", gm_min_db)
    pm_min_deg = in_range("pm_min_deg", pm_min_deg, 0.0, 90.0)
    return ~result["stable"] | (result["gm"] < gm_min_db) | (result["pm"] < pm_min_deg)

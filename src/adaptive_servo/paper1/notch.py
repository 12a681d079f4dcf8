"""Digital notch filters of Kang & Kim (2003), eqs. (6)-(9) and (60)-(61).

A notch is returned as ``(b, a)``, coefficients in powers of z^-1 with ``a[0] = 1``, the
form ``scipy.signal.lfilter``/``freqz`` take.  The depth is given in dB
(``depth_db < 0``): the paper's constant a of (6) is ``10**(depth_db/20)``.
"""

import numpy as np
import control

from ..base.checks import below_nyquist, count, finite, finite_array, in_range, positive
from ..core.lti import filter_response

__all__ = [
    "depth_factor", "continuous", "prewarped_omega", "design", "from_lambda",
    "coefficients_61", "xi_from_coefficients", "phase_loss_deg", "width_hz",
    "band_edges_hz", "xi_to_cover"
]


def depth_factor(depth_db):
    """The notch's depth as a gain ratio, 10^(depth_db/20), for depth_db < 0."""
    depth_db = finite("depth_db", depth_db)
    if depth_db >= 0:
        raise ValueError(f"depth_db must be < 0 dB (a notch attenuates), got {depth_db!r}")
    return 10.0 ** (depth_db / 20.0)


def continuous(f_hz, depth_db, xi):
    """Continuous notch, eq. (6): (s^2 + 2 xi a wc s + wc^2) / (s^2 + 2 xi wc s + wc^2).

    ``f_hz`` centre frequency [Hz], ``depth_db`` gain at the centre [dB] (a = 10^(depth/20)),
    ``xi`` > 0 the damping that sets the width.  Returns a ``control.TransferFunction``.
    """
    f_hz = positive("f_hz", f_hz)
    a = depth_factor(depth_db)
    xi = positive("xi", xi)
    wc = 2 * np.pi * f_hz
    return control.tf([1.0, 2 * xi * a * wc, wc * wc], [1.0, 2 * xi * wc, wc * wc])


def prewarped_omega(f_hz, Ts):
    """Omega_c = tan(wc Ts / 2), eq. (8b), dimensionless."""
    Ts = positive("Ts", Ts)
    f_hz = below_nyquist("f_hz", f_hz, Ts)
    return float(np.tan(np.pi * f_hz * Ts))


def _coefficients(omega, depth, xi):
    """(b, a) of eq. (9b) from the prewarped Omega_c, depth factor a and damping xi."""
    den = 1 + 2 * xi * omega + omega**2
    b = np.array([1 + 2 * xi * depth * omega + omega**2, 2 * (omega**2 - 1),
                  1 - 2 * xi * depth * omega + omega**2]) / den
    a = np.array([den, 2 * (omega**2 - 1), 1 - 2 * xi * omega + omega**2]) / den
    return b, a


def design(f_hz, Ts, depth_db, xi):
    """Digital notch centred at f_hz, eq. (9): bilinear transform of the prewarped (8).

    Returns ``(b, a)`` = ((alpha0, alpha1, alpha2), (1, beta1, beta2)).  The gain is
    exactly ``depth_db`` at ``f_hz`` and 1 at DC and at Nyquist.
    """
    omega = prewarped_omega(f_hz, Ts)
    return _coefficients(omega, depth_factor(depth_db), positive("xi", xi))


def from_lambda(lam, Ts, depth_db, xi):
    """Notch centred where the estimation filter's zero sits, eqs. (60)-(61).

    With lambda* = cos(wr Ts), Omega_c^2 = (1 - lambda*)/(1 + lambda*) (60) and the
    coefficients reduce to (61): alpha0 = (1 + xi a s)/(1 + xi s), alpha1 = beta1 =
    -2 lambda*/(1 + xi s), alpha2 = (1 - xi a s)/(1 + xi s), beta2 = (1 - xi s)/(1 + xi s)
    with s = sqrt(1 - lambda*^2).  ``Ts`` is accepted for symmetry with :func:`design`
    and validated, although (61) does not depend on it.
    """
    lam = in_range("lam", lam, -1.0, high=1.0, low_open=True, high_open=True)
    positive("Ts", Ts)
    (b0, b1, b2), (a1, a2) = coefficients_61(lam, depth_factor(depth_db), positive("xi", xi))
    return np.array([b0, b1, b2]), np.array([1.0, a1, a2])


def coefficients_61(lam, depth, xi):
    """((alpha0, alpha1, alpha2), (beta1, beta2)) of (61) for lambda* in (-1, 1), a float
    or an array (then each coefficient an array of the same shape); ``depth`` the gain
    ratio at the centre (:func:`depth_factor`), in (0, 1), and ``xi`` > 0."""
    lam = finite_array("lam", lam)
    if not np.all((lam > -1) & (lam < 1)):
        raise ValueError(f"lam must lie in (-1, 1), got {lam!r:.60}")
    depth = in_range("depth", depth, 0.0, high=1.0, low_open=True, high_open=True)
    xi = positive("xi", xi)
    lam = lam if lam.ndim else float(lam)
    s = np.sqrt(1 - lam * lam)
    den = 1 + xi * s
    return ((1 + xi * depth * s) / den, -2 * lam / den, (1 - xi * depth * s) / den), \
        (-2 * lam / den, (1 - xi * s) / den)


def xi_from_coefficients(lam, beta2):
    """The damping xi that makes beta2 of (61) equal a given value, for lambda*."""
    lam = in_range("lam", lam, -1.0, high=1.0, low_open=True, high_open=True)
    beta2 = in_range("beta2", beta2, -1.0, high=1.0, low_open=True, high_open=True)
    s = np.sqrt(1 - lam * lam)
    return float((1 - beta2) / (1 + beta2) / s)


def phase_loss_deg(b, a, f_hz, *, Ts):
    """Phase lag the filter adds at f_hz [deg, positive for a lag]."""
    f_hz = finite("f_hz", f_hz)                  # one frequency: the result is a float
    return float(-np.degrees(np.angle(filter_response(b, a, f_hz, Ts=Ts))))


def width_hz(b, a, Ts, *, level_db=-3.0, n=20001):
    """Width of the band where the notch gain is below ``level_db`` [Hz]."""
    level_db, n = finite("level_db", level_db), count("n", n, 2, high=10**7)
    f = np.linspace(0.0, 0.5 / positive("Ts", Ts), n)
    below = 20 * np.log10(np.abs(filter_response(b, a, f, Ts=Ts))) < level_db
    if not below.any():
        return 0.0
    idx = np.nonzero(below)[0]
    return float(f[idx[-1]] - f[idx[0]])


def _level_ratio(depth, level_db):
    """r = sqrt((L^2 - a^2)/(1 - L^2)) of the band edges at gain L = 10^(level_db/20)."""
    level = 10.0 ** (in_range("level_db", level_db, 20 * np.log10(depth), high=0.0,
                              low_open=True, high_open=True) / 20.0)
    if not 1 - level**2 > 0:          # a level a hair below 0 dB rounds to 0 dB
        raise ValueError(f"level_db must be below 0 dB by more than float rounding, got "
                         f"{level_db!r}")
    return np.sqrt((level**2 - depth**2) / (1 - level**2))


def band_edges_hz(f_hz, Ts, depth_db, *, xi, level_db=-3.0):
    """(f_low, f_high) [Hz] where the digital notch (9) has gain ``level_db``, exactly.

    With Omega = tan(w T/2), (9) is the prototype (6) in Omega with centre Omega_c of
    (8b), so abs(G)^2 = L^2 gives abs(Omega_c^2 - Omega^2) = 2 xi r Omega_c Omega with
    r = sqrt((L^2 - a^2)/(1 - L^2)); the two positive roots, mapped back by
    f = arctan(Omega)/(pi T), are the edges.  ``level_db`` must lie between the depth
    and 0 dB.  At half power (L^2 = 1/2, -3.01 dB), r = sqrt(1 - 2 a^2): the width
    grows, and saturates, as the notch deepens.
    """
    omega = prewarped_omega(f_hz, Ts)
    depth = depth_factor(depth_db)
    xi = positive("xi", xi)
    kappa = 2 * xi * omega * _level_ratio(depth, level_db)
    root = np.sqrt(kappa * kappa + 4 * omega * omega)
    lo, hi = (root - kappa) / 2, (root + kappa) / 2
    return float(np.arctan(lo) / (np.pi * Ts)), float(np.arctan(hi) / (np.pi * Ts))


def xi_to_cover(f_hz, Ts, depth_db, *, f_lo_hz, f_hi_hz, level_db=-10.0):
    """Smallest damping xi for which the notch (9) centred at f_hz attenuates to
    ``level_db`` or below over the whole band [f_lo_hz, f_hi_hz] (f_lo < f_hz < f_hi).

    Inverts :func:`band_edges_hz` at each end of the band:
    xi = abs(Omega_c^2 - Omega^2) / (2 r Omega_c Omega) with Omega = tan(pi f T); the
    larger of the two values is binding.
    """
    omega = prewarped_omega(f_hz, Ts)
    f_lo_hz = below_nyquist("f_lo_hz", f_lo_hz, Ts)
    f_hi_hz = below_nyquist("f_hi_hz", f_hi_hz, Ts)
    if not f_lo_hz < f_hz < f_hi_hz:
        raise ValueError(f"need f_lo_hz < f_hz < f_hi_hz, got {f_lo_hz:g}, {f_hz:g}, "
                         f"{f_hi_hz:g}")
    r = _level_ratio(depth_factor(depth_db), level_db)
    t = np.tan(np.pi * np.array([f_lo_hz, f_hi_hz]) * Ts)
    return float(np.max(np.abs(omega**2 - t**2) / (2 * r * omega * t)))

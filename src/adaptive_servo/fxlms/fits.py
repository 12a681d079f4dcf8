"""Fitting a compensator to tracked frequency-response points (section 4.2)."""

import numpy as np

from ..base.checks import complex_array, count, finite_array, in_range
from ..core.lti import filter_response
from .models import omega_T

__all__ = ["fit_fir", "fit_iir", "relative_rms", "fit_candidates"]


MAX_ORDER = 1000          # coefficients of a fitted filter
MAX_ITERATIONS = 10**4    # re-weightings of an IIR fit


def fit_fir(f_hz, H, order, *, Ts):
    """Least-squares FIR h_0..h_order with sum h_m e^{-j m w T} ~ H(f) (complex LS)."""
    wT = omega_T(f_hz, Ts)
    H = complex_array("H", H)
    try:
        order = count("order", order, high=MAX_ORDER)
    except ValueError:
        raise ValueError(f"order must be an integer in [0, {MAX_ORDER}], got {order!r}") from None
    if np.shape(H) != np.shape(wT):
        raise ValueError(f"H must have the shape of f_hz {np.shape(wT)}, got {np.shape(H)}")
    E = np.exp(-1j * np.outer(wT, np.arange(order + 1)))
    A = np.vstack([E.real, E.imag])
    rhs = np.concatenate([np.real(H), np.imag(H)])
    h, *_ = np.linalg.lstsq(A, rhs, rcond=None)
    return h


def fit_iir(f_hz, H, nb, *, na, Ts, iterations=10):
    """IIR B(z^-1)/A(z^-1) fitted to H(f) by iterated linearised least squares.

    Levy's linearisation B - H A ~ 0 with a[0] = 1, re-weighted by 1/abs(A) (Steiglitz-
    McBride style).  Returns (b, a) in powers of z^-1.
    """
    wT = omega_T(f_hz, Ts)
    H = complex_array("H", H)
    try:
        nb, na = count("nb", nb, high=MAX_ORDER), count("na", na, high=MAX_ORDER)
    except ValueError:
        raise ValueError(f"nb and na must be integers in [0, {MAX_ORDER}], got nb={nb!r}, "
                         f"na={na!r}") from None
    if H.shape != np.shape(wT):
        raise ValueError(f"H must have the shape of f_hz {np.shape(wT)}, got {H.shape}")
    Eb = np.exp(-1j * np.outer(wT, np.arange(nb + 1)))
    Ea = np.exp(-1j * np.outer(wT, np.arange(1, na + 1)))
    weight = np.ones_like(wT)
    for _ in range(count("iterations", iterations, 1, high=MAX_ITERATIONS)):
        M = np.hstack([Eb, -H[:, None] * Ea]) * weight[:, None]
        rhs = H * weight
        sol, *_ = np.linalg.lstsq(np.vstack([M.real, M.imag]),
                                  np.concatenate([rhs.real, rhs.imag]), rcond=None)
        b, a = sol[: nb + 1], np.concatenate([[1.0], sol[nb + 1:]])
        weight = 1 / np.abs(np.polyval(a[::-1], np.exp(-1j * wT)))
    return b, a


def relative_rms(H, reference):
    """RMS of H - reference relative to the RMS of reference (complex responses)."""
    H, reference = complex_array("H", H), complex_array("reference", reference)
    if H.shape != reference.shape:
        raise ValueError(f"H must have the shape of reference {reference.shape}, got {H.shape}")
    return float(np.sqrt(np.mean(np.abs(H - reference) ** 2) / np.mean(np.abs(reference) ** 2)))


def fit_candidates(f_hz, H, Ts, *, f_lo_hz=8.0, fir_orders=range(11),
                   iir_orders=(1, 2, 3)):
    """FIR and IIR compensators fitted to tracked points H(f) above ``f_lo_hz``.

    Returns (fits, errors, poles), each keyed by ("FIR", order) or ("IIR", order) (IIR
    orders are (order, order)): the (b, a) pair, the relative RMS error on the fitted
    points, and the largest pole magnitude (0 for an FIR), from which section 4.2's
    compensator is chosen.
    """
    f, H = finite_array("f_hz", f_hz, ndim=1), complex_array("H", H, ndim=1)
    if H.shape != f.shape or np.any(f <= 0):
        raise ValueError(f"f_hz must be frequencies > 0 and H of their shape {f.shape}, "
                         f"got {f_hz!r:.60} and shape {H.shape}")
    sel = f >= in_range("f_lo_hz", f_lo_hz, 0.0, high=np.inf)
    if sel.sum() < 3:
        raise ValueError(f"f_lo_hz must leave at least 3 points above it, got {f_lo_hz!r}")
    fits = {("FIR", m): (fit_fir(f[sel], H[sel], m, Ts=Ts), np.array([1.0]))
            for m in fir_orders}
    fits.update({("IIR", m): fit_iir(f[sel], H[sel], m, na=m, Ts=Ts) for m in iir_orders})
    errors = {k: relative_rms(filter_response(*ba, f[sel], Ts=Ts), H[sel]) for k, ba in fits.items()}
    poles = {k: float(np.abs(np.roots(ba[1])).max()) if len(ba[1]) > 1 else 0.0
             for k, ba in fits.items()}
    return fits, errors, poles

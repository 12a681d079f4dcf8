"""Stability margins and stability of a discrete SISO loop gain L: the one routine.

Every margin in the package comes from here: :class:`~adaptive_servo.core.loop.Loop`,
paper 1's drive (``hdd`` re-exports these functions), the fleet (whose grid metrics
are read by :func:`grid_margins`, the batched form), the explorers and the IEEJ drive.  Convention
(Kang & Kim, Fig. 1): L = C N P, S = 1/(1 + L); the phase margin is the angle of -L
at the gain crossover, the gain margin -20 log10 abs(L) at a phase crossover (L real
and negative).  A real system's L is real at Nyquist (z = -1), so a loop whose L is
negative there has a phase crossover at Nyquist; the scan includes it.
"""

from dataclasses import dataclass

import control
import numpy as np
from scipy.optimize import brentq

from ..base.checks import below_nyquist, complex_array, finite_array, system
from .lti import response_hz

__all__ = ["GRID_POINTS", "Margins", "margins", "crossover_hz", "phase_margin_deg",
           "phase_crossovers_hz", "gain_margin_db", "gain_crossovers_hz", "is_stable",
           "closed_loop_stable", "grid_margins"]

GRID_POINTS = 4000
"""Log-spaced points from ``f_min_hz`` to Nyquist on which crossings are bracketed (with
201 more around each pole or zero whose resonance is narrower than 10 cells); each
bracket is then refined to 1e-9 Hz by Brent's method on the exact response."""


@dataclass(frozen=True)
class Margins:
    """Stability margins of a loop gain L (frequencies in Hz, angles in degrees).

    ``crossover_hz``: the lowest gain crossover (abs(L) falling through 1);
    ``phase_margin_deg`` the angle of -L there; ``gain_margin_db`` the smallest
    -20 log10 abs(L) over the phase crossovers above the crossover (inf if none);
    ``stable`` the closed loop's verdict; ``gain_crossovers_hz`` and
    ``phase_crossovers_hz`` every crossing found (a phase crossover at Nyquist
    included), as tuples.
    """

    crossover_hz: float
    phase_margin_deg: float
    gain_margin_db: float
    stable: bool
    gain_crossovers_hz: tuple = ()
    phase_crossovers_hz: tuple = ()


def _grid(L, f_min_hz):
    Ts = system("loop", L)
    f_lo = below_nyquist("f_min_hz", f_min_hz, Ts)
    f_hi = 0.5 / Ts * (1 - 1e-6)
    f = np.geomspace(f_lo, f_hi, GRID_POINTS)
    # a pole or zero r near the unit circle is a resonance (antiresonance) of half-width
    # (1 - abs(r)) / (2 pi Ts) Hz; within a few cells of the log grid it can hold two
    # crossings the grid does not see (tests/test_oracles_margins.py: a mode of damping
    # 0.001 at 10 kHz, 1 dB above 0 dB, lost both).  A root whose half-width is below
    # 10 cells gets 201 points over +-10 half-widths (spacing a tenth of it, finer than
    # the cell), so a 0 dB excursion of more than about 0.05 dB is bracketed.
    sys = control.ss(L)
    roots = np.concatenate([sys.poles(), sys.zeros()])
    roots = roots[(np.imag(roots) > 0) & np.isfinite(roots)]
    f_r = np.angle(roots) / (2 * np.pi * Ts)
    half = np.abs(1 - np.abs(roots)) / (2 * np.pi * Ts)
    cell = f_r * (np.exp(np.log(f_hi / f_lo) / (GRID_POINTS - 1)) - 1)
    narrow = half < 10 * cell
    if narrow.any():
        extra = f_r[narrow, None] + np.maximum(half[narrow], 1e-6 * f_r[narrow])[:, None] \
            * np.linspace(-10, 10, 201)
        f = np.unique(np.concatenate([f, extra[(extra > f_lo) & (extra < f_hi)]]))
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        Lf = response_hz(L, f)
    if not np.isfinite(Lf[0]):        # z = e^(j w Ts) rounds onto a pole at z = 1
        raise ValueError(f"f_min_hz = {f_min_hz!r} is too close to 0 Hz: L is not finite "
                         f"there (a pole at z = 1); raise f_min_hz")
    if not np.all(np.isfinite(Lf)):
        raise ValueError(f"L must be finite on the unit circle, got inf at "
                         f"{f[~np.isfinite(Lf)][0]:g} Hz (a pole on it)")
    return Ts, f, Lf


def _log_gain(L):
    return lambda f: float(np.log(np.abs(response_hz(L, f))))


def _gain_brackets(Lf):
    g = np.log(np.abs(Lf))
    down = np.nonzero((g[:-1] > 0) & (g[1:] <= 0))[0]
    up = np.nonzero((g[:-1] <= 0) & (g[1:] > 0))[0]
    return down, np.sort(np.concatenate([down, up]))


def _phase_crossings(L, Ts, f, Lf):
    # -L crosses the positive real axis where Im(-L) changes sign with Re(-L) > 0
    im = np.imag(-Lf)
    out = []
    for i in np.nonzero(np.sign(im[:-1]) != np.sign(im[1:]))[0]:
        x = brentq(lambda s: np.imag(-response_hz(L, s)), f[i], f[i + 1], xtol=1e-9)
        if np.real(-response_hz(L, x)) > 0:
            out.append(x)
    nyquist = 0.5 / Ts
    if np.real(-response_hz(L, nyquist)) > 0:
        out.append(nyquist)
    return np.array(out)


def margins(L, f_min_hz=10.0):
    """:class:`Margins` of the discrete SISO loop gain ``L`` (python-control system with
    its own ``dt``), scanned from ``f_min_hz`` to Nyquist; ValueError if abs(L) never
    falls through 1 there."""
    system("L", L)                      # named as the caller wrote it (_grid says loop)
    Ts, f, Lf = _grid(L, f_min_hz)
    down, every = _gain_brackets(Lf)
    if down.size == 0:
        raise ValueError("the loop gain never crosses 0 dB between "
                         f"{f_min_hz:g} Hz and Nyquist")
    gain_hz = tuple(brentq(_log_gain(L), f[i], f[i + 1], xtol=1e-9) for i in every)
    fc = gain_hz[list(every).index(down[0])]
    fp = _phase_crossings(L, Ts, f, Lf)
    above = fp[fp > fc]
    gm = float(np.min(-20 * np.log10(np.abs(response_hz(L, above))))) if above.size \
        else np.inf
    return Margins(crossover_hz=fc,
                   phase_margin_deg=float(np.degrees(np.angle(-response_hz(L, fc)))),
                   gain_margin_db=gm, stable=closed_loop_stable(L),
                   gain_crossovers_hz=gain_hz, phase_crossovers_hz=tuple(fp.tolist()))


def crossover_hz(loop, f_min_hz=10.0):
    """Lowest gain-crossover frequency of L: first f where abs(L) falls through 1."""
    system("loop", loop)                # named as the caller wrote it
    return margins(loop, f_min_hz).crossover_hz


def phase_margin_deg(loop, f_min_hz=10.0):
    """Phase margin: angle of -L at the (lowest) gain crossover, in degrees."""
    system("loop", loop)                # named as the caller wrote it
    return margins(loop, f_min_hz).phase_margin_deg


def phase_crossovers_hz(loop, f_min_hz=10.0):
    """Frequencies where the angle of L passes through -180 deg (L real and negative),
    Nyquist included when L is negative there."""
    Ts, f, Lf = _grid(loop, f_min_hz)
    return _phase_crossings(loop, Ts, f, Lf)


def gain_crossovers_hz(loop, f_min_hz=10.0):
    """Every frequency where abs(L) passes through 1, in either direction."""
    system("loop", loop)                # named as the caller wrote it
    return np.array(margins(loop, f_min_hz).gain_crossovers_hz)


def gain_margin_db(loop, f_min_hz=10.0):
    """Gain margin above crossover: smallest -20 log10 abs(L) over the phase crossovers
    above the gain-crossover frequency [dB] (inf if there are none).

    Paper 1's loop (3)/(4) also crosses -180 deg below crossover (integral action of the
    bias estimate); that lower, gain-reduction margin is not what this function returns.
    """
    system("loop", loop)                # named as the caller wrote it
    return margins(loop, f_min_hz).gain_margin_db


def is_stable(sys):
    """True when every pole of the discrete system lies strictly inside the unit circle."""
    system("sys", sys, siso=False)
    return bool(np.all(np.abs(np.linalg.eigvals(np.asarray(control.ss(sys).A))) < 1.0))


def closed_loop_stable(loop):
    """Stability of the unity feedback loop 1/(1 + L)."""
    system("loop", loop)
    return is_stable(control.feedback(control.ss(loop), 1, sign=-1))


def grid_margins(L, f_hz):
    """Crossover [Hz], phase margin [deg] and gain margin above crossover [dB] of each row
    of sampled loop gains ``L`` (rows, len(f_hz)) on the ascending grid ``f_hz``.

    The batched form of :func:`margins` for loops known only on a grid (a fleet): the
    crossings are bracketed as there and located by linear interpolation, log abs(L)
    for the gain crossover and Im(L) for the phase crossovers, L itself interpolated at
    each.  The compiled ``kernels.fleet.loop_rows`` computes the same (tested).
    """
    f = finite_array("f_hz", f_hz, ndim=1)
    if f.size < 2 or np.any(np.diff(f) < 0):
        raise ValueError(f"f_hz must be a non-descending grid of at least 2 frequencies, got "
                         f"{f_hz!r:.60}")
    L = complex_array("L", L)
    if L.ndim != 2 or L.shape[1] != f.size:
        raise ValueError(f"L must have shape (rows, {f.size}), got {L.shape}")
    mag = np.log(np.abs(L))
    n = L.shape[0]
    fc = np.full(n, np.nan)
    pm = np.full(n, np.nan)
    down = (mag[:, :-1] > 0) & (mag[:, 1:] <= 0)
    first = np.where(down.any(axis=1), down.argmax(axis=1), -1)
    rows = np.nonzero(first >= 0)[0]
    i = first[rows]
    t = mag[rows, i] / (mag[rows, i] - mag[rows, i + 1])
    fc[rows] = f[i] + t * (f[i + 1] - f[i])
    Lc = L[rows, i] + t * (L[rows, i + 1] - L[rows, i])
    pm[rows] = np.degrees(np.angle(-Lc))
    im = np.imag(-L)
    cross = np.sign(im[:, :-1]) != np.sign(im[:, 1:])
    with np.errstate(divide="ignore", invalid="ignore"):    # rows without a crossing
        t = np.where(cross, L.imag[:, :-1] / (L.imag[:, :-1] - L.imag[:, 1:]), 0.0)
    Lp = L[:, :-1] + t * (L[:, 1:] - L[:, :-1])
    fp = f[None, :-1] + t * np.diff(f)[None, :]
    cross &= (np.real(-Lp) > 0) & (fp > fc[:, None])
    with np.errstate(divide="ignore"):
        g = np.where(cross, -20 * np.log10(np.abs(Lp)), np.inf)
    return fc, pm, g.min(axis=1)

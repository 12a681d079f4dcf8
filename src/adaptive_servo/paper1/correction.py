"""The loop-corrected estimate of this book: the closed loop of a tone experiment undone.

The paper's estimate lambda* = R(1)/R(0) weights the tones by the closed-loop response
-P S, so it is biased towards the closed-loop resonance.  Here the PES of the same
experiment is fitted tone by tone (:func:`tone_responses`), the plant is recovered with
the drive's own controller (:func:`open_loop_from_closed`) and its peak on the tone grid
is refined by a parabola (:func:`parabolic_peak`).

What it assumes: the record is the steady state of known tones (a swept-sine tone fit,
not LMS), the drive's controller and notches are known, and the plant is a rigid body
times its modes, so dividing the rigid body out leaves the mode's own response.  The
default rigid body is a double integrator (abs(P) times w^2); :func:`mode_peak` takes any
other rigid-body response at the tones (``rigid``).
"""

import warnings

import numpy as np

from ..base import cache
from ..core.loop import Loop
from ..base.checks import (below_nyquist, complex_array, count, finite_array, flag, instance,
                           positive)

__all__ = [
    "ToneGridWarning", "tone_responses", "open_loop_from_closed", "parabolic_offset",
    "parabolic_peak", "mode_peak", "corrected_from_pes"
]


class ToneGridWarning(UserWarning):
    """The recovered mode peaks on the first or last tone: the mode is probably outside
    the tone grid, and the estimate is only the grid's edge."""


def tone_responses(record, tones_hz, Ts, *, amplitude=1.0):
    """Complex response per unit excitation of each tone, by least squares.

    Fits ``record`` ~ sum_i Re(c_i e^{j w_i k}) and returns c_i / amplitude, i.e. the
    closed-loop transfer from the zero-phase tones of (10) to the signal.  Exact for a
    noise-free steady state; noise averages out with the record length.
    """
    record = finite_array("record", record, ndim=1)
    Ts = positive("Ts", Ts)
    tones = finite_array("tones_hz", tones_hz, ndim=1)
    for i, f in enumerate(tones):
        below_nyquist(f"tones_hz[{i}]", f, Ts)
    if record.size < 2 * tones.size:
        raise ValueError(f"record must hold at least 2 samples per tone ({2 * tones.size}), got {record.size}")
    A, gram = _tone_basis(tuple(tones.tolist()), Ts, record.size)
    # normal equations: 2 x tones unknowns against a long record, well conditioned for
    # distinct tones, and 15x faster than lstsq's QR of the tall matrix
    try:
        coef = np.linalg.solve(gram, A.T @ np.asarray(record, float))
    except np.linalg.LinAlgError:
        raise ValueError(f"tones_hz must be distinct tones (got {tones_hz!r:.60}): the "
                         "least-squares fit is singular") from None
    n = tones.size
    return (coef[:n] + 1j * coef[n:]) / positive("amplitude", amplitude)


@cache.read_only(2)
def _tone_basis(tones, Ts, n):
    """The fit's design matrix (cosines, then minus sines, per tone) for a record of n
    samples and its Gram matrix A^T A, read-only: a chapter fits many records of one
    length against one tone set, and building A was most of each fit.  Two are kept
    (one is 9 MB for 18,000 samples and 31 tones)."""
    k = np.arange(n)
    w = 2 * np.pi * np.array(tones) * Ts
    A = np.hstack([np.cos(np.outer(k, w)), -np.sin(np.outer(k, w))])
    gram = A.T @ A
    A.flags.writeable = gram.flags.writeable = False
    return A, gram


def open_loop_from_closed(T_tones, C_tones):
    """Plant response P from the measured excitation-to-PES response T = -P/(1 + C P).

    Solving for P gives P = -T / (1 + C T); C is the drive's own controller, known to
    its firmware.  Used to remove the closed-loop bias of lambda* (Part III study).
    """
    T_tones = complex_array("T_tones", T_tones)
    C_tones = complex_array("C_tones", C_tones)
    if T_tones.shape != C_tones.shape:
        raise ValueError(f"T_tones and C_tones must have one shape, got {T_tones.shape} and {C_tones.shape}")
    return -T_tones / (1 + C_tones * T_tones)


def parabolic_offset(y_left, y_mid, y_right):
    """Vertex of the parabola through three equally spaced samples, in grid steps from
    the middle one (within +-0.5 when the middle sample is the largest); 0 where the
    three lie on a line (no vertex: the middle sample itself).  Scalars or arrays."""
    y_left, y_mid, y_right = (finite_array(n, v) for n, v in
                              (("y_left", y_left), ("y_mid", y_mid), ("y_right", y_right)))
    if not y_left.shape == y_mid.shape == y_right.shape:
        raise ValueError(f"y_left, y_mid and y_right must have one shape, got {y_left.shape}, "
                         f"{y_mid.shape} and {y_right.shape}")
    curvature = y_left - 2 * y_mid + y_right
    flat = curvature == 0
    out = 0.5 * (y_left - y_right) / np.where(flat, 1.0, curvature)
    out = np.where(flat, 0.0, out)
    return out if out.ndim else float(out)


def parabolic_peak(grid, y):
    """Peak of y sampled on an evenly spaced ``grid`` (last axis), refined by
    a parabola through the largest sample and its two neighbours.

    Returns (position, interior): a maximum at either end of the grid cannot be
    refined, and there the position is that grid point and ``interior`` is False.
    """
    grid = finite_array("grid", grid, ndim=1)
    if grid.size >= 3 and not np.allclose(np.diff(grid), grid[1] - grid[0], rtol=1e-6, atol=0):
        raise ValueError(f"grid must be evenly spaced, got steps from {np.diff(grid).min():g} "
                         f"to {np.diff(grid).max():g}")
    y = finite_array("y", y)
    if y.ndim == 0 or y.shape[-1] != grid.size or grid.size < 3:
        raise ValueError(f"y must have {grid.size} (>= 3) samples along its last axis, got {y.shape}")
    top = np.argmax(y, axis=-1)
    interior = (top > 0) & (top < grid.size - 1)
    i = np.clip(top, 1, grid.size - 2)[..., None]
    left, mid, right = (np.take_along_axis(y, i + s, axis=-1)[..., 0] for s in (-1, 0, 1))
    refined = grid[i[..., 0]] + (grid[1] - grid[0]) * parabolic_offset(left, mid, right)
    return np.where(interior, refined, grid[top]), interior


def mode_peak(tones_hz, plant_tones, *, rigid=None, warn=True):
    """Peak of the mode's own response over the tone grid: (frequency_hz, interior).

    ``plant_tones`` is the plant's complex response at ``tones_hz`` (recovered or
    measured); the rigid body is divided out, abs(P / R), with R = ``rigid`` (its complex
    response at the tones) or, by default, the double integrator R = 1/w^2.  The
    largest tone and its neighbours are refined by a parabola in log magnitude.  A peak
    on the grid's edge gives a :class:`ToneGridWarning` (``warn``) saying which way to
    move the tones, and interior False.
    """
    tones = finite_array("tones_hz", tones_hz, ndim=1)
    P = complex_array("plant_tones", plant_tones, ndim=1)
    if P.shape != tones.shape:
        raise ValueError(f"plant_tones must have one value per tone of tones_hz ({tones.size}), "
                         f"got {P.shape}")
    if rigid is None:
        mode = np.abs(P) * (2 * np.pi * tones) ** 2
    else:
        R = complex_array("rigid", rigid, ndim=1)
        if R.shape != tones.shape or np.any(R == 0):
            raise ValueError(f"rigid must hold one non-zero response per tone ({tones.size}), "
                             f"got shape {R.shape}")
        mode = np.abs(P / R)
    if np.any(mode <= 0):
        raise ValueError("plant_tones must be non-zero at every tone (the record holds no "
                         "response at some tone)")
    warn = flag("warn", warn)
    peak, interior = parabolic_peak(tones, np.log(mode))
    peak, interior = float(peak), bool(interior)
    if not interior and warn:
        up = peak >= tones.max()
        warnings.warn(f"the mode's response peaks at the {'last' if up else 'first'} tone "
                      f"({peak:.1f} Hz): the mode is probably {'above' if up else 'below'} the "
                      f"tone grid [{tones.min():g}, {tones.max():g}] Hz; move the tones "
                      f"{'up' if up else 'down'} (the estimate is only the grid's edge)",
                      ToneGridWarning, stacklevel=3)
    return peak, interior


def corrected_from_pes(loop, pes, tones_hz, *, amplitude=1.0, start=0, with_interior=False):
    """Resonance frequency from the PES of a tone experiment, with the loop undone.

    The record (starting at sample ``start`` of the excitation) is fitted tone by tone,
    T = -P S; the plant follows with the loop's own controller and notches,
    P = -T/(1 + C N T); the rigid body is divided out (:func:`mode_peak`, abs(w^2 P)) and the peak over the tone grid refined by a parabola in log magnitude.
    The tone grid must straddle the peak (else a :class:`ToneGridWarning`).  Units of
    ``pes`` are the plant's output units.  With ``with_interior`` the result is
    (frequency, interior), interior False for a peak on the grid's edge.
    """
    tones = finite_array("tones_hz", tones_hz, ndim=1)
    Ts = instance("loop", loop, Loop).Ts
    start = count("start", start)
    with_interior = flag("with_interior", with_interior)
    T = tone_responses(pes, tones, Ts, amplitude=amplitude) * np.exp(-2j * np.pi * tones * Ts * start)
    CN = loop.response(tones, "controller") * loop.response(tones, "notches")
    peak, interior = mode_peak(tones, open_loop_from_closed(T, CN))
    return (peak, interior) if with_interior else peak

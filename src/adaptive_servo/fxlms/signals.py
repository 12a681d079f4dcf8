"""Reference signals of section 4: a tone and the 1 -> 40 Hz chirp."""

import numpy as np

from ..base.checks import MAX_SIZE, below_nyquist, count, finite, positive
from .models import omega_T

__all__ = ["tone", "chirp"]


def tone(f_hz, Ts, n, *, phase=0.0, amplitude=1.0):
    """Harmonic disturbance d(k) = amplitude cos(2 pi f k Ts + phase)."""
    f_hz = finite("f_hz", f_hz)                  # one tone: a scalar frequency
    omega_T(f_hz, Ts)
    n, phase, amplitude = count("n", n, 1, high=MAX_SIZE), finite("phase", phase), positive("amplitude", amplitude)
    return amplitude * np.cos(2 * np.pi * f_hz * Ts * np.arange(n) + phase)


def chirp(f0_hz, f1_hz, duration_s, *, Ts):
    """Linear chirp cos(phase(t)) from f0 to f1 over duration_s, and its frequency track."""
    Ts = positive("Ts", Ts)
    duration_s = positive("duration_s", duration_s)
    below_nyquist("f0_hz", f0_hz, Ts)
    below_nyquist("f1_hz", f1_hz, Ts)
    t = np.arange(int(round(duration_s / Ts))) * Ts
    f = f0_hz + (f1_hz - f0_hz) * t / duration_s
    phase = 2 * np.pi * (f0_hz * t + 0.5 * (f1_hz - f0_hz) * t * t / duration_s)
    return np.cos(phase), f

"""Tracking a drifting resonance frame by frame: the FFT peak tracker the drift study
compares with the LMS estimator."""

import numpy as np

from ._checks import finite_array, positive
from .correction import _parabolic_offset


def fft_peak_track(x, Ts, n_fft, hop, f_lo_hz, f_hi_hz):
    """Frequency of the strongest spectral line of x in [f_lo, f_hi], frame by frame.

    Hann window of ``n_fft`` samples every ``hop`` samples, peak bin refined by parabolic
    interpolation of the log magnitude (the scheme of FFT notch trackers in flight
    controllers).  Returns (sample index at the end of each frame, frequency in Hz).
    """
    x = finite_array("x", x, ndim=1)
    if not 8 <= int(n_fft) <= x.size:
        raise ValueError(f"n_fft must be an integer in [8, {x.size}], got {n_fft!r}")
    if int(hop) < 1:
        raise ValueError(f"hop must be an integer >= 1, got {hop!r}")
    if not 0 <= f_lo_hz < f_hi_hz <= 0.5 / positive("Ts", Ts):
        raise ValueError(f"need 0 <= f_lo_hz < f_hi_hz <= Nyquist, got [{f_lo_hz}, {f_hi_hz}]")
    win = np.hanning(n_fft)
    freqs = np.fft.rfftfreq(n_fft, Ts)
    band = np.nonzero((freqs >= f_lo_hz) & (freqs <= f_hi_hz))[0]
    ends, out = [], []
    for end in range(n_fft, len(x) + 1, int(hop)):
        spec = np.log(np.abs(np.fft.rfft(win * x[end - n_fft:end])) + 1e-300)
        i = band[np.argmax(spec[band])]
        ends.append(end - 1)
        offset = _parabolic_offset(spec[i - 1], spec[i], spec[i + 1])
        out.append(freqs[i] + offset * (freqs[1] - freqs[0]))
    return np.array(ends), np.array(out)

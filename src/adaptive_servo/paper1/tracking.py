"""Tracking a drifting resonance frame by frame: the FFT peak tracker the drift study
compares with the LMS estimator."""

import numpy as np

from ..base.checks import count, finite, finite_array, positive
from .correction import parabolic_offset

__all__ = ["fft_peak_track"]


def fft_peak_track(x, Ts, n_fft, *, hop, f_lo_hz, f_hi_hz):
    """Frequency of the strongest spectral line of x in [f_lo, f_hi], frame by frame.

    Hann window of ``n_fft`` samples every ``hop`` samples, peak bin refined by parabolic
    interpolation of the log magnitude (the scheme of FFT notch trackers in flight
    controllers).  Returns (sample index at the end of each frame, frequency in Hz).
    """
    x = finite_array("x", x, ndim=1)
    n_fft = count("n_fft", n_fft, 8, high=max(x.size, 8))
    if n_fft > x.size:
        raise ValueError(f"n_fft must be an integer in [8, {x.size}] (the record), "
                         f"got {n_fft!r}")
    hop = count("hop", hop, 1, high=x.size)
    nyquist = 0.5 / positive("Ts", Ts)
    f_lo_hz, f_hi_hz = finite("f_lo_hz", f_lo_hz), finite("f_hi_hz", f_hi_hz)
    if not 0 <= f_lo_hz < f_hi_hz <= nyquist:
        raise ValueError(f"need 0 <= f_lo_hz < f_hi_hz <= Nyquist {nyquist:g} Hz, "
                         f"got [{f_lo_hz}, {f_hi_hz}]")
    win = np.hanning(n_fft)
    freqs = np.fft.rfftfreq(n_fft, Ts)
    band = np.nonzero((freqs >= f_lo_hz) & (freqs <= f_hi_hz))[0]
    if band.size == 0:
        raise ValueError(f"the band [f_lo_hz, f_hi_hz] = [{f_lo_hz:g}, {f_hi_hz:g}] Hz holds "
                         f"no FFT bin (spacing {freqs[1]:g} Hz): widen it or raise n_fft")
    # a real frame's magnitude spectrum is even in frequency and n_fft-periodic: the
    # neighbours of the DC and the last bin are mirrored bins, not the array's other end
    mirror = lambda j: np.minimum(j % n_fft, n_fft - j % n_fft)
    ends, out = [], []
    for end in range(n_fft, len(x) + 1, hop):
        spec = np.log(np.abs(np.fft.rfft(win * x[end - n_fft:end])) + 1e-300)
        i = band[np.argmax(spec[band])]
        ends.append(end - 1)
        offset = parabolic_offset(spec[mirror(i - 1)], spec[i], spec[mirror(i + 1)])
        out.append(min(max(freqs[i] + offset * freqs[1], 0.0), nyquist))
    return np.array(ends), np.array(out)

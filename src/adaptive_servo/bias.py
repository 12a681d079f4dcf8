"""The closed-loop bias of lambda* (21) against cos(w_r Ts) (22): helpers of the Part III study.

Every quantity is an expectation (:func:`experiment.expected_autocorrelation`): no
simulation, no seed.  Frequencies in Hz; a bias is the estimate of (22) minus the true
mode.
"""

import dataclasses

import numpy as np

from . import estimator, experiment
from ._checks import finite, finite_array, positive


def tone_set(center_hz, width_hz, spacing_hz):
    """Uniform tone set like (63): center +- width/2 in steps of ``spacing_hz`` [Hz].

    ``width_hz`` must be a whole multiple of ``spacing_hz`` (both ends are tones).
    """
    center_hz = positive("center_hz", center_hz)
    width_hz = positive("width_hz", width_hz)
    spacing_hz = positive("spacing_hz", spacing_hz)
    count = width_hz / spacing_hz
    if abs(count - round(count)) > 1e-9 * max(count, 1.0):
        raise ValueError(f"width_hz must be a whole multiple of spacing_hz={spacing_hz:g}, "
                         f"got {width_hz:g}")
    return center_hz - width_hz / 2 + spacing_hz * np.arange(int(round(count)) + 1)


def scaled_noise(scale, noise=experiment.Noise()):
    """The noise model ``noise`` with both RMS values (runout, measurement) times ``scale``."""
    scale = finite("scale", scale)
    if scale < 0:
        raise ValueError(f"scale must be >= 0, got {scale!r}")
    return dataclasses.replace(noise, nrro_rms=noise.nrro_rms * scale,
                               measurement_rms=noise.measurement_rms * scale)


def estimate_hz(scenario, noise=True):
    """Frequency (22) of the expected lambda* = R(1)/R(0) (21) of ``scenario`` [Hz]."""
    R = experiment.expected_autocorrelation(scenario, 1, noise=noise)
    return float(estimator.frequency_hz(R[1] / R[0], scenario.Ts))


def bias_hz(scenario, mode_index=0, noise=False):
    """Expected estimate (21)/(22) minus the true frequency of mode ``mode_index`` [Hz].

    Noise-free by default (the closed-loop tone weighting alone)."""
    if mode_index not in range(len(scenario.modes)):
        raise ValueError(f"mode_index must be in [0, {len(scenario.modes) - 1}], "
                         f"got {mode_index!r}")
    return estimate_hz(scenario, noise) - float(scenario.modes[mode_index][0])


def estimate_curve_hz(scenario, mode_index, modes_hz, noise=True):
    """Expected estimate (22) of lambda* (21) for each true position in ``modes_hz`` of
    mode ``mode_index`` (damping and the other mode as in ``scenario``) [Hz]."""
    if mode_index not in range(len(scenario.modes)):
        raise ValueError(f"mode_index must be in [0, {len(scenario.modes) - 1}], "
                         f"got {mode_index!r}")
    modes_hz = finite_array("modes_hz", modes_hz, ndim=1)
    out = []
    for f_hz in modes_hz:
        modes = list(scenario.modes)
        modes[mode_index] = (float(f_hz), modes[mode_index][1])
        out.append(estimate_hz(dataclasses.replace(scenario, modes=tuple(modes)), noise))
    return np.array(out)


def noise_alone(scenario):
    """(lambda, share) of the band-passed noise alone: its own R(1)/R(0) of (21), and its
    share of the total expected R(0) (tones + noise) of ``scenario``."""
    nz = scenario.noise
    if not (nz.nrro_rms or nz.measurement_rms):
        raise ValueError(f"scenario.noise must have a nonzero RMS value, got {nz!r}")
    R_noise = experiment.expected_autocorrelation(scenario, 1, amplitude=0.0)
    R_all = experiment.expected_autocorrelation(scenario, 1)
    return float(R_noise[1] / R_noise[0]), float(R_noise[0] / R_all[0])

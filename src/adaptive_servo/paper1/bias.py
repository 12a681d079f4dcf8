"""The closed-loop bias of lambda* (21) against cos(w_r Ts) (22): helpers of the Part III study.

Every quantity is an expectation (:func:`expected_autocorrelation`): no simulation, no
seed; :func:`lambda_star_parts` takes the bias apart (tone weighting, feedback, noise),
:func:`mode_for_lambda_star` asks the inverse question, :func:`simulate_open_loop` is the
ablation by simulation.  Frequencies in Hz; a bias is the estimate of (22) minus the true
mode.
"""

import dataclasses
from dataclasses import dataclass

import numpy as np
from scipy import signal
from scipy.optimize import brentq

from . import estimator, experiment, hdd
from ..base import cache
from ..core import lti
from ..base.checks import (below_nyquist, count, finite, finite_array, finite_vector, flag,
                           in_range, instance, positive)
from .experiment import PES_COUNTS_PER_UNIT, Run, predicted_lambda_star

__all__ = [
    "tone_set", "scaled_noise", "estimate_hz", "bias_hz", "estimate_curve_hz",
    "noise_alone", "expected_autocorrelation", "LambdaStarParts", "lambda_star_parts",
    "mode_for_lambda_star", "simulate_open_loop"
]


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
    instance("noise", noise, experiment.Noise)
    return dataclasses.replace(noise, nrro_rms=noise.nrro_rms * scale,
                               measurement_rms=noise.measurement_rms * scale)


def _scenario(scenario):
    """The scenario, its fields checked again (every tone below Nyquist among them)."""
    return instance("scenario", scenario, experiment.Scenario).check("scenario")


def _mode_index(scenario, mode_index):
    """An index into the scenario's modes (mode_index must be in [0, modes - 1])."""
    try:
        return count("mode_index", mode_index, 0, high=len(scenario.modes) - 1)
    except ValueError:
        raise ValueError(f"mode_index must be in [0, {len(scenario.modes) - 1}], "
                         f"got {mode_index!r}") from None


def estimate_hz(scenario, noise=True):
    """Frequency (22) of the expected lambda* = R(1)/R(0) (21) of ``scenario`` [Hz]."""
    R = expected_autocorrelation(_scenario(scenario), 1, noise=noise)
    return float(estimator.frequency_hz(R[1] / R[0], scenario.Ts))


def bias_hz(scenario, mode_index=0, noise=False):
    """Expected estimate (21)/(22) minus the true frequency of mode ``mode_index`` [Hz].

    Noise-free by default (the closed-loop tone weighting alone)."""
    mode_index = _mode_index(_scenario(scenario), mode_index)
    return estimate_hz(scenario, noise) - float(scenario.modes[mode_index][0])


def estimate_curve_hz(scenario, mode_index, modes_hz, *, noise=True):
    """Expected estimate (22) of lambda* (21) for each true position in ``modes_hz`` of
    mode ``mode_index`` (damping and the other mode as in ``scenario``) [Hz]."""
    mode_index = _mode_index(_scenario(scenario), mode_index)
    modes_hz, noise = finite_array("modes_hz", modes_hz, ndim=1), flag("noise", noise)
    out = []
    for f_hz in modes_hz:
        modes = list(scenario.modes)
        modes[mode_index] = (float(f_hz), modes[mode_index][1])
        out.append(estimate_hz(dataclasses.replace(scenario, modes=tuple(modes)), noise))
    return np.array(out)


def noise_alone(scenario):
    """(lambda, share) of the band-passed noise alone: its own R(1)/R(0) of (21), and its
    share of the total expected R(0) (tones + noise) of ``scenario``."""
    nz = _scenario(scenario).noise
    if not (nz.nrro_rms or nz.measurement_rms):
        raise ValueError(f"scenario.noise must have a nonzero RMS value, got {nz!r}")
    R_noise = expected_autocorrelation(scenario, 1, amplitude=0.0)
    R_all = expected_autocorrelation(scenario, 1)
    return float(R_noise[1] / R_noise[0]), float(R_noise[0] / R_all[0])



# --- the closed-loop bias of lambda*, taken apart ----------------------------------------

def _fixed_parts(scenario, noise, grid):
    """What :func:`expected_autocorrelation` needs that does not depend on the modes:
    the frequencies (tones, then the noise grid's midpoints), C and H_BPF there, and the
    noise spectrum Phi (None without noise), as read-only arrays."""
    nz = scenario.noise
    b, a = (tuple(np.asarray(c, float).tolist()) for c in scenario.bpf)
    return _fixed_parts_of(tuple(np.asarray(scenario.tones_hz, float).tolist()), b, a,
                           nz, bool(noise and (nz.nrro_rms or nz.measurement_rms)),
                           int(grid), float(scenario.Ts))


@cache.read_only(16)
def _fixed_parts_of(tones, b, a, nz, with_noise, grid, Ts):
    # a chapter's scenarios differ in their modes and share the rest: the controller's
    # response on the 8192-point noise grid was most of an expected_autocorrelation
    w, f, C, H = _frequency_parts(tones, b, a, with_noise, grid, Ts)
    phi = None
    if with_noise:
        b_lp, a_lp = signal.butter(2, nz.nrro_corner_hz, fs=1.0 / Ts)
        shape = np.abs(signal.freqz(b_lp, a_lp, worN=w)[1]) ** 2
        phi = nz.nrro_rms**2 * shape / shape.mean() + nz.measurement_rms**2
        phi.flags.writeable = False
    tones = np.array(tones)
    tones.flags.writeable = False
    return tones, w, f, C, H, phi


@cache.read_only(8)
def _frequency_parts(tones, b, a, with_noise, grid, Ts):
    """(noise grid w, frequencies f, C and H_BPF at f), read-only; shared by every
    noise model (a study of the noise level changes only Phi)."""
    w = (np.arange(grid) + 0.5) * np.pi / grid if with_noise else np.empty(0)  # midpoints of [0, pi]
    f = np.concatenate([np.array(tones), w / (2 * np.pi * Ts)])
    C = lti.response_hz(hdd.default_controller(float(Ts)), f)
    H = lti.filter_response(np.array(b), np.array(a), f, Ts=Ts)
    for part in (w, f, C, H):
        part.flags.writeable = False
    return w, f, C, H


def _autocorrelation(scenario, lags, amplitude, fixed):
    """Expected R(lags) of ``scenario`` from its :func:`_fixed_parts` ``fixed``."""
    tones, w, f, C, H, phi = fixed
    P = lti.response_hz(hdd.default_plant(scenario.modes, float(scenario.Ts)), f)
    gain = np.abs(P / (1 + C * P) * H)                                          # abs(P S H)
    a = amplitude * PES_COUNTS_PER_UNIT * gain[:tones.size]
    R = 0.5 * (a**2) @ np.cos(np.outer(2 * np.pi * tones * scenario.Ts, lags))
    if phi is not None:
        S_H = (gain / np.abs(P))[tones.size:]                                   # abs(S H)
        R = R + (phi * S_H**2) @ np.cos(np.outer(w, lags)) / len(w)
    return R


def expected_autocorrelation(scenario, lags=2, amplitude=1.0, *, noise=True, grid=1 << 13):
    """Expected R(0..lags) of the band-passed PES in steady state [counts^2], no simulation.

    Each tone of amplitude a in the filtered PES adds a^2/2 cos(w l Ts); the noise model
    (if ``noise``) adds (1/pi) int_0^pi Phi(w) abs(S H)^2 cos(w l) dw, with the NRRO
    spectrum of the Butterworth low-pass and the white measurement noise scaled to
    their RMS values, as :func:`~adaptive_servo.paper1.experiment.noise_to_pes` draws them.
    """
    _scenario(scenario)
    lags = np.arange(count("lags", lags, high=10**6) + 1)
    amplitude = in_range("amplitude", amplitude, 0.0, high=np.inf)
    grid, noise = count("grid", grid, 16, high=10**7), flag("noise", noise)
    return _autocorrelation(scenario, lags, amplitude, _fixed_parts(scenario, noise, grid))


@dataclass(frozen=True)
class LambdaStarParts:
    """lambda* of one experiment built up one effect at a time, each as a frequency [Hz].

    ``mode_hz`` is the true mode, whose cos(w_r Ts) (22) lambda* is meant to find;
    ``open_loop_hz`` weights the tones by abs(P) abs(H_BPF) only (no feedback, no
    noise); ``closed_loop_hz`` by abs(P S) abs(H_BPF) (what the loop adds);
    ``noisy_hz`` adds the noise model's expected autocorrelation.
    """

    mode_hz: float
    open_loop_hz: float
    closed_loop_hz: float
    noisy_hz: float

    @property
    def weighting_hz(self):
        """Bias from the tone weighting of the plant alone."""
        return self.open_loop_hz - self.mode_hz

    @property
    def feedback_hz(self):
        """What the feedback loop (S) adds to it."""
        return self.closed_loop_hz - self.open_loop_hz

    @property
    def noise_hz(self):
        """What the noise model adds on top."""
        return self.noisy_hz - self.closed_loop_hz

    @property
    def total_hz(self):
        return self.noisy_hz - self.mode_hz


def lambda_star_parts(scenario, mode_index):
    """:class:`LambdaStarParts` of ``scenario`` for its mode ``mode_index`` (0 or 1)."""
    mode_index = _mode_index(_scenario(scenario), mode_index)
    modes = scenario.modes
    Ts = scenario.Ts
    tones = np.asarray(scenario.tones_hz, float)
    h_bpf = np.abs(lti.filter_response(*scenario.bpf, tones, Ts=Ts))
    P = np.abs(lti.response_hz(hdd.default_plant(modes, float(Ts)), tones))
    to_hz = lambda lam: float(estimator.frequency_hz(lam, Ts))
    R = expected_autocorrelation(scenario, 1)
    return LambdaStarParts(
        mode_hz=float(modes[mode_index][0]),
        open_loop_hz=to_hz(estimator.lambda_star_from_tones(P * h_bpf, tones, Ts)),
        closed_loop_hz=to_hz(predicted_lambda_star(scenario)),
        noisy_hz=to_hz(R[1] / R[0]))


def mode_for_lambda_star(lam, scenario, mode_index, *, damping=None, noise=True,
                         bracket_hz=None):
    """True frequency of mode ``mode_index`` for which the loop returns lambda* = ``lam``.

    The inverse question of the estimation chapters: the loop's other mode stays as in
    ``scenario``; ``damping`` replaces the mode's damping (None keeps it); with ``noise``
    the expected noisy lambda* (:func:`expected_autocorrelation`) is matched, else the
    noise-free one.  Returns the frequency in Hz, or NaN when ``lam`` is not reached
    inside ``bracket_hz`` (default: the tone range +-15 %).
    """
    lam = in_range("lam", lam, -1.0, high=1.0)
    mode_index = _mode_index(_scenario(scenario), mode_index)
    f0, z0 = scenario.modes[mode_index]
    z = z0 if damping is None else positive("damping", damping)
    tones = np.asarray(scenario.tones_hz, float)
    if bracket_hz is None:
        bracket_hz = (0.85 * tones.min(), min(1.15 * tones.max(), 0.49 / scenario.Ts))
    lo, hi = (below_nyquist(f"bracket_hz[{i}]", f, scenario.Ts)
              for i, f in enumerate(finite_vector("bracket_hz", bracket_hz, 2)))
    if not lo < hi:
        raise ValueError(f"bracket_hz must be increasing, got {bracket_hz!r}")

    fixed = _fixed_parts(scenario, flag("noise", noise), 1 << 13)    # modes only move
    lags = np.arange(2)

    def gap(f_hz):
        modes = list(scenario.modes)
        modes[mode_index] = (f_hz, z)
        sc = dataclasses.replace(scenario, modes=tuple(modes))
        R = _autocorrelation(sc, lags, 1.0, fixed)
        return R[1] / R[0] - lam

    grid = np.linspace(lo, hi, 25)
    signs = [np.sign(gap(grid[0]))]
    for i in range(grid.size - 1):     # the first sign change brackets the answer
        signs.append(np.sign(gap(grid[i + 1])))
        if signs[i] != signs[i + 1]:
            return float(brentq(gap, grid[i], grid[i + 1], xtol=0.01))
    return float("nan")


def simulate_open_loop(scenario, n=20000, settle=2000, *, amplitude=1.0):
    """The experiment with the feedback loop cut: PES = -P ext, noise-free, eq. (11).

    The ablation of the loop's part of the bias of (21): the scenario's tones drive the
    plant alone (no controller, no noise; ``scenario.noise`` is ignored).  The rigid
    body 1/s^2 started at rest drifts (a constant velocity from the tones' first
    half-cycle), which a steady-state tone model (11) does not contain; the least-squares
    line of the PES is removed before the band-pass filter.  Returns a :class:`Run`.
    """
    n = count("n", n, 4)
    settle = count("settle", settle, 0, high=n - 3)
    _scenario(scenario)
    ext = estimator.excitation(scenario.tones_hz, scenario.Ts, n, amplitude=positive("amplitude", amplitude))
    pes = -lti.simulate(hdd.plant(scenario.modes, Ts=scenario.Ts), ext) * PES_COUNTS_PER_UNIT
    k = np.arange(n)
    pes = pes - np.polyval(np.polyfit(k, pes, 1), k)
    b, a = scenario.bpf
    return Run(ext, pes, signal.lfilter(b, a, pes), settle)

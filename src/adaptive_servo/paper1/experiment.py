"""The estimation experiment of Kang & Kim (2003), section IV, simulated.

Paper 1's closed servo loop (:func:`adaptive_servo.paper1.hdd.paper_loop`, a Loop) is excited with the tone set (63) or
(66) at the actuator input; the PES picks up non-repeatable runout and measurement
noise; the band-pass filter (64) or (67) cleans it; the LMS estimator (31) runs on the
result.  The paper gives neither its DSP units nor its noise, so this module states
them (:data:`PES_COUNTS_PER_UNIT`, :class:`Noise`) and every chapter that uses them says so.
"""

from collections.abc import Mapping
from dataclasses import dataclass, field

import control
import numpy as np
from scipy import signal

from ..base import cache, paper
from ..core import lti
from ..core.loop import Loop
from ..kernels.state_space import run_blocks
from . import batched, estimator, hdd
from ..base.checks import (MAX_SIZE, below_nyquist, check_modes, count, filter_pair, finite,
                           finite_array, in_range, instance, positive, text)
from .correction import corrected_from_pes
from .measured import DEFAULT_MU_FRACTION, Estimate, analyse, controller_response, estimate_from_pes

__all__ = [
    "PES_COUNTS_PER_UNIT", "Noise", "NO_NOISE", "Scenario", "printed_bpf", "MODE1",
    "MODE2", "Run", "noise_to_pes", "simulate", "closed_loop_pes", "tone_amplitudes",
    "predicted_lambda_star", "simulate_drift", "corrected_estimate_hz",
    "DEFAULT_MU_FRACTION", "Estimate", "settle_samples", "estimate", "estimate_from_pes"
]

PES_COUNTS_PER_UNIT = 2.0**15
"""DSP scaling of the PES: counts per unit of the model's position (a Q15 fixed-point
choice of this book).  With unit-amplitude tones it gives a band-passed PES of about
10 counts RMS for mode 1, where the paper's step sizes satisfy Theorem 1's (38)."""


@dataclass(frozen=True)
class Noise:
    """Noise added to the position before it is read as PES, in PES counts (our choice).

    ``nrro_rms``: non-repeatable runout, white noise through a second-order Butterworth
    low-pass at ``nrro_corner_hz`` (runout lives mostly below the servo bandwidth);
    ``measurement_rms``: white PES demodulation noise.  Both enter
    at the output and reach the PES through the sensitivity S = 1/(1 + L).
    """

    nrro_rms: float = 20.0
    nrro_corner_hz: float = 500.0
    measurement_rms: float = 2.0

    def __post_init__(self):
        in_range("nrro_rms", self.nrro_rms, 0.0, high=np.inf)
        positive("nrro_corner_hz", self.nrro_corner_hz)
        in_range("measurement_rms", self.measurement_rms, 0.0, high=np.inf)


NO_NOISE = Noise(0.0, 500.0, 0.0)


@dataclass(frozen=True)
class Scenario:
    """One estimation run: the tone set, the band-pass filter and the loop it excites."""

    tones_hz: np.ndarray
    bpf: tuple
    modes: tuple = hdd.DEFAULT_MODES
    noise: Noise = field(default_factory=Noise)
    Ts: float = paper.TS

    def __post_init__(self):
        self.check()

    def check(self, name=None):
        """The scenario, its fields checked (again, where a function takes one: a frozen
        Scenario can still be altered through object.__setattr__); with ``name`` the
        errors name ``<name>.<field>``."""
        if name is not None:
            text("name", name)
        try:
            tones = finite_array("tones_hz", self.tones_hz, ndim=1)
            filter_pair("bpf", self.bpf)
            check_modes(self.modes, positive("Ts", self.Ts))
            for f in tones:       # a tone at or above Nyquist aliases onto another one
                below_nyquist("tones_hz", float(f), self.Ts)
            instance("noise", self.noise, Noise)
        except (TypeError, ValueError) as err:
            if name is None:
                raise
            raise type(err)(f"{name}.{err}") from None
        return self


def _scenario(scenario, amplitude=1.0):
    """The scenario, checked again, and the tone amplitude (> 0)."""
    scenario = instance("scenario", scenario, Scenario).check("scenario")
    return scenario, positive("amplitude", amplitude)


def printed_bpf(spec):
    """(b, a) of a band-pass filter exactly as printed, (64) or (67): ``spec`` is a
    mapping with the gain "K" and the coefficient lists "b" and "a"."""
    if not isinstance(spec, Mapping) or not {"K", "b", "a"} <= set(spec):
        raise TypeError(f"spec must be a mapping with keys 'K', 'b' and 'a' (like "
                        f"paper.BPF_MODE1), got {spec!r:.60}")
    return (finite("spec['K']", spec["K"]) * finite_array("spec['b']", spec["b"], ndim=1),
            finite_array("spec['a']", spec["a"], ndim=1))


MODE1 = Scenario(paper.TONES_MODE1_HZ, printed_bpf(paper.BPF_MODE1))
"""First-mode experiment: tones (63), band-pass filter (64) as printed."""
MODE2 = Scenario(paper.TONES_MODE2_HZ, printed_bpf(paper.BPF_MODE2))
"""Second-mode experiment: tones (66), band-pass filter (67) as printed."""


@dataclass(frozen=True)
class Run:
    """Signals of one simulated run (all in PES counts except the excitation)."""

    excitation: np.ndarray
    pes: np.ndarray
    filtered: np.ndarray
    settle: int

    @property
    def x(self):
        """The band-passed PES after the loop's transient, what the estimator sees."""
        return self.filtered[self.settle:]


def noise_to_pes(noise, n, Ts, *, rng):
    """Output noise (NRRO + measurement) in counts, before the loop acts on it."""
    instance("noise", noise, Noise)
    instance("rng", rng, np.random.Generator)
    n = count("n", n, 1, high=MAX_SIZE)
    below_nyquist("noise.nrro_corner_hz", noise.nrro_corner_hz, positive("Ts", Ts))
    b, a = signal.butter(2, noise.nrro_corner_hz, fs=1.0 / Ts)
    raw = signal.lfilter(b, a, rng.standard_normal(n))
    raw *= noise.nrro_rms / max(np.std(raw), 1e-300)
    return raw + noise.measurement_rms * rng.standard_normal(n)


def simulate(scenario, n=20000, seed=0, *, settle=2000, amplitude=1.0):
    """Excite the loop with the scenario's tones and return the PES and band-passed PES.

    PES = -P S ext - S d (ext at the actuator input, d the output noise), in counts
    (:data:`PES_COUNTS_PER_UNIT`); the first ``settle`` samples of the filtered PES are
    the loop's transient and are excluded from :attr:`Run.x`.
    """
    n = count("n", n, 1)
    scenario, amplitude = _scenario(scenario, amplitude)
    settle = count("settle", settle, 0, high=n - 1)
    Ts = scenario.Ts
    rng = np.random.default_rng(count("seed", seed))
    ext = estimator.excitation(scenario.tones_hz, Ts, n, amplitude=amplitude)
    d = None
    if scenario.noise.nrro_rms or scenario.noise.measurement_rms:
        d = noise_to_pes(scenario.noise, n, Ts, rng=rng) / PES_COUNTS_PER_UNIT
    to_pes, sensitivity = _paper_loop_systems(check_modes(scenario.modes), float(Ts))
    pes = _pes(to_pes, sensitivity, ext, d) * PES_COUNTS_PER_UNIT
    b, a = scenario.bpf
    return Run(ext, pes, signal.lfilter(b, a, pes), settle)


@cache.read_only(32)
def _paper_loop_matrices(modes, Ts):
    """(A, B, C, D) of the excitation-to-PES path and of the sensitivity of
    ``hdd.paper_loop(modes)``, read-only: building them cost a third of a
    20,000-sample run, and a chapter simulates one loop with many seeds and noise."""
    loop = hdd.paper_loop(modes, Ts=Ts)
    return tuple(tuple(np.asarray(m, float) for m in (s.A, s.B, s.C, s.D))
                 for s in (loop.excitation_to_pes(), loop.sensitivity()))


def _paper_loop_systems(modes, Ts):
    """(excitation to PES, sensitivity) of paper 1's loop, new systems each call."""
    return tuple(control.ss(*m, Ts) for m in _paper_loop_matrices(modes, Ts))


def _pes(to_pes, sensitivity, excitation, output_noise):
    """-P S excitation - S d from rest, d = ``output_noise`` (or None)."""
    pes = lti.simulate(to_pes, excitation)
    if output_noise is not None:
        pes = pes - lti.simulate(sensitivity, output_noise)
    return pes


def closed_loop_pes(loop, excitation, output_noise=None):
    """PES of a :class:`~adaptive_servo.core.loop.Loop` from rest: -P S excitation - S d.

    The excitation enters the actuator input after the notches; ``output_noise`` d (or
    None) is added to the position before it is read.  Units: those of the loop (the
    paper-1 scenarios scale to DSP counts around it).
    """
    excitation = finite_array("excitation", excitation, ndim=1)
    if output_noise is not None:
        output_noise = finite_array("output_noise", output_noise, ndim=1)
    _loop(loop)
    if output_noise is not None and np.shape(output_noise) != np.shape(excitation):
        raise ValueError(f"output_noise must have the shape of excitation "
                         f"{np.shape(excitation)}, got {np.shape(output_noise)}")
    return _pes(loop.excitation_to_pes(),
                None if output_noise is None else loop.sensitivity(), excitation,
                output_noise)


def tone_amplitudes(scenario, amplitude=1.0):
    """Steady-state amplitude of each tone in the band-passed PES [counts], from the
    frequency responses (no simulation): abs(P S) abs(H_BPF) per tone."""
    scenario, amplitude = _scenario(scenario, amplitude)
    h_bpf = lti.filter_response(*scenario.bpf, scenario.tones_hz, Ts=scenario.Ts)
    gain = _excitation_to_pes_gain(check_modes(scenario.modes), float(scenario.Ts),
                                   tuple(np.asarray(scenario.tones_hz, float).tolist()))
    return amplitude * PES_COUNTS_PER_UNIT * gain * np.abs(h_bpf)


@cache.read_only(64)
def _excitation_to_pes_gain(modes, Ts, tones_hz):
    """abs(P S) at the tones, read-only: :func:`hdd.excitation_to_pes` without notches
    (the same plant, controller and feedback), its controller built once per Ts.  A
    chapter asks for one scenario's tone amplitudes several times (lambda* (21) and
    the strongest tone) and for hundreds of scenarios with one controller."""
    to_pes = -control.feedback(hdd.default_plant(modes, Ts), hdd.default_controller(Ts),
                               sign=-1)
    return np.abs(lti.response_hz(to_pes, np.array(tones_hz)))


def predicted_lambda_star(scenario):
    """lambda* of (21) from the tone amplitudes of the noise-free closed loop."""
    return estimator.lambda_star_from_tones(tone_amplitudes(scenario), scenario.tones_hz,
                                            scenario.Ts)


def simulate_drift(scenario, f1_hz, f2_hz, *, block=227, seed=0, amplitude=1.0):
    """Excite a loop whose modes drift: ``f1_hz``, ``f2_hz`` give each sample's mode
    frequencies (arrays of length n); the plant matrices are recomputed every ``block``
    samples (the state keeps its physical meaning across the switch).  Returns a
    :class:`Run` (PES and band-passed PES in counts, settle 2000 samples)."""
    f1_hz = finite_array("f1_hz", f1_hz, ndim=1)
    f2_hz = finite_array("f2_hz", f2_hz, ndim=1)
    if f1_hz.shape != f2_hz.shape:
        raise ValueError(f"f1_hz and f2_hz must have one shape, got {f1_hz.shape} and {f2_hz.shape}")
    block = count("block", block, 1)
    scenario, amplitude = _scenario(scenario, amplitude)
    n = f1_hz.size
    Ts = scenario.Ts
    starts = np.arange(0, n, block)
    (fa, xa), (fb, xb) = scenario.modes
    M, Be, Bd, Cp, Dp = batched.closed_loop_system(f1_hz[starts], f2_hz[starts], np.full(starts.size, xa),
                                                 xi2=np.full(starts.size, xb), Ts=Ts)
    rng = np.random.default_rng(count("seed", seed))
    ext = estimator.excitation(scenario.tones_hz, Ts, n, amplitude=amplitude)
    d = noise_to_pes(scenario.noise, n, Ts, rng=rng) / PES_COUNTS_PER_UNIT
    pes = np.empty(n)
    # inputs (excitation, output noise): the excitation has no direct feedthrough
    run_blocks(M, np.stack([Be, Bd], axis=2), Cp, np.column_stack([np.zeros(starts.size), Dp]),
                   block, np.column_stack([ext, d]), pes)
    pes *= PES_COUNTS_PER_UNIT
    b, a = scenario.bpf
    return Run(ext, pes, signal.lfilter(b, a, pes), 2000)


def corrected_estimate_hz(run, scenario, amplitude=1.0):
    """Resonance frequency from a run with the closed-loop bias removed (this book's).

    1. the PES is fitted tone by tone (:func:`~adaptive_servo.paper1.correction.tone_responses`), giving T = -P S;
    2. the plant is recovered with the drive's own controller, P = -T/(1 + C T);
    3. the rigid body is divided out (abs(w^2 P) is the mode's own response) and the peak
       over the tone grid is located by parabolic interpolation in log magnitude.

    Needs the tone grid to straddle the peak; returns the peak frequency in Hz.
    """
    instance("run", run, Run)
    instance("scenario", scenario, Scenario)
    pes = run.pes[run.settle:] / PES_COUNTS_PER_UNIT
    modes, Ts = check_modes(scenario.modes), float(scenario.Ts)
    loop = Loop(hdd.default_plant(modes, Ts), hdd.default_controller(Ts))
    return corrected_from_pes(loop, pes, scenario.tones_hz, amplitude=amplitude, start=run.settle)


# --- the experiment on any loop -----------------------------------------------------------

def _loop(loop):
    """A closed-loop stable Loop: an unstable one has no steady PES to estimate from."""
    if not isinstance(loop, Loop):
        raise ValueError(f"loop must be an adaptive_servo.Loop, got {type(loop).__name__}")
    if not loop.is_stable():
        radius = np.max(np.abs(np.linalg.eigvals(np.asarray(loop.excitation_to_pes().A, float))))
        raise ValueError(f"loop must be closed-loop stable: the closed loop is unstable "
                         f"(largest closed-loop pole |z| = {radius:.4g} >= 1), so its PES "
                         "grows without bound; stabilise it (controller, notches) first")
    return loop


def settle_samples(loop, n):
    """Samples until the loop's slowest closed-loop pole has decayed by e^-7 (within
    [200, n // 4]): the transient the estimator must not see."""
    n = count("n", n, 1, high=MAX_SIZE)
    r = np.max(np.abs(np.linalg.eigvals(np.asarray(_loop(loop).excitation_to_pes().A, float))))
    k = 200 if r <= 0 else int(np.ceil(7.0 / max(-np.log(r), 1e-12)))
    return int(np.clip(k, 200, max(200, n // 4)))


def estimate(loop, tones_hz, bpf, *, n=20000, seed=0, amplitude=1.0, noise=None, mu=None,
             settle=None):
    """The paper's estimation experiment on any :class:`~adaptive_servo.core.loop.Loop`.

    The loop is excited with equal tones (10) of ``amplitude`` (the plant's input units)
    at the actuator input; ``noise`` (a :class:`Noise` in the plant's output units, or
    None for a noise-free run) is added at the output and reaches the PES through S; the
    band-pass filter ``bpf`` = (b, a) cleans the PES; the LMS recursion (31) runs with
    step ``mu`` (default
    :data:`~adaptive_servo.paper1.measured.DEFAULT_MU_FRACTION` of 1/gamma).  The first ``settle``
    samples (default :func:`settle_samples`) are the loop's transient and are not used.
    Returns an :class:`Estimate`.
    """
    _loop(loop)
    n = count("n", n, 1000)
    b, a = filter_pair("bpf", bpf)
    amplitude, seed = positive("amplitude", amplitude), count("seed", seed)
    if noise is not None and not isinstance(noise, Noise):
        raise ValueError(f"noise must be None or an experiment.Noise, got {noise!r}")
    Ts = loop.Ts
    settle = settle_samples(loop, n) if settle is None else count("settle", settle, 0, high=n // 2)
    tones = finite_array("tones_hz", tones_hz, ndim=1)
    ext = estimator.excitation(tones, Ts, n, amplitude=amplitude)
    d = None
    if noise is not None and (noise.nrro_rms or noise.measurement_rms):
        d = noise_to_pes(noise, n, Ts, rng=np.random.default_rng(seed))
    pes = closed_loop_pes(loop, ext, d)
    CN = controller_response(loop.controller, loop.notches, tones)
    return analyse(pes, tones, (b, a), Ts=Ts, CN=CN, amplitude=amplitude, settle=settle,
                   mu=mu)

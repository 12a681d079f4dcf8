"""The estimation experiment of Kang & Kim (2003), section IV, simulated.

The closed servo loop of :mod:`adaptive_servo.hdd` is excited with the tone set (63) or
(66) at the actuator input; the PES picks up non-repeatable runout and measurement
noise; the band-pass filter (64) or (67) cleans it; the LMS estimator (31) runs on the
result.  The paper gives neither its DSP units nor its noise, so this module states
them (:data:`PES_COUNTS_PER_UNIT`, :class:`Noise`) and every chapter that uses them says so.
"""

from dataclasses import dataclass, field

import functools

import control
import numpy as np
from scipy import signal

from . import estimator, hdd, lti, paper
from ._checks import below_nyquist, finite_array, in_range, positive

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


NO_NOISE = Noise(0.0, 500.0, 0.0)


@dataclass(frozen=True)
class Scenario:
    """One estimation run: the tone set, the band-pass filter and the loop it excites."""

    tones_hz: np.ndarray
    bpf: tuple
    modes: tuple = hdd.DEFAULT_MODES
    noise: Noise = field(default_factory=Noise)
    Ts: float = paper.TS


def printed_bpf(spec):
    """(b, a) of a band-pass filter exactly as printed, (64) or (67)."""
    return spec["K"] * np.array(spec["b"]), np.array(spec["a"])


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


def noise_to_pes(noise, n, Ts, rng):
    """Output noise (NRRO + measurement) in counts, before the loop acts on it."""
    b, a = signal.butter(2, noise.nrro_corner_hz, fs=1.0 / Ts)
    raw = signal.lfilter(b, a, rng.standard_normal(n))
    raw *= noise.nrro_rms / max(np.std(raw), 1e-300)
    return raw + noise.measurement_rms * rng.standard_normal(n)


def simulate(scenario, n=20000, seed=0, settle=2000, amplitude=1.0):
    """Excite the loop with the scenario's tones and return the PES and band-passed PES.

    PES = -P S ext - S d (ext at the actuator input, d the output noise), in counts
    (:data:`PES_COUNTS_PER_UNIT`); the first ``settle`` samples of the filtered PES are
    the loop's transient and are excluded from :attr:`Run.x`.
    """
    n = int(positive("n", n))
    Ts = scenario.Ts
    rng = np.random.default_rng(seed)
    ext = estimator.excitation(scenario.tones_hz, Ts, n, amplitude)
    to_pes = hdd.excitation_to_pes(scenario.modes, Ts=Ts)
    pes = lti.simulate(to_pes, ext) * PES_COUNTS_PER_UNIT
    if scenario.noise.nrro_rms or scenario.noise.measurement_rms:
        S = control.feedback(1, hdd.open_loop(scenario.modes, Ts=Ts), sign=-1)
        d = noise_to_pes(scenario.noise, n, Ts, rng)
        pes = pes - lti.simulate(S, d)
    b, a = scenario.bpf
    return Run(ext, pes, signal.lfilter(b, a, pes), int(settle))


def tone_amplitudes(scenario, amplitude=1.0):
    """Steady-state amplitude of each tone in the band-passed PES [counts], from the
    frequency responses (no simulation): abs(P S) abs(H_BPF) per tone."""
    to_pes = hdd.excitation_to_pes(scenario.modes, Ts=scenario.Ts)
    h_bpf = lti.filter_response(*scenario.bpf, scenario.tones_hz, scenario.Ts)
    return (amplitude * PES_COUNTS_PER_UNIT
            * np.abs(lti.response_hz(to_pes, scenario.tones_hz)) * np.abs(h_bpf))


def predicted_lambda_star(scenario):
    """lambda* of (21) from the tone amplitudes of the noise-free closed loop."""
    return estimator.lambda_star_from_tones(tone_amplitudes(scenario), scenario.tones_hz,
                                            scenario.Ts)


def tone_responses(record, tones_hz, Ts, amplitude=1.0):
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
    k = np.arange(len(record))
    w = 2 * np.pi * tones * Ts
    A = np.hstack([np.cos(np.outer(k, w)), -np.sin(np.outer(k, w))])
    # normal equations: 2 x tones unknowns against a long record, well conditioned for
    # distinct tones, and 15x faster than lstsq's QR of the tall matrix
    coef = np.linalg.solve(A.T @ A, A.T @ np.asarray(record, float))
    n = w.size
    return (coef[:n] + 1j * coef[n:]) / amplitude


def open_loop_from_closed(T_tones, C_tones):
    """Plant response P from the measured excitation-to-PES response T = -P/(1 + C P).

    Solving for P gives P = -T / (1 + C T); C is the drive's own controller, known to
    its firmware.  Used to remove the closed-loop bias of lambda* (Part III study).
    """
    T_tones = np.asarray(T_tones, complex)
    C_tones = np.asarray(C_tones, complex)
    if T_tones.shape != C_tones.shape:
        raise ValueError(f"T_tones and C_tones must have one shape, got {T_tones.shape} and {C_tones.shape}")
    return -T_tones / (1 + C_tones * T_tones)


def _parabolic_offset(y_left, y_mid, y_right):
    """Vertex of the parabola through three equally spaced samples, in grid steps from
    the middle one (within +-0.5 when the middle sample is the largest)."""
    return 0.5 * (y_left - y_right) / (y_left - 2 * y_mid + y_right)


def parabolic_peak(grid, y):
    """Peak of y sampled on an evenly spaced ``grid`` (last axis), refined by
    a parabola through the largest sample and its two neighbours.

    Returns (position, interior): a maximum at either end of the grid cannot be
    refined, and there the position is that grid point and ``interior`` is False.
    """
    grid = finite_array("grid", grid, ndim=1)
    y = np.asarray(y, float)
    if y.shape[-1] != grid.size or grid.size < 3:
        raise ValueError(f"y must have {grid.size} (>= 3) samples along its last axis, got {y.shape}")
    top = np.argmax(y, axis=-1)
    interior = (top > 0) & (top < grid.size - 1)
    i = np.clip(top, 1, grid.size - 2)[..., None]
    left, mid, right = (np.take_along_axis(y, i + s, axis=-1)[..., 0] for s in (-1, 0, 1))
    with np.errstate(divide="ignore", invalid="ignore"):    # edge rows are discarded below
        refined = grid[i[..., 0]] + (grid[1] - grid[0]) * _parabolic_offset(left, mid, right)
    return np.where(interior, refined, grid[top]), interior


def corrected_estimate_hz(run, scenario, amplitude=1.0):
    """Resonance frequency from a run with the closed-loop bias removed (this book's).

    1. the PES is fitted tone by tone (:func:`tone_responses`), giving T = -P S;
    2. the plant is recovered with the drive's own controller, P = -T/(1 + C T);
    3. the rigid body is divided out (abs(w^2 P) is the mode's own response) and the peak
       over the tone grid is located by parabolic interpolation in log magnitude.

    Needs the tone grid to straddle the peak; returns the peak frequency in Hz.
    """
    Ts = scenario.Ts
    tones = np.asarray(scenario.tones_hz, float)
    pes = run.pes[run.settle:] / PES_COUNTS_PER_UNIT
    T_tones = tone_responses(pes, tones, Ts, amplitude)
    T_tones = T_tones * np.exp(-2j * np.pi * tones * Ts * run.settle)   # record starts at settle
    C = lti.response_hz(hdd.controller(Ts=Ts), tones)
    mode = np.abs(open_loop_from_closed(T_tones, C)) * (2 * np.pi * tones) ** 2
    return float(parabolic_peak(tones, np.log(mode))[0])


def simulate_drift(scenario, f1_hz, f2_hz, block=227, seed=0, amplitude=1.0):
    """Excite a loop whose modes drift: ``f1_hz``, ``f2_hz`` give each sample's mode
    frequencies (arrays of length n); the plant matrices are recomputed every ``block``
    samples (the state keeps its physical meaning across the switch).  Returns a
    :class:`Run` (PES and band-passed PES in counts, settle 2000 samples)."""
    from . import fleet
    f1_hz = finite_array("f1_hz", f1_hz, ndim=1)
    f2_hz = finite_array("f2_hz", f2_hz, ndim=1)
    if f1_hz.shape != f2_hz.shape:
        raise ValueError(f"f1_hz and f2_hz must have one shape, got {f1_hz.shape} and {f2_hz.shape}")
    if int(block) < 1:
        raise ValueError(f"block must be an integer >= 1, got {block!r}")
    n = f1_hz.size
    Ts = scenario.Ts
    starts = np.arange(0, n, int(block))
    (fa, xa), (fb, xb) = scenario.modes
    M, Be, Bd, Cp, Dp = fleet.closed_loop_system(f1_hz[starts], f2_hz[starts], np.full(starts.size, xa),
                                                 np.full(starts.size, xb), Ts=Ts)
    rng = np.random.default_rng(seed)
    ext = estimator.excitation(scenario.tones_hz, Ts, n, amplitude)
    d = noise_to_pes(scenario.noise, n, Ts, rng) / PES_COUNTS_PER_UNIT
    pes = np.empty(n)
    # inputs (excitation, output noise): the excitation has no direct feedthrough
    lti._run_blocks(M, np.stack([Be, Bd], axis=2), Cp, np.column_stack([np.zeros(starts.size), Dp]),
                   int(block), np.column_stack([ext, d]), pes)
    pes *= PES_COUNTS_PER_UNIT
    b, a = scenario.bpf
    return Run(ext, pes, signal.lfilter(b, a, pes), 2000)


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


# --- the closed-loop bias of lambda*, taken apart ----------------------------------------

@functools.lru_cache(maxsize=8)
def _controller(Ts):
    return hdd.controller(Ts=Ts)


def _plant_and_controller(scenario, f_hz):
    """P and C of the scenario's loop at f_hz (the controller does not depend on the modes)."""
    P = lti.response_hz(hdd.plant(scenario.modes, Ts=scenario.Ts), f_hz)
    return P, lti.response_hz(_controller(float(scenario.Ts)), f_hz)


def expected_autocorrelation(scenario, lags=2, amplitude=1.0, noise=True, grid=1 << 13):
    """Expected R(0..lags) of the band-passed PES in steady state [counts^2], no simulation.

    Each tone of amplitude a in the filtered PES adds a^2/2 cos(w l Ts); the noise model
    (if ``noise``) adds (1/pi) int_0^pi Phi(w) abs(S H)^2 cos(w l) dw, with the NRRO
    spectrum of the Butterworth low-pass and the white measurement noise scaled to
    their RMS values, as :func:`noise_to_pes` draws them.
    """
    Ts = scenario.Ts
    if int(lags) != lags or lags < 0:
        raise ValueError(f"lags must be an integer >= 0, got {lags!r}")
    lags = np.arange(int(lags) + 1)
    tones = np.asarray(scenario.tones_hz, float)
    nz = scenario.noise
    with_noise = noise and (nz.nrro_rms or nz.measurement_rms)
    w = (np.arange(grid) + 0.5) * np.pi / grid if with_noise else np.empty(0)  # midpoints of [0, pi]
    f = np.concatenate([tones, w / (2 * np.pi * Ts)])
    P, C = _plant_and_controller(scenario, f)
    gain = np.abs(P / (1 + C * P) * lti.filter_response(*scenario.bpf, f, Ts))   # abs(P S H)
    a = amplitude * PES_COUNTS_PER_UNIT * gain[:tones.size]
    R = 0.5 * (a**2) @ np.cos(np.outer(2 * np.pi * tones * Ts, lags))
    if with_noise:
        b, a_lp = signal.butter(2, nz.nrro_corner_hz, fs=1.0 / Ts)
        shape = np.abs(signal.freqz(b, a_lp, worN=w)[1]) ** 2
        phi = nz.nrro_rms**2 * shape / shape.mean() + nz.measurement_rms**2
        S_H = (gain / np.abs(P))[tones.size:]                                   # abs(S H)
        R = R + (phi * S_H**2) @ np.cos(np.outer(w, lags)) / grid
    return R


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
    modes = scenario.modes
    if mode_index not in range(len(modes)):
        raise ValueError(f"mode_index must be in [0, {len(modes) - 1}], got {mode_index!r}")
    Ts = scenario.Ts
    tones = np.asarray(scenario.tones_hz, float)
    h_bpf = np.abs(lti.filter_response(*scenario.bpf, tones, Ts))
    P = np.abs(lti.response_hz(hdd.plant(modes, Ts=Ts), tones))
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
    import dataclasses
    from scipy.optimize import brentq
    lam = in_range("lam", lam, -1.0, 1.0)
    if mode_index not in range(len(scenario.modes)):
        raise ValueError(f"mode_index must be in [0, {len(scenario.modes) - 1}], got {mode_index!r}")
    f0, z0 = scenario.modes[mode_index]
    z = z0 if damping is None else positive("damping", damping)
    tones = np.asarray(scenario.tones_hz, float)
    if bracket_hz is None:
        bracket_hz = (0.85 * tones.min(), min(1.15 * tones.max(), 0.49 / scenario.Ts))
    lo, hi = (below_nyquist(f"bracket_hz[{i}]", f, scenario.Ts) for i, f in enumerate(bracket_hz))
    if not lo < hi:
        raise ValueError(f"bracket_hz must be increasing, got {bracket_hz!r}")

    def gap(f_hz):
        modes = list(scenario.modes)
        modes[mode_index] = (f_hz, z)
        sc = dataclasses.replace(scenario, modes=tuple(modes))
        R = expected_autocorrelation(sc, 1, noise=noise)
        return R[1] / R[0] - lam
    grid = np.linspace(lo, hi, 25)
    values = np.array([gap(f) for f in grid])
    sign_change = np.nonzero(np.sign(values[:-1]) != np.sign(values[1:]))[0]
    if not sign_change.size:
        return float("nan")
    i = sign_change[0]
    return float(brentq(gap, grid[i], grid[i + 1], xtol=0.01))


def simulate_open_loop(scenario, n=20000, settle=2000, amplitude=1.0):
    """The experiment with the feedback loop cut: PES = -P ext, noise-free, eq. (11).

    The ablation of the loop's part of the bias of (21): the scenario's tones drive the
    plant alone (no controller, no noise; ``scenario.noise`` is ignored).  The rigid
    body 1/s^2 started at rest drifts (a constant velocity from the tones' first
    half-cycle), which a steady-state tone model (11) does not contain; the least-squares
    line of the PES is removed before the band-pass filter.  Returns a :class:`Run`.
    """
    n = int(positive("n", n))
    settle = int(in_range("settle", settle, 0, n - 3))
    ext = estimator.excitation(scenario.tones_hz, scenario.Ts, n, amplitude)
    pes = -lti.simulate(hdd.plant(scenario.modes, Ts=scenario.Ts), ext) * PES_COUNTS_PER_UNIT
    k = np.arange(n)
    pes = pes - np.polyval(np.polyfit(k, pes, 1), k)
    b, a = scenario.bpf
    return Run(ext, pes, signal.lfilter(b, a, pes), settle)


# --- the experiment on any loop -----------------------------------------------------------

DEFAULT_MU_FRACTION = 0.05
"""Step size :func:`estimate` uses when none is given, as a fraction of Theorem 1's
1/gamma (38) for the band-passed PES it sees.  For paper 1's loop it converges within
the first half of 20,000 samples and the time average stays within 6 Hz of lambda*
(0.25 of 1/gamma biases it by 20-40 Hz, 0.02 has not converged by then)."""


@dataclass(frozen=True)
class Estimate:
    """Result of :func:`estimate` (frequencies in Hz; signals in the loop's own units).

    ``lms_hz``: the paper's estimate, the time average of lambda over the second half of
    the LMS run, as a frequency (22); ``lambda_star_hz``: R(1)/R(0) of the band-passed
    PES (21); ``corrected_hz``: the peak of the plant recovered with the loop's own
    controller and notches (closed-loop bias removed); ``corrected_interior`` is False
    when that peak lies on the first or last tone, so the mode may be outside the grid
    and ``corrected_hz`` is only the grid's edge.
    """

    lms_hz: float
    lambda_star_hz: float
    corrected_hz: float
    corrected_interior: bool
    mu: float
    excitation: np.ndarray
    pes: np.ndarray
    filtered: np.ndarray
    lam: np.ndarray
    settle: int


def settle_samples(loop, n):
    """Samples until the loop's slowest closed-loop pole has decayed by e^-7 (within
    [200, n // 4]): the transient the estimator must not see."""
    r = np.max(np.abs(np.linalg.eigvals(np.asarray(loop.excitation_to_pes().A, float))))
    k = 200 if r <= 0 else int(np.ceil(7.0 / max(-np.log(r), 1e-12)))
    return int(np.clip(k, 200, max(200, n // 4)))


def corrected_from_pes(loop, pes, tones_hz, amplitude=1.0, start=0, with_interior=False):
    """Resonance frequency from the PES of a tone experiment, with the loop undone.

    The record (starting at sample ``start`` of the excitation) is fitted tone by tone,
    T = -P S; the plant follows with the loop's own controller and notches,
    P = -T/(1 + C N T); the rigid body is divided out (abs(w^2 P)) and the peak over the
    tone grid refined by a parabola in log magnitude.  The tone grid must straddle the
    peak.  Units of ``pes`` are the plant's output units.  With ``with_interior`` the
    result is (frequency, interior), interior False for a peak on the grid's edge.
    """
    tones = finite_array("tones_hz", tones_hz, ndim=1)
    Ts = loop.Ts
    T = tone_responses(pes, tones, Ts, amplitude) * np.exp(-2j * np.pi * tones * Ts * start)
    CN = loop.response(tones, "controller") * loop.response(tones, "notches")
    mode = np.abs(open_loop_from_closed(T, CN)) * (2 * np.pi * tones) ** 2
    peak, interior = parabolic_peak(tones, np.log(mode))
    return (float(peak), bool(interior)) if with_interior else float(peak)


def estimate(loop, tones_hz, bpf, *, n=20000, seed=0, amplitude=1.0, noise=None, mu=None,
             settle=None):
    """The paper's estimation experiment on any :class:`~adaptive_servo.loop.Loop`.

    The loop is excited with equal tones (10) of ``amplitude`` (the plant's input units)
    at the actuator input; ``noise`` (a :class:`Noise` in the plant's output units, or
    None for a noise-free run) is added at the output and reaches the PES through S; the
    band-pass filter ``bpf`` = (b, a) cleans the PES; the LMS recursion (31) runs with
    step ``mu`` (default :data:`DEFAULT_MU_FRACTION` of 1/gamma).  The first ``settle``
    samples (default :func:`settle_samples`) are the loop's transient and are not used.
    Returns an :class:`Estimate`.
    """
    from .loop import Loop
    if not isinstance(loop, Loop):
        raise ValueError(f"loop must be an adaptive_servo.Loop, got {type(loop).__name__}")
    n = int(positive("n", n))
    if n < 1000:
        raise ValueError(f"n must be at least 1000 samples, got {n}")
    b, a = (finite_array(f"bpf {k}", c, ndim=1) for k, c in zip("ba", bpf))
    if noise is not None and not isinstance(noise, Noise):
        raise ValueError(f"noise must be None or an experiment.Noise, got {noise!r}")
    Ts = loop.Ts
    settle = settle_samples(loop, n) if settle is None else int(settle)
    if not 0 <= settle <= n // 2:
        raise ValueError(f"settle must lie in [0, {n // 2}], got {settle}")
    ext = estimator.excitation(tones_hz, Ts, n, amplitude)
    pes = lti.simulate(loop.excitation_to_pes(), ext)
    if noise is not None and (noise.nrro_rms or noise.measurement_rms):
        d = noise_to_pes(noise, n, Ts, np.random.default_rng(seed))
        pes = pes - lti.simulate(loop.sensitivity(), d)
    filtered = signal.lfilter(b, a, pes)
    x = filtered[settle:]
    mu = DEFAULT_MU_FRACTION * estimator.theorem1_step_limit(x) if mu is None else positive("mu", mu)
    lam = estimator.lms(x, mu)
    corrected, interior = corrected_from_pes(loop, pes[settle:], tones_hz, amplitude, settle,
                                             with_interior=True)
    return Estimate(
        lms_hz=float(estimator.frequency_hz(np.mean(lam[lam.size // 2:]), Ts)),
        lambda_star_hz=float(estimator.frequency_hz(estimator.lambda_star(x), Ts)),
        corrected_hz=corrected, corrected_interior=interior, mu=float(mu), excitation=ext,
        pes=pes, filtered=filtered, lam=lam, settle=settle)

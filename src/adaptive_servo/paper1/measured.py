"""Measured data in: the estimation experiment from a logged PES record, no plant model.

A drive engineer has logged PES records (or a measured frequency response), not a
state-space model of the actuator.  The loop-corrected estimate needs only the record,
the known excitation (tones and amplitude) and the drive's own controller and notches:
the record is fitted tone by tone (a swept-sine fit, not LMS), the plant recovered as
P = -T/(1 + C N T), the rigid body divided out and the peak picked on the tone grid
(:mod:`~adaptive_servo.paper1.correction`).  The paper's LMS estimate (31) and lambda* (21)
run on the band-passed record as in :func:`adaptive_servo.paper1.experiment.estimate`.

Record layout (:func:`read_record`, :func:`write_record`)
    A CSV file with a header row naming two columns, the first ``t_s`` (time [s] since
    the excitation's first sample) or ``k`` (the sample index since then), the second
    ``pes`` (position error in the plant's output units, the units the controller
    reads, e.g. tracks or m); lines starting with ``#`` are comments, and a comment
    ``# Ts_s = <value>`` gives the sampling period of a ``k`` record.  A ``.npy`` file
    holds the same as a structured array with the fields ``t_s`` (or ``k``) and ``pes``,
    or as an (n, 2) float array of ``t_s`` and ``pes``.  Samples are uniform and in
    order.  The excitation is the zero-phase tones (10) of ``amplitude`` (the plant's
    input units, e.g. A) starting at k = 0, so PES per unit amplitude is the loop's
    excitation-to-PES response -P S in (output units) per (input unit).
"""

import csv
import pathlib
import re
from dataclasses import dataclass

import numpy as np
from scipy import signal

from ..base.checks import (MAX_SIZE, below_nyquist, complex_array, count, filter_pair,
                           finite_array, notch_list, positive, system)
from ..core import lti
from . import estimator
from .correction import mode_peak, open_loop_from_closed, tone_responses

__all__ = [
    "DEFAULT_MU_FRACTION", "DEFAULT_BPF_R", "CLIP_COUNT", "CLIP_RATIO", "MIN_LEVELS", "TONE_SNR",
    "Estimate", "Record",
    "write_record", "read_record", "check_record", "controller_response", "band_filter",
    "analyse",
    "estimate_from_pes", "plant_from_response", "estimate_from_response"
]

DEFAULT_MU_FRACTION = 0.05
"""Step size the LMS runs with when none is given, as a fraction of Theorem 1's
1/gamma (38) for the band-passed PES it sees.  For paper 1's loop it converges within
the first half of 20,000 samples and the time average stays within 6 Hz of lambda*
(0.25 of 1/gamma biases it by 20-40 Hz, 0.02 has not converged by then)."""

DEFAULT_BPF_R = 0.6
"""Pole radius r of the band-pass filter (12) :func:`estimate_from_pes` builds when
none is given, centred on the middle of the tone band."""

CLIP_COUNT = 5
"""Fewest samples at the record's extreme value that can make it clipped (:data:`CLIP_RATIO`)."""

CLIP_RATIO = 3.0
"""A record is refused as clipped (a saturated D/A monitor or ADC) when at least
``CLIP_COUNT`` samples share its largest (or smallest) value and that is more than
``CLIP_RATIO`` times as many as share either of the next two values inward (values
within 1e-9 of the record's range count as one).  Clipping piles every sample beyond
the rail onto the rail; an unclipped record, periodic or not, reaches its extreme on
a smooth crest, where a quantised sine puts at most about 2.4 times as many samples on
its top level as on the next one (a periodic record repeats its maximum once per
period, and the next values as often or twice as often).  The rule does not look at
runs in time: a slow tone on a coarse monitor sits on its top level for many samples
in a row without being clipped.  Its limit: a noise-free periodic record clipped only
at its crests (the IEEJ record at 0.95 of its peak: 2 samples a period on the rail, 1
on the next value) looks like an unclipped crest and passes; with 5 % noise the
records clipped at 0.5 to 0.95 of their peak are refused (tests/test_measured.py)."""

MIN_LEVELS = 20
"""A record with fewer distinct values than this is refused: the monitor's step is too
coarse for the signal.  On the IEEJ drive's weaker record (chapter "Your own drive",
12-bit monitor, 5 % noise, 6 seeds) 20 or more levels keep both notches within 5 Hz of
the noise-free design, 16 levels move them by up to 10 Hz, 11 to 14 levels by 25 to 60
Hz."""

TONE_SNR = 5.0
"""A tone is "in the record" when its fitted amplitude exceeds this many standard
errors of the fit (residual RMS times sqrt(2/n)); an absent tone exceeds 5 with
probability exp(-12.5), about 4e-6."""


@dataclass(frozen=True)
class Estimate:
    """Result of :func:`adaptive_servo.paper1.experiment.estimate` and
    :func:`~adaptive_servo.paper1.measured.estimate_from_pes` (frequencies in Hz; signals
    in the loop's own units).

    ``lms_hz``: the paper's estimate, the time average of lambda over the second half of
    the LMS run, as a frequency (22); ``lambda_star_hz``: R(1)/R(0) of the band-passed
    PES (21); ``corrected_hz``: the peak of the plant recovered with the loop's own
    controller and notches (closed-loop bias removed); ``corrected_interior`` is False
    when that peak lies on the first or last tone (a ToneGridWarning is issued), so the
    mode may be outside the grid and ``corrected_hz`` is only the grid's edge;
    ``plant``: the plant's complex response recovered at the tones, P = -T/(1 + C N T).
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
    plant: np.ndarray = None


@dataclass(frozen=True)
class Record:
    """A logged PES record: ``pes`` (output units), sampling period ``Ts`` [s] and
    ``start``, the index of its first sample since the excitation began."""

    pes: np.ndarray
    Ts: float
    start: int = 0

    def __post_init__(self):
        finite_array("pes", self.pes, ndim=1)
        positive("Ts", self.Ts)
        count("start", self.start, 0, high=MAX_SIZE)


def write_record(path, pes, *, Ts, start=0, units="plant output units"):
    """Save a PES record in the documented layout (CSV or ``.npy`` by the suffix):
    columns ``t_s`` and ``pes``, a comment with ``Ts_s`` and the units in a CSV."""
    pes = finite_array("pes", pes, ndim=1)
    Ts, start = positive("Ts", Ts), count("start", start)
    path = pathlib.Path(path)
    t = (start + np.arange(pes.size)) * Ts
    if path.suffix == ".npy":
        rec = np.empty(pes.size, dtype=[("t_s", float), ("pes", float)])
        rec["t_s"], rec["pes"] = t, pes
        np.save(path, rec)
    elif path.suffix == ".csv":
        with open(path, "w", newline="") as f:
            f.write(f"# Ts_s = {float(Ts)!r}\n# pes units: {units}\n")
            w = csv.writer(f)
            w.writerow(("t_s", "pes"))
            w.writerows(zip((repr(float(v)) for v in t), (repr(float(v)) for v in pes)))
    else:
        raise ValueError(f"path must end in .csv or .npy, got {str(path)!r}")
    return path


def _columns_from_csv(path):
    with open(path, newline="") as f:
        lines = f.read().splitlines()
    comments = [ln for ln in lines if ln.startswith("#")]
    rows = [ln for ln in lines if ln.strip() and not ln.startswith("#")]
    if not rows:
        raise ValueError(f"path {str(path)!r} holds no header row (t_s or k, pes)")
    names = [c.strip() for c in next(csv.reader([rows[0]]))]
    try:
        data = np.array([[float(v) for v in r] for r in csv.reader(rows[1:])], float)
    except ValueError as e:
        raise ValueError(f"path {str(path)!r}: every row after the header must be two "
                         f"numbers ({e})") from None
    ts = None
    for ln in comments:
        m = re.match(r"#\s*Ts_s\s*=\s*(\S+)", ln)
        if m:
            ts = float(m.group(1))
    return names, data.reshape(-1, len(names)) if data.size else data, ts


def _columns_from_npy(path):
    arr = np.load(path, allow_pickle=False)
    if arr.dtype.names:
        names = list(arr.dtype.names)
        return names, np.column_stack([arr[n].astype(float) for n in names]), None
    arr = np.asarray(arr, float)
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise ValueError(f"path {str(path)!r} must hold fields (t_s or k, pes) or an "
                         f"(n, 2) array of t_s and pes, got shape {arr.shape}")
    return ["t_s", "pes"], arr, None


def read_record(path, *, Ts=None):
    """Read a PES record in the layout of this module's docstring; returns a
    :class:`Record`.  ``Ts`` is needed for a ``k`` record without a ``Ts_s`` comment,
    and must agree with the ``t_s`` column's spacing when both are given."""
    path = pathlib.Path(path)
    if path.suffix not in (".csv", ".npy"):
        raise ValueError(f"path must end in .csv or .npy, got {str(path)!r}")
    names, data, ts_comment = (_columns_from_csv if path.suffix == ".csv"
                               else _columns_from_npy)(path)
    if len(names) != 2 or names[0] not in ("t_s", "k") or names[1] != "pes":
        raise ValueError(f"path {str(path)!r}: the columns must be (t_s or k, pes), got {names}")
    if data.shape[0] < 2:
        raise ValueError(f"path {str(path)!r} holds {data.shape[0]} samples, need >= 2")
    first, pes = data[:, 0], data[:, 1]
    Ts = ts_comment if Ts is None else positive("Ts", Ts)
    if names[0] == "t_s":
        step = float(np.mean(np.diff(first)))
        Ts = step if Ts is None else Ts
        if step <= 0 or np.max(np.abs(np.diff(first) - Ts)) > 1e-6 * Ts:
            raise ValueError(f"path {str(path)!r}: t_s must be uniform with step Ts = {Ts!r} s")
        index = first / Ts
    else:
        if Ts is None:
            raise ValueError(f"Ts must be given for a k record without a Ts_s comment "
                             f"({str(path)!r})")
        index = first
        if np.any(np.diff(index) != 1):
            raise ValueError(f"path {str(path)!r}: k must count 0, 1, 2, ... in steps of 1")
    if abs(index[0] - round(index[0])) > 1e-6 or index[0] < -0.5:
        raise ValueError(f"path {str(path)!r}: the first sample must lie on a sample "
                         f"k >= 0 of the excitation, got k = {index[0]:g}")
    return Record(pes, float(Ts), int(round(index[0])))


def _tones(tones_hz, Ts):
    """The tone frequencies, each strictly between 0 and the Nyquist frequency."""
    tones = finite_array("tones_hz", tones_hz, ndim=1)
    for i, f in enumerate(tones):
        below_nyquist(f"tones_hz[{i}]", float(f), Ts)
    return tones


def _pile_at_extremes(raw):
    """For the largest and the smallest value: (name, value, samples there, most
    samples at either of the next two values inward), values within 1e-9 of the
    record's range counted as one."""
    x = np.sort(raw)
    tol = 1e-9 * (x[-1] - x[0])
    cluster = np.concatenate([[0], np.cumsum(np.diff(x) > tol)])
    counts = np.bincount(cluster)
    out = []
    for name, c, at in (("largest", counts[::-1], -1), ("smallest", counts, 0)):
        out.append((name, x[at], int(c[0]), int(np.max(c[1:3], initial=0))))
    return out


def check_record(pes, tones_hz, Ts, *, settle=0):
    """The record, checked: finite, on enough levels, not clipped, long enough to resolve the tones
    after ``settle`` samples, not growing (a loop that logged it unstable), and every
    tone present (fit amplitude above :data:`TONE_SNR` standard errors).  Returns the
    record as a float array; a bad record raises ValueError saying what is wrong."""
    raw = finite_array("pes", pes, ndim=1, check_finite=False)
    bad = np.flatnonzero(~np.isfinite(raw))
    if bad.size:
        raise ValueError(f"pes must contain only finite values: {raw[bad[0]]} at index "
                         f"{bad[0]} ({bad.size} samples); a record that ends in inf or NaN "
                         "comes from an unstable loop or a broken log")
    Ts = positive("Ts", Ts)
    tones = _tones(tones_hz, Ts)
    if tones.size == 0 or np.unique(tones).size != tones.size:
        raise ValueError(f"tones_hz must be distinct tones (at least one), got {tones_hz!r:.60}")
    settle = count("settle", settle, 0, high=max(raw.size - 1, 0))
    levels = np.unique(raw).size
    if levels < MIN_LEVELS:
        raise ValueError(f"pes takes only {levels} distinct values (< {MIN_LEVELS}): the "
                         "monitor's step is too coarse for the signal; narrow the full-scale "
                         "range or raise the tone amplitude")
    for name, value, n_at, n_next in _pile_at_extremes(raw):
        if n_at >= CLIP_COUNT and n_at > CLIP_RATIO * n_next:
            raise ValueError(f"pes looks clipped: {n_at} samples at its {name} value "
                             f"{value:g}, against at most {n_next} at either of the next "
                             f"two values (clipped: >= {CLIP_COUNT} and > {CLIP_RATIO:g} "
                             "times as many); lower the tone amplitude or widen the "
                             "monitor's full-scale range")
    x = raw[settle:]
    spacing = np.min(np.diff(np.sort(tones))) if tones.size > 1 else tones[0] / 10
    need = max(int(np.ceil(1.0 / (spacing * Ts))), 2 * tones.size + 1, 3)
    if x.size < need:
        raise ValueError(f"pes is too short to resolve the tones: {x.size} samples after "
                         f"settle = {settle}, need >= {need} (1/(tone spacing {spacing:g} Hz "
                         f"x Ts)); log longer or space the tones wider")
    tenth = max(x.size // 10, 1)
    growth = np.std(x[-tenth:]) / max(np.std(x[:tenth]), 1e-300)
    if growth > 10.0:
        raise ValueError(f"pes grows {growth:.3g}-fold over the record: the closed loop that "
                         "logged it is unstable (or far from steady state; raise settle)")
    c = tone_responses(x, tones, Ts)
    k = np.arange(x.size)
    fit = np.real(np.exp(1j * np.outer(k, 2 * np.pi * tones * Ts)) @ c)
    se = np.std(x - fit) * np.sqrt(2.0 / x.size)
    weak = np.flatnonzero(np.abs(c) <= TONE_SNR * max(se, 1e-300))
    if weak.size:
        raise ValueError(f"tones_hz {tones[weak].tolist()!r:.80} are not in the record: their "
                         f"fitted amplitudes are within {TONE_SNR:g} standard errors "
                         f"({se:.3g}) of zero; check the tones, Ts and the record")
    return raw


def controller_response(controller, notches, tones_hz):
    """C N at the tones from the drive's controller (a discrete python-control system)
    and notches ((b, a) pairs at the controller's dt)."""
    Ts = system("controller", controller)
    tones = _tones(tones_hz, Ts)
    CN = lti.response_hz(controller, tones)
    for b, a in notch_list("notches", notches):
        CN = CN * lti.filter_response(b, a, tones, Ts=Ts)
    return CN


def band_filter(tones_hz, Ts):
    """The band-pass filter (12) centred on the middle of the tone band, pole radius
    :data:`DEFAULT_BPF_R`: the default of :func:`estimate_from_pes` and of the recipe."""
    tones = _tones(tones_hz, Ts)
    if tones.size == 0:
        raise ValueError("tones_hz must hold at least one tone")
    return estimator.bandpass(0.5 * (tones.min() + tones.max()), DEFAULT_BPF_R, Ts)


def analyse(pes, tones_hz, bpf, *, Ts, CN, amplitude=1.0, settle=0, start=0, mu=None,
            rigid=None):
    """The estimates from a PES record already checked: LMS (31) and lambda* (21) on
    the band-passed record after ``settle``, and the corrected estimate from the tone fit
    with the loop's C N at the tones (``CN``); ``start`` is the record's first sample
    since the excitation began.  Returns an :class:`Estimate`."""
    pes = finite_array("pes", pes, ndim=1)
    b, a = filter_pair("bpf", bpf)
    tones = finite_array("tones_hz", tones_hz, ndim=1)
    settle = count("settle", settle, 0, high=pes.size - 3)
    start, Ts = count("start", start, 0, high=MAX_SIZE), positive("Ts", Ts)
    amplitude, CN = positive("amplitude", amplitude), complex_array("CN", CN, ndim=1)
    if CN.shape != tones.shape:
        raise ValueError(f"CN must hold one value per tone of tones_hz ({tones.size}), got "
                         f"shape {CN.shape}")
    filtered = signal.lfilter(b, a, pes)
    x = filtered[settle:]
    mu = DEFAULT_MU_FRACTION * estimator.theorem1_step_limit(x) if mu is None else positive("mu", mu)
    lam = estimator.lms(x, mu)
    phase = np.exp(-2j * np.pi * tones * Ts * (start + settle))
    T = tone_responses(pes[settle:], tones, Ts, amplitude=amplitude) * phase
    P = open_loop_from_closed(T, CN)
    corrected, interior = mode_peak(tones, P, rigid=rigid)
    return Estimate(
        lms_hz=float(estimator.frequency_hz(np.mean(lam[lam.size // 2:]), Ts)),
        lambda_star_hz=float(estimator.frequency_hz(estimator.lambda_star(x), Ts)),
        corrected_hz=corrected, corrected_interior=interior, mu=float(mu),
        excitation=estimator.excitation(tones, Ts, pes.size, amplitude=amplitude),
        pes=pes, filtered=filtered, lam=lam, settle=settle, plant=P)


def estimate_from_pes(pes, tones_hz, *, Ts, controller, notches=(), amplitude, bpf=None,
                      settle=None, start=0, mu=None, rigid=None):
    """The estimation experiment from a logged PES record, with no plant model.

    ``pes``: the record (1-D, the plant's output units, or a
    :class:`~adaptive_servo.paper1.measured.Record`, whose ``Ts`` and ``start`` are then
    used, ``Ts`` None or equal); ``tones_hz`` and ``amplitude`` (the plant's input
    units) the excitation that was applied at the actuator input from sample 0;
    ``controller`` and ``notches`` the drive's own, as they were while logging;
    ``bpf`` = (b, a) (default: (12) centred on the tone band,
    r = :data:`~adaptive_servo.paper1.measured.DEFAULT_BPF_R`);
    the first ``settle`` samples (default a tenth of the record) are the loop's
    transient.  ``rigid``: the rigid body's response at the tones (default 1/w^2).
    Returns the :class:`~adaptive_servo.paper1.measured.Estimate` that
    :func:`adaptive_servo.paper1.experiment.estimate` returns.
    """
    if isinstance(pes, Record):
        if Ts is not None and abs(positive("Ts", Ts) - pes.Ts) > 1e-9 * pes.Ts:
            raise ValueError(f"Ts must be None or the record's Ts = {pes.Ts!r}, got {Ts!r}")
        pes, Ts, start = pes.pes, pes.Ts, pes.start
    Ts = positive("Ts", Ts)
    system("controller", controller, Ts)
    n = np.size(pes)
    settle = n // 10 if settle is None else count("settle", settle, 0, high=max(n // 2, 0))
    tones = finite_array("tones_hz", tones_hz, ndim=1)
    pes = check_record(pes, tones, Ts, settle=settle)       # the tones are checked there
    if bpf is None:
        bpf = band_filter(tones, Ts)
    return analyse(pes, tones, bpf, Ts=Ts, CN=controller_response(controller, notches, tones),
                   amplitude=positive("amplitude", amplitude), settle=settle,
                   start=count("start", start, 0, high=MAX_SIZE), mu=mu, rigid=rigid)


_KINDS = ("excitation_to_pes", "open_loop", "plant")


def plant_from_response(response, CN, *, of="excitation_to_pes"):
    """The plant's response from a measured one: the excitation-to-PES response T
    (P = -T/(1 + C N T)), the open loop L = C N P (P = L / (C N)) or the plant itself."""
    if of not in _KINDS:
        raise ValueError(f"of must be one of {_KINDS}, got {of!r}")
    H, CN = complex_array("response", response, ndim=1), complex_array("CN", CN, ndim=1)
    if CN.shape != H.shape:
        raise ValueError(f"CN must hold one value per value of response ({H.size}), got "
                         f"shape {CN.shape}")
    if of == "excitation_to_pes":
        return open_loop_from_closed(H, CN)
    return H / CN if of == "open_loop" else H


def estimate_from_response(f_hz, response, *, controller, notches=(), of="excitation_to_pes",
                           rigid=None):
    """Corrected estimate from a measured frequency response (a dynamic signal
    analyser's sweep): ``f_hz`` an evenly spaced grid around the mode, ``response`` the
    complex values there (``of``: excitation to PES, open loop or plant).  Returns
    (frequency_hz, interior) of the mode's peak, as in :func:`estimate_from_pes`."""
    f = finite_array("f_hz", f_hz, ndim=1)
    Ts = system("controller", controller)
    if f.size < 3 or np.any(np.abs(np.diff(f) - (f[1] - f[0])) > 1e-6 * abs(f[1] - f[0])):
        raise ValueError(f"f_hz must be an evenly spaced grid of >= 3 frequencies, got {f.size}")
    if np.any((f <= 0) | (f >= 0.5 / Ts)) or f[1] <= f[0]:
        raise ValueError(f"f_hz must ascend inside (0, {0.5 / Ts:g}) Hz")
    H = complex_array("response", response, ndim=1)
    if H.shape != f.shape:
        raise ValueError(f"response must hold {f.size} finite complex values, got {H.shape}")
    P = plant_from_response(H, controller_response(controller, notches, f), of=of)
    return mode_peak(f, P, rigid=rigid)

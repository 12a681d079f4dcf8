"""Oracles for core.margins (issue 24): random loops against a dense scan evaluated with
numpy's polyval on the loop's transfer function, and against python-control.

tests/test_margins.py already scans paper 1's drive with two random modes; here the
loops are built from scratch (python-control's c2d of continuous prototypes) in four
families: several gain crossings, conditionally stable loops, lightly damped modes near
Nyquist, and a phase crossover at Nyquist.

Tolerances.  The package refines every crossing by Brent's method to 1e-9 Hz; the
scan brackets each crossing between two points of a linear grid of spacing h = 0.028 Hz
(400,001 points).  Within a bracket abs(L) and arg(L) are monotone (h is below a
thousandth of the narrowest half-width used, 2.8 Hz), so the package's crossing must lie
in the scan's bracket (+-1e-6 Hz for Brent's tolerance and rounding), and its phase or
gain margin between the values at the bracket's two ends (+-1e-6 deg or dB: the
change over 1e-9 Hz is below 1e-8).  That is a bound, not a fitted tolerance: an
interpolated estimate is reported alongside in the lead's note.
"""

import warnings

import control
import numpy as np
import pytest

from adaptive_servo import margins, paper

TS = paper.TS
FN = 0.5 / TS
F_MIN = 10.0
N_SCAN = 400_001
SLACK_HZ = 1e-6
SLACK = 1e-6


def _tf_arrays(L):
    num, den = control.tfdata(control.tf(L))
    return np.asarray(num[0][0], float), np.asarray(den[0][0], float)


def _H(num, den, f):
    z = np.exp(2j * np.pi * np.asarray(f) * TS)
    return np.polyval(num, z) / np.polyval(den, z)


def dense_scan(L):
    """Brackets of every crossing on the linear grid [F_MIN, FN) and L at Nyquist."""
    num, den = _tf_arrays(L)
    f = np.linspace(F_MIN, FN, N_SCAN)[:-1]        # Nyquist itself separately (L real)
    H = _H(num, den, f)
    g = np.log(np.abs(H))
    gain = np.nonzero((g[:-1] > 0) != (g[1:] > 0))[0]
    im = H.imag
    cross = np.nonzero(np.sign(im[:-1]) != np.sign(im[1:]))[0]
    # keep crossings of the negative real axis (L at the bracket's ends on that side)
    phase = cross[(H.real[cross] < 0) & (H.real[cross + 1] < 0)]
    return f, H, gain, phase, float(np.real(_H(num, den, FN)))


def _random_modes(L, rng, k, lo=0.3, hi=0.99, zeta=(0.002, 0.03)):
    for _ in range(k):
        w = 2 * np.pi * rng.uniform(lo, hi) * FN
        z = rng.uniform(*zeta)
        L = L * control.c2d(control.tf([w * w], [1, 2 * z * w, w * w]), TS, "zoh")
    return L


def loop_several_crossings(seed):
    """Double integrator with a lead (crossover 500-2000 Hz) and 1-3 lightly damped modes
    whose peaks may rise above 0 dB again."""
    rng = np.random.default_rng(seed)
    wc = 2 * np.pi * rng.uniform(500, 2000)
    s = control.tf("s")
    Lc = (s / (wc / 3) + 1) / (s * s / wc**2 * (s / (3 * wc) + 1)) / 3
    L = _random_modes(control.c2d(Lc, TS, "zoh"), rng, rng.integers(1, 4))
    return L * rng.uniform(0.7, 1.5)


def loop_conditionally_stable(seed):
    """K (s/wz + 1)^2 / (s^3 (s/wp + 1)^2): phase below -180 deg at low frequency, above
    it around crossover, below again beyond: phase crossovers on both sides."""
    rng = np.random.default_rng(100 + seed)
    wz, wp = 2 * np.pi * rng.uniform(80, 250), 2 * np.pi * rng.uniform(5000, 9000)
    s = control.tf("s")
    shape = (s / wz + 1) ** 2 / (s**3 * (s / wp + 1) ** 2)
    w0 = np.sqrt(wz * wp) * rng.uniform(0.7, 1.4)
    K = 1 / abs(control.evalfr(shape, 1j * w0))
    return _random_modes(control.c2d(K * shape, TS, "zoh"), rng, rng.integers(0, 2))


def loop_mode_near_nyquist(seed):
    """A double-integrator loop and a mode at 0.85-0.99 Nyquist with damping 5e-4-3e-3,
    scaled so that its peak rises 0.1-3 dB above 0 dB: two crossings a few Hz apart."""
    rng = np.random.default_rng(200 + seed)
    wc = 2 * np.pi * 1000.0
    s = control.tf("s")
    base = control.c2d((s / (wc / 3) + 1) / (s * s / wc**2 * (s / (3 * wc) + 1)) / 3, TS, "zoh")
    L = _random_modes(base, rng, 1, lo=0.85, hi=0.99, zeta=(5e-4, 3e-3))
    num, den = _tf_arrays(L)
    f = np.linspace(0.8 * FN, FN, 200_001)
    peak = np.abs(_H(num, den, f)).max()
    delta_db = rng.uniform(0.1, 3.0)
    return L * (10 ** (delta_db / 20) / peak)


def loop_nyquist_crossover(seed):
    """K/(z - 1) times a random real first-order section: L(-1) is real; the gain is
    chosen so that L(-1) < 0 and the gain margin is set at Nyquist."""
    rng = np.random.default_rng(300 + seed)
    a, b = rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6)
    shape = control.tf([1, -a], [1, -1], TS) * control.tf([1], [1, -b], TS)
    num, den = _tf_arrays(shape)
    at_nyquist = np.polyval(num, -1.0) / np.polyval(den, -1.0)
    sign = -np.sign(at_nyquist)         # make L(-1) negative ...
    gm_db = rng.uniform(1.0, 10.0)      # ... with this gain margin there
    return sign * 10 ** (-gm_db / 20) / abs(at_nyquist) * shape


FAMILIES = {"several crossings": loop_several_crossings,
            "conditionally stable": loop_conditionally_stable,
            "mode near Nyquist": loop_mode_near_nyquist,
            "crossover at Nyquist": loop_nyquist_crossover}
CASES = [(name, seed) for name in FAMILIES for seed in range(6)]


def _between(x, a, b, slack):
    return min(a, b) - slack <= x <= max(a, b) + slack


@pytest.mark.parametrize("family, seed", CASES)
def test_margins_equal_a_dense_polyval_scan(family, seed):
    L = FAMILIES[family](seed)
    m = margins.margins(L, F_MIN)
    f, H, gain, phase, L_nyq = dense_scan(L)
    # every gain crossing, each inside its bracket
    got = np.array(m.gain_crossovers_hz)
    assert got.size == gain.size, (family, seed, got, f[gain])
    for x, i in zip(got, gain):
        assert f[i] - SLACK_HZ <= x <= f[i + 1] + SLACK_HZ
    # the crossover: the first fall through 0 dB, and the phase margin there
    first = next(j for j, i in enumerate(gain) if abs(H[i]) > 1)
    i = gain[first]
    assert m.crossover_hz == got[first]
    pm = np.degrees(np.angle(-H[[i, i + 1]]))
    assert _between(m.phase_margin_deg, *pm, SLACK)
    # phase crossovers below Nyquist in their brackets, Nyquist when L(-1) < 0
    at_nyq = L_nyq < 0
    fp = np.array(m.phase_crossovers_hz)
    inner = fp[fp < FN]
    assert inner.size == phase.size, (family, seed, fp, f[phase])
    for x, i in zip(inner, phase):
        assert f[i] - SLACK_HZ <= x <= f[i + 1] + SLACK_HZ
    assert (fp.size > inner.size) == at_nyq
    # gain margin: the smallest over the crossovers above the crossover, bounded by
    # the bracket ends' values (exact at Nyquist)
    ends = [-20 * np.log10(np.abs(H[[i, i + 1]])) for i in phase if f[i] > m.crossover_hz]
    if at_nyq:
        ends.append(np.full(2, -20 * np.log10(abs(L_nyq))))
    if ends:
        lo = min(e.min() for e in ends)
        hi = min(e.max() for e in ends)
        assert lo - SLACK <= m.gain_margin_db <= hi + SLACK
    else:
        assert m.gain_margin_db == np.inf
    # stability: the roots of den + num, the closed loop's characteristic polynomial
    num, den = _tf_arrays(L)
    char = np.polyadd(den, num)
    assert m.stable == bool(np.max(np.abs(np.roots(char))) < 1)


def test_the_families_reach_what_they_are_for():
    """The generators are not vacuous: several gain crossings, phase crossovers on both
    sides of the crossover, close pairs near Nyquist and gain margins at Nyquist."""
    several = [len(margins.margins(loop_several_crossings(s)).gain_crossovers_hz)
               for s in range(6)]
    assert max(several) >= 3
    for s in range(6):
        m = margins.margins(loop_conditionally_stable(s))
        fp = np.array(m.phase_crossovers_hz)
        assert fp.min() < m.crossover_hz < fp.max()
        fc = np.array(margins.margins(loop_mode_near_nyquist(s)).gain_crossovers_hz)
        assert fc.size >= 3 and fc[-1] > 0.85 * FN and fc[-1] - fc[-2] < 60.0
        m = margins.margins(loop_nyquist_crossover(s))
        assert m.phase_crossovers_hz[-1] == FN


def test_a_narrow_pair_of_crossings_is_not_lost():
    """A mode of damping 0.001 at 10 kHz whose peak is 0.3 dB above 0 dB: its two
    crossings lie 5.4 Hz apart, inside one 17.6 Hz cell of the 4000-point log grid;
    before issue 24 margins listed neither."""
    wc = 2 * np.pi * 1000.0
    s = control.tf("s")
    base = control.c2d((s / (wc / 3) + 1) / (s * s / wc**2 * (s / (3 * wc) + 1)) / 3, TS, "zoh")
    w = 2 * np.pi * 10000.0
    L = base * control.c2d(control.tf([w * w], [1, 0.002 * w, w * w]), TS, "zoh")
    num, den = _tf_arrays(L)
    f = np.linspace(9900, 10100, 200_001)
    L = L * (10 ** (0.3 / 20) / np.abs(_H(num, den, f)).max())
    fc = np.array(margins.margins(L).gain_crossovers_hz)
    assert fc.size == 3 and 3.0 < fc[2] - fc[1] < 8.0
    assert np.allclose(np.abs(_H(*_tf_arrays(L), fc)), 1.0, atol=1e-9)


@pytest.mark.parametrize("family, seed", [(n, s) for n in FAMILIES for s in range(3)])
def test_margins_equal_python_controls_polynomial_margins(family, seed):
    """python-control's stability_margins(returnall=True, method='poly') finds the
    crossings as roots of polynomials on the unit circle, with its own conventions:
    all crossings (also below the crossover) rather than the lowest crossover and the
    gain margin above it; PM = (arg L mod 360) - 180, equal to our arg(-L) away from
    +-180 deg; GM as a ratio 1/abs(L), ours in dB.  Two differences of its method are
    filtered, not hidden: it keeps roots up to eps**(1/degree) (about 0.2) off the unit
    circle, which adds spurious "crossings" near resonances and near z = 1 (here kept
    only where abs(L) = 1, or L is real and negative, to 1e-6); and it never reports
    the phase crossover at Nyquist (z = -1), which ours includes (issue 24, item 1).
    Frequencies agree to 1e-6 relative (np.roots' backward error, about 1e-13 on these
    polynomials of degree <= 14, amplified by clustered roots near lightly damped
    poles: measured below 1e-8), margins to 1e-4 deg and dB.
    """
    L = FAMILIES[family](seed)
    m = margins.margins(L, F_MIN)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")          # 0 Hz roots: abs(L) infinite there
        gm, pm, _, w180, wc, _ = control.stability_margins(control.tf(L), returnall=True,
                                                           method="poly")
    num, den = _tf_arrays(L)
    f_gain, f_phase = wc / (2 * np.pi), w180 / (2 * np.pi)
    with np.errstate(divide="ignore", invalid="ignore"):     # its roots at z = 1
        Hg, Hp = _H(num, den, f_gain), _H(num, den, f_phase)
    keep = (f_gain > F_MIN) & (np.abs(np.abs(Hg) - 1) < 1e-6)
    assert np.allclose(np.sort(f_gain[keep]), m.gain_crossovers_hz, rtol=1e-6, atol=0)
    order = np.argsort(f_gain[keep])
    pm_ours = np.degrees(np.angle(-_H(num, den, m.gain_crossovers_hz)))
    assert np.allclose(pm[keep][order], pm_ours, atol=1e-4)
    keep = (f_phase > F_MIN) & (np.abs(Hp.imag) < 1e-6 * np.abs(Hp)) & (Hp.real < 0)
    ours = np.array(m.phase_crossovers_hz)
    nyquist = ours.size and ours[-1] == FN
    assert not np.any(f_phase >= FN * (1 - 1e-9))        # python-control: none at z = -1
    assert np.allclose(np.sort(f_phase[keep]), ours[:ours.size - nyquist], rtol=1e-6, atol=0)
    above = f_phase[keep] > m.crossover_hz
    gms = list(20 * np.log10(gm[keep][above]))
    if nyquist:
        gms.append(-20 * np.log10(abs(_H(num, den, FN))))
    assert m.gain_margin_db == pytest.approx(min(gms, default=np.inf), abs=1e-4)


def test_python_controls_default_gain_margin_is_another_definition():
    """The convention difference made visible: on a conditionally stable loop whose
    crossover sits close above the lower phase crossover, python-control's scalar gm
    is the margin closest to 0 dB over all phase crossovers, here the gain-reduction
    margin below the crossover (-12.5 dB at 161 Hz), which ours leaves out (22.7 dB at
    3.7 kHz, above the crossover)."""
    s = control.tf("s")
    wz, wp = 2 * np.pi * 150, 2 * np.pi * 7000
    shape = (s / wz + 1) ** 2 / (s**3 * (s / wp + 1) ** 2)
    K = 1 / abs(control.evalfr(shape, 0.4j * np.sqrt(wz * wp)))
    L = control.c2d(K * shape, TS, "zoh")
    m = margins.margins(L)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gm, pm, _, wpc, _, _ = control.stability_margins(control.tf(L), method="poly")
    assert wpc / (2 * np.pi) < m.crossover_hz < m.phase_crossovers_hz[-1]
    assert 20 * np.log10(gm) < 0 < m.gain_margin_db
    assert pm == pytest.approx(m.phase_margin_deg, abs=1e-4)   # one gain crossover

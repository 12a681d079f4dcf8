"""The vectorised fleet computations equal the single-drive model of hdd.py."""

import control
import numpy as np
import pytest

from adaptive_servo import margins, lti
from adaptive_servo import Loop, fleet, hdd, notch, paper

TS = paper.TS
F1 = np.array([7400.0, 6900.0, 8100.0])
F2 = np.array([10050.0, 9400.0, 10900.0])
XI = np.array([0.03, 0.01, 0.06])


def test_plant_response_equals_state_space_model():
    f = np.geomspace(50, 11300, 200)
    P = fleet.plant_response(F1, F2, XI, xi2=XI, f_hz=f)
    for i in range(3):
        ref = lti.response_hz(hdd.plant(((F1[i], XI[i]), (F2[i], XI[i]))), f)
        # two routes to the same sampled model differ by rounding, which the double
        # integrator amplifies at low frequency (1/(w Ts)^2 ~ 1e3)
        assert np.max(np.abs(P[i] / ref - 1)) < 1e-10


@pytest.mark.parametrize("with_notches", [False, True])
def test_closed_loop_radius_equals_python_control(with_notches):
    nts = [notch.design(7400, TS, -20, 0.3), notch.design(10050, TS, -20, 0.3)] if with_notches else []
    rad = fleet.drive_radius(F1, F2, XI, xi2=XI, notches=nts)
    for i in range(3):
        L = hdd.open_loop(((F1[i], XI[i]), (F2[i], XI[i])), notches=nts)
        ref = np.max(np.abs(np.linalg.eigvals(control.feedback(L, 1, sign=-1).A)))
        assert rad[i] == pytest.approx(ref, abs=1e-10)


def test_loop_metrics_match_single_drive_margins():
    f = np.concatenate([np.geomspace(100, 4000, 600), np.linspace(4000, 11330, 4000)[1:]])
    P = fleet.plant_response(F1[:1], F2[:1], XI[:1], xi2=XI[:1], f_hz=f)
    L = fleet.controller_response(f) * P
    fc, pm, gm = margins.grid_margins(L, f)
    Lr = hdd.open_loop()
    assert fc[0] == pytest.approx(hdd.crossover_hz(Lr), rel=1e-3)
    assert pm[0] == pytest.approx(hdd.phase_margin_deg(Lr), abs=0.05)
    assert gm[0] == pytest.approx(hdd.gain_margin_db(Lr), abs=0.05)


def test_draw_keeps_its_random_numbers_across_choices():
    base = fleet.draw(500, seed=3)
    none = fleet.draw(500, seed=3, spread=0.0, temp_coeff=0.0, damping=(0.03, 0.03))
    assert np.array_equal(none.f1_hz, np.full(500, paper.MODE1_HZ_ESTIMATED))
    assert np.array_equal(none.f2_hz, np.full(500, paper.MODE2_HZ_ESTIMATED))
    assert np.array_equal(none.xi1, np.full(500, 0.03))
    assert np.array_equal(base.temp_c, none.temp_c)       # same draw order
    drift = 1 - 0.001 * (base.temp_c - 25)
    m1 = base.f1_hz / (paper.MODE1_HZ_ESTIMATED * drift) - 1
    assert np.abs(m1).max() <= 0.1 + 1e-12 and np.abs(m1).max() > 0.09
    assert 0.015 <= base.xi2.min() and base.xi2.max() <= 0.045
    assert np.array_equal(base.subset(7).f2_hz, base.f2_hz[:7])


def test_tone_estimates_equal_the_single_drive_experiment():
    import dataclasses
    from adaptive_servo import estimator, experiment
    drives = fleet.Fleet(np.array([7420.0, 6600.0]), np.array([10050.0, 9900.0]),
                         np.array([0.03, 0.02]), np.array([0.03, 0.04]), np.zeros(2))
    lam, peak, interior = fleet.tone_estimates(drives.plants(), hdd.controller(),
                                               paper.TONES_MODE1_HZ, bpf=experiment.MODE1.bpf)
    for i in range(2):
        sc = dataclasses.replace(experiment.MODE1, modes=((drives.f1_hz[i], drives.xi1[i]),
                                                          (drives.f2_hz[i], drives.xi2[i])))
        assert lam[i] == pytest.approx(experiment.predicted_lambda_star(sc), abs=1e-12)
    assert list(interior) == [True, False]
    f = np.linspace(7300, 7500, 2001)       # peak of abs(w^2 P) on a fine grid
    P = lti.response_hz(hdd.plant(((7420.0, 0.03), (10050.0, 0.03))), f)
    assert peak[0] == pytest.approx(f[np.argmax(np.abs(P) * f**2)], abs=3.0)
    assert peak[1] == pytest.approx(estimator.frequency_hz(lam[1], TS), abs=1e-9)


@pytest.mark.parametrize("model", ["derived", "printed"])
def test_evaluate_equals_the_per_drive_functions(model):
    """The generic engine (modal plants, any controller) against the physical model and
    the paper's controller, drive by drive."""
    drives = fleet.Fleet(F1, F2, XI, XI, np.zeros(3))
    f = np.concatenate([np.geomspace(100, 4000, 300), np.linspace(4000, 11330, 1200)[1:]])
    wide = [fleet.fixed_notches(3, 7400.0, 1.0), fleet.fixed_notches(3, 10050.0, 1.0)]
    ctrl = hdd.controller(estimator_model=model)
    out = fleet.evaluate(drives.plants(), ctrl, {"none": [], "wide": wide}, f_hz=f, chunk=2)
    C = fleet.controller_response(f, estimator_model=model)
    for name, pairs in (("none", []), ("wide", wide)):
        L = C * fleet.plant_response(F1, F2, XI, xi2=XI, f_hz=f)
        for b, a in pairs:
            L = L * lti.filter_response(b, a, f, Ts=paper.TS)
        for key, ref in zip(("crossover_hz", "phase_margin_deg", "gain_margin_db"), margins.grid_margins(L, f)):
            assert np.allclose(getattr(out[name], key), ref, rtol=1e-9, atol=1e-9)
        rad = fleet.drive_radius(F1, F2, XI, xi2=XI, notches=pairs, estimator_model=model)
        assert np.array_equal(out[name].stable, rad < 1)
        # the radius kept by evaluate is the generic route's: modal states, so only
        # the coordinates differ from the physical model's
        assert np.allclose(out[name].radius, rad, rtol=0, atol=1e-9)
        assert np.array_equal(out[name].subset(2).radius, out[name].radius[:2])
        peaks = [[20 * np.log10(np.abs(L[i, np.abs(f / fm - 1) < 0.03])).max()
                  for fm in (F1[i], F2[i])] for i in range(3)]
        assert np.allclose(out[name].peak_db, peaks, atol=1e-9)
    assert not np.array_equal(fleet.evaluate(drives.plants(), hdd.controller(), {"none": []},
                                             f_hz=f)["none"].phase_margin_deg,
                              out["none"].phase_margin_deg) or model == "derived"


@pytest.mark.parametrize("gain", [2.0, 0.5])
def test_order_zero_filter_agrees_with_loop(gain):
    """A filter ([g], [1]) is a gain with no state (issue 24, item 3): evaluate,
    drive_radius and closed_loop_radii take it, and agree with Loop drive by drive
    (gain 2 makes these drives unstable, 0.5 keeps them stable)."""
    drives = fleet.Fleet(F1, F2, XI, XI, np.zeros(3))
    f = np.geomspace(50, 0.5 / TS, 3000)       # to Nyquist: the gain margin may sit there
    pair = ([gain], [1.0])
    out = fleet.evaluate(drives.plants(), hdd.controller(), {"g": [pair]}, f_hz=f)["g"]
    rad = fleet.drive_radius(F1, F2, XI, xi2=XI, notches=[pair])
    radii = fleet.closed_loop_radii(F1, F2, XI, xi2=XI, strategies={"g": [pair]})["g"]
    for i in range(3):
        loop = Loop(hdd.plant(((F1[i], XI[i]), (F2[i], XI[i]))), hdd.controller(), [pair])
        m = loop.margins()
        poles = control.poles(loop.sensitivity())
        assert out.stable[i] == loop.is_stable() == (gain < 1)
        assert rad[i] == pytest.approx(np.abs(poles).max(), rel=1e-9)
        assert radii[i] == rad[i]
        assert out.crossover_hz[i] == pytest.approx(m.crossover_hz, rel=1e-4)
        assert out.phase_margin_deg[i] == pytest.approx(m.phase_margin_deg, abs=1e-3)
        assert out.gain_margin_db[i] == pytest.approx(m.gain_margin_db, abs=1e-3)


def test_evaluate_rejects_notches_for_another_number_of_drives():
    drives = fleet.Fleet(F1, F2, XI, XI, np.zeros(3))
    with pytest.raises(ValueError, match=r"notch b of strategy 'x' must have shape \(k,\) or \(3, k\)"):
        fleet.evaluate(drives.plants(), hdd.controller(), {"x": [fleet.fixed_notches(5, 7400.0, 0.3)]},
                       f_hz=[100.0, 200.0])


def test_evaluate_rejects_a_controller_at_another_rate():
    drives = fleet.Fleet(F1, F2, XI, XI, np.zeros(3))
    slow = control.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]], dt=2 * paper.TS)
    with pytest.raises(ValueError, match="controller.dt must equal"):
        fleet.evaluate(drives.plants(), slow, {"none": []}, f_hz=[100.0, 200.0])


def test_margin_loss_thresholds():
    z = np.zeros(4)
    r = fleet.LoopMetrics(z, np.array([31.0, 40.0, 29.9, 40.0]), np.array([5.0, 2.9, 5.0, 9.0]),
                          np.zeros((4, 2)), np.array([True, True, True, False]))
    assert list(fleet.margin_loss(r)) == [False, True, True, True]
    assert list(fleet.margin_loss(r, gm_min_db=2.0, pm_min_deg=25.0)) == [False, False, False, True]


def test_plant_response_handles_equal_close_and_overdamped_modes():
    """The physical-coordinate evaluation against hdd's state-space model where a
    partial-fraction form divides by the modes' separation."""
    f = np.linspace(50.0, 11000.0, 400)
    for (fa, xa), (fb, xb) in (((7400.0, 0.03), (7400.0, 0.03)),
                               ((7400.0, 0.03), (7400.0 * (1 + 1e-6), 0.03)),
                               ((7400.0, 1.0), (10050.0, 0.03)),
                               ((7400.0, 2.5), (10050.0, 1.2))):
        ref = lti.response_hz(hdd.plant(((fa, xa), (fb, xb))), f)
        got = fleet.plant_response([fa], [fb], xa, xi2=xb, f_hz=f)[0]
        assert np.max(np.abs(got / ref - 1)) < 1e-12




@pytest.mark.parametrize("kwargs, exc, fragment", [
    ({"Td": float("nan")}, ValueError, "Td must be finite"),
    ({"Td": paper.TS}, ValueError, r"Td must lie in \[0, 4.41e-05\)"),
    ({"Ts": 0.0}, ValueError, "Ts must be > 0"),
    ({"Ka": -1.0}, ValueError, "Ka must be > 0"),
    ({"Ka": "19008"}, TypeError, "Ka must be a real number, got the string"),
])
def test_plant_response_checks_its_sampling_arguments(kwargs, exc, fragment):
    with pytest.raises(exc, match=fragment):
        fleet.plant_response([7400.0], [10050.0], 0.03, xi2=0.03, f_hz=[100.0], **kwargs)


def test_loop_rows_band_search_equals_the_full_scan():
    """On an ascending grid the kernel finds each mode's +-3 % band by bisection; on
    any other order it scans the whole grid.  The largest gain over a set does not
    depend on its order, so both must give the same peaks, bit for bit, also for a
    band cut by either end of the grid and for a mode outside it (no points)."""
    from adaptive_servo.kernels.fleet import loop_rows
    rng = np.random.default_rng(3)
    f = np.sort(rng.uniform(100.0, 12000.0, 700))
    modes = np.array([[f[0], 7400.0], [f[-1] * 1.01, 11990.0], [50.0, 30000.0]])
    PC = rng.normal(size=(3, f.size)) + 1j * rng.normal(size=(3, f.size))
    zpow = np.ones((f.size, 1))
    none = np.zeros((0, 3, 1))
    peaks = []
    for order in (np.arange(f.size), rng.permutation(f.size)):
        out = [np.empty(3), np.empty(3), np.empty(3), np.empty((3, 2))]
        loop_rows(np.ascontiguousarray(PC[:, order]), f[order], zpow, none, none, modes, *out)
        peaks.append(out[3])
    ref = [[20 * np.log10(np.abs(PC[i, np.abs(f / fm - 1) < 0.03])).max()
            if np.any(np.abs(f / fm - 1) < 0.03) else -np.inf for fm in modes[i]]
           for i in range(3)]
    assert np.array_equal(peaks[0], peaks[1])
    assert np.allclose(peaks[0], ref, rtol=1e-12, atol=0)   # numpy's abs and log10
    assert peaks[0][2, 0] == peaks[0][2, 1] == -np.inf and np.isfinite(peaks[0][:2]).all()


def test_closed_loop_radii_equal_one_strategy_at_a_time():
    """The plants sampled once for all strategies: the same radii as one call per
    strategy, bit for bit."""
    nts = [fleet.fixed_notches(3, 7400.0, 0.3), fleet.fixed_notches(3, 10050.0, 0.3)]
    strategies = {"none": [], "one": nts[:1], "two": nts}
    got = fleet.closed_loop_radii(F1, F2, XI, xi2=XI, strategies=strategies, estimator_model="printed")
    for name, pairs in strategies.items():
        want = fleet.drive_radius(F1, F2, XI, xi2=XI, notches=pairs, estimator_model="printed")
        assert np.array_equal(got[name], want)
    assert not np.array_equal(got["none"], got["two"])


def test_notches_from_lambda_equal_notch_from_lambda_bit_for_bit():
    """The whole array at once, against one notch.from_lambda per drive."""
    rng = np.random.default_rng(5)
    lam = np.concatenate([rng.uniform(-1, 1, 500), [-0.999999, 0.0, 0.999999]])
    for depth_db, xi in ((paper.NOTCH_DEPTH_DB, paper.NOTCH_XI), (-40.0, 1.0)):
        b, a = fleet.notches_from_lambda(lam, depth_db, xi)
        ref = [notch.from_lambda(float(l), TS, depth_db, xi) for l in lam]
        assert np.array_equal(b, [r[0] for r in ref])
        assert np.array_equal(a, [r[1] for r in ref])
    assert fleet.notches_from_lambda(0.3)[0].shape == (1, 3)
    with pytest.raises(ValueError, match="lam must lie in"):
        fleet.notches_from_lambda([0.2, 1.0, 0.3])
    with pytest.raises(ValueError, match="xi must be > 0"):
        fleet.notches_from_lambda([0.2], xi=0.0)
    with pytest.raises(ValueError, match="lam must hold at least one"):
        fleet.notches_from_lambda([])

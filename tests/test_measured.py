"""Measured data in (issue 25): estimate_from_pes on a record simulated from a known
loop (by python-control, not the package's simulator) gives the corrected estimate of
experiment.estimate on that loop; the record files round-trip; bad records raise; the
multi-mode recipe places notches as good as notches at the true modes."""

import warnings

import control
import numpy as np
import pytest

from adaptive_servo import Loop, estimator, experiment, hdd, ieej, measured, notch, paper, recipe
from adaptive_servo.correction import ToneGridWarning

TS = 1.0 / 40e3


def two_mode_loop(f1, z1, f2, z2, *, Ts=TS, f_cross=500.0, lead_deg=45.0):
    """Rigid body 3e7/s^2 times two modes, ZOH at Ts; lead at f_cross, Tustin."""
    s = control.tf("s")
    rigid = 3e7 / s**2
    P = rigid
    for f, z in ((f1, z1), (f2, z2)):
        w = 2 * np.pi * f
        P = P * w * w / (s**2 + 2 * z * w * s + w * w)
    wc, sin = 2 * np.pi * f_cross, np.sin(np.radians(lead_deg))
    beta = np.sqrt((1 + sin) / (1 - sin))
    lead = (beta * s / wc + 1) / (s / (beta * wc) + 1)
    k = 1 / abs(control.evalfr(rigid * lead, 1j * wc))
    return Loop(control.c2d(control.ss(P), Ts, "zoh"), control.c2d(k * lead, Ts, "tustin"))


def random_drive(seed):
    rng = np.random.default_rng(seed)
    f1, f2 = rng.uniform(3000.0, 4500.0), rng.uniform(6000.0, 8500.0)
    z1, z2 = rng.uniform(0.01, 0.04, 2)
    return two_mode_loop(f1, z1, f2, z2), (f1, f2)


def grid_around(f_hz, half=0.12, step=0.01):
    return np.round(f_hz, -1) * np.arange(1 - half, 1 + half + 1e-9, step)


DRIVES = {
    "hdd": lambda: (hdd.paper_loop(), tuple(f for f, _ in hdd.DEFAULT_MODES),
                    (paper.TONES_MODE1_HZ, paper.TONES_MODE2_HZ)),
    "ieej": lambda: (ieej.loop("RT"), (ieej.MODE_HZ[1], ieej.MODE_HZ[5]),
                     (np.arange(4600.0, 6001.0, 50.0), np.arange(8800.0, 10401.0, 50.0))),
    **{f"random{seed}": (lambda seed=seed: (lambda lp, fs: (lp, fs, tuple(grid_around(f) for f in fs)))(
        *random_drive(seed))) for seed in range(3)},
}


def python_control_record(loop, tones, n=20000, amplitude=1.0):
    """PES of the loop's tone experiment, simulated by python-control."""
    ext = estimator.excitation(tones, loop.Ts, n, amplitude=amplitude)
    return control.forced_response(loop.excitation_to_pes(), U=ext).outputs


@pytest.mark.parametrize("name", sorted(DRIVES))
def test_estimate_from_pes_equals_estimate_on_the_loop(name):
    loop, true_hz, tone_sets = DRIVES[name]()
    assert loop.is_stable()
    for tones, f_true in zip(tone_sets, true_hz):
        bpf = estimator.bandpass(0.5 * (tones[0] + tones[-1]), 0.6, loop.Ts)
        ref = experiment.estimate(loop, tones, bpf, amplitude=0.5)
        pes = python_control_record(loop, tones, amplitude=0.5)
        got = experiment.estimate_from_pes(pes, tones, Ts=loop.Ts, controller=loop.controller,
                                           amplitude=0.5, bpf=bpf, settle=ref.settle)
        assert isinstance(got, type(ref)) and got.corrected_interior
        assert abs(got.corrected_hz / ref.corrected_hz - 1) < 1e-3, (name, f_true)
        assert abs(got.lms_hz - ref.lms_hz) < 1e-3 * f_true
        # the corrected estimate is of the mode itself (not only self-consistent)
        assert abs(got.corrected_hz / f_true - 1) < 0.01, (name, f_true, got.corrected_hz)


@pytest.mark.filterwarnings("ignore::adaptive_servo.correction.ToneGridWarning")
def test_amplitude_units_divide_out_but_a_wrong_amplitude_or_controller_does_not():
    loop, (f1, _), (tones, _) = DRIVES["random0"]()
    pes = python_control_record(loop, tones, amplitude=2.0)
    kw = dict(Ts=TS, controller=loop.controller, settle=2000)
    right = measured.estimate_from_pes(pes, tones, amplitude=2.0, **kw).corrected_hz
    wrong = measured.estimate_from_pes(pes, tones, amplitude=0.2, **kw).corrected_hz
    assert abs(right / f1 - 1) < 0.01 and abs(wrong / right - 1) > 0.01
    other = two_mode_loop(4000.0, 0.02, 7000.0, 0.02, f_cross=900.0).controller
    kw["controller"] = other
    off = measured.estimate_from_pes(pes, tones, amplitude=2.0, **kw).corrected_hz
    assert abs(off / right - 1) > 1e-3


@pytest.mark.parametrize("suffix", [".csv", ".npy"])
def test_record_files_round_trip(tmp_path, suffix):
    loop, _, (tones, _) = DRIVES["ieej"]()
    pes = python_control_record(loop, tones)
    path = measured.write_record(tmp_path / f"rec{suffix}", pes[500:], Ts=loop.Ts, start=500)
    rec = measured.read_record(path)
    assert rec.start == 500 and abs(rec.Ts / loop.Ts - 1) < 1e-9
    assert np.array_equal(rec.pes, pes[500:])
    a = measured.estimate_from_pes(rec, tones, Ts=None, controller=loop.controller, amplitude=1.0)
    b = measured.estimate_from_pes(pes, tones, Ts=loop.Ts, controller=loop.controller,
                                   amplitude=1.0)
    assert abs(a.corrected_hz / b.corrected_hz - 1) < 1e-4


def test_k_column_record_and_bad_layouts(tmp_path):
    p = tmp_path / "k.csv"
    p.write_text("k,pes\n0,1.0\n1,2.0\n2,0.5\n")
    with pytest.raises(ValueError, match="Ts must be given for a k record"):
        measured.read_record(p)
    assert measured.read_record(p, Ts=1e-4).pes.tolist() == [1.0, 2.0, 0.5]
    p.write_text("time,pes\n0,1.0\n1,2.0\n")
    with pytest.raises(ValueError, match=r"columns must be \(t_s or k, pes\)"):
        measured.read_record(p)
    p.write_text("t_s,pes\n0,1.0\n1e-4,2.0\n3e-4,2.0\n")
    with pytest.raises(ValueError, match="t_s must be uniform"):
        measured.read_record(p)
    with pytest.raises(ValueError, match=r"path must end in .csv or .npy"):
        measured.read_record(tmp_path / "rec.txt")


def _ieej_record():
    loop, _, (tones, _) = DRIVES["ieej"]()
    return loop, tones, python_control_record(loop, tones)


def test_bad_records_raise_clear_errors():
    loop, tones, pes = _ieej_record()
    kw = dict(Ts=loop.Ts, controller=loop.controller, amplitude=1.0)
    nan = pes.copy()
    nan[1234] = np.nan
    with pytest.raises(ValueError, match="pes must contain only finite values: nan at index 1234"):
        measured.estimate_from_pes(nan, tones, **kw)
    with pytest.raises(ValueError, match="pes is too short to resolve the tones"):
        measured.estimate_from_pes(pes[:1000], tones, **kw)      # 1/(50 Hz Ts) = 1008 samples
    clipped = np.clip(pes, -np.inf, 0.5 * pes.max())
    with pytest.raises(ValueError, match="pes looks clipped: .* samples at its largest value"):
        measured.estimate_from_pes(clipped, tones, **kw)
    with pytest.raises(ValueError, match=r"tones_hz \[6025.0, 6075.0\] are not in the record"):
        measured.estimate_from_pes(pes, np.append(tones, [6025.0, 6075.0]), **kw)
    low = np.clip(pes, pes.min() * 0.5, np.inf)
    with pytest.raises(ValueError, match="pes looks clipped: .* at its smallest value"):
        measured.estimate_from_pes(low, tones, **kw)
    coarse = np.round(pes / (0.3 * pes.max())) * 0.3 * pes.max()       # 7 levels
    with pytest.raises(ValueError, match=r"pes takes only \d distinct values \(< 20\)"):
        measured.estimate_from_pes(coarse, tones, **kw)
    grow = pes * np.exp(np.arange(pes.size) / 4000)
    with pytest.raises(ValueError, match="grows .*-fold.*closed loop that logged it is unstable"):
        measured.estimate_from_pes(grow, tones, **kw)
    with pytest.raises(ValueError, match="controller.dt must equal Ts"):
        measured.estimate_from_pes(pes, tones, **{**kw, "Ts": 2 * loop.Ts})


def _monitor(pes, full_scale, seed, bits=12, noise=0.05):
    rng = np.random.default_rng(seed)
    y = pes + noise * np.std(pes) * rng.standard_normal(pes.size)
    q = 2 * full_scale / 2**bits
    return q * np.clip(np.round(y / q), -2 ** (bits - 1), 2 ** (bits - 1) - 1)


@pytest.mark.parametrize("factor", (0.5, 0.6, 0.7, 0.8, 0.9, 0.95))
def test_a_monitor_clipping_just_below_the_peak_is_refused(factor):
    loop, tones, pes = _ieej_record()
    runs = ((0, 0.05), (7, 0.05), (11, 0.05)) + (((0, 0.0),) if factor <= 0.9 else ())
    for seed, noise in runs:            # noise-free: periodic, 19 samples per value
        rec = _monitor(pes, factor * np.max(np.abs(pes)), seed, noise=noise)
        with pytest.raises(ValueError, match="pes looks clipped"):
            measured.check_record(rec, tones, loop.Ts)


def test_a_noise_free_periodic_record_clipped_at_its_crest_only_is_not_seen():
    # the limit of the rule, as documented: 2 samples a period on the rail against 1 on
    # the next value is what an unclipped crest can show too
    loop, tones, pes = _ieej_record()
    rec = _monitor(pes, 0.95 * np.max(np.abs(pes)), 0, noise=0.0)
    assert measured.check_record(rec, tones, loop.Ts) is not None


def test_unclipped_records_pass_the_clip_check():
    loop, tones, pes = _ieej_record()
    peak = np.max(np.abs(pes))
    for factor in (1.05, 2.0, 4.0, 16.0):          # the monitor above the peak
        for seed in (0, 7, 11):
            rec = _monitor(pes, factor * peak, seed)
            assert measured.check_record(rec, tones, loop.Ts) is not None
    for noise in (0.0, 0.05):                      # periodic (800 samples), 25 periods
        rec = _monitor(pes, 1.05 * peak, 3, noise=noise)
        measured.check_record(rec, tones, loop.Ts)
    k = np.arange(20000)
    for f in (50.0, 200.0, 400.0):                 # one tone, periodic, many repeats
        x = np.cos(2 * np.pi * f * TS * k)
        for lsb in (None, 1 / 25, 1 / 2000):       # float, coarse (51 levels), fine
            y = x if lsb is None else lsb * np.round(x / lsb)
            measured.check_record(y, [f], TS)
    with pytest.raises(ValueError, match="pes looks clipped: .* at its smallest"):
        measured.check_record(np.clip(np.cos(2 * np.pi * 50.0 * TS * k), -0.97, 1), [50.0], TS)


def test_a_record_on_eleven_levels_is_refused():
    loop, tones, pes = _ieej_record()
    lsb = 2 * np.max(np.abs(pes)) / 10
    rec = lsb * np.round(pes / lsb)
    assert np.unique(rec).size == 11
    with pytest.raises(ValueError, match=r"pes takes only 11 distinct values \(< 20\)"):
        measured.check_record(rec, tones, loop.Ts)


def test_a_quantised_record_passes_the_checks_and_keeps_its_estimate():
    loop, tones, pes = _ieej_record()
    rng = np.random.default_rng(5)
    kw = dict(Ts=loop.Ts, controller=loop.controller, amplitude=1.0)
    exact = measured.estimate_from_pes(pes, tones, **kw).corrected_hz
    for lsb in (np.max(np.abs(pes)) / 2048, np.max(np.abs(pes)) / 32):
        q = lsb * np.round((pes + 0.05 * np.std(pes) * rng.standard_normal(pes.size)) / lsb)
        r = measured.estimate_from_pes(q, tones, **kw)
        assert abs(r.corrected_hz / exact - 1) < 0.002 and r.corrected_hz != exact


def test_a_noisy_record_still_passes_the_tone_check():
    loop, tones, pes = _ieej_record()
    rng = np.random.default_rng(3)
    noisy = pes + 0.3 * np.std(pes) * rng.standard_normal(pes.size)
    r = measured.estimate_from_pes(noisy, tones, Ts=loop.Ts, controller=loop.controller,
                                   amplitude=1.0)
    assert abs(r.corrected_hz / ieej.MODE_HZ[1] - 1) < 0.01


def test_measured_frequency_response_path():
    loop, true_hz, (tones, _) = DRIVES["random1"]()
    f = np.linspace(tones[0], tones[-1], 41)
    for of in ("excitation_to_pes", "open_loop", "plant"):
        hz, interior = measured.estimate_from_response(
            f, loop.response(f, of), controller=loop.controller, of=of)
        assert interior and abs(hz / true_hz[0] - 1) < 0.005, of
    with pytest.raises(ValueError, match="of must be one of"):
        measured.estimate_from_response(f, loop.response(f), controller=loop.controller,
                                        of="sensitivity")


def test_rigid_body_model_can_be_changed():
    loop, true_hz, (tones, _) = DRIVES["random2"]()
    f = np.linspace(tones[0], tones[-1], 41)
    P = loop.response(f, "plant")
    default, _ = measured.estimate_from_response(f, P, controller=loop.controller, of="plant")
    flat, _ = measured.estimate_from_response(f, P, controller=loop.controller, of="plant",
                                              rigid=np.ones(f.size))
    # without dividing out 1/w^2 the peak of abs(P) itself lies below the mode
    assert abs(default / true_hz[0] - 1) < 0.005 and flat < default - 5


# --- issue 24, items 5 and 10 ---------------------------------------------------------

def test_estimate_refuses_an_unstable_loop():
    unstable = Loop(hdd.plant(), control.ss([], [], [], [[50.0]], paper.TS))
    assert not unstable.is_stable()
    with pytest.raises(ValueError, match="the closed loop is unstable"):
        experiment.estimate(unstable, paper.TONES_MODE1_HZ, experiment.MODE1.bpf)


def test_an_unstable_loop_without_notches_says_so():
    bench = Loop(ieej.vcm_plant("RT"), ieej.benchmark_vcm_controller())   # unstable alone
    with pytest.raises(ValueError, match="loop must be closed-loop stable: the closed loop is "
                                         "unstable"):
        experiment.estimate(bench, np.arange(4600.0, 6001.0, 50.0),
                            estimator.bandpass(5300.0, 0.6, ieej.TS))


@pytest.mark.parametrize("grid, way", [(np.arange(4000.0, 4601.0, 50.0), "up"),
                                       (np.arange(5600.0, 6201.0, 50.0), "down")])
def test_a_mode_outside_the_grid_warns_which_way_to_move_the_tones(grid, way):
    loop = two_mode_loop(5000.0, 0.02, 9000.0, 0.02)
    with pytest.warns(ToneGridWarning, match=f"move the tones {way}"):
        r = experiment.estimate(loop, grid, estimator.bandpass(grid.mean(), 0.6, TS))
    assert not r.corrected_interior and r.corrected_hz in (grid[0], grid[-1])
    assert issubclass(ToneGridWarning, UserWarning)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ToneGridWarning)
        inside = np.arange(4700.0, 5301.0, 50.0)
        experiment.estimate(loop, inside, estimator.bandpass(5000.0, 0.6, TS))


# --- the multi-mode recipe ---------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(DRIVES))
def test_recipe_restores_the_margins_of_notches_at_the_true_modes(name):
    loop, true_hz, tone_sets = DRIVES[name]()
    d = recipe.design_notches(loop, tone_sets)
    ideal = loop.with_notches(*(notch.design(f, loop.Ts, paper.NOTCH_DEPTH_DB, paper.NOTCH_XI)
                                for f in true_hz)).margins()
    assert len(d.notches) == len(tone_sets) and d.after.stable
    assert abs(d.after.phase_margin_deg - ideal.phase_margin_deg) < 1.0, name
    assert abs(d.after.gain_margin_db - ideal.gain_margin_db) < 1.0, name
    assert all(a < min(b - 3, 0) for a, b in zip(d.peak_after_db, d.peak_before_db))
    # from records logged on the un-notched loop, the same notches
    recs = [python_control_record(loop, t) for t in tone_sets]
    m = recipe.design_notches(recs, tone_sets, controller=loop.controller, Ts=loop.Ts)
    assert np.allclose(m.frequencies_hz, d.frequencies_hz, rtol=1e-3)
    assert np.allclose(m.peak_before_db, d.peak_before_db, atol=0.1)
    assert np.allclose(m.peak_after_db, d.peak_after_db, atol=0.1)


def test_recipe_rejects_bad_input():
    loop, _, tone_sets = DRIVES["random0"]()
    with pytest.raises(ValueError, match="tone_sets must be a non-empty sequence"):
        recipe.design_notches(loop, [])
    with pytest.raises(ValueError, match="controller must be given with records"):
        recipe.design_notches([np.zeros(100)], tone_sets[:1])
    with pytest.raises(ValueError, match="one record per tone set"):
        recipe.design_notches([np.zeros(100)], tone_sets, controller=loop.controller)


def test_estimate_from_pes_checks_its_other_arguments():
    loop, tones, pes = _ieej_record()
    kw = dict(Ts=loop.Ts, controller=loop.controller, amplitude=1.0)
    with pytest.raises(ValueError, match="tones_hz must be distinct tones"):
        measured.estimate_from_pes(pes, np.append(tones, tones[0]), **kw)
    with pytest.raises(TypeError, match="controller must be a discrete"):
        measured.estimate_from_pes(pes, tones, **{**kw, "controller": "C"})
    rec = measured.Record(pes, loop.Ts)
    with pytest.raises(ValueError, match="Ts must be None or the record's Ts"):
        measured.estimate_from_pes(rec, tones, **{**kw, "Ts": 2 * loop.Ts})

"""The estimation experiment on a loop that is neither paper's: a random stable modal
plant with a lead controller designed here.  Noise-free, the loop-corrected estimate must
find the true mode within 0.5 %; the paper's lambda* is biased by the closed loop."""

import control
import numpy as np
import pytest

from adaptive_servo import Loop, estimator, experiment

TS = 1.0 / 40e3


def modal_loop(f_mode_hz, damping, f_cross_hz=250.0):
    """Rigid body and one mode, ZOH at TS; lead controller for crossover f_cross_hz."""
    w = 2 * np.pi * f_mode_hz
    P_c = control.tf([3e7], [1, 0, 0]) * control.tf([w * w], [1, 2 * damping * w, w * w])
    wc = 2 * np.pi * f_cross_hz
    lead = control.tf([1 / (wc / 3), 1], [1 / (3 * wc), 1])
    k = 1 / abs(control.evalfr(control.tf([3e7], [1, 0, 0]) * lead, 1j * wc))
    C = control.c2d(k * lead, TS, "tustin")
    return Loop(control.c2d(control.ss(P_c), TS, "zoh"), C)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_corrected_estimate_finds_a_random_mode(seed):
    rng = np.random.default_rng(seed)
    f_mode, damping = rng.uniform(3000.0, 8000.0), rng.uniform(0.01, 0.05)
    loop = modal_loop(f_mode, damping)
    assert loop.is_stable()
    tones = np.arange(0.88, 1.125, 0.01) * np.round(f_mode, -1)
    bpf = estimator.bandpass(float(np.round(f_mode, -1)), 0.6, TS)
    r = experiment.estimate(loop, tones, bpf, n=20000)
    assert abs(r.corrected_hz / f_mode - 1) < 0.005, (f_mode, r.corrected_hz)
    # LMS converges to R(1)/R(0) (the paper's estimate) ...
    assert abs(r.lms_hz - r.lambda_star_hz) < 0.002 * f_mode
    # ... and the result carries its own signals, consistent with each other
    assert r.lam.size == r.filtered.size - r.settle and r.pes.size == r.excitation.size == 20000


def test_estimate_on_paper_loop_equals_the_paper_experiment():
    from adaptive_servo import hdd
    loop = Loop(hdd.plant(), hdd.controller())
    sc = experiment.MODE1
    r = experiment.estimate(loop, sc.tones_hz, sc.bpf)
    # noise-free lambda* of the simulation equals the frequency-domain prediction
    lam_pred = experiment.predicted_lambda_star(
        experiment.Scenario(sc.tones_hz, sc.bpf, noise=experiment.NO_NOISE))
    assert abs(r.lambda_star_hz - estimator.frequency_hz(lam_pred, sc.Ts)) < 2.0
    assert abs(r.corrected_hz - sc.modes[0][0]) < 15.0
    assert abs(r.lambda_star_hz - sc.modes[0][0]) > 150.0     # the closed-loop bias


def test_estimate_rejects_bad_input():
    loop = modal_loop(5000.0, 0.02)
    tones, bpf = [4900.0, 5000.0, 5100.0], estimator.bandpass(5000.0, 0.6, TS)
    with pytest.raises(ValueError, match="loop must be an adaptive_servo.Loop"):
        experiment.estimate("drive", tones, bpf)
    with pytest.raises(ValueError, match="n must be an integer >= 1000"):
        experiment.estimate(loop, tones, bpf, n=500)
    with pytest.raises(ValueError, match="noise must be None or an experiment.Noise"):
        experiment.estimate(loop, tones, bpf, noise=2.0)
    with pytest.raises(ValueError, match=r"settle must be an integer in \[0, 10000\]"):
        experiment.estimate(loop, tones, bpf, settle=-1)


def test_a_mode_outside_the_tone_grid_is_flagged():
    loop = modal_loop(5000.0, 0.02)
    bpf = estimator.bandpass(5000.0, 0.6, TS)
    inside = experiment.estimate(loop, np.arange(4700.0, 5301.0, 50.0), bpf)
    with pytest.warns(UserWarning, match="mode is probably above the tone grid"):
        above = experiment.estimate(loop, np.arange(4000.0, 4601.0, 50.0), bpf)
    assert inside.corrected_interior and abs(inside.corrected_hz / 5000.0 - 1) < 0.005
    assert not above.corrected_interior and above.corrected_hz == 4600.0

"""The vectorised fleet computations equal the single-drive model of hdd.py."""

import control
import numpy as np
import pytest

from adaptive_servo import fleet, hdd, notch, paper

TS = paper.TS
F1 = np.array([7400.0, 6900.0, 8100.0])
F2 = np.array([10050.0, 9400.0, 10900.0])
XI = np.array([0.03, 0.01, 0.06])


def test_plant_response_equals_state_space_model():
    f = np.geomspace(50, 11300, 200)
    P = fleet.plant_response(F1, F2, XI, XI, f)
    for i in range(3):
        ref = hdd.frequency_response(hdd.plant(((F1[i], XI[i]), (F2[i], XI[i]))), f)
        assert np.max(np.abs(P[i] / ref - 1)) < 1e-10


@pytest.mark.parametrize("with_notches", [False, True])
def test_closed_loop_radius_equals_python_control(with_notches):
    nts = [notch.design(7400, TS, -20, 0.3), notch.design(10050, TS, -20, 0.3)] if with_notches else []
    rad = fleet.closed_loop_radius(F1, F2, XI, XI, nts)
    for i in range(3):
        L = hdd.open_loop(((F1[i], XI[i]), (F2[i], XI[i])), notches=nts)
        ref = np.max(np.abs(np.linalg.eigvals(control.feedback(L, 1, sign=-1).A)))
        assert rad[i] == pytest.approx(ref, abs=1e-10)


def test_loop_metrics_match_single_drive_margins():
    f = np.concatenate([np.geomspace(100, 4000, 600), np.linspace(4000, 11330, 4000)[1:]])
    P = fleet.plant_response(F1[:1], F2[:1], XI[:1], XI[:1], f)
    L = fleet.controller_response(f) * P
    fc, pm, gm = fleet.loop_metrics(L, f)
    Lr = hdd.open_loop()
    assert fc[0] == pytest.approx(hdd.crossover_hz(Lr), rel=1e-3)
    assert pm[0] == pytest.approx(hdd.phase_margin_deg(Lr), abs=0.05)
    assert gm[0] == pytest.approx(hdd.gain_margin_db(Lr), abs=0.05)

"""The IEEJ benchmark's VCM stage (ieej.py): the modal sum, its cases and the loops."""

import control
import numpy as np
import pytest

from adaptive_servo import ieej


def modal_sum(f_hz, case):
    """Direct evaluation of Kp sum kappa_i/(s^2 + 2 zeta_i w_i s + w_i^2) at s = j w."""
    ff, zf = ieej.CASES[case]
    s = 2j * np.pi * np.asarray(f_hz)
    out = 0
    for f, z, k in zip(ieej.MODE_HZ, ieej.MODE_DAMPING, ieej.MODE_GAIN):
        w = 2 * np.pi * f * ff
        out = out + k * ieej.KP / (s * s + 2 * z * zf * w * s + w * w)
    return out


@pytest.mark.parametrize("case", sorted(ieej.CASES))
def test_continuous_plant_is_the_modal_sum(case):
    f = np.array([50.0, 1000.0, 5000.0, 5300.0, 9600.0, 21000.0])
    got = np.array([control.evalfr(ieej.continuous_plant(case), 2j * np.pi * x) for x in f])
    assert np.allclose(got, modal_sum(f, case), rtol=1e-9)
    first = ieej.modes(case)[0]
    assert first[0] == pytest.approx(5300.0 * ieej.CASES[case][0]) and first[2] == -1.0
    assert len(ieej.modes(case)) == 15 and len(ieej.MODE_HZ) == 16


def test_sampling_and_the_benchmark_controller():
    assert ieej.TS == pytest.approx(1 / (7200 / 60 * 420))
    # the published controller runs at the servo rate (its dt is TS rounded) ...
    assert abs(1.9841e-05 / ieej.TS - 1) < 2e-5
    # ... and does not stabilise the VCM stage alone at that rate (it is a dual-stage design)
    for case in ieej.CASES:
        assert not ieej.loop(case, ieej.benchmark_vcm_controller()).is_stable()


def test_book_controller_stabilises_every_case_at_its_design_crossover():
    for case in ieej.CASES:
        m = ieej.loop(case).margins()
        assert m.stable and abs(m.crossover_hz / 1000.0 - 1) < 0.06 and m.phase_margin_deg > 30


def test_bad_input():
    with pytest.raises(ValueError, match="case must be one of"):
        ieej.modes("cold")
    with pytest.raises(ValueError, match="crossover_hz must lie in"):
        ieej.vcm_controller(crossover_hz=20000.0)


def test_mode_gains_replace_the_published_ones():
    gains = list(ieej.MODE_GAIN)
    gains[1] = -gains[1]
    f = 2j * np.pi * 5300.0
    a = control.evalfr(ieej.continuous_plant("RT"), f)
    b = control.evalfr(ieej.continuous_plant("RT", mode_gains=gains), f)
    assert abs(a - b) > 0.5 * abs(a)
    with pytest.raises(ValueError, match="mode_gains must hold 16 finite values"):
        ieej.continuous_plant("RT", mode_gains=[1.0])

"""Edge cases an independent fuzz campaign found after the round-2 fuzz (issue 24),
rewritten as our own: each failed with another exception or a wrong value before."""

import numpy as np
import pytest

from adaptive_servo import correction, notch, paper
from adaptive_servo.fxlms import conditions, models, simulation


def test_parabolic_peak_refuses_an_uneven_grid():
    with pytest.raises(ValueError, match=r"\bgrid\b.*evenly spaced"):
        correction.parabolic_peak(np.array([0.0, 1.0, 3.0, 3.5, 9.0]),
                                  np.array([0.0, 1.0, 3.0, 2.0, 0.5]))
    grid = np.arange(7000.0, 7101.0, 25.0)          # an even grid still works
    pos, interior = correction.parabolic_peak(grid, -(grid - 7040.0) ** 2)
    assert interior and abs(pos - 7040.0) < 1e-6


def test_band_edges_at_a_level_that_rounds_to_0_db():
    with pytest.raises(ValueError, match=r"\blevel_db\b"):
        notch.band_edges_hz(7400.0, paper.TS, -20.0, xi=0.3, level_db=-1e-300)
    lo, hi = notch.band_edges_hz(7400.0, paper.TS, -20.0, xi=0.3, level_db=-1e-6)
    assert lo < 7400.0 < hi


def test_mu_max_mean_with_a_vanishing_amplitude():
    with pytest.raises(ValueError, match=r"\bV\b"):
        conditions.mu_max_mean(0.5 + 0.5j, 1e-300)
    assert conditions.mu_max_mean(0.5 + 0.5j, 1e-100) == pytest.approx(4e200)


def test_check_timing_names_a_plant_that_is_no_system():
    with pytest.raises(TypeError, match=r"\bGu\b"):
        simulation.check_timing(1.0, False)
    Gu, _ = models.plant()
    assert simulation.check_timing(Gu, False) is False


def test_margins_from_a_frequency_that_rounds_onto_the_integrator():
    from adaptive_servo import hdd, margins
    with pytest.raises(ValueError, match=r"\bf_min_hz\b"):
        margins.margins(hdd.open_loop(), f_min_hz=1e-300)
    assert margins.margins(hdd.open_loop(), f_min_hz=1e-3).crossover_hz == pytest.approx(
        margins.margins(hdd.open_loop()).crossover_hz, rel=1e-6)

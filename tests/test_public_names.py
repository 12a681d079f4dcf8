"""The public names the project's design fixes (the ones readers, chapters and tests
rely on) still import from where they always did, with their documented parameters."""

import importlib
import inspect

import pytest

STABLE = {
    "adaptive_servo.hdd.open_loop": ["modes", "notches"],
    "adaptive_servo.hdd.discretize_with_delay": ["sys", "Ts", "Td"],
    "adaptive_servo.notch.design": ["f_hz", "Ts", "depth_db", "xi"],
    "adaptive_servo.notch.from_lambda": ["lam", "Ts", "depth_db", "xi"],
    "adaptive_servo.estimator.bandpass": ["fc_hz", "r", "Ts"],
    "adaptive_servo.estimator.lms": ["x", "mu", "lam0"],
    "adaptive_servo.estimator.frequency_hz": ["lam", "Ts"],
    "adaptive_servo.theorem.bound": ["mu", "M", "delta", "h"],
    "adaptive_servo.fxlms.phase_ratio_deg": ["Gu", "Gu_hat", "f_hz", "Ts"],
    "adaptive_servo.Loop": ["plant", "controller", "notches"],
    "adaptive_servo.experiment.estimate": ["loop", "tones_hz", "bpf", "n", "seed",
                                           "amplitude", "noise", "mu", "settle"],
    # the fixed-point model the C firmware and the CMSIS-DSP comparison are held to
    "adaptive_servo.fixed_point.quantize": ["value", "fmt"],
    "adaptive_servo.fixed_point.section": ["b", "a", "data", "post_shift"],
    "adaptive_servo.fixed_point.biquad": ["x", "sec", "rounding", "overflow"],
    "adaptive_servo.fixed_point.lms": ["x", "mu", "data", "lam_bits", "lam0", "rounding"],
    "adaptive_servo.fixed_point.estimate_lambda": ["pes", "bpf", "mu", "arithmetic",
                                                   "settle", "lam0"],
    "adaptive_servo.fixed_point.notch_section": ["lam", "depth_db", "xi", "data",
                                                 "lam_bits", "post_shift"],
    "adaptive_servo.experiment.estimate_from_pes": ["pes", "tones_hz", "Ts", "controller",
                                                    "notches", "amplitude", "bpf", "settle"],
    "adaptive_servo.recipe.design_notches": ["source", "tone_sets"],
}


@pytest.mark.parametrize("dotted", sorted(STABLE))
def test_stable_name_imports_with_its_parameters(dotted):
    module, _, name = dotted.rpartition(".")
    obj = getattr(importlib.import_module(module), name)
    params = list(inspect.signature(obj).parameters)
    assert params[:len(STABLE[dotted])] == STABLE[dotted]


def test_short_module_names_are_the_layered_modules():
    import adaptive_servo
    from adaptive_servo.paper1 import hdd
    assert importlib.import_module("adaptive_servo.hdd") is hdd is adaptive_servo.hdd
    from adaptive_servo.hdd import open_loop             # the form a reader types
    assert open_loop is hdd.open_loop
    from adaptive_servo.paper1 import fixed_point
    assert importlib.import_module("adaptive_servo.fixed_point") is fixed_point

"""The fuzz campaign's table and its one generator of calls, shared by tests/test_fuzz.py
(which asserts the contract) and benchmarks/fuzz_report.py (which tallies outcomes).

SPEC names, for every public function, a valid call (``base``: keyword arguments; the
others keep their defaults) and the kind of every parameter.  A kind says which inputs
are clearly bad (they must raise ValueError naming the parameter, TypeError for a wrong
type) and which unusual inputs are valid (they must work and return finite numbers).
"""

import functools
import inspect
import math
import warnings
from dataclasses import fields, is_dataclass

import control
import numpy as np
from hypothesis import strategies as st

from adaptive_servo import (bias, correction, estimator, experiment, fleet, fxlms, hdd, ieej,
                            lti, notch, paper, population, report, theorem, tracking)

NAN, INF = float("nan"), float("inf")
TS = paper.TS
T2 = 1.0 / paper.FX_SAMPLING_HZ


# --- valid objects the base calls share (built once, on first use) ----------------------

@functools.cache
def obj(name):
    """Shared valid inputs, by name (systems, scenarios, signals)."""
    k = np.arange(400)
    make = {
        "X": lambda: np.cos(0.7 * k) + 0.3 * np.sin(0.31 * k),
        "L": lambda: hdd.open_loop(),
        "loop": lambda: hdd.paper_loop(),
        "ctrl": lambda: hdd.controller(),
        "GU": lambda: fxlms.plant()[0],
        "GD": lambda: fxlms.plant()[1],
        "GB": lambda: fxlms.filter_model(0.5, 40.0),
        "act": lambda: hdd.actuator(),
        "plants": lambda: fleet.draw(2).plants(),
        "modal": lambda: population.from_product([[7400.0, 10050.0]], [[0.03, 0.03]],
                                                 paper.KA, TS, paper.TD),
        "D": lambda: np.cos(2 * np.pi * 48.0 * T2 * np.arange(300)),
        "V": lambda: np.sin(2 * np.pi * 48.0 * T2 * np.arange(300)),
        "metrics": lambda: fleet.LoopMetrics(np.ones(2), np.full(2, 40.0), np.full(2, 6.0),
                                             np.ones((2, 2)), np.ones(2, bool)),
        "run": lambda: experiment.simulate(experiment.MODE1, n=4000, settle=500),
        "pes": lambda: experiment.estimate(hdd.paper_loop(), experiment.MODE1.tones_hz,
                                           experiment.MODE1.bpf, n=4000).pes,
        "notch": lambda: notch.design(7400.0, TS, -20.0, 0.3),
        "rows": lambda: [report.Comparison("x", "s", 1.0, 1.0, 0.1)],
        "eps": lambda: np.geomspace(1.0, 1e-3, 60),
    }
    return make[name]()


# --- what is bad and what is a valid edge, per kind --------------------------------------

STRING_NUMBER = "19008"          # float() accepts it; the package must not


def _bad(kind, base):
    """Clearly invalid values for a parameter of ``kind`` whose valid value is ``base``."""
    typed = [STRING_NUMBER, None, [1.0, 2.0]]
    scalar = [NAN, INF, -INF] + typed
    if kind in ("pos", "freq"):
        return scalar + [0.0, -1.0, -1e-300] + ([1e300] if kind == "freq" else [])
    if kind == "nonneg":
        return scalar + [-1.0, -1e-300]
    if kind == "real":
        return scalar
    if kind == "num":                      # any real number, NaN included
        return typed
    if kind == "delay":                    # 0 <= Td < Ts
        return scalar + [-1e-9, TS, 1.0]
    if kind in ("lam", "lamc", "lamn"):    # lamn: +-1 are neither bad nor a useful edge
        return scalar + [1.5, -1.0 - 1e-9, 1e300] + ([1.0, -1.0] if kind == "lam" else [])
    if kind == "unit":                     # (0, 1)
        return scalar + [0.0, 1.0, -0.5, 1.5]
    if kind == "frac":                     # [0, 1]
        return scalar + [-0.5, 1.5]
    if kind == "count":
        return [NAN, INF, 2.5, -1, "3", None]
    if kind == "cplx":
        return [complex(NAN, 0), complex(0, INF), "1+1j", None, [1.0, 2.0]]
    if kind == "arrnan":                   # non-finite entries are valid data here
        return [v for v in _bad("arr", base) if not (isinstance(v, np.ndarray)
                                                      and v.dtype.kind == "f" and v.shape ==
                                                      np.shape(base))]
    if kind == "rng":                      # a (low, high) search range: 6 s a fit, no edges
        return _bad("parr", base)
    if kind in ("arr", "barr", "carr", "parr"):
        b = np.asarray([1.0, 2.0] if base is None else base)      # an optional array
        out = [None, "1, 2"]
        if kind == "parr" and b.ndim:      # an empty grid of frequencies is merely empty
            out.append(np.array([]).reshape((0,) * b.ndim))
        if b.size:
            for v in (NAN, INF):
                w = b.astype(complex if kind == "carr" else float).copy()
                w.flat[0] = v
                out.append(w)
            out.append(b.astype(str))
            if b.ndim and kind != "barr":
                out.append(b[..., None] * np.ones(2))       # one axis too many
            if kind == "parr":
                w = b.astype(float).copy()
                w.flat[0] = -abs(w.flat[0])
                out.append(w)
        return out
    if kind in ("sys", "sys2", "msys"):    # sys2: at another argument's rate; msys: MIMO too
        cont = control.ss(hdd.actuator())
        out = [1.0, None, "sys", cont]
        if kind != "msys" and isinstance(base, (control.StateSpace, control.TransferFunction)):
            ss = control.ss(base)
            out.append(control.ss(ss.A, ss.B, np.vstack([ss.C, ss.C]),
                                  np.vstack([ss.D, ss.D]), ss.dt))          # one input, two outputs
            if kind == "sys2":
                out.append(control.ss(ss.A, ss.B, ss.C, ss.D, 2 * ss.dt))   # another rate
        return out
    if kind == "csys":                     # a continuous system
        return [1.0, None, "sys", obj("L"), control.ss(control.tf([1.0], [1.0, 1.0]), dt=TS)]
    if kind == "choice":
        return ["nope", 3, None]
    if kind == "pairs":                    # modes: ((f_hz, damping), ...)
        return [7400.0, None, "7400", ((NAN, 0.03),), ((7400.0, -0.03),), ((7400.0,),)]
    if kind == "opaque":
        return [None, 1.0, "x"]
    if kind == "filters":                  # a sequence of (b, a)
        return [([1.0, NAN, 1.0], [1.0, 0.0, 0.5]), [([1.0, INF], [1.0])], "notch", 3.0]
    return []                              # "flag", "skip": not fuzzed


def _edges(kind, base):
    """Unusual but valid values: they must work and give finite results."""
    if kind in ("arr", "barr", "carr", "parr"):
        b = np.asarray(base)
        if b.dtype.kind not in "fc" or b.size == 0:
            return []
        ro = b.copy()
        ro.flags.writeable = False
        out = [ro, list(b) if b.ndim == 1 else b.tolist()]
        if b.dtype.kind == "f":
            out.append(b.astype(np.float32))
        if b.ndim == 2:
            out.append(np.asfortranarray(b))
        return out
    if kind == "lamc":
        return [1.0, -1.0]
    if kind in ("sys", "sys2", "msys", "csys") and isinstance(base, control.StateSpace):
        return [control.tf(base)]
    return []


# --- the table: every public function, a valid call and its parameters' kinds -----------

def _spec(base, kinds, cost=1):
    return {"base": base, "kinds": kinds, "cost": cost}


MODES = ((7400.0, 0.03), (10050.0, 0.03))
FREQS = np.array([100.0, 1000.0, 7400.0])
AMPS = np.array([1.0, 0.5])
TONES = np.array([7000.0, 7200.0])
F12 = dict(f1_hz=np.array([7400.0, 7300.0]), f2_hz=np.array([10050.0, 10000.0]),
           xi1=0.03, xi2=0.03)
K12 = dict(f1_hz="parr", f2_hz="parr", xi1="parr", xi2="parr")
SAMPLING = dict(Ka="pos", Ts="pos", Td="delay")
FX = dict(P=1.0 + 0.2j, f_hz=48.0, Ts=T2)
FXK = dict(P="cplx", f_hz="freq", Ts="pos")
BPF = experiment.MODE1.bpf

SPEC = {
    # hdd
    "hdd.actuator": _spec(lambda: {}, dict(modes="pairs", Ka="pos")),
    "hdd.blended_eq2": _spec(lambda: dict(c=0.5), dict(c="nonneg", **SAMPLING)),
    "hdd.closed_loop_stable": _spec(lambda: dict(loop=obj("L")), dict(loop="sys")),
    "hdd.controller": _spec(lambda: {}, dict(estimator_gains="arr", feedback_gains="arr",
                                             estimator_model="choice", **SAMPLING), cost=2),
    "hdd.crossover_hz": _spec(lambda: dict(loop=obj("L")), dict(loop="sys", f_min_hz="pos"), cost=3),
    "hdd.delay_matrices": _spec(lambda: dict(sys=obj("act"), Ts=TS, Td=paper.TD),
                                dict(sys="csys", Ts="pos", Td="delay")),
    "hdd.discretize_with_delay": _spec(lambda: dict(sys=obj("act"), Ts=TS, Td=paper.TD),
                                       dict(sys="csys", Ts="pos", Td="delay")),
    "hdd.estimator_poles": _spec(lambda: {}, dict(estimator_gains="arr", Ka="pos", Ts="pos")),
    "hdd.excitation_to_pes": _spec(lambda: {}, dict(modes="pairs", notches="filters",
                                                    estimator_gains="arr",
                                                    feedback_gains="arr", **SAMPLING), cost=10),
    "hdd.fit_gain_and_delay": _spec(lambda: dict(target_crossover_hz=1270.0, target_pm_deg=33.6,
                                                 iterations=2),
                                    dict(target_crossover_hz="freq", target_pm_deg="real",
                                         modes="pairs", gain_range="rng",
                                         delay_range="rng", iterations="count"), cost=20),
    "hdd.gain_margin_db": _spec(lambda: dict(loop=obj("L")), dict(loop="sys", f_min_hz="pos"), cost=3),
    "hdd.is_stable": _spec(lambda: dict(sys=obj("L")), dict(sys="msys")),
    "hdd.open_loop": _spec(lambda: {}, dict(modes="pairs", notches="filters",
                                            estimator_gains="arr", feedback_gains="arr",
                                            **SAMPLING), cost=10),
    "hdd.paper_loop": _spec(lambda: {}, dict(modes="pairs", notches="filters",
                                             estimator_gains="arr", feedback_gains="arr",
                                             estimator_model="choice", **SAMPLING), cost=10),
    "hdd.peak_gain_db": _spec(lambda: dict(loop=obj("L"), f_lo_hz=5000.0, f_hi_hz=9000.0),
                              dict(loop="sys", f_lo_hz="freq", f_hi_hz="freq", n="count")),
    "hdd.perturbed_loop": _spec(lambda: {}, dict(gain="pos", extra_delay="real",
                                                 modes="pairs", ctrl="sys2", notches="filters"), cost=4),
    "hdd.phase_crossovers_hz": _spec(lambda: dict(loop=obj("L")),
                                     dict(loop="sys", f_min_hz="pos"), cost=3),
    "hdd.phase_margin_deg": _spec(lambda: dict(loop=obj("L")), dict(loop="sys", f_min_hz="pos"), cost=3),
    "hdd.plant": _spec(lambda: {}, dict(modes="pairs", **SAMPLING)),
    "hdd.printed_eq2": _spec(lambda: {}, dict(SAMPLING)),
    "hdd.regulator_poles": _spec(lambda: {}, dict(feedback_gains="arr", **SAMPLING), cost=2),
    "hdd.rigid_body_with_bias": _spec(lambda: {}, dict(Ka="pos")),
    "hdd.subresonant_gain": _spec(lambda: dict(f_hz=1000.0), dict(f_hz="pos", modes="pairs")),
    # lti
    "lti.filter_response": _spec(lambda: dict(b=[1.0, -1.2, 1.0], a=[1.0, -1.0, 0.5],
                                              f_hz=FREQS, Ts=TS),
                                 dict(b="arr", a="arr", f_hz="arr", Ts="pos")),
    "lti.response_hz": _spec(lambda: dict(sys=obj("L"), f_hz=FREQS), dict(sys="sys", f_hz="arr")),
    "lti.sampling_period": _spec(lambda: dict(sys=obj("L")), dict(sys="msys")),
    "lti.shared_dt": _spec(lambda: dict(Gu=obj("GU"), Gd=obj("GD")), dict(Gu="sys", Gd="sys2")),
    "lti.simulate": _spec(lambda: dict(sys=obj("L"), u=obj("X")), dict(sys="sys", u="arr")),
    "lti.ss_arrays": _spec(lambda: dict(sys=obj("L")), dict(sys="sys")),
    "lti.zoh": _spec(lambda: dict(sys=obj("act"), Ts=TS), dict(sys="csys", Ts="pos")),
    # notch
    "notch.band_edges_hz": _spec(lambda: dict(f_hz=7400.0, Ts=TS, depth_db=-20.0, xi=0.3),
                                 dict(f_hz="freq", Ts="pos", depth_db="real", xi="pos",
                                      level_db="real")),
    "notch.continuous": _spec(lambda: dict(f_hz=7400.0, depth_db=-20.0, xi=0.3),
                              dict(f_hz="pos", depth_db="real", xi="pos")),
    "notch.design": _spec(lambda: dict(f_hz=7400.0, Ts=TS, depth_db=-20.0, xi=0.3),
                          dict(f_hz="freq", Ts="pos", depth_db="real", xi="pos")),
    "notch.from_lambda": _spec(lambda: dict(lam=0.4, Ts=TS, depth_db=-20.0, xi=0.3),
                               dict(lam="lam", Ts="pos", depth_db="real", xi="pos")),
    "notch.phase_loss_deg": _spec(lambda: dict(b=obj("notch")[0], a=obj("notch")[1],
                                               f_hz=1000.0, Ts=TS),
                                  dict(b="arr", a="arr", f_hz="nonneg", Ts="pos")),
    "notch.prewarped_omega": _spec(lambda: dict(f_hz=7400.0, Ts=TS), dict(f_hz="freq", Ts="pos")),
    "notch.width_hz": _spec(lambda: dict(b=obj("notch")[0], a=obj("notch")[1], Ts=TS),
                            dict(b="arr", a="arr", Ts="pos", level_db="real", n="count")),
    "notch.xi_from_coefficients": _spec(lambda: dict(lam=0.4, beta2=0.5),
                                        dict(lam="lam", beta2="lam")),
    "notch.xi_to_cover": _spec(lambda: dict(f_hz=7400.0, Ts=TS, depth_db=-20.0, f_lo_hz=7000.0,
                                            f_hi_hz=7800.0),
                               dict(f_hz="freq", Ts="pos", depth_db="real", f_lo_hz="freq",
                                    f_hi_hz="freq", level_db="real")),
    # estimator
    "estimator.autocorrelation": _spec(lambda: dict(x=obj("X")), dict(x="arr", max_lag="count")),
    "estimator.bandpass": _spec(lambda: dict(fc_hz=7400.0, r=0.6, Ts=TS),
                                dict(fc_hz="freq", r="unit", Ts="pos")),
    "estimator.bandpass_gain": _spec(lambda: dict(fc_hz=7400.0, r=0.6, Ts=TS),
                                     dict(fc_hz="freq", r="unit", Ts="pos")),
    "estimator.cost": _spec(lambda: dict(lam=0.3, R=[1.0, 0.5, 0.1]), dict(lam="lamc", R="arr")),
    "estimator.excitation": _spec(lambda: dict(tones_hz=TONES, Ts=TS, n=50),
                                  dict(tones_hz="arr", Ts="pos", n="count", amplitude="pos",
                                       phases="arr")),
    "estimator.fir_filter": _spec(lambda: dict(lam=0.3), dict(lam="lamc")),
    "estimator.fir_output": _spec(lambda: dict(x=obj("X"), lam=0.3), dict(x="arr", lam="lamc")),
    "estimator.frequency_hz": _spec(lambda: dict(lam=0.3, Ts=TS), dict(lam="lamc", Ts="pos")),
    "estimator.lambda_of": _spec(lambda: dict(f_hz=7400.0, Ts=TS), dict(f_hz="arr", Ts="pos")),
    "estimator.lambda_star": _spec(lambda: dict(x=obj("X")), dict(x="arr")),
    "estimator.lambda_star_from_tones": _spec(lambda: dict(amplitudes=AMPS, tones_hz=TONES, Ts=TS),
                                              dict(amplitudes="arr", tones_hz="arr", Ts="pos")),
    "estimator.lms": _spec(lambda: dict(x=obj("X"), mu=1e-3),
                           dict(x="arr", mu="parr", lam0="lamc", every="count",
                                final_only="flag", out="skip")),
    "estimator.theorem1_step_limit": _spec(lambda: dict(x=obj("X")), dict(x="arr")),
    # theorem
    "theorem.best_h": _spec(lambda: dict(x=obj("X"), mu=1e-2),
                            dict(x="arr", mu="pos", lam_star="lamc", h_values="skip"), cost=4),
    "theorem.bound": _spec(lambda: dict(mu=1e-3, M=1.0, delta=1.0, h=10),
                           dict(mu="parr", M="nonneg", delta="pos", h="pos")),
    "theorem.bound_derivative": _spec(lambda: dict(mu=1e-3, M=1.0, delta=1.0, h=10),
                                      dict(mu="parr", M="nonneg", delta="pos", h="pos")),
    "theorem.bound_infimum": _spec(lambda: dict(x=obj("X")),
                                   dict(x="arr", lam_star="lamc", h_values="skip"), cost=4),
    "theorem.bound_limit": _spec(lambda: dict(M=1.0, delta=1.0, h=10),
                                 dict(M="nonneg", delta="pos", h="pos")),
    "theorem.contraction_exponent": _spec(lambda: dict(x=obj("X"), mu=1e-2),
                                          dict(x="arr", mu="pos")),
    "theorem.error_recursion": _spec(lambda: dict(x=obj("X"), mu=1e-2, e0=0.1, lam_star=0.2),
                                     dict(x="arr", mu="pos", e0="real", lam_star="lamc")),
    "theorem.excitation_level": _spec(lambda: dict(x=obj("X"), h=10), dict(x="arr", h="count")),
    "theorem.excursion_threshold": _spec(lambda: dict(x=obj("X"), mus=[1e-3, 1e-2]),
                                         dict(x="arr", mus="parr", lam_star="lamc",
                                              limit="pos")),
    "theorem.m_bound": _spec(lambda: dict(x=obj("X"), lam_star=0.2), dict(x="arr", lam_star="lamc")),
    "theorem.measure": _spec(lambda: dict(x=obj("X"), h=10),
                             dict(x="arr", h="count", lam_star="lamc")),
    "theorem.q": _spec(lambda: dict(x=obj("X"), lam_star=0.2), dict(x="arr", lam_star="lamc")),
    "theorem.transient_gain": _spec(lambda: dict(x=obj("X"), mu=1e-2), dict(x="arr", mu="pos")),
    "theorem.ultimate_error": _spec(lambda: dict(x=obj("X"), mu=1e-2),
                                    dict(x="arr", mu="pos", lam_star="lamc", lam0="lamc",
                                         every="count")),
    "theorem.y_star_bound": _spec(lambda: dict(amplitudes=AMPS, tones_hz=TONES, f_r_hz=7400.0,
                                               Ts=TS),
                                  dict(amplitudes="arr", tones_hz="arr", f_r_hz="freq",
                                       Ts="pos")),
    "theorem.y_star_bound_exact": _spec(lambda: dict(amplitudes=AMPS, tones_hz=TONES,
                                                     lam_star=0.2, Ts=TS),
                                        dict(amplitudes="arr", tones_hz="arr", lam_star="lamc",
                                             Ts="pos")),
    # tracking
    "tracking.fft_peak_track": _spec(lambda: dict(x=obj("X"), Ts=TS, n_fft=64, hop=100,
                                                  f_lo_hz=1000.0, f_hi_hz=5000.0),
                                     dict(x="arr", Ts="pos", n_fft="count", hop="count",
                                          f_lo_hz="nonneg", f_hi_hz="freq")),
}

MODE1 = experiment.MODE1
SPEC |= {
    # experiment, correction, bias (paper 1's experiment)
    "experiment.closed_loop_pes": _spec(lambda: dict(loop=obj("loop"), excitation=obj("X")),
                                        dict(loop="opaque", excitation="arr",
                                             output_noise="arr")),
    "experiment.estimate": _spec(lambda: dict(loop=obj("loop"), tones_hz=MODE1.tones_hz,
                                              bpf=BPF, n=2000),
                                 dict(loop="opaque", tones_hz="arr", bpf="filters", n="count",
                                      seed="count", amplitude="pos", noise="opaque",
                                      mu="pos", settle="count"), cost=8),
    "experiment.noise_to_pes": _spec(lambda: dict(noise=experiment.Noise(), n=100, Ts=TS,
                                                  rng=np.random.default_rng(0)),
                                     dict(noise="opaque", n="count", Ts="pos", rng="opaque")),
    "experiment.predicted_lambda_star": _spec(lambda: dict(scenario=MODE1),
                                              dict(scenario="opaque"), cost=4),
    "experiment.printed_bpf": _spec(lambda: dict(spec=paper.BPF_MODE1), dict(spec="opaque")),
    "experiment.settle_samples": _spec(lambda: dict(loop=obj("loop"), n=4000),
                                       dict(loop="opaque", n="count")),
    "experiment.simulate": _spec(lambda: dict(scenario=MODE1, n=2000, settle=200),
                                 dict(scenario="opaque", n="count", seed="count",
                                      settle="count", amplitude="pos"), cost=8),
    "experiment.simulate_drift": _spec(lambda: dict(scenario=MODE1, f1_hz=np.full(1000, 7400.0),
                                                    f2_hz=np.full(1000, 10050.0)),
                                       dict(scenario="opaque", f1_hz="parr", f2_hz="parr",
                                            block="count", seed="count", amplitude="pos"),
                                       cost=10),
    "experiment.tone_amplitudes": _spec(lambda: dict(scenario=MODE1),
                                        dict(scenario="opaque", amplitude="pos"), cost=4),
    "correction.corrected_estimate_hz": _spec(lambda: dict(run=obj("run"), scenario=MODE1),
                                              dict(run="opaque", scenario="opaque",
                                                   amplitude="pos"), cost=16),
    "correction.corrected_from_pes": _spec(lambda: dict(loop=obj("loop"), pes=obj("pes"),
                                                        tones_hz=MODE1.tones_hz),
                                           dict(loop="opaque", pes="arr", tones_hz="arr",
                                                amplitude="pos", start="count",
                                                with_interior="flag"), cost=16),
    "correction.open_loop_from_closed": _spec(lambda: dict(T_tones=np.array([0.5 + 0.1j, 0.2j]),
                                                           C_tones=np.array([1.0 + 1j, 2.0])),
                                              dict(T_tones="carr", C_tones="carr")),
    "correction.parabolic_peak": _spec(lambda: dict(grid=np.arange(5.0),
                                                    y=np.array([0.0, 1.0, 3.0, 2.0, 0.5])),
                                       dict(grid="arr", y="arr")),
    "correction.tone_responses": _spec(lambda: dict(record=obj("X"), tones_hz=TONES, Ts=TS),
                                       dict(record="arr", tones_hz="arr", Ts="pos",
                                            amplitude="pos")),
    "bias.bias_hz": _spec(lambda: dict(scenario=MODE1),
                          dict(scenario="opaque", mode_index="count", noise="flag"), cost=10),
    "bias.estimate_curve_hz": _spec(lambda: dict(scenario=MODE1, mode_index=0,
                                                 modes_hz=[7400.0], noise=False),
                                    dict(scenario="opaque", mode_index="count", modes_hz="barr",
                                         noise="flag"), cost=8),
    "bias.estimate_hz": _spec(lambda: dict(scenario=MODE1, noise=False),
                              dict(scenario="opaque", noise="flag"), cost=4),
    "bias.expected_autocorrelation": _spec(lambda: dict(scenario=MODE1, grid=1024),
                                           dict(scenario="opaque", lags="count",
                                                amplitude="nonneg", noise="flag", grid="count"),
                                           cost=2),
    "bias.lambda_star_parts": _spec(lambda: dict(scenario=MODE1, mode_index=0),
                                    dict(scenario="opaque", mode_index="count"), cost=4),
    "bias.mode_for_lambda_star": _spec(lambda: dict(lam=-0.4, scenario=MODE1, mode_index=0,
                                                    noise=False),
                                       dict(lam="lamn", scenario="opaque", mode_index="count",
                                            damping="pos", noise="flag", bracket_hz="parr"),
                                       cost=20),
    "bias.noise_alone": _spec(lambda: dict(scenario=MODE1), dict(scenario="opaque"), cost=4),
    "bias.scaled_noise": _spec(lambda: dict(scale=0.5), dict(scale="nonneg", noise="opaque")),
    "bias.simulate_open_loop": _spec(lambda: dict(scenario=MODE1, n=2000, settle=200),
                                     dict(scenario="opaque", n="count", settle="count",
                                          amplitude="pos"), cost=4),
    "bias.tone_set": _spec(lambda: dict(center_hz=7500.0, width_hz=1000.0, spacing_hz=50.0),
                           dict(center_hz="pos", width_hz="pos", spacing_hz="pos")),
    # fleet and population
    "fleet.closed_loop_radius": _spec(lambda: dict(F12), dict(K12, notches="filters",
                                                              estimator_model="choice",
                                                              **SAMPLING), cost=6),
    "fleet.closed_loop_system": _spec(lambda: dict(F12), dict(K12, notches="filters",
                                                              estimator_model="choice",
                                                              controller="sys2", **SAMPLING),
                                      cost=6),
    "fleet.controller_response": _spec(lambda: dict(f_hz=FREQS),
                                       dict(f_hz="arr", Ts="pos", Td="delay",
                                            estimator_model="choice"), cost=3),
    "fleet.draw": _spec(lambda: dict(n=3), dict(n="count", seed="count", spread="nonneg",
                                                temp_range_c="arr", temp_coeff="real",
                                                damping="parr", nominal_hz="parr",
                                                ref_temp_c="real")),
    "fleet.evaluate": _spec(lambda: dict(plants=obj("plants"), controller=obj("ctrl"),
                                         strategies={"none": []}, f_hz=np.linspace(50, 2e4, 64)),
                            dict(plants="opaque", controller="sys2", strategies="opaque",
                                 f_hz="arr", chunk="count"), cost=4),
    "fleet.fixed_notches": _spec(lambda: dict(n=2, f_hz=7400.0, xi=0.3),
                                 dict(n="count", f_hz="freq", xi="pos", depth_db="real",
                                      Ts="pos")),
    "fleet.loop_metrics": _spec(lambda: dict(L=np.array([[3.0, 0.5 - 0.5j, -0.2 + 0.01j,
                                                          -0.1 - 0.01j]]),
                                             f_hz=np.array([10.0, 100.0, 1000.0, 2000.0])),
                                dict(L="carr", f_hz="arr")),
    "fleet.margin_loss": _spec(lambda: dict(metrics=obj("metrics")),
                               dict(metrics="opaque", gm_min_db="nonneg", pm_min_deg="nonneg")),
    "fleet.notches_from_lambda": _spec(lambda: dict(lam=[0.3, 0.4]),
                                       dict(lam="arr", depth_db="real", xi="pos", Ts="pos")),
    "fleet.plant_response": _spec(lambda: dict(F12, f_hz=FREQS), dict(K12, f_hz="arr",
                                                                      **SAMPLING), cost=2),
    "fleet.tone_estimates": _spec(lambda: dict(plants=obj("plants"), controller=obj("ctrl"),
                                               tones_hz=MODE1.tones_hz, bpf=BPF),
                                  dict(plants="opaque", controller="sys2", tones_hz="arr",
                                       bpf="filters"), cost=2),
    "fleet.with_notches": _spec(lambda: dict(controller=obj("ctrl"), notches=[obj("notch")], n=2),
                                dict(controller="sys", notches="filters", n="count", Ts="pos")),
    "population.closed_loop": _spec(lambda: dict(plant_arrays=population.state_space(obj("modal")),
                                                 controller=obj("ctrl")),
                                    dict(plant_arrays="opaque", controller="sys")),
    "population.closed_loop_radius": _spec(lambda: dict(plants=obj("modal"),
                                                        controller=obj("ctrl")),
                                           dict(plants="opaque", controller="sys2")),
    "population.from_modal_sum": _spec(lambda: dict(f_hz=[[5000.0]], damping=[[0.02]],
                                                    gain=[[1.0]], rigid_gain=1.0, Ts=TS),
                                       dict(f_hz="parr", damping="parr", gain="arr",
                                            rigid_gain="arr", Ts="pos", Td="delay")),
    "population.from_product": _spec(lambda: dict(f_hz=[[7400.0, 10050.0]],
                                                  damping=[[0.03, 0.03]], Ka=paper.KA, Ts=TS),
                                     dict(f_hz="parr", damping="parr", **SAMPLING)),
    "population.response": _spec(lambda: dict(plants=obj("modal"), f_hz=FREQS),
                                 dict(plants="opaque", f_hz="arr")),
    "population.series_with_filters": _spec(lambda: dict(controller=obj("ctrl"),
                                                         b=[[1.0, -1.2, 1.0]],
                                                         a=[[1.0, -1.0, 0.5]], n=1),
                                            dict(controller="sys", b="arr", a="arr",
                                                 n="count")),
    "population.spectral_radius": _spec(lambda: dict(M=np.full((1, 2, 2), 0.3)),
                                        dict(M="arr")),
    "population.state_space": _spec(lambda: dict(plants=obj("modal")), dict(plants="opaque")),
    # ieej
    "ieej.benchmark_vcm_controller": _spec(lambda: {}, {}),
    "ieej.continuous_plant": _spec(lambda: {}, dict(case="choice", mode_gains="arr")),
    "ieej.loop": _spec(lambda: {}, dict(case="choice", controller="sys2", notches="filters"), cost=3),
    "ieej.modes": _spec(lambda: {}, dict(case="choice")),
    "ieej.vcm_controller": _spec(lambda: {}, dict(crossover_hz="freq", lead_ratio="pos",
                                                  integral_fraction="nonneg", rolloff_hz="freq",
                                                  Ts="pos")),
    "ieej.vcm_plant": _spec(lambda: {}, dict(case="choice", Ts="pos", mode_gains="arr")),
    # report
    "report.Comparison": _spec(lambda: dict(quantity="x", source="s", printed=1.0, ours=1.0,
                                            tol=0.1),
                               dict(quantity="skip", source="skip", printed="real", ours="num",
                                    tol="nonneg", unit="skip", relative="flag", why="skip",
                                    expect="choice")),
    "report.assert_all": _spec(lambda: dict(rows=obj("rows")), dict(rows="opaque",
                                                                   chapter="skip")),
    "report.cell": _spec(lambda: dict(value=1.0), dict(value="skip", fmt="skip")),
    "report.comparison_table": _spec(lambda: dict(rows=obj("rows")), dict(rows="opaque")),
    "report.glue": _spec(lambda: dict(name="fuzz_x", value=1.0),
                         dict(name="skip", value="skip", fmt="skip")),
    "report.record": _spec(lambda: dict(rows=obj("rows"), chapter="fuzz"),
                           dict(rows="opaque", chapter="skip")),
    "report.table": _spec(lambda: dict(columns=("a", "b"), rows=[(1.0, 2.0)]),
                          dict(columns="skip", rows="skip", formats="skip", caption="skip")),
}

FXS = dict(Gu=obj, Gd=obj)
SPEC |= {
    # fxlms (paper 2)
    "fxlms.absolute_phase_condition": _spec(lambda: dict(FX), dict(FXK)),
    "fxlms.characteristic_coefficients": _spec(lambda: dict(FX, mu=0.1, V=1.0),
                                               dict(FXK, mu="pos", V="pos", printed="flag")),
    "fxlms.chirp": _spec(lambda: dict(f0_hz=1.0, f1_hz=40.0, duration_s=1.0, Ts=T2),
                         dict(f0_hz="freq", f1_hz="freq", duration_s="pos", Ts="pos")),
    "fxlms.classify": _spec(lambda: dict(final_error=[0.01, 2.0], max_growth=[0.0, 0.1]),
                            dict(final_error="arrnan", max_growth="arrnan", growth_tol="nonneg",
                                 converged="pos")),
    "fxlms.convergence_map": _spec(lambda: dict(Gu=obj("GU"), Gd=obj("GD"), f_hz=48.0,
                                                phases_deg=[0.0], mu_v2=[0.1], seeds=1, n=300,
                                                start=50),
                                   dict(Gu="sys", Gd="sys2", f_hz="freq", phases_deg="arr",
                                        mu_v2="parr", magnitude="pos", seeds="count",
                                        n="count", start="count", normalised="flag",
                                        update_first="flag"), cost=4),
    "fxlms.convergence_time_s": _spec(lambda: dict(eps_norm=obj("eps"), Ts=T2),
                                      dict(eps_norm="arr", Ts="pos", level="unit")),
    "fxlms.disturbance_output": _spec(lambda: dict(Gd=obj("GD"), d=obj("D")),
                                      dict(Gd="sys", d="barr")),
    "fxlms.eq28_floquet_radius": _spec(lambda: dict(P=0.9, f_hz=48.0, Ts=T2, mu=0.1),
                                       dict(FXK, mu="pos", phase="real")),
    "fxlms.eq9_floquet_radius": _spec(lambda: dict(FX, mu=0.1),
                                      dict(FXK, mu="pos", V="pos", phase="real")),
    "fxlms.eq9_mu_limit": _spec(lambda: dict(FX, points_per_decade=5, iterations=10),
                                dict(FXK, V="pos", lo="pos", hi="pos", points_per_decade="count",
                                     iterations="count"), cost=4),
    "fxlms.exact_mu_limit": _spec(lambda: dict(Gu=obj("GU"), Gu_hat=obj("GB"), f_hz=48.0,
                                               points_per_decade=5, iterations=10),
                                  dict(Gu="sys", Gu_hat="sys2", f_hz="freq", normalised="flag",
                                       update_first="flag", lo="pos", hi="pos",
                                       points_per_decade="count", iterations="count"), cost=4),
    "fxlms.filter_model": _spec(lambda: dict(zeta=0.5, fn_hz=40.0),
                                dict(zeta="pos", fn_hz="freq", Ts="pos")),
    "fxlms.filtered_reference": _spec(lambda: dict(Gu_hat=obj("GB"), d=obj("D")),
                                      dict(Gu_hat="sys", d="barr")),
    "fxlms.fit_candidates": _spec(lambda: dict(f_hz=np.linspace(10.0, 200.0, 12),
                                               H=np.exp(-1j * np.linspace(0.1, 2.0, 12)), Ts=T2,
                                               fir_orders=(0, 2), iir_orders=(1,)),
                                  dict(f_hz="parr", H="carr", Ts="pos", f_lo_hz="nonneg",
                                       fir_orders="skip", iir_orders="skip"), cost=2),
    "fxlms.fit_fir": _spec(lambda: dict(f_hz=np.linspace(10.0, 200.0, 12),
                                        H=np.exp(-1j * np.linspace(0.1, 2.0, 12)), order=2,
                                        Ts=T2),
                           dict(f_hz="parr", H="carr", order="count", Ts="pos")),
    "fxlms.fit_iir": _spec(lambda: dict(f_hz=np.linspace(10.0, 200.0, 12),
                                        H=np.exp(-1j * np.linspace(0.1, 2.0, 12)), nb=1, na=1,
                                        Ts=T2),
                           dict(f_hz="parr", H="carr", nb="count", na="count", Ts="pos",
                                iterations="count")),
    "fxlms.floquet_radii": _spec(lambda: dict(Gu=obj("GU"), Gu_hat=obj("GB"), f_hz=48.0,
                                              mus=[0.1, 0.2]),
                                 dict(Gu="sys", Gu_hat="sys2", f_hz="freq", mus="barr",
                                      normalised="flag", update_first="flag")),
    "fxlms.floquet_radius": _spec(lambda: dict(Gu=obj("GU"), Gu_hat=obj("GB"), f_hz=48.0,
                                               mu=0.1),
                                  dict(Gu="sys", Gu_hat="sys2", f_hz="freq", mu="pos",
                                       normalised="flag", update_sign="choice",
                                       update_first="flag", phase="real")),
    "fxlms.growth_steps": _spec(lambda: dict(eps_norm=obj("eps")),
                                dict(eps_norm="arr", tol="nonneg", floor="nonneg")),
    "fxlms.ideal_compensator": _spec(lambda: dict(Gu=obj("GU"), Gd=obj("GD"), f_hz=48.0),
                                     dict(Gu="sys", Gd="sys2", f_hz="arr")),
    "fxlms.ideal_filter": _spec(lambda: dict(Gu=obj("GU"), Gd=obj("GD")),
                                dict(Gu="sys", Gd="sys2")),
    "fxlms.mean_condition": _spec(lambda: dict(P=1.0 + 0.2j, mu=0.1, V=1.0),
                                  dict(P="cplx", mu="pos", V="pos")),
    "fxlms.mean_condition_exact": _spec(lambda: dict(FX, mu=0.1, V=1.0),
                                        dict(FXK, mu="pos", V="pos")),
    "fxlms.mean_matrix": _spec(lambda: dict(FX, mu=0.1, V=1.0), dict(FXK, mu="pos", V="pos")),
    "fxlms.mean_spectral_radius": _spec(lambda: dict(FX, mu=0.1, V=1.0),
                                        dict(FXK, mu="pos", V="pos")),
    "fxlms.model_for_ratio": _spec(lambda: dict(Gu=obj("GU"), P=1.0 + 0.2j, f_hz=48.0),
                                   dict(Gu="sys", P="cplx", f_hz="freq")),
    "fxlms.mu_limit_mean_exact": _spec(lambda: dict(FX, V=1.0), dict(FXK, V="pos")),
    "fxlms.mu_max_absolute": _spec(lambda: dict(P=1.0 + 0.2j, V=1.0), dict(P="cplx", V="pos")),
    "fxlms.mu_max_mean": _spec(lambda: dict(P=1.0 + 0.2j, V=1.0), dict(P="cplx", V="pos")),
    "fxlms.mu_max_normalised": _spec(lambda: dict(P=1.0 + 0.2j), dict(P="cplx")),
    "fxlms.phase_ratio_deg": _spec(lambda: dict(Gu=obj("GU"), Gu_hat=obj("GB"), f_hz=48.0),
                                   dict(Gu="sys", Gu_hat="sys2", f_hz="arr", Ts="pos")),
    "fxlms.plant": _spec(lambda: {}, dict(zeta="pos", fn_hz="freq", tau="pos", K="real",
                                          Ts="pos")),
    "fxlms.q2": _spec(lambda: dict(v=obj("V"), **FX, mu=0.1),
                      dict(v="arr", **FXK, mu="parr")),
    "fxlms.ratio": _spec(lambda: dict(Gu=obj("GU"), Gu_hat=obj("GB"), f_hz=48.0),
                         dict(Gu="sys", Gu_hat="sys2", f_hz="arr")),
    "fxlms.ratio_model": _spec(lambda: dict(Gu=obj("GU"), P=1.0 + 0.2j, f_hz=48.0),
                               dict(Gu="sys", P="cplx", f_hz="freq")),
    "fxlms.relative_rms": _spec(lambda: dict(H=[1.0 + 1j, 2.0], reference=[1.0, 2.0 + 0.1j]),
                                dict(H="carr", reference="carr")),
    "fxlms.second_order": _spec(lambda: dict(zeta=0.7, fn_hz=50.0),
                                dict(zeta="pos", fn_hz="pos")),
    "fxlms.simulate": _spec(lambda: dict(Gu=obj("GU"), Gd=obj("GD"), d=obj("D"), v=obj("V"),
                                         mu=0.1),
                            dict(Gu="sys", Gd="sys2", d="arr", v="arr", mu="parr",
                                 w_init="arr", w_true="arr", start="count", normalised="flag",
                                 update_sign="choice", update_first="flag", noise="arr",
                                 every="count", keep="flag", signal_index="skip"), cost=2),
    "fxlms.tf_coefficients": _spec(lambda: dict(sys=obj("GU")), dict(sys="sys")),
    "fxlms.tone": _spec(lambda: dict(f_hz=48.0, Ts=T2, n=50),
                        dict(f_hz="freq", Ts="pos", n="count", phase="real", amplitude="pos")),
    "fxlms.transition_matrix": _spec(lambda: dict(Gu=obj("GU"), d=obj("D")[:100],
                                                  v=obj("V")[:100], mu=0.1),
                                     dict(Gu="sys", d="arr", v="arr", mu="pos",
                                          normalised="flag", update_sign="choice",
                                          update_first="flag")),
    "fxlms.two_tap": _spec(lambda: dict(H=1.0 + 0.3j, f_hz=48.0, Ts=T2),
                           dict(H="carr", f_hz="arr", Ts="pos")),
}

# presentation only, and plotting.py belongs to another engineer's work
NOT_FUZZED = {
    "plotting.use_book_style": "presentation only",
    "plotting.bode_axes": "presentation only",
    "plotting.bode": "presentation only",
    "plotting.mark_frequency": "presentation only",
    "plotting.class_map": "presentation only",
}


# --- one call and its outcome ------------------------------------------------------------

OUTCOMES = ("named", "poor message", "another exception", "silent non-finite",
            "plausible value", "numeric string accepted", "edge failed", "edge ok")


def function(qual):
    """The public function called qual = 'module.name'."""
    module, name = qual.split(".")
    return getattr(globals()[module], name)


def _non_finite(value, depth=0):
    """Count of NaN (and, separately, inf) entries anywhere in a result."""
    if depth > 4 or value is None or isinstance(value, (str, bytes, bool)):
        return 0, 0
    if isinstance(value, (control.StateSpace, control.TransferFunction)):
        return _non_finite(control.ss(value).A, depth + 1)
    if is_dataclass(value) and not isinstance(value, type):
        return _sum(_non_finite(getattr(value, f.name), depth + 1) for f in fields(value))
    if isinstance(value, dict):
        return _sum(_non_finite(v, depth + 1) for v in value.values())
    if isinstance(value, (tuple, list)):
        return _sum(_non_finite(v, depth + 1) for v in value)
    arr = np.asarray(value)
    if arr.dtype.kind not in "fc":
        return 0, 0
    return int(np.isnan(arr).sum()), int(np.isinf(arr).sum())


def _sum(pairs):
    pairs = list(pairs)
    return sum(p[0] for p in pairs), sum(p[1] for p in pairs)


@functools.cache
def base_result(qual):
    """Non-finite counts of the valid base call (a gain margin may be inf by design)."""
    spec = SPEC[qual]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return _non_finite(function(qual)(**spec["base"]()))


def classify(qual, param, value, edge):
    """Call qual with ``param`` replaced by ``value``; the row of the table it lands in."""
    kwargs = SPEC[qual]["base"]() | {param: value}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            out = function(qual)(**kwargs)
    except (ValueError, TypeError) as e:
        if edge:
            return "edge failed", f"{type(e).__name__}: {e}"
        return ("named" if param in str(e) else "poor message"), f"{type(e).__name__}: {e}"
    except Exception as e:                  # noqa: BLE001 - the point is to catch them all
        return ("edge failed" if edge else "another exception"), f"{type(e).__name__}: {e}"
    nan, inf = _non_finite(out)
    base_nan, base_inf = base_result(qual)
    if nan > base_nan or inf > base_inf:
        return ("edge failed" if edge else "silent non-finite"), f"{nan} NaN, {inf} inf"
    if edge:
        return "edge ok", ""
    if isinstance(value, str) and value.replace(".", "", 1).lstrip("-").isdigit():
        return "numeric string accepted", ""
    return "plausible value", repr(out)[:80]


def base_value(qual, param):
    """The valid value of param in the base call (its default when the call omits it)."""
    base = SPEC[qual]["base"]()
    if param in base:
        return base[param]
    default = inspect.signature(function(qual)).parameters[param].default
    return None if default is inspect.Parameter.empty else default


def corpus(qual):
    """Every (param, value, edge) of the kinds' fixed lists, in a stable order."""
    out = []
    for param, kind in SPEC[qual]["kinds"].items():
        base = base_value(qual, param)
        default = inspect.signature(function(qual)).parameters.get(param)
        optional = default is not None and default.default is None
        out += [(param, v, False) for v in _bad(kind, base) if not (optional and v is None)]
        out += [(param, v, True) for v in _edges(kind, base)]
    return out[::SPEC[qual]["cost"]]         # a costly function: every cost-th case


REGIONS = {"pos": st.floats(max_value=0.0), "freq": st.floats(max_value=0.0),
           "nonneg": st.floats(max_value=-1e-12),
           "lam": st.floats(min_value=1.0, allow_nan=False) | st.floats(max_value=-1.0),
           "lamc": st.floats(min_value=1.0 + 1e-12, allow_nan=False),
           "count": st.floats(allow_nan=False).filter(lambda v: not float(v).is_integer())}


def generated(qual):
    """Hypothesis strategy of (param, value, False): reals drawn from the bad region of
    each scalar kind (beyond the fixed lists), or None if the function has none."""
    options = [st.tuples(st.just(p), REGIONS[k], st.just(False))
               for p, k in SPEC[qual]["kinds"].items() if k in REGIONS]
    return st.one_of(options) if options else None


EXAMPLES = 12                    # generated calls per function of cost 1; costly: fewer


def examples(qual):
    return max(2, EXAMPLES // SPEC[qual]["cost"])


def drive(qual, record):
    """Make every call of one function: the fixed lists of its kinds, then generated
    reals (hypothesis, derandomised), handing each (param, value, edge) to ``record``;
    the test and the report make the same calls."""
    for case in corpus(qual):
        record(*case)
    strategy = generated(qual)
    if strategy is None:
        return
    from hypothesis import HealthCheck, given, settings

    @settings(max_examples=examples(qual), derandomize=True, database=None, deadline=None,
              suppress_health_check=list(HealthCheck), print_blob=False)
    @given(strategy)
    def run(case):
        record(*case)

    run()

"""The fuzz table's part for paper1.fixed_point (the chain in Q15/Q31/float32), merged
into fuzz_table.SPEC when the package has that module (it was added on main while
the fuzz's round 2 was written on a branch: this table is used from the merge on)."""

import numpy as np

from fuzz_table import TS, _spec, obj
import adaptive_servo

fp = getattr(adaptive_servo, "fixed_point", None)

NONE = lambda: {}                 # noqa: E731
WORDS = np.array([100, -2000, 30000, 5, -7, 12000, -30000, 3] * 8)
NOTCH = ([0.9, -1.2, 0.9], [1.0, -1.2, 0.8])


def _fp(name):
    return {
        "sec": lambda: fp.section(*NOTCH),
        "pes": lambda: 50.0 * np.cos(0.7 * np.arange(400)),
    }[name]()


FIXED_POINT = {} if fp is None else {
    "fixed_point.QFormat": _spec(lambda: dict(word=16, frac=15),
                                 dict(word="size", frac="count")),
    "fixed_point.QFormat.lsb": _spec(NONE, {}) | {"self": lambda: fp.Q15},
    "fixed_point.QFormat.limits": _spec(NONE, {}) | {"self": lambda: fp.Q31},
    "fixed_point.StepSize": _spec(lambda: dict(mantissa=100, shift=23),
                                  dict(mantissa="size", shift="skip")),
    "fixed_point.StepSize.value": _spec(NONE, {}) | {"self": lambda: fp.PAPER_STEPS[0]},
    "fixed_point.quantize": _spec(lambda: dict(value=np.array([0.5, -0.25]), fmt=fp.Q15),
                                  dict(value="barr", fmt="opaque")),     # any shape
    "fixed_point.dequantize": _spec(lambda: dict(q=np.array([100, -2]), fmt=fp.Q15),
                                    dict(q="arr", fmt="opaque")),
    "fixed_point.Section.fmt": _spec(NONE, {}) | {"self": lambda: _fp("sec")},
    "fixed_point.Section.cmsis": _spec(NONE, {}) | {"self": lambda: _fp("sec")},
    "fixed_point.Section.ba": _spec(NONE, {}) | {"self": lambda: _fp("sec")},
    "fixed_point.section": _spec(lambda: dict(b=NOTCH[0], a=NOTCH[1]),
                                 dict(b="arr", a="arr", data="choice", post_shift="count")),
    "fixed_point.biquad": _spec(lambda: dict(x=WORDS, sec=_fp("sec")),
                                dict(x="arr", sec="opaque", rounding="choice",
                                     overflow="choice")),
    "fixed_point.lms": _spec(lambda: dict(x=WORDS, mu=fp.StepSize(100, 30)),
                             dict(x="arr", mu="opaque", data="choice", lam_bits="size",
                                  lam0="lamc", rounding="choice", outputs="flag")),
    "fixed_point.Arithmetic": _spec(NONE, dict(data="choice", lam_bits="size",
                                               lms_rounding="choice",
                                               biquad_rounding="choice",
                                               input_shift="skip")),
    "fixed_point.Arithmetic.shift": _spec(NONE, {}) | {"self": lambda: fp.Arithmetic()},
    "fixed_point.FixedRun.final": _spec(NONE, {}) | {
        "self": lambda: fp.estimate_lambda(_fp("pes"), NOTCH, fp.PAPER_STEPS[0])},
    "fixed_point.estimate_lambda": _spec(lambda: dict(pes=_fp("pes"), bpf=NOTCH,
                                                      mu=fp.PAPER_STEPS[0]),
                                         dict(pes="arr", bpf="opaque", mu="opaque",
                                              arithmetic="opaque", settle="count",
                                              lam0="lamc")),
    "fixed_point.notch_section": _spec(lambda: dict(lam=0.4, depth_db=-20.0, xi=0.3),
                                       dict(lam="lam", depth_db="real", xi="pos",
                                            data="choice", lam_bits="size",
                                            post_shift="count")),
    "fixed_point.quantized_notch": _spec(lambda: dict(lam=0.4, Ts=TS, depth_db=-20.0,
                                                      xi=0.3, lam_bits=16, coeff_bits=16),
                                         dict(lam="lam", Ts="pos", depth_db="real",
                                              xi="pos", lam_bits="size",
                                              coeff_bits="size")),
    "fixed_point.centre_hz": _spec(lambda: dict(b=NOTCH[0], a=NOTCH[1], Ts=TS,
                                                near_hz=2000.0),
                                   dict(b="arr", a="arr", Ts="pos", near_hz="freq",
                                        span_hz="pos")),
    "fixed_point.zero_input_tail": _spec(lambda: dict(x=WORDS, sec=_fp("sec")),
                                         dict(x="arr", sec="opaque", rounding="choice",
                                              tail="size")),
    "fixed_point.peak_gain": _spec(lambda: dict(b=NOTCH[0], a=NOTCH[1]),
                                   dict(b="arr", a="arr", n="size")),
}

RECORDS_FIXED_POINT = {} if fp is None else {
    "fixed_point.Section": "a result record: built by section() and notch_section()",
    "fixed_point.FixedRun": "a result record: built by estimate_lambda()",
}

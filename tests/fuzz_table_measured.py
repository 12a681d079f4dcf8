"""The fuzz table's part for paper1.measured and paper1.recipe (measured data in, the
multi-mode notch recipe) and correction.mode_peak, merged into fuzz_table.SPEC when the
package has them (they came to main while the fuzz's round 2 was written on a branch:
this table is used from the merge on)."""

import functools

import numpy as np

from fuzz_table import TS, _spec
import adaptive_servo
from adaptive_servo import correction, estimator, experiment, hdd, paper

measured = getattr(adaptive_servo, "measured", None)
recipe = getattr(adaptive_servo, "recipe", None)
TONES = paper.TONES_MODE1_HZ
NONE = lambda: {}                 # noqa: E731


@functools.cache
def mobj(name):
    """Shared valid inputs: the paper loop's tone record and its responses."""
    loop = hdd.paper_loop()
    make = {
        "loop": lambda: loop,
        "pes": lambda: experiment.closed_loop_pes(loop, estimator.excitation(TONES, TS, 4000)),
        "CN": lambda: measured.controller_response(loop.controller, (), TONES),
        "resp": lambda: loop.response(TONES, of="excitation_to_pes"),
        "P": lambda: loop.response(TONES, of="plant"),
        "design": lambda: recipe.design_notches(loop, (TONES,), n=4000),
    }
    return make[name]()


MEASURED = {} if measured is None else {
    "measured.Record": _spec(lambda: dict(pes=mobj("pes"), Ts=TS),
                             dict(pes="arr", Ts="pos", start="count")),
    "measured.check_record": _spec(lambda: dict(pes=mobj("pes"), tones_hz=TONES, Ts=TS),
                                   dict(pes="arr", tones_hz="tones", Ts="pos",
                                        settle="count")),
    "measured.controller_response": _spec(
        lambda: dict(controller=mobj("loop").controller, notches=(), tones_hz=TONES),
        dict(controller="sys", notches="filters", tones_hz="tones")),
    "measured.band_filter": _spec(lambda: dict(tones_hz=TONES, Ts=TS),
                                  dict(tones_hz="tones", Ts="pos")),
    "measured.analyse": _spec(lambda: dict(pes=mobj("pes"), tones_hz=TONES,
                                           bpf=experiment.MODE1.bpf, Ts=TS, CN=mobj("CN")),
                              dict(pes="arr", tones_hz="tones", bpf="filters", Ts="pos",
                                   CN="carr", amplitude="pos", settle="count",
                                   start="count", mu="pos", rigid="carr"), cost=4),
    "measured.estimate_from_pes": _spec(
        lambda: dict(pes=mobj("pes"), tones_hz=TONES, Ts=TS,
                     controller=mobj("loop").controller, amplitude=1.0),
        dict(pes="arr", tones_hz="tones", Ts="pos", controller="sys", notches="filters",
             amplitude="pos", bpf="filters", settle="count", start="count", mu="pos",
             rigid="carr"), cost=4),
    "measured.plant_from_response": _spec(lambda: dict(response=mobj("resp"), CN=mobj("CN")),
                                          dict(response="carr", CN="carr", of="choice")),
    "measured.estimate_from_response": _spec(
        lambda: dict(f_hz=TONES, response=mobj("resp"), controller=mobj("loop").controller),
        dict(f_hz="tones", response="carr", controller="sys", notches="filters",
             of="choice", rigid="carr")),
}
MEASURED |= {} if recipe is None else {
    "recipe.design_notches": _spec(lambda: dict(source=mobj("loop"), tone_sets=(TONES,),
                                                n=4000),
                                   dict(source="loop", tone_sets="opaque", controller="sys2",
                                        notches="filters", Ts="pos", amplitude="pos",
                                        settle="count", depth_db="real", xi="pos",
                                        n="size", noise="noise", seed="seed"), cost=12),
    "recipe.NotchDesign.frequencies_hz": _spec(NONE, {}) | {"self": lambda: mobj("design")},
}
MEASURED |= {} if not hasattr(correction, "mode_peak") else {
    "correction.mode_peak": _spec(lambda: dict(tones_hz=TONES, plant_tones=mobj("P")),
                                  dict(tones_hz="tones", plant_tones="carr", rigid="carr",
                                       warn="flag")),
}

RECORDS_MEASURED = {q: r for q, r, m in (
    ("measured.Estimate", "a result record: built by measured.analyse", measured),
    ("measured.write_record", "writes a file (its round trip is tested in test_measured)",
     measured),
    ("measured.read_record", "reads a file (its round trip and bad files are tested in "
     "test_measured)", measured),
    ("recipe.NotchDesign", "a result record: built by recipe.design_notches", recipe),
    ("correction.ToneGridWarning", "a warning class",
     getattr(correction, "ToneGridWarning", None))) if m is not None}

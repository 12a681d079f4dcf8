"""The fuzz campaign's kinds and its one generator of calls, shared by tests/test_fuzz.py
(which asserts the contract) and benchmarks/fuzz_report.py (which tallies outcomes).

tests/fuzz_table.py names, for every public function, a valid call and the kind of
every parameter.  A kind says which inputs are clearly bad (they must raise ValueError
naming the parameter, TypeError for a wrong type) and which unusual inputs are valid
(they must work and return finite numbers).
"""

import functools
import inspect
import re
import signal
import time
import warnings
from dataclasses import fields, is_dataclass

import control
import numpy as np
from hypothesis import strategies as st

from adaptive_servo import (actuator, batched, bias, correction, diagrams, estimator,  # noqa: F401
                            experiment, explorer, explorer_figures, fleet, fxlms, hdd, ieej, lti,
                            margins, notch, paper, population, rare, report, scale, theorem,
                            tracking)
from adaptive_servo.core import loop  # noqa: F401 - Loop's home, "loop.Loop" in the table
import adaptive_servo
fixed_point = getattr(adaptive_servo, "fixed_point", None)   # on main since round 2 began
measured = getattr(adaptive_servo, "measured", None)         # so are these two
recipe = getattr(adaptive_servo, "recipe", None)
from fuzz_table import NOT_FUZZED, SPEC, TS, obj  # noqa: F401 - re-exported for the test

NAN, INF = float("nan"), float("inf")


# --- what is bad and what is a valid edge, per kind --------------------------------------

STRING_NUMBER = "19008"          # float() accepts it; the package must not


HUGE = 10**12                    # a count no call may take: a size limit must refuse it


def _bad(kind, base, nyquist=None):
    """Clearly invalid values for a parameter of ``kind`` whose valid value is ``base``
    (``nyquist``: the call's Nyquist frequency, for a frequency below it)."""
    typed = [STRING_NUMBER, None, [1.0, 2.0]]
    scalar = [NAN, INF, -INF, True] + typed        # True is a flag, not the number 1
    if kind in ("pos", "freq", "freqn"):   # freqn: up to Nyquist, Nyquist included
        edge = [nyquist, nyquist * (1 + 1e-9)] if kind != "pos" and nyquist else []
        return scalar + [0.0, -1.0, -1e-300] + ([1e300] if kind != "pos" else []) + \
            edge[kind == "freqn":]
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
    if kind == "count":                    # True is not 1; a huge count is refused
        return [NAN, INF, 2.5, -1, "3", None, True, HUGE]
    if kind == "size":                     # a count >= 1 (samples, points, iterations)
        return _bad("count", base) + [0]
    if kind == "seed":                     # a seed for np.random.default_rng
        return [NAN, 2.5, -1, "3", None, True]
    if kind == "gen":                      # a np.random.Generator
        return [None, 1.5, "rng", np.random.RandomState(0)]
    if kind == "flag":                     # strict: a real bool, never a truth-tested value
        return ["no", 1, None, 0.0, "True"]
    if kind == "grid":                     # an ascending frequency grid (a negative
        return _bad("arr", base) + [np.asarray(base, float)[::-1].copy()]  # f: conjugate)
    if kind == "tones":                    # tone frequencies, each below Nyquist
        nyq = nyquist or 0.5 / TS
        edge = [np.append(np.asarray(base, float), v) for v in (nyq, nyq * (1 + 1e-9))]
        return _bad("arr", base) + edge
    if kind == "text":                     # a label or a name
        return [None, 1.0, ["a"]]
    if kind == "opttext":                  # a name, or None for none
        return [1.0, ["a"]]
    if kind == "loop":                     # an adaptive_servo.Loop, closed-loop stable
        return [None, "loop", 1.0, obj("L"), obj("unstable")]
    if kind == "scenario":                 # an experiment.Scenario
        return [None, "MODE1", 1.0, experiment.Noise(), obj("tone_above_nyquist")]
    if kind == "noise":                    # an experiment.Noise
        return [None, "noise", 1.0, experiment.MODE1]
    if kind == "plants":                   # population.ModalPlants
        return [None, "plants", 1.0, obj("fleet")]
    if kind == "pop":                      # a rare.Population
        return [None, "pop", 1.0, obj("fleet"), rare.widened(rare.Population())]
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
        out = [None, "1, 2", [[1.0, 2.0], [1.0]]]                 # ragged: no array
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
        if isinstance(base, (control.StateSpace, control.TransferFunction)):
            ss = control.ss(base)
            if ss.nstates:                 # NaN and inf in the matrices
                out += [control.ss(ss.A * NAN, ss.B, ss.C, ss.D, ss.dt),
                        control.ss(ss.A, ss.B * INF, ss.C, ss.D, ss.dt)]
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
    return []                              # "skip": not fuzzed


SCALARS = ("pos", "freq", "freqn", "real", "nonneg", "delay", "lam", "lamc", "lamn", "unit",
           "frac")


def _edges(kind, base):
    """Unusual but valid values: they must work and give finite results."""
    if kind in SCALARS and isinstance(base, (float, np.floating)):
        out = [np.array(base)]             # a 0-d array
        if float(np.float32(base)) == float(base) or kind != "pos":
            out.append(np.float32(base))
        return out
    if kind in ("count", "size", "seed") and isinstance(base, (int, np.integer)) \
            and not isinstance(base, bool):
        return [np.int64(base), np.array(base)]
    if kind == "flag" and isinstance(base, (bool, np.bool_)):
        return [np.bool_(base)]
    if kind in ("arr", "barr", "carr", "parr", "tones"):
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


def _either(kind, base):
    """Values that may be accepted or refused: refused, only by a ValueError/TypeError
    naming the argument; accepted, the result must be finite."""
    if kind == "pos" and isinstance(base, (float, np.floating)) and \
            float(np.float32(base)) != float(base):
        return [np.float32(base)]          # float32 Ts beside a system at float64 Ts
    if kind == "seed":                     # a Generator where a seed is expected
        return [np.random.default_rng(0), 2**40]
    if kind == "gen":
        return [3]                         # a seed where a Generator is expected
    return []


# --- one call and its outcome ------------------------------------------------------------

OUTCOMES = ("named", "poor message", "another exception", "silent non-finite",
            "plausible value", "numeric string accepted", "hang", "edge failed", "edge ok")
LIMIT_S = 8.0                    # a call slower than this is a hang (no size limit)


class Hang(BaseException):
    """Raised by the watchdog inside a call that ran past LIMIT_S (a BaseException, so
    no ``except Exception`` in the package swallows it)."""


def function(qual, instance=None):
    """The public callable called qual: 'module.name' (a function or a class), or a
    method or property of a valid instance ('module.Class.name', the table's ``self``,
    or ``instance``)."""
    spec = SPEC.get(qual, {})
    if spec.get("target") is not None:     # a wrapper (Loop.with_notches takes *notches)
        return spec["target"]()
    if spec.get("self") is not None:
        name = qual.rpartition(".")[2]
        instance = spec["self"]() if instance is None else instance
        if isinstance(getattr(type(instance), name, None), property):
            return lambda: getattr(instance, name)
        return getattr(instance, name)
    module, name = qual.split(".")[:2]
    return getattr(globals()[module], name)


def public_callables():
    """Every public callable, as the table names it: each module's ``__all__`` functions
    and classes, and each public class's methods and properties ('module.Class.name')."""
    import adaptive_servo
    out = []
    for module in (*adaptive_servo.MODULES, adaptive_servo.fxlms, loop):
        short = module.__name__.rpartition(".")[2]
        for name in getattr(module, "__all__", ()):
            thing = getattr(module, name)
            home = getattr(thing, "__module__", "") or ""
            if not callable(thing) or not home.startswith("adaptive_servo") or \
                    (module is not adaptive_servo.fxlms and home != module.__name__):
                continue
            out.append(f"{short}.{name}")
            if inspect.isclass(thing):
                out += [f"{short}.{name}.{a}" for a, v in vars(thing).items()
                        if not a.startswith("_")
                        and (isinstance(v, property) or inspect.isfunction(v))]
    return out


def names(message, param):
    """The message names ``param`` as a whole word (a one-letter name does not match
    every message that contains the letter)."""
    return re.search(rf"(?<![\w]){re.escape(param)}(?![\w])", message) is not None


def _watchdog(_signum, _frame):
    raise Hang("no answer within the limit")


def timed_call(func, kwargs, limit=LIMIT_S):
    """func(**kwargs) under a ``limit`` [s] watchdog (SIGALRM in the main thread); Hang if it
    ran past the limit, even when it ended by itself (a compiled loop is not
    interruptible)."""
    try:
        previous, armed = signal.signal(signal.SIGALRM, _watchdog), True
    except (ValueError, AttributeError):   # not the main thread, or no SIGALRM: time only
        previous, armed = None, False
    t0 = time.perf_counter()
    if armed:
        signal.setitimer(signal.ITIMER_REAL, limit)
    try:
        out = func(**kwargs)
    finally:
        if armed:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, previous)
    if time.perf_counter() - t0 > limit:
        raise Hang(f"took {time.perf_counter() - t0:.1f} s")
    return out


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


BASE = "(valid call)"            # the param of the case that makes the base call itself
SELF = "(instance)"              # the param of a method called on another valid instance


def classify(qual, param, value, edge):
    """Call qual with ``param`` replaced by ``value``; the row of the table it lands in.
    ``edge``: True for a valid edge, False for a bad value, None for a value that may
    be accepted (then with a finite result) or refused (naming the argument)."""
    kwargs = SPEC[qual]["base"]()
    if param not in (BASE, SELF):
        kwargs |= {param: value}
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            func = function(qual, value if param == SELF else None)
            # the valid call itself (1.6 s at most, measured) gets room on a busy machine
            out = timed_call(func, kwargs, LIMIT_S * (4 if param in (BASE, SELF) else 1))
    except Hang as e:
        return "hang", str(e)
    except (ValueError, TypeError) as e:
        named = names(str(e), param)
        if edge or (edge is None and not named):   # python-control's "invalid timebase"
            return "edge failed", f"{type(e).__name__}: {e}"
        return ("named" if named else "poor message"), f"{type(e).__name__}: {e}"
    except Exception as e:                  # noqa: BLE001 - the point is to catch them all
        return ("edge failed" if edge else "another exception"), f"{type(e).__name__}: {e}"
    nan, inf = _non_finite(out)
    base_nan, base_inf = (nan, inf) if param in (BASE, SELF) else base_result(qual)
    if nan > base_nan or inf > base_inf:
        return ("edge failed" if edge else "silent non-finite"), f"{nan} NaN, {inf} inf"
    if edge or edge is None:
        return "edge ok", ""
    if isinstance(value, str) and value.replace(".", "", 1).lstrip("-").isdigit():
        return "numeric string accepted", ""
    return "plausible value", repr(out)[:80]


def base_value(qual, param):
    """The valid value of param in the base call (its default when the call omits it)."""
    base = SPEC[qual]["base"]()
    if param in base:
        return base[param]
    default = signature(qual).parameters[param].default
    return None if default is inspect.Parameter.empty else default


@functools.cache
def signature(qual):
    return inspect.signature(function(qual))


def nyquist(qual):
    """The Nyquist frequency of the base call when it has a Ts (given or default)."""
    if "Ts" not in signature(qual).parameters:
        return None
    Ts = base_value(qual, "Ts")
    return None if Ts is None else 0.5 / float(Ts)


def corpus(qual):
    """The base call, then every (param, value, edge) of the kinds' fixed lists, in a
    stable order."""
    out = []
    for param, kind in SPEC[qual]["kinds"].items():
        base = base_value(qual, param)
        default = signature(qual).parameters.get(param)
        optional = default is not None and default.default is None
        out += [(param, v, False) for v in _bad(kind, base, nyquist(qual))
                if not (optional and v is None)]
        if SPEC[qual].get("valid", True):
            out += [(param, v, True) for v in _edges(kind, base)]
            out += [(param, v, None) for v in _either(kind, base)]
    # a costly function: every cost-th case; "valid": False, no valid call can run here
    valid = [(BASE, None, True)] if SPEC[qual].get("valid", True) else []
    valid += [(SELF, make(), True) for make in SPEC[qual].get("selves", ())]
    return valid + out[::SPEC[qual]["cost"]]


REGIONS = {"pos": st.floats(max_value=0.0), "freq": st.floats(max_value=0.0),
           "freqn": st.floats(max_value=0.0),
           "nonneg": st.floats(max_value=-1e-12),
           "lam": st.floats(min_value=1.0, allow_nan=False) | st.floats(max_value=-1.0),
           "lamc": st.floats(min_value=1.0 + 1e-12, allow_nan=False),
           "count": st.floats(allow_nan=False).filter(lambda v: not float(v).is_integer()),
           "size": st.floats(allow_nan=False).filter(lambda v: not float(v).is_integer()),
           "seed": st.integers(max_value=-1)}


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
    the test and the report make the same calls.  The valid call runs once first,
    untimed: a compiled kernel's first call compiles it (seconds), which is no hang."""
    base_result(qual) if SPEC[qual].get("valid", True) else None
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

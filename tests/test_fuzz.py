"""Our own fuzz campaign (issue 16): every public function, per parameter kind, gets
generated bad inputs (NaN, inf, out-of-range, numeric strings, wrong types and shapes,
continuous, MIMO or mis-sampled systems) and valid edge inputs (float32, read-only,
Fortran-ordered arrays, lambda = +-1, a TransferFunction for a StateSpace).

Each function gets every value of its kinds' fixed lists (a costly one every cost-th)
and generated reals from the bad region of its scalar kinds.  The contract: bad input raises ValueError (TypeError for a wrong type) and never another
exception, a silent NaN/inf or a plausible value; valid edges work and stay finite.  The
table and the generator live in tests/fuzz_cases.py; benchmarks/fuzz_report.py tallies
the same calls.  KNOWN_GAPS lists what is not yet fixed, parameter by parameter, so the
test holds the line on everything else; remove an entry when it is fixed.
"""

import inspect

import pytest

import fuzz_cases as fc
from test_bad_input import _public_functions

BROKEN = {"another exception", "silent non-finite", "plausible value",
          "numeric string accepted", "edge failed"}
MIN_CALLS = 3000

# what is not yet fixed, {"module.function": {"param": (rows, ...)}}: empty since
# estimator.py's counts, amplitude, step size, records and lambda range are checked
KNOWN_GAPS = {}


def test_every_public_function_has_a_parameter_kind_table():
    public = set(_public_functions())
    missing = sorted(public - set(fc.SPEC) - set(fc.NOT_FUZZED))
    assert not missing, f"public functions without a fuzz entry in fuzz_cases.SPEC: {missing}"
    assert not sorted(set(fc.SPEC) - public), "SPEC names functions that no longer exist"
    untyped = []
    for qual, spec in fc.SPEC.items():
        params = inspect.signature(fc.function(qual)).parameters.values()
        untyped += [f"{qual}({p.name})" for p in params
                    if p.kind is not p.VAR_KEYWORD and p.name not in spec["kinds"]]
    assert not untyped, f"parameters without a kind: {untyped}"


@pytest.fixture(scope="module")
def calls_made():
    counts = {}
    yield counts
    if len(counts) == len(fc.SPEC):             # the whole table ran in this session
        assert sum(counts.values()) >= MIN_CALLS, f"only {sum(counts.values())} calls"


@pytest.mark.parametrize("qual", sorted(fc.SPEC))
def test_contract_holds_under_generated_input(qual, calls_made):
    calls_made[qual] = 0
    gaps = KNOWN_GAPS.get(qual, {})

    def record(param, value, edge):
        calls_made[qual] += 1
        row, why = fc.classify(qual, param, value, edge)
        if row in BROKEN and row not in gaps.get(param, ()):
            pytest.fail(f"{qual}({param}={value!r:.60}): {row}: {why}")

    fc.drive(qual, record)

"""Tally the fuzz campaign's outcomes (tests/fuzz_cases.py) into issue 24's table (calls and
callables per category).

Runs the same derandomised calls as tests/test_fuzz.py, but records every outcome
instead of stopping at the first broken contract.  Usage:

    .venv/bin/python benchmarks/fuzz_report.py [--details]

To measure another checkout, put its src first: PYTHONPATH=/path/to/src.
"""

import collections
import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "tests"))

import fuzz_cases as fc                                        # noqa: E402

ROWS = [("named", "ValueError / TypeError naming the argument"),
        ("poor message", "poor message (does not name the argument as a word)"),
        ("another exception", "another exception"),
        ("silent non-finite", "silent NaN/inf"),
        ("plausible value", "plausible value for invalid input"),
        ("numeric string accepted", "numeric string accepted as a number"),
        ("hang", f"hang (over {fc.LIMIT_S:g} s: no size limit)"),
        ("edge failed", "valid edge case raised (or NaN)"),
        ("edge ok", "valid call or edge case that worked")]
BROKEN = ("poor message", "another exception", "silent non-finite", "plausible value",
          "numeric string accepted", "hang", "edge failed")


def main(details=False):
    tally = collections.Counter()
    per_function = collections.defaultdict(collections.Counter)
    kinds = collections.defaultdict(collections.Counter)
    examples = collections.defaultdict(list)
    t0 = time.perf_counter()
    for qual in sorted(fc.SPEC):
        def record(param, value, edge, qual=qual):
            try:
                row, why = fc.classify(qual, param, value, edge)
            except Exception as e:          # noqa: BLE001 - a base call that broke
                row, why = "another exception", f"base call: {type(e).__name__}: {e}"
            tally[row] += 1
            per_function[qual][row] += 1
            if row == "another exception":
                kinds[row][why.split(":")[0]] += 1
            if row not in ("named", "edge ok"):
                examples[(qual, row)].append(f"{param}={value!r:.40}: {why[:100]}")
        try:
            fc.drive(qual, record)
        except Exception as e:              # noqa: BLE001
            tally["another exception"] += 1
            per_function[qual]["another exception"] += 1
            examples[(qual, "another exception")].append(f"base: {e!r:.100}")
    seconds = time.perf_counter() - t0
    total = sum(tally.values())
    print(f"{total} calls over {len(fc.SPEC)} callables in {seconds:.1f} s "
          f"({len(fc.public_callables())} public callables, {len(fc.NOT_FUZZED)} with a "
          f"reason not to fuzz)\n")
    print("| category | calls | callables |\n|---|---|---|")
    for key, label in ROWS:
        extra = ""
        if key == "another exception" and kinds[key]:
            extra = " (" + ", ".join(f"{k} {n}" for k, n in kinds[key].most_common()) + ")"
        n_fn = sum(1 for c in per_function.values() if c[key])
        print(f"| {label}{extra} | {tally[key]:,} | {n_fn} |")
    bad = [q for q, c in per_function.items() if any(c[k] for k in BROKEN)]
    print(f"\ncallables with at least one case that is not a clean pass: {len(bad)} of "
          f"{len(fc.SPEC)}")
    if details:
        for (qual, row), lines in sorted(examples.items()):
            print(f"\n{qual} [{row}] x{len(lines)}")
            for line in sorted(set(lines))[:6]:
                print("   ", line)


def gaps():
    """KNOWN_GAPS for tests/test_fuzz.py: the broken rows per function and parameter."""
    found = {}
    for qual in sorted(fc.SPEC):
        def record(param, value, edge, qual=qual):
            row, _ = fc.classify(qual, param, value, edge)
            if row in BROKEN and row != "poor message":
                found.setdefault(qual, {}).setdefault(param, set()).add(row)
        fc.drive(qual, record)
    for qual, params in found.items():
        inner = ", ".join(f'"{p}": {tuple(sorted(r))!r}' for p, r in sorted(params.items()))
        print(f'    "{qual}": {{{inner}}},')


if __name__ == "__main__":
    if "--gaps" in sys.argv:
        gaps()
    else:
        main(details="--details" in sys.argv)

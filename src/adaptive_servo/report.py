""""Paper versus this book" comparisons: one row per printed number, asserted.

Each chapter builds a list of :class:`Comparison` rows, shows them with
:func:`markdown` and calls :func:`assert_all`, so nbval fails the moment a
reproduction drifts outside its stated tolerance.
"""

from dataclasses import dataclass

import json
import os
import pathlib

import numpy as np

STATUS_DIR_ENV = "ADAPTIVE_SERVO_STATUS_DIR"
"""When this environment variable names a folder, :func:`assert_all` records every
chapter's rows there (one JSON file per chapter).  The book build sets it, and the
intro's reproduction-status table is generated from what the chapters asserted."""


@dataclass(frozen=True)
class Comparison:
    """A printed value, the book's value, and the tolerance that decides the verdict.

    ``tol`` is absolute in the unit of the quantity unless ``relative`` is true, in
    which case it is a fraction of the printed value.  ``why`` says where the
    tolerance comes from (rounding of the print, unknown damping, ...).

    ``expect="differ"`` marks a printed value that the chapter has shown does *not*
    follow from the paper's own parameters: the row then asserts that the difference
    is larger than the tolerance, and ``why`` names the cause found.
    """

    quantity: str
    source: str
    printed: float
    ours: float
    tol: float
    unit: str = ""
    relative: bool = False
    why: str = ""
    expect: str = "agree"

    def __post_init__(self):
        if self.expect not in ("agree", "differ"):
            raise ValueError(f"expect must be 'agree' or 'differ', got {self.expect!r}")

    @property
    def difference(self):
        return self.ours - self.printed

    @property
    def within(self):
        limit = self.tol * abs(self.printed) if self.relative else self.tol
        return bool(np.isfinite(self.ours) and abs(self.difference) <= limit)

    @property
    def ok(self):
        return self.within == (self.expect == "agree")

    @property
    def verdict(self):
        if self.ok:
            return "agrees" if self.within else "differs (explained)"
        return "UNEXPECTED: " + ("differs" if not self.within else "now agrees")

    @property
    def tolerance_text(self):
        return f"±{100 * self.tol:g} %" if self.relative else f"±{self.tol:g} {self.unit}".strip()


def _fmt(x):
    return f"{x:.4g}" if abs(x) >= 1e-3 or x == 0 else f"{x:.3e}"


def escape(text):
    """Escape the column separator so that abs bars inside a cell do not split the table."""
    return str(text).replace("|", "\\|")


def markdown(rows):
    """The comparison rows as a Markdown table (quantity, source, paper, book, ...)."""
    head = ("| quantity | source | paper | this book | difference | tolerance | verdict | why |\n"
            "|---|---|---|---|---|---|---|---|\n")
    body = "".join(
        f"| {escape(r.quantity)} | {escape(r.source)} | {_fmt(r.printed)} {r.unit} | {_fmt(r.ours)} {r.unit} "
        f"| {_fmt(r.difference)} | {r.tolerance_text} | {r.verdict} | {escape(r.why)} |\n"
        for r in rows)
    return head + body


def record(rows, chapter):
    """Write the rows of one chapter to the status folder (if the build asked for it)."""
    folder = os.environ.get(STATUS_DIR_ENV)
    if not folder:
        return None
    path = pathlib.Path(folder) / f"{chapter}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    data = [{"quantity": r.quantity, "source": r.source, "printed": r.printed,
             "ours": float(r.ours), "tolerance": r.tolerance_text, "unit": r.unit,
             "expect": r.expect, "why": r.why, "verdict": r.verdict, "ok": r.ok} for r in rows]
    path.write_text(json.dumps(data, indent=1))
    return path


def assert_all(rows, chapter=None):
    """Raise AssertionError naming every row outside its tolerance.

    With ``chapter`` given, the rows are also recorded (see :data:`STATUS_DIR_ENV`) so
    the book's status table shows exactly what this chapter asserted.
    """
    if chapter is not None:
        record(rows, chapter)
    bad = [r for r in rows if not r.ok]
    if bad:
        lines = "; ".join(f"{r.quantity}: paper {r.printed}, book {r.ours} "
                          f"(tolerance {r.tolerance_text}, expected to {r.expect})" for r in bad)
        raise AssertionError(f"{len(bad)} reproduction(s) out of tolerance: {lines}")
    return True

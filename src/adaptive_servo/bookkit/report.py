""""Paper versus this book" comparisons, the book's tables, and numbers glued into prose.

Each chapter builds a list of :class:`Comparison` rows (a printed value against the
book's) and :class:`Finding` rows (a result of this book with the range it is asserted
to lie in), shows them with :func:`comparison_table` and calls :func:`assert_all`, so
nbval fails the moment a reproduction drifts outside its stated tolerance.

Every other table a chapter shows is built with :func:`table`, which renders as an HTML
``<table>`` in the built book (myst-nb shows Markdown outputs as CommonMark, which has
no tables) and as aligned text in a terminal.  Numbers quoted in a chapter's prose are
stored with :func:`glue` and written as ``{glue:text}`name:.1f``` in the Markdown.
"""

from dataclasses import dataclass

import html
import json
import numbers
import os
import pathlib

import numpy as np

from ..base.checks import finite, flag, in_range, text

try:                             # myst-nb comes with the book toolchain ([book] extra)
    from myst_nb import glue as myst_glue
except ImportError:
    myst_glue = None

__all__ = [
    "STATUS_DIR_ENV", "STATUSES", "Comparison", "NotChecked", "Finding", "Table", "cell", "table",
    "comparison_table", "Tables", "glue", "record", "assert_all"
]

STATUS_DIR_ENV = "ADAPTIVE_SERVO_STATUS_DIR"
"""When this environment variable names a folder, :func:`assert_all` records every
chapter's rows there (one JSON file per chapter).  The book build sets it, and the
intro's reproduction-status table is generated from what the chapters asserted."""


STATUSES = {
    "reproduced": "reproduced",
    "tuned": "reproduced within a tolerance or reading chosen after seeing the gap",
    "inconsistent": "printed value inconsistent with the paper's own equations or parameters",
    "model": "the book's model differs from the paper's measurement",
    "self-check": "not a printed value: the book checked against its own computation",
}
"""The class of a :class:`Comparison` row (its ``status``), with what each means.
Printed items with no row are :class:`NotChecked` rows."""


@dataclass(frozen=True)
class Comparison:
    """A printed value, the book's value, and the tolerance that decides the verdict.

    ``tol`` is absolute in the unit of the quantity unless ``relative`` is true, in
    which case it is a fraction of the printed value.  ``why`` says where the
    tolerance comes from (rounding of the print, unknown damping, ...).

    ``expect="differ"`` marks a row that the chapter has shown does *not* agree: it
    then asserts that the difference is larger than the tolerance, and ``why`` names
    the cause found.  ``status`` says what kind of agreement or difference the row is
    (one of :data:`STATUSES`; default "reproduced" for an agreeing row, "inconsistent"
    for a differing one):

    - "reproduced": within a tolerance fixed by the print's rounding or an identity;
    - "tuned": within a tolerance, reading or parameter chosen after seeing the gap;
      ``chosen`` names the choice and, where a chosen value flips the verdict, where;
    - "inconsistent": the printed value does not follow from the paper's own
      equations or parameters (typo, dropped term; ``why`` gives the cause or says
      none was found);
    - "model": the book's model against the paper's measurement; ``chosen`` names the
      chosen quantities the book's value rests on (damping, noise model, ...);
    - "self-check": the "paper" column is the book's own computation.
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
    status: str = None
    chosen: str = ""

    def __post_init__(self):
        if self.expect not in ("agree", "differ"):
            raise ValueError(f"expect must be 'agree' or 'differ', got {self.expect!r}")
        if self.status is None:
            object.__setattr__(self, "status",
                               "reproduced" if self.expect == "agree" else "inconsistent")
        if self.status not in STATUSES:
            raise ValueError(f"status must be one of {', '.join(STATUSES)}; "
                             f"got {self.status!r} (row {self.quantity!r})")
        if self.status in ("reproduced", "tuned") and self.expect != "agree":
            raise ValueError(f"status {self.status!r} needs expect='agree', got "
                             f"expect={self.expect!r} (row {self.quantity!r})")
        if self.status in ("tuned", "model") and not self.chosen.strip():
            raise ValueError(f"status {self.status!r} needs chosen (the values chosen "
                             f"that the row rests on), got {self.chosen!r} "
                             f"(row {self.quantity!r})")
        finite("printed", self.printed)
        flag("relative", self.relative)
        _real("ours", self.ours)              # NaN or inf allowed: a failed result fails its row
        in_range("tol", self.tol, 0.0, high=np.inf)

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


@dataclass(frozen=True)
class NotChecked:
    """A printed item the chapter does not compare, and why (no verdict to assert)."""

    item: str
    source: str
    why: str

    def __post_init__(self):
        for name in ("item", "source", "why"):
            text(name, getattr(self, name))
        if not self.why.strip():
            raise ValueError(f"NotChecked {self.item!r}: why must say why, got {self.why!r}")

    ok = True
    verdict = "not checked"


@dataclass(frozen=True)
class Finding:
    """A result of this book (no printed counterpart), asserted to lie in [low, high].

    Part III's headline numbers are findings, not comparisons with a "paper value":
    ``statement`` says what was measured, ``low``/``high`` (either may be None) the
    range the chapter's text relies on, ``why`` what the range means.
    """

    statement: str
    source: str
    value: float
    low: float = None
    high: float = None
    unit: str = ""
    why: str = ""

    def __post_init__(self):
        text("statement", self.statement), text("source", self.source)
        _real("value", self.value)           # NaN allowed: a failed result fails its row
        for name in ("low", "high"):         # None: no bound on that side
            if getattr(self, name) is not None:
                finite(name, getattr(self, name))
        if self.low is None and self.high is None:
            raise ValueError(f"Finding {self.statement!r}: give low, high or both")
        if self.low is not None and self.high is not None and not self.low <= self.high:
            raise ValueError(f"Finding {self.statement!r}: need low <= high, got [{self.low}, {self.high}]")

    @property
    def ok(self):
        v = float(self.value)
        return bool(np.isfinite(v) and (self.low is None or v >= self.low)
                    and (self.high is None or v <= self.high))

    @property
    def range_text(self):
        lo = "" if self.low is None else _fmt(self.low)
        hi = "" if self.high is None else _fmt(self.high)
        if self.low is None:
            return f"≤ {hi} {self.unit}".strip()
        if self.high is None:
            return f"≥ {lo} {self.unit}".strip()
        return f"[{lo}, {hi}] {self.unit}".strip()

    @property
    def verdict(self):
        return "holds" if self.ok else "UNEXPECTED: outside its range"


SHORT_STATUS = {"reproduced": "reproduced",
                "tuned": "reproduced, tolerance chosen after the gap",
                "inconsistent": "print inconsistent with the paper",
                "model": "model differs from the measurement",
                "self-check": "self-check (no printed value)"}
_ROW_TYPES = (Comparison, Finding, NotChecked)


def _fmt(x):
    x = float(x)
    return f"{x:.4g}" if abs(x) >= 1e-3 or x == 0 else f"{x:.3e}"


class Table:
    """A table that renders as HTML in the book and as aligned text elsewhere.

    Built by :func:`table`; cells are already strings.
    """

    def __init__(self, columns, rows, caption=None):
        for name, v in (("columns", columns), ("rows", rows)):
            if isinstance(v, (str, bytes)) or not hasattr(v, "__iter__"):
                raise TypeError(f"{name} must be a sequence, got {v!r:.60}")
        self.columns = [str(c) for c in columns]
        self.rows = [[str(c) for c in row] for row in rows]
        self.caption = caption
        for i, row in enumerate(self.rows):
            if len(row) != len(self.columns):
                raise ValueError(f"rows[{i}] has {len(row)} cells, the table has "
                                 f"{len(self.columns)} columns")

    def _repr_html_(self):
        def numeric(cell):
            try:
                float(cell.replace("−", "-").split()[0])
                return True
            except (ValueError, IndexError):
                return False
        head = "".join(f"<th>{html.escape(c)}</th>" for c in self.columns)
        body = "".join(
            "<tr>" + "".join(
                f"<td class=\"num\">{html.escape(c)}</td>" if numeric(c) else f"<td>{html.escape(c)}</td>"
                for c in row) + "</tr>" for row in self.rows)
        cap = f"<caption>{html.escape(self.caption)}</caption>" if self.caption else ""
        return (f"<table class=\"table book-table\">{cap}<thead><tr>{head}</tr></thead>"
                f"<tbody>{body}</tbody></table>")

    def __repr__(self):
        widths = [max(len(c), *(len(r[i]) for r in self.rows)) if self.rows else len(c)
                  for i, c in enumerate(self.columns)]
        line = lambda cells: "  ".join(c.ljust(w) for c, w in zip(cells, widths)).rstrip()
        out = ([self.caption] if self.caption else []) + [line(self.columns), line("-" * w for w in widths)]
        return "\n".join(out + [line(r) for r in self.rows])


def cell(value, fmt=None):
    """One table cell: numbers formatted with ``fmt`` (default 4 significant digits)."""
    if isinstance(value, str):
        return value
    if isinstance(value, (numbers.Number, np.number)):
        if fmt is not None:
            return format(float(value) if not isinstance(value, (int, np.integer)) else value, fmt)
        if isinstance(value, (bool, np.bool_)):
            return str(bool(value))
        return str(int(value)) if isinstance(value, (int, np.integer)) else _fmt(value)
    return str(value)


def table(columns, rows, formats=None, *, caption=None):
    """A :class:`Table` from column headers (put units in them: "f [Hz]") and rows.

    ``formats`` is one format spec per column (None: 4 significant digits for numbers),
    or a single spec for every numeric cell.
    """
    columns = list(columns)
    if formats is None or isinstance(formats, str):
        formats = [formats] * len(columns)
    if len(formats) != len(columns):
        raise ValueError(f"formats must give one entry per column ({len(columns)}), got {len(formats)}")
    return Table(columns, [[cell(v, f) for v, f in zip(row, formats)] for row in rows], caption)


def comparison_table(rows):
    """The chapter's "paper versus this book" rows as a :class:`Table`.

    :class:`Comparison` rows and :class:`Finding` rows go to separate tables when both
    occur; the result is the comparison table, or a pair of tables."""
    rows = _checked_rows(rows)
    comparisons = [r for r in rows if isinstance(r, Comparison)]
    findings = [r for r in rows if isinstance(r, Finding)]
    unchecked = [r for r in rows if isinstance(r, NotChecked)]
    tables = []
    if comparisons:
        tables.append(table(
            ("quantity", "source", "paper", "this book", "tolerance", "verdict", "class",
             "why", "rests on (chosen)"),
            [(r.quantity, r.source, f"{_fmt(r.printed)} {r.unit}".strip(), f"{_fmt(r.ours)} {r.unit}".strip(),
              r.tolerance_text, r.verdict, SHORT_STATUS[r.status], r.why, r.chosen)
             for r in comparisons]))
    if findings:
        tables.append(table(("finding", "source", "this book", "asserted range", "verdict", "why"),
                            [(r.statement, r.source, f"{_fmt(r.value)} {r.unit}".strip(), r.range_text,
                              r.verdict, r.why)
                             for r in findings]))
    if unchecked:
        tables.append(table(("printed item not checked", "source", "why"),
                            [(r.item, r.source, r.why) for r in unchecked]))
    if not tables:
        raise ValueError("rows must hold at least one Comparison or Finding")
    return tables[0] if len(tables) == 1 else Tables(tables)


def _not_a_table(i, value):
    raise TypeError(f"tables[{i}] must be a report.Table, got {type(value).__name__}")


class Tables:
    """Several tables shown one after the other."""

    def __init__(self, tables):
        if isinstance(tables, (str, bytes)) or not hasattr(tables, "__iter__"):
            raise TypeError(f"tables must be a sequence of report.Table, got {tables!r:.60}")
        self.tables = [t if isinstance(t, Table) else _not_a_table(i, t)
                       for i, t in enumerate(tables)]

    def _repr_html_(self):
        return "".join(t._repr_html_() for t in self.tables)

    def __repr__(self):
        return "\n\n".join(repr(t) for t in self.tables)


def glue(name, value, fmt=None):
    """Store ``value`` for the chapter's prose (``{glue:text}`name``` in Markdown).

    numpy scalars become Python numbers (myst-nb formats the plain-text form, and
    numpy's ``np.float64(...)`` repr cannot be formatted); with ``fmt`` the value is
    stored as the formatted string.  Returns the value, so a cell can glue and use it.
    Outside a book build (no myst-nb) nothing is stored.
    """
    if not isinstance(name, str) or not name:
        raise ValueError(f"name must be a non-empty string, got {name!r}")
    stored = value
    if isinstance(value, (np.generic, np.ndarray)) and np.ndim(value) == 0:
        stored = value.item()
    if fmt is not None:
        stored = format(stored, fmt)
    if myst_glue is None:        # the package without the book toolchain
        return value
    myst_glue(name, stored, display=False)
    return value


def _real(name, value):
    """float(value) for a real number (NaN included); TypeError for text or None."""
    if isinstance(value, (str, bytes)):
        raise TypeError(f"{name} must be a real number, got the string {value!r}")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a real number, got {value!r:.60}") from None


def record(rows, chapter):
    """Write the rows of one chapter to the status folder (if the build asked for it)."""
    if isinstance(rows, (str, bytes)) or not all(isinstance(r, _ROW_TYPES)
                                                 for r in np.atleast_1d(np.array(rows, object))):
        raise TypeError(f"rows must be a sequence of Comparison and Finding rows, got {rows!r:.60}")
    folder = os.environ.get(STATUS_DIR_ENV)
    if not folder:
        return None
    path = pathlib.Path(folder) / f"{chapter}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    data = []
    for r in rows:
        if isinstance(r, NotChecked):
            data.append({"kind": "not-checked", "quantity": r.item, "source": r.source,
                         "why": r.why, "status": "not checked", "verdict": r.verdict,
                         "ok": True})
        elif isinstance(r, Finding):
            data.append({"kind": "finding", "quantity": r.statement, "source": r.source,
                         "ours": float(r.value), "range": r.range_text, "unit": r.unit,
                         "why": r.why, "verdict": r.verdict, "ok": r.ok})
        else:
            data.append({"kind": "comparison", "quantity": r.quantity, "source": r.source,
                         "printed": r.printed, "ours": float(r.ours), "tolerance": r.tolerance_text,
                         "unit": r.unit, "expect": r.expect, "why": r.why, "verdict": r.verdict,
                         "status": r.status, "chosen": r.chosen, "ok": r.ok})
    path.write_text(json.dumps(data, indent=1))
    return path


def _checked_rows(rows):
    """``rows`` as a list of :class:`Comparison` / :class:`Finding`, or a named error."""
    if isinstance(rows, (str, bytes)) or not hasattr(rows, "__iter__"):
        raise TypeError(f"rows must be a sequence of Comparison or Finding rows, got {rows!r}")
    rows = list(rows)
    for i, r in enumerate(rows):
        if not isinstance(r, _ROW_TYPES):
            raise ValueError(f"rows[{i}] must be a Comparison, a Finding or a NotChecked, "
                             f"got {type(r).__name__}")
    return rows


def assert_all(rows, chapter=None):
    """Raise AssertionError naming every row outside its tolerance (returns None).

    With ``chapter`` given, the rows are also recorded (see :data:`STATUS_DIR_ENV`) so
    the book's status table shows exactly what this chapter asserted.
    """
    rows = _checked_rows(rows)
    if chapter is not None:
        record(rows, chapter)
    bad = [r for r in rows if not r.ok]
    if bad:
        lines = "; ".join(
            f"{r.statement}: book {r.value} outside {r.range_text}" if isinstance(r, Finding) else
            f"{r.quantity}: paper {r.printed}, book {r.ours} (tolerance {r.tolerance_text}, expected to {r.expect})"
            for r in bad)
        raise AssertionError(f"{len(bad)} reproduction(s) out of tolerance: {lines}")

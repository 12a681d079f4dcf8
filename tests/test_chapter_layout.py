"""What a reader sees, checked on the stored chapters (the browser check sees the rest).

Every table comes from ``report.table``/``report.comparison_table`` (no pipe strings
assembled in code); every figure is captioned and named; every glued name used in the
prose is glued in the chapter; solutions are executed cells, not code in Markdown;
code fits its box.
"""

import json
import pathlib
import re

import pytest

BOOK = pathlib.Path(__file__).resolve().parent.parent / "book"
CHAPTERS = sorted(BOOK.glob("*.ipynb"))
STUDIES = [p for p in CHAPTERS if p.stem.startswith("study_")]
MAX_LINE = 80          # characters of a code line that fit the code box of the theme
MAX_CELL_LINES = 15    # lines of a code cell in a reading chapter


def cells(path):
    return json.loads(path.read_text())["cells"]


def source(cell):
    return "".join(cell["source"])


def plots(cell):
    return cell["cell_type"] == "code" and re.search(r"plt\.show\(\)|\.savefig\(", source(cell))


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_code_fits_its_box(path):
    wide = [(i, line) for i, c in enumerate(cells(path)) if c["cell_type"] == "code"
            for line in source(c).splitlines() if len(line) > MAX_LINE]
    assert not wide, f"{len(wide)} code lines wider than {MAX_LINE}: {wide[:3]}"
    long = [(i, len(source(c).splitlines())) for i, c in enumerate(cells(path))
            if c["cell_type"] == "code" and len(source(c).splitlines()) > MAX_CELL_LINES]
    assert not long, f"code cells longer than {MAX_CELL_LINES} lines (cell, lines): {long}"


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_tables_come_from_report(path):
    bad = [i for i, c in enumerate(cells(path)) if c["cell_type"] == "code"
           and re.search(r"[\"']\|[ -]|Markdown\(", source(c))]
    assert not bad, f"cells {bad} assemble Markdown/pipe tables; use report.table"


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_every_figure_is_named_and_captioned(path):
    missing = [i for i, c in enumerate(cells(path)) if plots(c)
               and not {"name", "caption"} <= set(c.get("metadata", {}).get("mystnb", {}).get("figure", {}))]
    assert not missing, f"plotting cells {missing} lack metadata mystnb.figure name and caption"


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_glued_names_are_glued_in_the_chapter(path):
    cs = cells(path)
    code = "\n".join(source(c) for c in cs if c["cell_type"] == "code")
    glued = set(re.findall(r"glue\(\s*[\"']([\w.-]+)[\"']", code))
    texts = [source(c) for c in cs if c["cell_type"] == "markdown"]
    texts += [c.get("metadata", {}).get("mystnb", {}).get("figure", {}).get("caption", "") for c in cs]
    used = {m.split(":")[0] for t in texts for m in re.findall(r"\{glue(?::\w+)?\}`([^`]+)`", t)}
    assert not used - glued, f"glued in prose but never in code: {sorted(used - glued)}"


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_solutions_are_executed_cells(path):
    md = [source(c) for c in cells(path) if c["cell_type"] == "markdown"]
    assert not any("```python" in t for t in md), "Python inside Markdown: make it a code cell"
    starts = sum(t.count("{solution-start}") for t in md)
    ends = sum(t.count("{solution-end}") for t in md)
    assert starts == ends, f"{starts} solution-start but {ends} solution-end"
    assert not any(re.search(r"^[`:]{3,}\{solution\}", t, re.M) for t in md), \
        "use the gated solution-start/solution-end with code cells, not {solution}"


@pytest.mark.parametrize("path", STUDIES, ids=lambda p: p.stem)
def test_studies_have_exercises(path):
    md = "".join(source(c) for c in cells(path) if c["cell_type"] == "markdown")
    assert md.count("{exercise") >= 2, "a Part III study needs at least two exercises"


SHOWN = ("display", "print", "plt.show", "report.assert_all", "plt.tight_layout",
         "fig.tight_layout")


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_no_cell_ends_in_a_value_that_would_be_shown(path):
    """A cell's last expression is displayed by Jupyter: a glued number or a list would
    appear as a stray output (the browser check cannot tell it from a printed result)."""
    import ast
    stray = []
    for i, c in enumerate(cells(path)):
        src = source(c)
        if c["cell_type"] != "code" or src.rstrip().endswith(";"):
            continue
        body = ast.parse(src).body
        if not body or not isinstance(body[-1], ast.Expr) or isinstance(body[-1].value, ast.Constant):
            continue
        value = body[-1].value
        name = ast.unparse(value.func) if isinstance(value, ast.Call) else ""
        if not (name in SHOWN or name.startswith(("ax.", "axes", "plotting.")) or name.endswith(".append")):
            stray.append((i, ast.unparse(value)[:40]))
    assert not stray, f"cells ending in a shown value (assign it to _): {stray}"

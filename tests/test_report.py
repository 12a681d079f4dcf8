"""The comparison rows decide their verdict from the numbers, in both directions."""

import pytest

from adaptive_servo import report


def test_agreeing_row_passes_and_failing_row_raises():
    good = report.Comparison("x", "eq. (1)", 1.0, 1.04, 0.05)
    bad = report.Comparison("y", "eq. (2)", 1.0, 1.2, 0.05)
    assert good.ok and good.verdict == "agrees"
    assert not bad.ok
    with pytest.raises(AssertionError, match="y: paper 1.0, book 1.2"):
        report.assert_all([good, bad])


def test_relative_tolerance():
    assert report.Comparison("f", "", 1000.0, 1049.0, 0.05, relative=True).ok
    assert not report.Comparison("f", "", 1000.0, 1051.0, 0.05, relative=True).ok


def test_expected_difference_must_actually_differ():
    explained = report.Comparison("K", "(67)", 0.2649, 0.318, 5e-5, expect="differ")
    assert explained.ok and explained.verdict == "differs (explained)"
    fixed = report.Comparison("K", "(67)", 0.2649, 0.26491, 5e-5, expect="differ")
    assert not fixed.ok
    with pytest.raises(AssertionError):
        report.assert_all([fixed])


def test_nan_never_agrees_and_bad_expect_raises():
    assert not report.Comparison("z", "", 1.0, float("nan"), 1.0).ok
    with pytest.raises(ValueError, match="expect must be 'agree' or 'differ'"):
        report.Comparison("z", "", 1.0, 1.0, 1.0, expect="maybe")


def test_markdown_lists_every_row():
    rows = [report.Comparison("a", "s", 1.0, 1.0, 0.1), report.Comparison("b", "s", 2.0, 2.0, 0.1)]
    text = report.markdown(rows)
    assert text.count("\n") == 4 and "| a |" in text and "| b |" in text


def test_pipes_in_cells_are_escaped():
    text = report.markdown([report.Comparison("|H| at fc", "eq. (12)", 1.0, 1.0, 0.1, why="|a| < 1")])
    row = text.splitlines()[2]
    assert row.count("|") - row.count("\\|") == 9


def test_rows_are_recorded_for_the_status_table_only_when_asked(tmp_path, monkeypatch):
    import json
    rows = [report.Comparison("a", "Fig. 1", 1.0, 1.0, 0.1),
            report.Comparison("b", "eq. (2)", 2.0, 3.0, 0.1, expect="differ", why="typo")]
    monkeypatch.delenv(report.STATUS_DIR_ENV, raising=False)
    assert report.record(rows, "chapter") is None
    monkeypatch.setenv(report.STATUS_DIR_ENV, str(tmp_path))
    report.assert_all(rows, chapter="chapter")
    data = json.loads((tmp_path / "chapter.json").read_text())
    assert [d["verdict"] for d in data] == ["agrees", "differs (explained)"] and all(d["ok"] for d in data)

"""The Markdown summary of ``arcloc regress``: aligned columns, failures first."""

from __future__ import annotations

from sim.outputs.regress import Verdict
from sim.outputs.regress_summary import markdown_table, summary_markdown


def test_markdown_table_columns_line_up():
    text = markdown_table([["a", "value"], ["long name", "1.5"], ["b", "12.25"]], [False, True])
    lines = text.splitlines()
    assert len({len(line) for line in lines}) == 1  # every row as wide: the pipes line up
    assert lines[1] == "|:----------|------:|"
    assert lines[2] == "| long name |   1.5 |"


def test_failures_first_then_changes_then_passes():
    verdicts = [Verdict("s1", "dr_rmse_x", 1.0, 1.0, 0.1),               # pass
                Verdict("s1", "mm_rmse_x", 1.0, 2.0, 0.1),               # FAIL
                Verdict("s2", "mm_rmse_y", 1.0, 0.5, 0.1),               # CHANGED
                Verdict("s2", "mm_rmse_x", 1.0, float("nan"), 0.1)]      # FAIL (not finite)
    text = summary_markdown(verdicts, {"profile": "paper", "seeds": [0, 1]})
    assert text.startswith("## ❌ arcloc regress: 1 passed, 3 failed")
    assert "- profile: `paper`" in text and "- seeds: `[0, 1]`" in text
    rows = [line for line in text.splitlines() if line.startswith("| ") and "scenario" not in line]
    assert [r.split("|")[1].strip() for r in rows] == ["FAIL", "FAIL", "CHANGED", "pass"]
    assert [r.split("|")[3].strip() for r in rows] == ["mm_rmse_x", "mm_rmse_x", "mm_rmse_y",
                                                       "dr_rmse_x"]


def test_all_passed_is_marked_so():
    text = summary_markdown([Verdict("s", "dr_rmse_x", 1.0, 1.01, 0.1)], {})
    assert text.startswith("## ✅ arcloc regress: 1 passed, 0 failed")

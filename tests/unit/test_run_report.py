"""The pure parts of ``arcloc report`` / ``diff``: the page model, improvements, changes, the
resolution of run names."""

from __future__ import annotations

import math

import pandas as pd
import pytest

from sim.errors import ConfigError
from sim.outputs.page import Heading, Image, Paragraph, Preformatted, Table, to_html, to_markdown
from sim.outputs.run_data import RunData, per_scenario, resolve_run
from sim.outputs.run_diff import change, diff_rows
from sim.outputs.run_report import improvement, table_ii_block


def test_improvement_is_a_dash_when_dead_reckoning_is_about_zero():
    assert improvement(2.0, 0.5) == "75.0"
    assert improvement(1.0, 2.0) == "-100.0"
    assert improvement(1e-9, 0.07) == "—"  # the clean profile: DR ~ 0 → no -68666335.3 %
    assert improvement(math.nan, 0.1) == "—" and improvement(1.0, None) == "—"


def test_change_absolute_and_relative():
    assert change(2.0, 3.0) == ("+1.0000", "+50.0")
    assert change(-2.0, -3.0) == ("-1.0000", "-50.0")
    assert change(0.0, 1.0) == ("+1.0000", "—")
    assert change(None, 1.0) == ("—", "—") and change(1.0, math.nan) == ("—", "—")


def _run(rows: list[dict], name: str = "r") -> RunData:
    from pathlib import Path

    return RunData(Path(name), pd.DataFrame(rows))


def test_several_seeds_are_compared_by_their_mean():
    run = _run([{"scenario": "a", "seed": 0, "dr_rmse_x": 1.0, "mm_rmse_x": 0.5},
                {"scenario": "a", "seed": 1, "dr_rmse_x": 3.0, "mm_rmse_x": 0.5},
                {"scenario": "b", "seed": 0, "dr_rmse_x": 2.0, "mm_rmse_x": 1.0}])
    means = per_scenario(run)
    assert list(means["scenario"]) == ["a", "b"] and list(means["n"]) == [2, 1]
    assert means["dr_rmse_x"].tolist() == [2.0, 2.0]
    other = _run([{"scenario": "a", "seed": 5, "dr_rmse_x": 1.0, "mm_rmse_x": 1.0}])
    rows = {(r[0], r[1], r[2]): r[3:] for r in diff_rows(run, other)}
    assert rows[("a", "dr", "rmse_x [m]")] == ["2.0000", "1.0000", "-1.0000", "-50.0"]
    assert rows[("a", "mm", "rmse_x [m]")] == ["0.5000", "1.0000", "+0.5000", "+100.0"]
    assert not any(r[0] == "b" for r in diff_rows(run, other))  # only in one run


def test_table_ii_puts_the_papers_numbers_beside_and_dashes_elsewhere():
    run = _run([{"scenario": "four_way/left_turn", "paper_id": 2, "dr_rmse_x": 3.0,
                 "mm_rmse_x": 0.3, "dr_rmse_y": 0.0, "mm_rmse_y": 0.1},
                {"scenario": "mine/new", "paper_id": math.nan, "dr_rmse_x": 1.0,
                 "mm_rmse_x": 0.5, "dr_rmse_y": 1.0, "mm_rmse_y": 0.5}])
    table = table_ii_block(run)
    first, second = table.rows
    assert first[:8] == ["2", "four_way/left_turn", "3.000", "0.300", "90.0", "0.000", "0.100",
                         "—"]
    assert first[8:10] == ["3.630", "0.352"]  # the paper's scenario 2
    assert second[0] == "—" and second[8:] == ["—"] * 6


def test_page_escapes_for_each_format_and_keeps_links_relative():
    blocks = [Heading("a <b> & c", 1), Paragraph("x|y <i>"), Table(["k", "v"], [["a|b", "<1>"]],
              [False, True]), Image("fig <1>", "four way.png"), Preformatted("```\n<x>")]
    md = to_markdown(blocks)
    assert "# a <b> & c" in md and "| a\\|b |" in md and "](four%20way.png)" in md
    assert "~~~~\n```\n<x>\n~~~~" in md  # a fence the text does not close
    page = to_html(blocks, "t<")
    assert "<title>t&lt;</title>" in page and "<h1>a &lt;b&gt; &amp; c</h1>" in page
    assert "<td class=r>&lt;1&gt;</td>" in page and 'src="four%20way.png"' in page
    assert "<i>" not in page and "<pre>```\n&lt;x&gt;</pre>" in page


def _folder(path, summary=True):
    path.mkdir(parents=True)
    if summary:
        (path / "summary.csv").write_text("scenario\na\n")
    return path


def test_names_resolve_under_runs_and_paths_must_be_run_folders(tmp_path, monkeypatch):
    runs = tmp_path / "results" / "runs"
    ok = _folder(runs / "ok")
    assert resolve_run("ok", runs) == ok
    assert resolve_run(str(ok), runs) == ok
    outside = _folder(tmp_path / "elsewhere")
    (runs / "link").symlink_to(outside)
    with pytest.raises(ConfigError, match="leads outside"):
        resolve_run("link", runs)
    _folder(tmp_path / "plain", summary=False)
    monkeypatch.chdir(tmp_path)
    for bad in ("plain", "../..", "/", "missing", "", "a/../../b"):
        with pytest.raises(ConfigError):
            resolve_run(bad, runs)
    with pytest.raises(ConfigError, match="runs there, newest first: "):
        resolve_run("missing", runs)


def test_latest_is_the_newest_run(tmp_path):
    import os

    runs = tmp_path / "runs"
    with pytest.raises(ConfigError, match="no finished run"):
        resolve_run("latest", runs)
    old, new = _folder(runs / "b-old"), _folder(runs / "a-new")
    os.utime(old / "summary.csv", ns=(1, 1_000))
    os.utime(new / "summary.csv", ns=(1, 2_000))
    _folder(runs / ".hidden-staging")
    assert resolve_run("latest", runs) == new

"""The long form of the metric tables and their dtypes, against hand-made wide tables; Table II's
improvement where dead reckoning is ~0."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from sim.outputs.long_form import estimators_in, metrics_long, tidy_dtypes
from sim.outputs.metrics import METRICS
from sim.outputs.report import table_ii


def _wide(estimates: dict[str, float], paper_ids: list) -> pd.DataFrame:
    """One row per paper id; metric ``i`` of estimate ``e`` is ``base[e] + i + row / 10``."""
    rows = []
    for r, pid in enumerate(paper_ids):
        row: dict[str, object] = {"scenario": f"g/m{r}", "paper_id": pid, "profile": "p",
                                  "seed": 3, "samples": float(100 + r), "duration_s": 1.5,
                                  "steps": float(200 + r), "yaw_rate_dropped": 2}
        for e, base in estimates.items():
            for i, m in enumerate(METRICS):
                row[f"{e}_{m.name}"] = base + i + r / 10
        row["improvement_x_pct"] = 50.0 + r
        row["improvement_y_pct"] = 60.0 + r
        row["projection_improvement_x_pct"] = 70.0 + r
        row["projection_improvement_y_pct"] = 80.0 + r
        rows.append(row)
    return pd.DataFrame(rows)


def test_one_row_per_row_and_estimator_with_every_metric() -> None:
    wide = _wide({"dr": 10.0, "mm": 1.0, "projection": 2.0}, [2, None, 5])
    assert estimators_in(wide) == ["dr", "mm", "projection"]
    long = metrics_long(wide.assign(run="r"), ["run", "scenario", "paper_id", "profile", "seed"])
    assert len(long) == 9
    assert list(long.estimator) == ["dr", "mm", "projection"] * 3
    assert list(long.scenario) == ["g/m0"] * 3 + ["g/m1"] * 3 + ["g/m2"] * 3
    for i, m in enumerate(METRICS):  # every metric of the list, whatever it holds
        got = long.loc[(long.scenario == "g/m2") & (long.estimator == "projection"), m.name]
        assert got.item() == pytest.approx(2.0 + i + 0.2)
    row = long[(long.scenario == "g/m1") & (long.estimator == "mm")].iloc[0]
    assert row.improvement_x_pct == 51.0 and row.improvement_y_pct == 61.0
    row = long[(long.scenario == "g/m1") & (long.estimator == "projection")].iloc[0]
    assert row.improvement_x_pct == 71.0 and row.improvement_y_pct == 81.0
    assert long.loc[long.estimator == "dr", "improvement_x_pct"].isna().all()
    assert long.samples.dtype == np.int64 and list(long.samples[:3]) == [100] * 3
    assert str(long.paper_id.dtype) == "Int64"
    assert long.paper_id.isna().tolist() == [False] * 3 + [True] * 3 + [False] * 3
    assert long.run.eq("r").all() and long.seed.eq(3).all()


def test_dtypes_of_a_wide_table() -> None:
    wide = tidy_dtypes(_wide({"dr": 1.0, "mm": 1.0}, [np.nan, 4.0]),
                       ["samples", "steps", "yaw_rate_dropped"])
    assert str(wide.paper_id.dtype) == "Int64" and wide.paper_id.isna().tolist() == [True, False]
    assert wide.samples.dtype == np.int64 and wide.steps.dtype == np.int64
    assert wide.yaw_rate_dropped.dtype == np.int64
    assert wide.dr_rmse_x.dtype == np.float64
    # a count missing in one row stays an integer column, nullable
    with_gap = tidy_dtypes(pd.DataFrame({"steps": [3.0, np.nan]}), ["steps"])
    assert str(with_gap.steps.dtype) == "Int64"


def test_an_empty_table_has_the_long_columns() -> None:
    long = metrics_long(pd.DataFrame({"scenario": []}), ["scenario"])
    assert len(long) == 0 and {m.name for m in METRICS} <= set(long.columns)


def test_table_ii_shows_no_percentage_of_a_dead_reckoning_that_is_zero() -> None:
    wide = _wide({"dr": 1.0, "mm": 0.5}, [1, 2])
    wide.loc[1, ["dr_rmse_x", "dr_rmse_y"]] = [1e-7, 2e-9]
    wide.loc[1, "improvement_x_pct"] = -68666335.3  # what (DR - MM) / DR gives there
    text = table_ii(wide)
    first, second = text.splitlines()[3:5]
    assert "50.0" in first and "—" not in first
    assert second.count("—") == 2 and "68666335" not in second


def test_tables_of_a_summary_with_a_scenario_not_in_the_paper() -> None:
    from sim.outputs.report import table_localizers

    wide = tidy_dtypes(_wide({"dr": 1.0, "mm": 0.5, "projection": 0.7}, [3, None]))
    assert wide.paper_id.isna().tolist() == [False, True]
    lines = table_ii(wide).splitlines()
    assert lines[3].lstrip().startswith("3 ") and "(not in the paper)" in lines[4]
    text = table_localizers(wide, ["arc_length", "projection"])
    assert "(not in the paper)" in text.splitlines()[-1]

"""The validation table against hand-made run tables."""

from __future__ import annotations

import numpy as np
import pandas as pd

from sim.outputs.paper_table import PAPER_TABLE_II
from sim.outputs.validation import format_validation, validation_table


def _runs(scale: float) -> pd.DataFrame:
    rows = []
    for pid, paper in PAPER_TABLE_II.items():
        for seed in range(21):
            f = scale * (0.5 + seed / 20)  # 0.5x .. 1.5x the paper's value, linearly
            rows.append({"paper_id": pid, "seed": seed, "dr_rmse_x": f * paper.dr_x,
                         "dr_rmse_y": f * paper.dr_y, "mm_rmse_x": f * paper.mm_x,
                         "mm_rmse_y": f * paper.mm_y})
    rows.append({"paper_id": np.nan, "seed": 0, "dr_rmse_x": 1.0, "dr_rmse_y": 1.0,
                 "mm_rmse_x": 1.0, "mm_rmse_y": 1.0})  # not a paper scenario: ignored
    return pd.DataFrame(rows)


def test_quantiles_of_a_known_spread() -> None:
    table = validation_table(_runs(1.0))
    assert len(table) == 12 and table["seeds"].eq(21).all()
    row = table[(table.paper_id == 4) & (table.axis == "X")].iloc[0]
    assert np.isclose(row.dr_median, PAPER_TABLE_II[4].dr_x)
    assert np.isclose(row.dr_p5, 0.55 * PAPER_TABLE_II[4].dr_x)
    assert np.isclose(row.dr_p95, 1.45 * PAPER_TABLE_II[4].dr_x)
    assert table["dr_inside"].all() and table["mm_inside"].all()


def test_a_world_with_errors_far_below_the_papers_is_outside() -> None:
    table = validation_table(_runs(0.1))
    assert not table["dr_inside"].any()
    assert format_validation(table).endswith("0 of 12 cells; MM: 0 of 12")


def test_means_with_their_t_interval() -> None:
    from sim.outputs.confidence import t_quantile

    table = validation_table(_runs(1.0))
    row = table[(table.paper_id == 4) & (table.axis == "Y")].iloc[0]
    values = np.array([(0.5 + s / 20) * PAPER_TABLE_II[4].dr_y for s in range(21)])
    half = t_quantile(0.975, 20) * values.std(ddof=1) / np.sqrt(21)
    assert row.dr_n == 21 and np.isclose(row.dr_mean, values.mean())
    assert np.isclose(row.dr_ci95_low, values.mean() - half)
    assert np.isclose(row.dr_ci95_high, values.mean() + half)
    assert f"[{row.dr_ci95_low:.2f}, {row.dr_ci95_high:.2f}]" in format_validation(table)

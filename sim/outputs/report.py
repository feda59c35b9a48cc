"""Plain-text tables for the terminal: our Table II beside the paper's."""

from __future__ import annotations

import math
from collections.abc import Sequence

import pandas as pd

from sim.outputs.metrics import METRICS, improvement_shown
from sim.outputs.paper_table import PAPER_TABLE_II


def _f(value: float, width: int, digits: int = 3) -> str:
    if value is None or _nan(value):
        return "-".rjust(width)
    return f"{value:{width}.{digits}f}"


def _improvement(dr: float, value: float, width: int) -> str:
    """An improvement [%] over DR, or "—" where DR is ~0 (below ``NEGLIGIBLE_DR_M``)."""
    return _f(value, width, 1) if improvement_shown(float(dr)) else "—".rjust(width)


def table_ii(summary: pd.DataFrame) -> str:
    """Our RMSE X/Y for DR and MM with % improvement, the paper's values beside them, then
    along-/cross-track RMSE, max and final error of the matched estimate."""
    n = scenario_column_width(summary)
    head = (f"{'id':>2} {'scenario':<{n}}|{'DR X':>7} {'MM X':>7} {'impr%':>7} "
            f"{'DR Y':>7} {'MM Y':>7} {'impr%':>7} |{'paper':>6}{'DR X':>7} {'MM X':>7} "
            f"{'DR Y':>7} {'MM Y':>7} |{'MM along':>9} {'cross':>6} {'max':>6} {'final':>6}")
    lines = ["Table II (RMSE [m] over the GPS outage; ours | the paper's | matched: along/"
             "cross-track RMSE, max, final error)", head, "-" * len(head)]
    for row in summary.itertuples(index=False):
        pid = getattr(row, "paper_id", None)
        paper = PAPER_TABLE_II.get(int(pid)) if pid is not None and not _nan(pid) else None
        pid_s = str(int(pid)) if paper else "-"
        ours = (f"{pid_s:>2} {row.scenario:<{n}}|{_f(row.dr_rmse_x, 7)} {_f(row.mm_rmse_x, 7)} "
                f"{_improvement(row.dr_rmse_x, row.improvement_x_pct, 7)} {_f(row.dr_rmse_y, 7)} "
                f"{_f(row.mm_rmse_y, 7)} {_improvement(row.dr_rmse_y, row.improvement_y_pct, 7)} |")
        theirs = (f"{'':>6}{_f(paper.dr_x, 7)} {_f(paper.mm_x, 7)} {_f(paper.dr_y, 7)} "
                  f"{_f(paper.mm_y, 7)} |" if paper else f"{'':>6}{'(not in the paper)':>31} |")
        extra = (f"{_f(row.mm_rmse_along, 9)} {_f(row.mm_rmse_cross, 6)} "
                 f"{_f(row.mm_max_error, 6, 2)} {_f(row.mm_final_error, 6, 2)}")
        lines.append(ours + theirs + extra)
    return "\n".join(lines)


# Column widths of the per-localizer table that differ from 6 characters
_WIDTH = {"rmse_along": 7}


def table_localizers(summary: pd.DataFrame, localizers: Sequence[str]) -> str:
    """One row per scenario, a column group per localizer (RMSE X/Y, along/cross-track), plain
    dead reckoning first and the paper's DR/MM numbers last."""
    groups = [("dr", "dead reckoning")] + [
        ("mm" if n == "arc_length" else n, n) for n in localizers]
    columns = [(m, _WIDTH.get(m.name, 6)) for m in METRICS if m.headline]
    width = sum(w + 1 for _, w in columns)
    n = scenario_column_width(summary)
    head1 = f"{'':>2} {'':<{n}}" + "".join(f"|{label[:width - 1]:^{width}}"
                                         for _, label in groups) + f"|{'paper':^31}"
    head2 = f"{'id':>2} {'scenario':<{n}}" + "".join(
        "|" + "".join(f"{m.short:>{w}} " for m, w in columns) for _ in groups) + (
        f"|{'DR X':>7} {'MM X':>7} {'DR Y':>7} {'MM Y':>7} ")
    lines = ["RMSE [m] over the GPS outage, per localizer (X/Y east/north, along/cross-track); "
             "the paper's Table II on the right", head1, head2, "-" * len(head2)]
    for row in summary.itertuples(index=False):
        pid = getattr(row, "paper_id", None)
        paper = PAPER_TABLE_II.get(int(pid)) if pid is not None and not _nan(pid) else None
        cells = f"{str(int(pid)) if paper else '-':>2} {row.scenario:<{n}}"
        get = row._asdict().get
        for prefix, _ in groups:
            cells += "|" + "".join(f"{_f(get(f'{prefix}_{m.name}'), w, 2)} " for m, w in columns)
        cells += (f"|{_f(paper.dr_x, 7, 2)} {_f(paper.mm_x, 7, 2)} {_f(paper.dr_y, 7, 2)} "
                  f"{_f(paper.mm_y, 7, 2)} " if paper else f"|{'(not in the paper)':^31}")
        lines.append(cells)
    return "\n".join(lines)


def table_traffic(summary: pd.DataFrame) -> str:
    """The drive in traffic, per scenario: time stopped and stops inside the outage, and the
    vehicles in the net (max, mean); scenarios without traffic show 0 stops and no vehicles."""
    n = scenario_column_width(summary) + 4
    head = (f"{'scenario':<{n}}|{'stopped s':>10} {'stops':>6} |{'vehicles max':>13} "
            f"{'mean':>6}")
    lines = ["The drive over the GPS outage (stopped: v < 0.1 m/s)", head, "-" * len(head)]
    for row in summary.itertuples(index=False):
        get = row._asdict().get
        vmax, vmean = get("traffic_vehicles_max"), get("traffic_vehicles_mean")
        lines.append(f"{row.scenario:<{n}}|{_f(get('stopped_s'), 10, 2)} "
                     f"{int(get('stops') or 0):>6d} |"
                     f"{'-' if _nan(vmax) or vmax is None else int(vmax):>13} "
                     f"{'-' if _nan(vmean) or vmean is None else int(vmean):>6}")
    return "\n".join(lines)


def scenario_column_width(summary: pd.DataFrame) -> int:
    """The scenario column's width: 24, or the longest name and a space."""
    names = [str(v) for v in summary["scenario"]] if "scenario" in summary else []
    return max([24] + [len(v) + 1 for v in names])


def _nan(v: object) -> bool:
    """Missing: NaN, or pandas' NA (a nullable Int64 ``paper_id``)."""
    return v is pd.NA or (isinstance(v, float) and math.isnan(v))


def aligned(rows: Sequence[Sequence[str]]) -> str:
    """Left-aligned columns."""
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return "\n".join("  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip()
                     for r in rows)

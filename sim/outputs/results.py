"""Result files of a run under ``results/runs/<name>/``: ``summary.csv`` / ``summary.parquet``
(one row per scenario), ``traces.parquet`` (one row per step) and ``manifest.json`` (what was
run). Every file is written atomically (temporary file, then rename)."""

from __future__ import annotations

import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import pandas as pd

from sim.atomic_files import write_atomic

if TYPE_CHECKING:  # the result type only: writing files must not load libsumo
    from sim.loop.closed_loop import RunResult

def default_results_dir() -> Path:
    env = os.environ.get("ARCLOC_RESULTS")
    return Path(env) if env else Path(__file__).resolve().parents[2] / "results"


def summary_row(result: RunResult) -> dict[str, object]:
    s = result.scenario
    row: dict[str, object] = {
        "scenario": s.name,
        "paper_id": s.paper_id if s.paper_id is not None else np.nan,
        "profile": result.profile.name,
        "seed": result.seed,
    }
    row.update(result.all_metrics)
    row["steps"] = result.steps
    row.update(result.counters)
    return row


def summary_frame(results: Sequence[RunResult]) -> pd.DataFrame:
    return pd.DataFrame([summary_row(r) for r in results])


def trace_frame(result: RunResult) -> pd.DataFrame:
    trace = result.trace
    frame = pd.DataFrame({c: trace[c] for c in trace.columns(in_file=True)})
    gps = result.gps
    idx = np.searchsorted(trace.t, gps["t"])
    # at the steps of the valid fixes; elsewhere NaN, and NMEA quality 0 (no fix)
    for col, values in {"x": gps["x"], "y": gps["y"], **result.gps_detail}.items():
        column = np.zeros(len(frame), values.dtype) if col == "quality" else np.full(
            len(frame), np.nan)
        column[idx] = values
        frame[f"gps_{col}"] = column
    frame.insert(0, "scenario", result.scenario.name)
    frame.insert(1, "seed", result.seed)
    return frame


def write_run(folder: Path, results: Sequence[RunResult], manifest: dict[str, object],
              traces: bool = True) -> pd.DataFrame:
    """Write the run's tables; returns the summary."""
    summary = summary_frame(results)
    write_atomic(folder / "summary.csv", lambda p: summary.to_csv(p, index=False))
    write_atomic(folder / "summary.parquet", lambda p: summary.to_parquet(p, index=False))
    if traces:
        frame = pd.concat([trace_frame(r) for r in results], ignore_index=True)
        write_atomic(folder / "traces.parquet", lambda p: frame.to_parquet(p, index=False))
    write_manifest(folder, manifest)
    return summary


def write_manifest(folder: Path, manifest: dict[str, object]) -> None:
    write_atomic(folder / "manifest.json",
                 lambda p: p.write_text(json.dumps(manifest, indent=2, sort_keys=True) + "\n"))

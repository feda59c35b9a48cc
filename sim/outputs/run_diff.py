"""``arcloc diff RUN_A RUN_B``: every metric of every estimate per scenario in two runs, and its
change from A to B, absolute and relative. Runs with several seeds are compared by their means
over the seeds (``n`` says how many)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from sim.outputs.metrics import METRICS
from sim.outputs.run_data import RunData, finite, per_scenario
from sim.outputs.run_report import number

RELATIVE_MIN = 1e-12
"""|A| below this: no relative change (—)."""


def change(a: Any, b: Any) -> tuple[str, str]:
    """(B - A, (B - A) / |A| in %) as text; — where a value is missing or A is 0."""
    if not (finite(a) and finite(b)):
        return "—", "—"
    rel = f"{(b - a) / abs(a) * 100.0:+.1f}" if abs(a) > RELATIVE_MIN else "—"
    return f"{b - a:+.4f}", rel


def diff_rows(a: RunData, b: RunData) -> list[list[str]]:
    """One row per scenario both runs have x estimate x metric."""
    ma = {r["scenario"]: r for r in per_scenario(a).to_dict("records")}
    mb = {r["scenario"]: r for r in per_scenario(b).to_dict("records")}
    estimates = list(dict.fromkeys([*a.estimators, *b.estimators]))
    rows = []
    for scenario in [s for s in ma if s in mb]:
        ra, rb = ma[scenario], mb[scenario]
        for prefix in estimates:
            for m in METRICS:
                key = f"{prefix}_{m.name}"
                va, vb = ra.get(key), rb.get(key)
                if va is None and vb is None:
                    continue
                rows.append([scenario, prefix, f"{m.name} [{m.unit}]", number(va, 4),
                             number(vb, 4), *change(va, vb)])
    return rows


def _describe(run: RunData) -> str:
    m = run.manifest
    seeds = m.get("seeds", m.get("seed", "?"))
    overrides = m.get("overrides") or {}
    text = f"{run.folder} (profile {m.get('profile', '?')}, seeds {seeds}"
    return text + (f", --set {overrides}" if overrides else "") + ")"


def right_aligned(rows: Sequence[Sequence[str]], left: int) -> str:
    """Columns padded to their widths, the first ``left`` left-aligned, the others right."""
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    return "\n".join("  ".join(c.ljust(w) if i < left else c.rjust(w)
                               for i, (c, w) in enumerate(zip(r, widths, strict=True))).rstrip()
                     for r in rows)


def diff_text(a: RunData, b: RunData) -> str:
    lines = [f"A: {_describe(a)}", f"B: {_describe(b)}"]
    sa, sb = list(per_scenario(a)["scenario"]), list(per_scenario(b)["scenario"])
    only_a, only_b = [s for s in sa if s not in sb], [s for s in sb if s not in sa]
    rows = diff_rows(a, b)
    if rows:
        header = ["scenario", "estimate", "metric", "A", "B", "B-A", "(B-A)/A %"]
        table = right_aligned([header, *rows], 3)
        rule = "-" * max(len(line) for line in table.splitlines())
        first, rest = table.split("\n", 1)
        lines += ["", first, rule, rest]
    else:
        lines.append("no scenario in both runs")
    if only_a:
        lines.append(f"only in A: {', '.join(only_a)}")
    if only_b:
        lines.append(f"only in B: {', '.join(only_b)}")
    return "\n".join(lines)

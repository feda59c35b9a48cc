"""The Markdown summary of ``arcloc regress`` for CI pages (``results/regress/summary.md``, and
appended to ``$GITHUB_STEP_SUMMARY`` when that is set): the outcome in one line, the run's
configuration, then one row per verdict in aligned columns, failures first."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from sim.errors import ArclocError
from sim.outputs.regress import Verdict, make_parent

# the order of the rows: what needs a look first
_RANK = {"FAIL": 0, "CHANGED": 1, "better": 2, "pass": 3}


def markdown_table(rows: Sequence[Sequence[str]], right: Sequence[bool]) -> str:
    """A Markdown table whose columns line up in plain text too; ``right`` marks the columns
    aligned right (numbers)."""
    widths = [max(3, *(len(r[i]) for r in rows)) for i in range(len(rows[0]))]

    def line(cells: Sequence[str]) -> str:
        return "| " + " | ".join(c.rjust(w) if r else c.ljust(w)
                                 for c, w, r in zip(cells, widths, right, strict=True)) + " |"

    rule = "|" + "|".join(("-" * (w + 1) + ":") if r else (":" + "-" * (w + 1))
                          for w, r in zip(widths, right, strict=True)) + "|"
    return "\n".join([line(rows[0]), rule, *(line(r) for r in rows[1:])])


def summary_markdown(verdicts: Sequence[Verdict], config: dict[str, Any]) -> str:
    """The page: ``config`` holds profile, seeds, overrides and the baseline's arcloc version."""
    failed = [v for v in verdicts if not v.passed]
    mark = "❌" if failed else "✅"
    lines = [f"## {mark} arcloc regress: {len(verdicts) - len(failed)} passed, "
             f"{len(failed)} failed", ""]
    for key, value in config.items():
        lines.append(f"- {key}: `{value}`")
    lines.append("")
    ordered = sorted(verdicts, key=lambda v: _RANK[v.status])  # stable: scenario order kept
    rows = [["result", "scenario", "metric", "baseline [m]", "now [m]", "delta [m]",
             "allowed [m]"]]
    rows += [[v.status, v.scenario, v.metric, f"{v.baseline:.4f}", f"{v.now:.4f}",
              f"{v.delta:+.4f}", f"{v.allowed:.4f}"] for v in ordered]
    lines.append(markdown_table(rows, [False, False, False, True, True, True, True]))
    return "\n".join(lines) + "\n"


def write_summary(path: Path, text: str) -> list[Path]:
    """Write ``text`` to ``path`` and append it to ``$GITHUB_STEP_SUMMARY`` if set; returns the
    files written."""
    from sim.atomic_files import write_atomic

    make_parent(path)
    write_atomic(path, lambda p: p.write_text(text, encoding="utf-8"))
    written = [path]
    step_summary = os.environ.get("GITHUB_STEP_SUMMARY")
    if step_summary:
        try:
            with open(step_summary, "a", encoding="utf-8") as f:
                f.write(text + "\n")
        except OSError as exc:
            raise ArclocError(f"{step_summary} ($GITHUB_STEP_SUMMARY): cannot be appended to: "
                              f"{exc.strerror}") from None
        written.append(Path(step_summary))
    return written

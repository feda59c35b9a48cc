"""``arcloc report RUN`` (``report.md`` and ``report.html`` in the run's folder) and ``arcloc
diff RUN_A RUN_B`` (per-metric changes, printed). RUN is a name under results/runs/ or the path
of a run's folder."""

from __future__ import annotations

import argparse
from pathlib import Path

RUN_HELP = "a run: its name under results/runs/, 'latest' (the newest), or its folder's path"


def add_parsers(sub: argparse._SubParsersAction) -> None:
    report = sub.add_parser("report", help="write report.md and report.html into a run's folder",
                            description="One page per run: what was run, Table II beside the "
                            "paper's, every metric, the figures and the manifest.")
    report.add_argument("run", metavar="RUN", help=RUN_HELP)
    report.add_argument("--results-dir", type=Path, default=None,
                        help="where runs/ is (default: results/ of this checkout)")
    report.set_defaults(handler=cmd_report)

    diff = sub.add_parser("diff", help="per-metric changes between two runs",
                          description="Every metric of every estimate per scenario in RUN_A "
                          "and RUN_B, and its change (absolute and relative to A).")
    diff.add_argument("run_a", metavar="RUN_A", help=RUN_HELP)
    diff.add_argument("run_b", metavar="RUN_B", help=RUN_HELP)
    diff.add_argument("--results-dir", type=Path, default=None,
                      help="where runs/ is (default: results/ of this checkout)")
    diff.set_defaults(handler=cmd_diff)


def _runs_dir(args: argparse.Namespace) -> Path:
    from sim.outputs.results import default_results_dir

    return (args.results_dir or default_results_dir()) / "runs"


def cmd_report(args: argparse.Namespace) -> int:
    from sim.errors import display_path
    from sim.outputs.run_data import load_run, resolve_run
    from sim.outputs.run_report import write_report

    run = load_run(resolve_run(args.run, _runs_dir(args)))
    md, page = write_report(run)
    print(f"report: {display_path(md)}, {display_path(page)}")
    return 0


def cmd_diff(args: argparse.Namespace) -> int:
    from sim.outputs.run_data import load_run, resolve_run
    from sim.outputs.run_diff import diff_text

    runs = _runs_dir(args)
    a = load_run(resolve_run(args.run_a, runs, "RUN_A"))
    b = load_run(resolve_run(args.run_b, runs, "RUN_B"))
    print(diff_text(a, b))
    return 0

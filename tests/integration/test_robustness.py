"""Faults and bad input with real SUMO: a clear one-line reason, nothing else lost, no hang."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest
from sumo_runs import arcloc_in, copy_scenarios

from sim.cli import app as cli
from sim.cli import scenarios as scenarios_command


@pytest.fixture
def root(tmp_path: Path) -> Path:
    return copy_scenarios(tmp_path, "four_way")


arcloc = arcloc_in


def test_an_ego_sumo_will_not_insert_fails_that_scenario_only(root, tmp_path):
    path = root / "four_way" / "left_turn.toml"
    text = path.read_text().replace("depart_pos_m = 10.0", "depart_pos_m = 395.0")
    path.write_text(text.replace("[outage]\nstart_m = 328.8", "[outage]\nstart_m = 420.0"))
    out = tmp_path / "res"
    proc = arcloc(root, "run", "-s", "four_way/left_turn", "-s", "four_way/straight",
                  "--no-plots", "--results-dir", str(out), "--name", "paper")
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert "Traceback" not in proc.stderr
    (line,) = [ln for ln in proc.stderr.splitlines() if "failed" in ln]
    assert "four_way/left_turn failed" in line
    # SUMO's reason once, in arcloc's line: SUMO's own console copy is muted
    assert proc.stderr.strip().splitlines() == [line], proc.stderr
    summary = pd.read_csv(out / "runs" / "paper" / "summary.csv")
    assert list(summary.scenario) == ["four_way/straight"]  # the other result is kept
    manifest = json.loads((out / "runs" / "paper" / "manifest.json").read_text())
    assert "four_way/left_turn" in manifest["failed"]


def test_an_unwritable_output_folder_fails_before_any_work(root, tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    proc = arcloc(root, "run", "--results-dir", str(blocker / "results"))
    assert proc.returncode == 2
    assert "output folder is not writable" in proc.stderr
    assert "Table II" not in proc.stdout  # nothing ran


def test_an_internal_error_is_one_line_with_a_debug_hint(monkeypatch, capsys):
    def broken(args):
        raise RuntimeError("something inside broke")

    monkeypatch.setattr(scenarios_command, "cmd_scenarios", broken)
    assert cli.main(["scenarios"]) == cli.EXIT_INTERNAL_ERROR
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ["arcloc: internal error: RuntimeError: something inside broke "
                   "(rerun with --debug for the traceback)"]
    with pytest.raises(RuntimeError):
        cli.main(["--debug", "scenarios"])


def test_a_user_error_never_shows_a_traceback(capsys):
    assert cli.main(["run", "--profile", "nope"]) == cli.EXIT_USER_ERROR
    err = capsys.readouterr().err
    assert "Traceback" not in err and err.count("\n") == 1


def test_a_stuck_ego_fails_within_its_step_budget(monkeypatch):
    """A run never hangs: when the ego does not reach run.end_m within the budget it fails."""
    from sim.errors import ScenarioRunError
    from sim.loop import build, closed_loop
    from sim.scenario.loading import resolve
    from sim.scenario.sensor_profile import load_profile

    monkeypatch.setattr(build, "step_budget", lambda *a: 500)
    (sc,) = resolve(["four_way/straight"])
    with pytest.raises(ScenarioRunError, match="did not reach run.end_m"):
        closed_loop.run_scenario(sc, load_profile("paper"))


def test_can_log_faults_are_survived_counted_and_flagged_in_the_trace():
    from sim.loop.closed_loop import run_scenario
    from sim.scenario.loading import resolve
    from sim.scenario.sensor_profile import load_profile

    (sc,) = resolve(["four_way/left_turn"])
    clean = run_scenario(sc, load_profile("paper"))
    faulty = run_scenario(sc, load_profile("paper", {
        "can.faults.nan_prob": 0.02, "can.faults.repeat_prob": 0.02,
        "can.faults.out_of_order_prob": 0.02}))
    c = faulty.counters
    assert c["can_injected_nan"] > 50 and c["can_injected_repeated"] > 50
    assert c["can_rejected_invalid"] >= c["can_injected_nan"] * 0.9  # NaN values ignored
    assert c["can_rejected_out_of_order"] > 0                        # late frames ignored
    assert faulty.trace["can_faults"].sum() == (c["can_injected_nan"] + c["can_injected_late"]
                                                + c["can_injected_repeated"])
    assert clean.trace["can_faults"].sum() == 0
    # the localizer keeps going: the matched error barely moves
    assert faulty.metrics["mm_rmse_x"] < clean.metrics["mm_rmse_x"] + 0.1
    assert faulty.metrics["mm_rmse_y"] < clean.metrics["mm_rmse_y"] + 0.1


def test_a_gps_history_too_short_to_initialize_is_a_clear_failure(root, tmp_path):
    path = root / "four_way" / "straight.toml"
    text = path.read_text()
    path.write_text(text.replace("[outage]\nstart_m = 328.8", "[outage]\nstart_m = 10.5"))
    proc = arcloc(root, "run", "-s", "four_way/straight", "--no-plots",
                  "--results-dir", str(tmp_path / "r"))
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert "Traceback" not in proc.stderr
    assert "initialization needs at least 2" in proc.stderr


def test_an_ego_removed_by_sumo_before_the_run_ends_is_a_clear_failure(root, tmp_path):
    import re

    path = root / "four_way" / "straight.toml"
    text = path.read_text().replace("end_m = 571.2", "end_m = 799.99")  # the route's very end
    path.write_text(re.sub(r"(position_m\s*=\s*\[[^\]]*?)([0-9.]+)(\s*\])", r"\g<1>1000.0\3",
                           text, count=1))
    proc = arcloc(root, "run", "-s", "four_way/straight", "--no-plots",
                  "--results-dir", str(tmp_path / "r"))
    assert proc.returncode == 1, proc.stdout + proc.stderr
    (line,) = [ln for ln in proc.stderr.splitlines() if "failed" in ln]
    assert "straight.toml: SUMO removed the ego at t=" in line

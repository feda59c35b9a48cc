"""The notebook API (``sim.run``, ``sim.run_many``) with real SUMO: the same numbers as
``arcloc run``, tables with the files' columns and dtypes, a Figure without pyplot or a backend
switch, clear errors; ``examples/notebook_api.py`` runs as it is."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

REPO = Path(__file__).resolve().parents[2]
ARCLOC = Path(sys.executable).parent / "arcloc"


@pytest.fixture(scope="module")
def left_turn():
    import sim

    return sim.run("four_way/left_turn", profile="paper", seed=2,
                   localizers=["heading_profile"], overrides={"can.yaw_rate.bias_dps": 0.2})


def test_the_api_gives_the_numbers_of_the_cli(left_turn, tmp_path: Path) -> None:
    proc = subprocess.run([str(ARCLOC), "run", "-s", "four_way/left_turn", "--seed", "2",
                           "-l", "heading_profile", "--set", "can.yaw_rate.bias_dps=0.2",
                           "--no-plots", "--results-dir", str(tmp_path), "--name", "cli"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    folder = tmp_path / "runs" / "cli"
    pd.testing.assert_frame_equal(left_turn.summary, pd.read_parquet(folder / "summary.parquet"))
    pd.testing.assert_frame_equal(left_turn.trace, pd.read_parquet(folder / "traces.parquet"))
    cli_long = pd.read_parquet(folder / "metrics.parquet")
    pd.testing.assert_frame_equal(left_turn.metrics_long, cli_long.drop(columns="run"))
    assert list(left_turn.metrics_long.estimator) == ["dr", "mm", "heading_profile"]
    assert str(left_turn.summary.paper_id.dtype) == "Int64"
    assert left_turn.summary.samples.dtype == "int64"


def test_plot_returns_a_figure_and_leaves_pyplot_and_the_backend_alone(left_turn) -> None:
    code = """
import matplotlib, sys
backend = matplotlib.get_backend()
import sim
r = sim.run("four_way/straight")
from matplotlib.figure import Figure
fig = r.plot()
assert isinstance(fig, Figure) and len(fig.axes) == 4, fig.axes
assert "matplotlib.pyplot" not in sys.modules
assert matplotlib.get_backend() == backend, (backend, matplotlib.get_backend())
other = Figure()
ax = other.add_subplot()
assert r.plot(ax=ax) is other and ax.lines
print("ok", backend)
"""
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    env["MPLBACKEND"] = "svg"  # a backend the API must not replace by Agg
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=300, env=env)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "ok svg"


def test_png_and_save(left_turn, tmp_path: Path) -> None:
    left_turn.plot(path=tmp_path / "f.png")
    assert (tmp_path / "f.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    folder = left_turn.save(results_dir=tmp_path)
    assert folder.parent == tmp_path / "runs" and folder.name.startswith("paper-")
    assert {"summary.csv", "metrics.parquet", "traces.parquet", "manifest.json",
            "four_way__left_turn.png"} <= {p.name for p in folder.iterdir()}
    import json

    manifest = json.loads((folder / "manifest.json").read_text())
    assert manifest["overrides"] == {"can.yaw_rate.bias_dps": 0.2}
    assert manifest["seeds"] == [2] and manifest["localizers"] == ["arc_length",
                                                                   "heading_profile"]


def test_run_many_is_scenarios_times_seeds() -> None:
    import sim
    from sim.scenario.loading import resolve

    (straight,) = resolve(["four_way/straight"])
    many = sim.run_many([straight, "y_junction/sharp_right"], seeds=range(2))
    assert [(r.result.scenario.name, r.result.seed) for r in many] == [
        ("four_way/straight", 0), ("four_way/straight", 1), ("y_junction/sharp_right", 0),
        ("y_junction/sharp_right", 1)]
    assert len(many.summary) == 4 and len(many.metrics_long) == 8
    assert str(many.summary.paper_id.dtype) == "Int64"
    assert set(many.trace.seed) == {0, 1}
    with pytest.raises(sim.ConfigError, match="one seed"):
        many.save()


@pytest.mark.parametrize("kwargs, words", [
    ({"scenario": "four_way/left_trn"}, "did you mean four_way/left_turn"),
    ({"scenario": 3}, "scenario: 3: expected a name"),
    ({"scenario": "four_way", "seed": 0}, "scenarios; run_many runs several"),
    ({"scenario": "four_way/left_turn", "seed": -1}, "seed: -1"),
    ({"scenario": "four_way/left_turn", "seed": 1.5}, "seed: 1.5"),
    ({"scenario": "four_way/left_turn", "localizers": ["nope"]}, "localizers: nope: unknown"),
    ({"scenario": "four_way/left_turn", "profile": 3}, "profile: 3: expected"),
    ({"scenario": "four_way/left_turn", "profile": "papr"}, "did you mean paper"),
    ({"scenario": "four_way/left_turn", "overrides": {"can.nope": 1}}, "can.nope"),
    ({"scenario": "four_way/left_turn", "overrides": ["x"]}, "overrides: ['x']: expected"),
])
def test_bad_arguments_are_config_errors(kwargs: dict, words: str) -> None:
    import sim

    with pytest.raises(sim.ConfigError) as info:
        sim.run(**kwargs)
    assert words in str(info.value)
    assert "\n" not in str(info.value)


def test_the_notebook_example_runs() -> None:
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    proc = subprocess.run([sys.executable, str(REPO / "examples" / "notebook_api.py")],
                          capture_output=True, text=True, timeout=600, cwd=REPO, env=env)
    assert proc.returncode == 0, proc.stderr
    assert "Figure 4 panels" in proc.stdout
    assert "did you mean four_way/left_turn" in proc.stdout
    assert "heading_profile" in proc.stdout and "roundabout/through" in proc.stdout

"""The sweep's grid: field namespace, list and range values, integer fields, aliases, the
cartesian product, run ids, and every user error rejected before anything runs (one line naming
the field). No SUMO runs here."""

from __future__ import annotations

import io
from pathlib import Path

import pytest

from sim.errors import ConfigError
from sim.scenario.loading import resolve
from sim.scenario.sensor_profile import load_profile, profile_path
from sim.sweep.field_namespace import SweepInputs, resolve_field
from sim.sweep.grid import build_grid, validate_grid
from sim.sweep.progress import Progress
from sim.sweep.run import SweepRequest, prepare, run_sweep
from sim.sweep.store import make_bundle, run_specs

SCENARIOS = ["four_way/straight", "four_way/left_turn"]


@pytest.fixture(scope="module")
def inputs() -> SweepInputs:
    return SweepInputs.load(profile_path("paper"), resolve(SCENARIOS))


def grid_of(inputs, *vary, fixed=(), seeds=(0,)):
    grid = build_grid(list(vary), list(fixed), list(seeds), inputs)
    validate_grid(grid, inputs)
    return grid


def error_of(inputs, *vary, fixed=()) -> str:
    with pytest.raises(ConfigError) as info:
        grid_of(inputs, *vary, fixed=fixed)
    text = str(info.value)
    assert "\n" not in text
    return text


def test_lists_and_ranges(inputs):
    grid = grid_of(inputs, "can.yaw_rate.bias_dps=0,0.1,0.2", "speed_scale=0.6:1.4:5")
    (bias, speed) = grid.axes
    assert bias.values == (0.0, 0.1, 0.2)
    assert speed.values == (0.6, 0.8, 1.0, 1.2, 1.4)  # rounded: no 1.2000000000000002
    assert all(isinstance(v, float) for v in bias.values + speed.values)


def test_integer_fields_keep_integers(inputs):
    (axis,) = grid_of(inputs, "batch_size=5:50:4").axes
    assert axis.field.integer and axis.values == (5, 20, 35, 50)
    assert all(type(v) is int for v in axis.values)
    (axis,) = grid_of(inputs, "localizer.batch_size=10,25.0").axes
    assert axis.values == (10, 25) and all(type(v) is int for v in axis.values)
    (axis,) = grid_of(inputs, "gps.white_std_m=0,1").axes  # a float field stays float
    assert not axis.field.integer and all(type(v) is float for v in axis.values)
    assert "non-integer values" in error_of(inputs, "batch_size=1:10:3")
    assert "batch_size: must be an integer, got '5.5'" in error_of(inputs, "batch_size=5.5")


def test_aliases_and_the_scenario_prefix(inputs):
    def target(name: str) -> str:
        return resolve_field(name, inputs, "--vary").target

    assert target("speed_scale") == "variation.speed_scale"
    assert target("map_offset_m") == "map.offset_m"
    assert target("map_noise_std_m") == "map.vertex_noise_std_m"
    assert target("batch_size") == "localizer.batch_size"
    assert target("outage_start_m") == "scenario.outage.start_m"
    grid = grid_of(inputs, "outage_start_m=300,320", "speed_scale=0.8,1.2")
    profile, scenario = grid.overrides(next(grid.points()))
    assert profile == {"variation.speed_scale": 0.8}
    assert scenario == {"outage.start_m": 300.0}


def test_grid_is_the_cartesian_product(inputs):
    grid = grid_of(inputs, "can.yaw_rate.bias_dps=0,0.1,0.2", "speed_scale=0.6:1.4:5",
                   seeds=(0, 1))
    assert (grid.size, grid.runs) == (15, 30)
    points = list(grid.points())
    assert len(points) == 15 and len({tuple(p.values()) for p in points}) == 15
    assert points[0] == {"can.yaw_rate.bias_dps": 0.0, "speed_scale": 0.6}
    assert points[1] == {"can.yaw_rate.bias_dps": 0.0, "speed_scale": 0.8}  # last axis fastest
    assert grid.default_name() == "yaw_rate.bias_dps-3x_speed_scale-5"


@pytest.mark.parametrize("spec", ["0.6:1.4:0", "1:x:3", "1:2", "1:2:3:4", "0:1:2.5", "0:1:1"])
def test_a_bad_range_is_one_line_naming_the_field(inputs, spec):
    text = error_of(inputs, f"speed_scale={spec}")
    assert text.startswith("--vary: speed_scale: bad range")


@pytest.mark.parametrize("spec", ["", "0,,1", "0,abc", "0,nan", "1,1"])
def test_bad_lists_name_the_field(inputs, spec):
    assert error_of(inputs, f"gps.white_std_m={spec}").startswith("--vary: gps.white_std_m: ")


def test_an_unknown_field_suggests_close_matches(inputs):
    text = error_of(inputs, "can.yaw_rate.bias=0,0.1")
    assert text.startswith("--vary: can.yaw_rate.bias: unknown field")
    assert "did you mean can.yaw_rate.bias_dps?" in text
    assert "did you mean speed_scale?" in error_of(inputs, "speed_scal=1,2")
    text = error_of(inputs, "scenario.outage.strt_m=300")
    assert "did you mean scenario.outage.start_m?" in text
    text = error_of(inputs, "gps.white_std_m=0", fixed=[("gps.white_std", 1)])
    assert text.startswith("--set: gps.white_std: unknown field")
    assert "did you mean gps.white_std_m?" in text


def test_apply_overrides_suggests_close_matches():
    """``arcloc run --set`` gets the same hints: close matches over the file's dotted keys."""
    with pytest.raises(ConfigError) as info:
        load_profile("paper", {"can.yaw_rate.bias": 0.2})
    assert str(info.value).endswith(
        "can.yaw_rate.bias: no such field in the file; did you mean can.yaw_rate.bias_dps?")
    with pytest.raises(ConfigError) as info:
        load_profile("paper", {"gps.white_std": 0.2})
    assert "did you mean gps.white_std_m?" in str(info.value)


def test_the_world_and_the_sensor_physics_are_sweepable_where_the_file_leaves_them_out(inputs):
    grid = grid_of(inputs, "can.yaw_rate.bias_instability_std_dph=0,20",
                   "can.vehicle_speed.pulses_per_rev=0,48", "vehicle.dynamics.mass_kg=1400,1800",
                   fixed=[("world.vehicle_model", "dynamic"),
                          ("can.vehicle_speed.measurement", "count")])
    assert grid.size == 8 and grid.fixed_profile["world.vehicle_model"] == "dynamic"
    assert [a.field.integer for a in grid.axes] == [False, True, False]
    assert "must be one of kinematic, dynamic" in error_of(
        inputs, "speed_scale=1", fixed=[("world.vehicle_model", "dinamic")])
    assert "can.vehicle_speed.min_speed_kph: must be <= 20" in error_of(
        inputs, "can.vehicle_speed.min_speed_kph=0,25")
    assert "not a numeric field" in error_of(inputs, "world.vehicle_model=1,2")


def test_other_user_errors(inputs):
    assert "not a numeric field" in error_of(inputs, "localizer.heading_source=1,2")
    assert "varied twice" in error_of(inputs, "speed_scale=1,2", "variation.speed_scale=1,2")
    assert "also given to --vary" in error_of(inputs, "speed_scale=1,2",
                                              fixed=[("speed_scale", 1.0)])
    assert "expected FIELD=VALUES" in error_of(inputs, "speed_scale")


@pytest.mark.parametrize(("vary", "field"), [
    ("gps.white_std_m=0.1,-0.5", "gps.white_std_m: must be >= 0"),
    ("map_noise_std_m=-1", "map.vertex_noise_std_m: must be >= 0"),
    ("speed_scale=0.1:1:3", "variation.speed_scale: must be >= 0.2"),
    ("scenario.outage.start_m=300,5000", "outage.start_m: must lie after"),
])
def test_out_of_domain_values_are_rejected_before_anything_is_written(tmp_path, vary, field):
    request = SweepRequest(vary=[vary], scenarios=SCENARIOS, results_dir=tmp_path,
                           out=io.StringIO(), err=io.StringIO())
    with pytest.raises(ConfigError) as info:
        run_sweep(request)
    assert field in str(info.value) and "\n" not in str(info.value)
    assert list(tmp_path.iterdir()) == []


def test_run_ids_are_deterministic_and_canonical(inputs):
    def ids(*vary, seeds=(0, 1), scenarios=SCENARIOS):
        local = SweepInputs.load(profile_path("paper"), resolve(scenarios))
        grid = grid_of(local, *vary, seeds=seeds)
        return [s.run_id for s in run_specs(grid, local, make_bundle(local), None)]

    first = ids("can.yaw_rate.bias_dps=0,0.1")
    assert len(first) == 4 and len(set(first)) == 4
    assert all(len(i) == 16 and int(i, 16) >= 0 for i in first)
    assert ids("can.yaw_rate.bias_dps=0,0.1") == first
    assert ids("can.yaw_rate.bias_dps=0.0,0.10") == first           # same values, same ids
    assert ids("can.yaw_rate.bias_dps=0:0.1:2") == first
    assert ids("can.yaw_rate.bias_dps=0,0.1", scenarios=SCENARIOS[::-1]) == first
    assert ids("can.yaw_rate.bias_dps=0,0.2")[:2] == first[:2]      # shared point, shared id
    assert ids("can.yaw_rate.bias_dps=0,0.2")[2:] != first[2:]
    assert ids("can.yaw_rate.bias_dps=0,0.1", seeds=(1, 2))[0] == first[1]
    assert ids("can.yaw_rate.bias_dps=0,0.1", scenarios=SCENARIOS[:1])[0] != first[0]


def test_dry_run_prints_the_size_and_runs_nothing(tmp_path):
    out = io.StringIO()
    request = SweepRequest(vary=["can.yaw_rate.bias_dps=0,0.1,0.2", "speed_scale=0.6:1.4:5"],
                           seeds=2, results_dir=tmp_path, dry_run=True, out=out)
    outcome = run_sweep(request)
    text = out.getvalue()
    assert outcome.dry_run and outcome.exit_code == 0
    assert "15 points x 2 seeds = 30 runs x 6 scenarios = 180 rows" in text
    assert "speed_scale=0.6" in text and "dry run: nothing was run" in text
    assert list(tmp_path.iterdir()) == []


def test_name_and_jobs_are_checked(tmp_path):
    for bad in (dict(name="a/b"), dict(jobs=0), dict(seeds=0), dict(scheduler="host:8786")):
        request = SweepRequest(vary=["speed_scale=1,1.2"], scenarios=SCENARIOS[:1],
                               results_dir=tmp_path, **bad)
        with pytest.raises(ConfigError):
            prepare(request)


def test_the_cli_handler_exits_2_with_one_line(capsys):
    from sim.cli.app import main

    assert main(["sweep", "--vary", "can.yaw_rate.bias=0,1", "--dry-run"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "did you mean can.yaw_rate.bias_dps?" in err[0]


def test_progress_prints_plain_lines_when_not_a_terminal():
    stream = io.StringIO()
    progress = Progress(20, stream)
    for i in range(20):
        progress.update(ok=i != 1)
    progress.close()
    lines = stream.getvalue().splitlines()
    assert "\r" not in stream.getvalue()
    assert len(lines) == 10  # every 10 %
    assert lines[0].startswith("sweep: 2/20 runs, 1 failed, ")
    assert lines[-1].startswith("sweep: 20/20 runs, 1 failed") and lines[-1].endswith("done")


def test_progress_draws_one_bar_on_a_terminal():
    class Tty(io.StringIO):
        def isatty(self) -> bool:
            return True

    stream = Tty()
    progress = Progress(4, stream)
    for _ in range(4):
        progress.update(ok=True)
    progress.close()
    text = stream.getvalue()
    assert text.count("\n") == 1 and text.count("\r") == 5
    assert "[" + "#" * 28 + "] 4/4" in text and "ETA" in text


def test_profile_path_outside_the_tree_keeps_its_name(tmp_path, inputs):
    """A profile given by file path: the bundle keeps its file name (the seed derives from
    the profile's name, so ids and noise do not depend on where the file lies)."""
    copy = tmp_path / "paper.toml"
    copy.write_bytes(Path(profile_path("paper")).read_bytes())
    other = SweepInputs.load(copy, list(inputs.scenarios))
    a = run_specs(grid_of(inputs, "speed_scale=1"), inputs, make_bundle(inputs), None)
    b = run_specs(grid_of(other, "speed_scale=1"), other, make_bundle(other), None)
    assert a[0].run_id == b[0].run_id


def test_traffic_scale_is_sweepable_where_the_scenario_has_traffic():
    traffic = SweepInputs.load(profile_path("paper"),
                               resolve(["four_way/signal_left", "roundabout/yield"]))
    (axis,) = grid_of(traffic, "traffic.scale=0,0.5,2").axes
    assert axis.field.target == "scenario.traffic.scale" and not axis.field.integer
    assert axis.values == (0.0, 0.5, 2.0)
    grid = grid_of(traffic, "traffic_scale=0,1")
    _, scenario = grid.overrides(next(grid.points()))
    assert scenario == {"traffic.scale": 0.0}
    for s in traffic.scenarios:  # the override reaches the loaded scenario
        from sim.scenario.loading import load_scenario

        assert load_scenario(s.path, s.geometry, {"traffic.scale": 0.5}).traffic.scale == 0.5
    assert "traffic.scale: must be >= 0" in error_of(traffic, "traffic.scale=-1,1")
    assert "has no [traffic]" in error_of(inputs_without_traffic(), "traffic.scale=0,1")


def inputs_without_traffic() -> SweepInputs:
    return SweepInputs.load(profile_path("paper"), resolve(SCENARIOS))

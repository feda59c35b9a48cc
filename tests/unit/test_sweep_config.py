"""``arcloc sweep --config sweep.toml``: reading the file, merging the command line over it."""

from __future__ import annotations

import pytest

from sim.errors import ConfigError
from sim.sweep.config_file import load_sweep_config, merged_fixed, merged_vary, relocated

GOOD = """\
profile = "paper"
scenarios = ["four_way/straight"]
seeds = 3
first_seed = 4
localizers = ["projection"]
traces = true

[vary]
can.yaw_rate.bias_dps = [0.0, 0.1, 0.2]
speed_scale = "0.6:1.4:5"
batch_size = 10

[set]
gps.white_std_m = 0.05
localizer.heading_source = "steering"
"""


def write(tmp_path, text: str):
    path = tmp_path / "sweep.toml"
    path.write_text(text)
    return path


def test_a_full_file(tmp_path):
    c = load_sweep_config(write(tmp_path, GOOD))
    assert c.vary == {"can.yaw_rate.bias_dps": "0.0,0.1,0.2", "speed_scale": "0.6:1.4:5",
                      "batch_size": "10"}
    assert c.fixed == {"gps.white_std_m": 0.05, "localizer.heading_source": "steering"}
    assert (c.profile, c.scenarios, c.seeds, c.first_seed) == ("paper", ["four_way/straight"],
                                                               3, 4)
    assert c.localizers == ["projection"] and c.traces is True and c.name is None


def test_a_profile_file_is_relative_to_the_sweep_file(tmp_path):
    c = load_sweep_config(write(tmp_path, 'profile = "profiles/mine.toml"\n'))
    assert c.profile == str(tmp_path / "profiles" / "mine.toml")


@pytest.mark.parametrize(("text", "field", "message"), [
    ("seedz = 2\n", "seedz", "did you mean seeds?"),
    ("seeds = 0\n", "seeds", "must be >= 1"),
    ("seeds = 1.5\n", "seeds", "must be an integer"),
    ("first_seed = -1\n", "first_seed", "must be >= 0"),
    ("traces = 1\n", "traces", "true or false"),
    ("scenarios = []\n", "scenarios", "at least 1"),
    ("scenarios = \"four_way/straight\"\n", "scenarios", "list of strings"),
    ("[vary]\nspeed_scale = []\n", "vary.speed_scale", "empty list"),
    ("[vary]\nspeed_scale = [1, true]\n", "vary.speed_scale[1]", "must be numbers"),
    ("[vary]\nspeed_scale = [1, nan]\n", "vary.speed_scale[1]", "finite"),
    ("vary = 3\n", "vary", "must be a table"),
])
def test_bad_files_name_the_file_and_field(tmp_path, text, field, message):
    with pytest.raises(ConfigError) as err:
        load_sweep_config(write(tmp_path, text))
    assert err.value.field == field and message in err.value.message
    assert err.value.source.endswith("sweep.toml")


def test_the_command_line_overrides_the_file_field_by_field(tmp_path):
    c = load_sweep_config(write(tmp_path, GOOD))
    vary, origin = merged_vary(c, ["speed_scale=0.8,1.0", "map_offset_m=0,1"])
    assert vary == ["can.yaw_rate.bias_dps=0.0,0.1,0.2", "speed_scale=0.8,1.0",
                    "batch_size=10", "map_offset_m=0,1"]
    assert origin == {"can.yaw_rate.bias_dps": "vary.can.yaw_rate.bias_dps",
                      "batch_size": "vary.batch_size"}
    fixed, origin = merged_fixed(c, [("gps.white_std_m", 0.1), ("map.offset_m", 1.0)])
    assert dict(fixed) == {"gps.white_std_m": 0.1, "localizer.heading_source": "steering",
                           "map.offset_m": 1.0}
    assert origin == {"localizer.heading_source": "set.localizer.heading_source"}
    assert merged_vary(None, ["a=1"]) == (["a=1"], {})


def test_errors_about_file_values_point_at_the_file(tmp_path):
    c = load_sweep_config(write(tmp_path, GOOD))
    _, origin = merged_vary(c, [])
    moved = relocated(ConfigError("--vary", "speed_scale", "bad range"), c, origin, False)
    assert (moved.source, moved.field) == (str(c.path), "vary.speed_scale")
    domain = relocated(ConfigError("paper.toml", "variation.speed_scale", "must be >= 0.2"), c,
                       origin, False)
    assert domain.field == "vary.speed_scale" and "paper.toml's variation.speed_scale" in str(
        domain)
    cli = ConfigError("--vary", "map_offset_m", "bad")  # from the command line: kept
    assert relocated(cli, c, origin, False) is cli
    loc = relocated(ConfigError("--localizer", "nope", "unknown"), c, origin, True)
    assert loc.field == "localizers" and "nope" in loc.message


def test_localizers_enter_the_run_id_only_when_there_are_others():
    from sim.scenario.loading import resolve
    from sim.scenario.sensor_profile import profile_path
    from sim.sweep.field_namespace import SweepInputs
    from sim.sweep.grid import build_grid
    from sim.sweep.store import make_bundle, run_specs

    inputs = SweepInputs.load(profile_path("paper"), resolve(["four_way/straight"]))
    grid = build_grid(["speed_scale=0.8,1.2"], [], [0, 1], inputs)
    bundle = make_bundle(inputs)
    plain = run_specs(grid, inputs, bundle, None)
    paper_only = run_specs(grid, inputs, bundle, None, localizers=("arc_length",))
    more = run_specs(grid, inputs, bundle, None, localizers=("arc_length", "projection"))
    assert [s.run_id for s in plain] == [s.run_id for s in paper_only]  # resumable as before
    assert not {s.run_id for s in plain} & {s.run_id for s in more}
    assert all(s.task.localizers == () for s in plain)
    assert all(s.task.localizers == ("arc_length", "projection") for s in more)

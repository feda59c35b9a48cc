"""The profile's ``[localizer]`` table -> :class:`LocalizerConfig`: every field settable (in the
file, with ``--set``, in a sweep), each validated once by the config's declared domain, bad values
one line naming the file and the field, and the repository's profiles unchanged. No SUMO."""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
import tomli_w

from localizer.config import Domain, LocalizerConfig, domain_of
from sim.cli.app import main
from sim.errors import ConfigError
from sim.scenario.loading import resolve
from sim.scenario.sensor_profile import load_profile, profile_path
from sim.sweep.field_namespace import SweepInputs, resolve_field
from sim.sweep.grid import build_grid, validate_grid

REPO = Path(__file__).resolve().parents[2]
PAPER = REPO / "scenarios" / "sensors" / "paper.toml"
FIELDS = dataclasses.fields(LocalizerConfig)


def _within(domain: Domain, value: float) -> bool:
    return ((domain.minimum is None or value >= domain.minimum)
            and (domain.maximum is None or value <= domain.maximum)
            and (domain.above is None or value > domain.above)
            and (domain.below is None or value < domain.below))


def other_value(field: dataclasses.Field) -> object:
    """A valid value of ``field`` other than its default."""
    domain, default = domain_of(field), field.default
    if isinstance(default, bool):
        return not default
    if domain.choices:
        return next(c for c in domain.choices if c != default)
    for candidate in (default * 1.5, default * 0.5, default + 1, default - 1):
        candidate = type(default)(candidate)
        if candidate != default and _within(domain, candidate):
            return candidate
    raise AssertionError(f"no other valid value for {field.name}")


def test_every_field_declares_its_unit_and_domain():
    for f in FIELDS:
        assert "domain" in f.metadata, f.name
        domain = domain_of(f)
        if isinstance(f.default, str) or f.name == "batch_clock_signal":
            assert domain.choices, f.name
        elif not isinstance(f.default, bool):
            assert domain.unit, f.name
            assert domain.minimum is not None or domain.above is not None, f.name


def test_the_repository_profiles_give_the_config_they_gave_before():
    """What the loader built by hand before (10 fields copied, the rest defaults)."""
    before = {
        "paper": LocalizerConfig(wheelbase_m=2.675, steering_ratio=15.0, batch_size=10,
                                 heading_source="yaw_rate", heading_fix_span=1,
                                 between_batches="dead_reckoning", heading_lag_m=0.25,
                                 keep_lateral_offset=True, calibrate_speed_scale=True,
                                 speed_latency_s=0.02),
        "clean": LocalizerConfig(wheelbase_m=2.675, steering_ratio=15.0, batch_size=10,
                                 heading_source="yaw_rate", heading_fix_span=1,
                                 between_batches="dead_reckoning", heading_lag_m=0.0,
                                 keep_lateral_offset=False, calibrate_speed_scale=False,
                                 speed_latency_s=0.0),
    }
    for name, config in before.items():
        got = load_profile(name).localizer
        assert dataclasses.asdict(got) == dataclasses.asdict(config), name
        for f in FIELDS:  # the same types too (a float stays a float)
            assert type(getattr(got, f.name)) is type(getattr(config, f.name)), f.name


def test_every_field_is_settable_in_the_file_and_with_set(tmp_path):
    doc = tomllib.loads(PAPER.read_text())
    values = {f.name: other_value(f) for f in FIELDS}
    doc["localizer"] = dict(values)
    path = tmp_path / "all.toml"
    path.write_text(tomli_w.dumps(doc))
    from_file = load_profile(str(path)).localizer
    from_set = load_profile("paper", {f"localizer.{k}": v for k, v in values.items()}).localizer
    for name, value in values.items():
        assert getattr(from_file, name) == value, name
        assert getattr(from_set, name) == value, name


def test_car_fields_come_from_the_vehicle_and_the_bus_unless_localizer_sets_them():
    p = load_profile("paper", {"vehicle.steering_ratio": 16.0,
                               "can.vehicle_speed.latency_s": 0.04})
    assert p.localizer.steering_ratio == 16.0 and p.localizer.speed_latency_s == 0.04
    p = load_profile("paper", {"localizer.wheelbase_m": 2.9, "localizer.speed_latency_s": 0.0})
    assert p.localizer.wheelbase_m == 2.9 and p.vehicle.wheelbase_m == 2.675
    assert p.localizer.speed_latency_s == 0.0 and p.can["vehicle_speed"].latency_s == 0.02


@pytest.mark.parametrize(("key", "value", "message"), [
    ("batch_size", 0, "localizer.batch_size: must be >= 1, got 0"),
    ("batch_size", 2.5, "localizer.batch_size: must be an integer, got float 2.5"),
    ("turn_search_m", -1.0, "localizer.turn_search_m: must be > 0 m, got -1"),
    ("heading_lag_m", "x", "localizer.heading_lag_m: must be a number [m], got str 'x'"),
    ("keep_lateral_offset", 1, "localizer.keep_lateral_offset: must be true or false"),
    ("batch_clock_signal", "wiper", "localizer.batch_clock_signal: must be one of"),
    ("speed_calibration_m", math.inf, "localizer.speed_calibration_m: must be finite"),
])
def test_a_bad_value_names_the_file_and_the_field(tmp_path, key, value, message):
    doc = tomllib.loads(PAPER.read_text())
    doc["localizer"][key] = value
    path = tmp_path / "bad.toml"
    path.write_text(tomli_w.dumps(doc))
    with pytest.raises(ConfigError) as info:
        load_profile(str(path))
    assert str(info.value).startswith(f"{path}: {message}"), str(info.value)


def test_a_bad_value_on_the_command_line_is_one_line_and_exit_2():
    arcloc = Path(sys.executable).parent / "arcloc"
    proc = subprocess.run([str(arcloc), "run", "--set", "localizer.batch_size=0"], cwd=REPO,
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert proc.stderr.splitlines() == [
        "arcloc: error: scenarios/sensors/paper.toml: localizer.batch_size: must be >= 1, got 0"]


def test_a_bad_value_of_a_field_the_file_leaves_out_exits_2(capsys):
    assert main(["run", "--set", "localizer.turn_flat_m=0"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].endswith(
        "paper.toml: localizer.turn_flat_m: must be > 0 m, got 0"), err


def test_unknown_keys_stay_errors_with_a_hint(tmp_path):
    text = PAPER.read_text().replace("[localizer]\n", "[localizer]\nturn_serch_m = 2.0\n")
    path = tmp_path / "typo.toml"
    path.write_text(text)
    with pytest.raises(ConfigError, match="localizer.turn_serch_m: unknown key; did you mean "
                       "turn_search_m"):
        load_profile(str(path))
    with pytest.raises(ConfigError, match="localizer.turn_serch_m: no such field in the file; "
                       "did you mean localizer.turn_search_m"):
        load_profile("paper", {"localizer.turn_serch_m": 2.0})


@pytest.fixture(scope="module")
def inputs() -> SweepInputs:
    return SweepInputs.load(profile_path("paper"), resolve(["four_way/straight"]))


def test_the_sweep_resolves_every_localizer_field(inputs):
    for f in FIELDS:
        name = f"localizer.{f.name}"
        assert resolve_field(name, inputs, "--set", numeric=False).target == name
        if type(f.default) in (int, float):
            assert resolve_field(name, inputs, "--vary").integer == (type(f.default) is int)
    assert resolve_field("batch_size", inputs, "--vary").target == "localizer.batch_size"


def test_a_sweep_over_a_field_the_profile_leaves_out(inputs):
    grid = build_grid(["localizer.turn_search_m=1,2", "localizer.heading_fix_span=1:3:2"],
                      [("localizer.batch_clock_signal", "vehicle_speed_kph")], [0], inputs)
    # the profile once with the first values, once per further value of each axis; the
    # scenario once
    assert validate_grid(grid, inputs) == 1 + (2 - 1) + (2 - 1) + 1
    (turn, span) = grid.axes
    assert turn.values == (1.0, 2.0) and span.field.integer and span.values == (1, 3)
    with pytest.raises(ConfigError, match="localizer.turn_search_m: must be > 0 m"):
        validate_grid(build_grid(["localizer.turn_search_m=0,1"], [], [0], inputs), inputs)

"""Units of configuration fields (``arcloc fields``, sweep axis labels) and the field listing."""

from __future__ import annotations

import dataclasses

import pytest

from localizer.config import LocalizerConfig, domain_of
from sim.cli.fields import field_rows
from sim.scenario.field_units import axis_label, unit_of
from sim.scenario.loading import resolve
from sim.scenario.sensor_profile import profile_path
from sim.sweep.field_namespace import ALIASES, SweepInputs, namespace, resolve_field


@pytest.mark.parametrize(("target", "unit"), [
    ("can.yaw_rate.bias_dps", "deg/s"), ("gps.white_std_m", "m"), ("gps.rate_hz", "Hz"),
    ("can.vehicle_speed.bias_kph", "km/h"), ("vehicle.max_accel_mps2", "m/s²"),
    ("can.vehicle_speed.growth_ref_speed_mps", "m/s"), ("vehicle.dynamics.mass_kg", "kg"),
    ("can.yaw_rate.bias_instability_std_dph", "deg/h"), ("scenario.outage.start_m", "m"),
    ("can.yaw_rate.bias_rate_random_walk_dps_per_sqrt_s", "deg/s/√s"),
    ("can.yaw_rate.dropout_prob", "-"), ("variation.speed_scale", "-"), ("m", "-"),
])
def test_unit_from_the_name(target, unit):
    assert unit_of(target) == unit


def test_localizer_fields_take_their_declared_unit():
    for f in dataclasses.fields(LocalizerConfig):
        assert unit_of(f"localizer.{f.name}") == domain_of(f).unit
    assert unit_of("localizer.turn_min_curvature") == "rad/m"  # no suffix, declared


def test_axis_label_shortens_and_keeps_the_alias_target_unit():
    assert axis_label("can.yaw_rate.bias_dps") == "yaw_rate.bias_dps [deg/s]"
    assert axis_label("map_offset_m", ALIASES["map_offset_m"]) == "map_offset_m [m]"
    assert axis_label("speed_scale", ALIASES["speed_scale"]) == "speed_scale [-]"


def test_every_listed_field_is_one_a_sweep_accepts():
    scenarios = resolve(["four_way/left_turn", "roundabout/through"], None)
    inputs = SweepInputs.load(profile_path("paper", None), scenarios)
    rows = field_rows("paper", ["four_way/left_turn", "roundabout/through"], None)
    assert [r[0] for r in rows] == namespace(inputs, numeric_only=True)
    for name, unit, default, _ in rows:
        field = resolve_field(name, inputs, "--vary")  # raises for a field a sweep refuses
        assert unit == unit_of(field.target)
        assert default != "-"
    by_name = {r[0]: r for r in rows}
    assert by_name["can.yaw_rate.bias_dps"][1:3] == ["deg/s", "0"]
    assert by_name["map_offset_m"][3] == "alias of map.offset_m"
    assert "(per scenario)" in by_name["scenario.outage.start_m"][2]

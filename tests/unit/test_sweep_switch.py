"""True/false fields in sweeps: ``--vary world.driver_uses_estimate=true,false`` (no SUMO)."""

from __future__ import annotations

import pytest

from sim.errors import ConfigError
from sim.scenario.loading import resolve
from sim.scenario.sensor_profile import profile_path
from sim.sweep.field_namespace import SweepInputs
from sim.sweep.grid import build_grid, format_value, validate_grid


def _grid(profile: str, *vary: str):
    inputs = SweepInputs.load(profile_path(profile), resolve(["four_way/left_turn_stop"]))
    grid = build_grid(list(vary), [], [0], inputs)
    validate_grid(grid, inputs)
    return grid


def test_a_switch_is_swept_with_true_and_false() -> None:
    grid = _grid("paper", "world.driver_uses_estimate=true,false", "localizer.zupt=false")
    (steer, zupt) = grid.axes
    assert steer.field.boolean and steer.values == (True, False)
    assert zupt.values == (False,) and all(type(v) is bool for v in steer.values)
    profile, _ = grid.overrides({"world.driver_uses_estimate": True, "localizer.zupt": False})
    assert profile == {"world.driver_uses_estimate": True, "localizer.zupt": False}
    assert [format_value(v) for v in steer.values] == ["true", "false"]


@pytest.mark.parametrize(("vary", "words"), [
    ("world.driver_uses_estimate=1,0", "true, false or true,false"),
    ("world.driver_uses_estimate=true,true", "repeated"),
    ("world.driver_uses_estimate=0:1:2", "true, false"),
])
def test_bad_switch_values(vary: str, words: str) -> None:
    with pytest.raises(ConfigError) as info:
        _grid("paper", vary)
    assert words in str(info.value) and "\n" not in str(info.value)


def test_the_kinematic_world_cannot_steer_on_the_estimate() -> None:
    with pytest.raises(ConfigError) as info:
        _grid("ideal", "world.driver_uses_estimate=true,false")
    assert "world.driver_uses_estimate" in str(info.value)
    assert "dynamic" in str(info.value)

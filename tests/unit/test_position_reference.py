"""Positions by reference: the grammar, and resolution on a route whose lanes are known."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sim.errors import ConfigError
from sim.scenario.built_route import BuiltRoute, RouteJunction, RouteLane
from sim.scenario.lane_map import LaneChain
from sim.scenario.position_reference import (
    PositionResolver,
    parse_reference,
    read_position,
    read_position_list,
    resolve_reference,
)
from sim.scenario.toml_table import Table

LANES = (RouteLane("S_in_1", 0.0, 378.8, ""), RouteLane(":C_11_0", 378.8, 386.97, "C"),
         RouteLane(":C_17_0", 386.97, 416.13, "C"), RouteLane("W_out_1", 416.13, 794.93, ""))
ROUTE = BuiltRoute(Path("/nonexistent.net.xml"), ("S_in", "W_out"),
                   LaneChain(("S_in_1",), (0.0,), np.zeros((2, 2)), np.zeros((2, 2)), ""),
                   LANES, (RouteJunction("C", 378.8, 416.13),))


@pytest.mark.parametrize("text,kind,target,anchor,offset", [
    ("junction C - 50", "junction", "C", "start", -50.0),
    ("junction C + 20", "junction", "C", "start", 20.0),
    ("junction C end + 2.5", "junction", "C", "end", 2.5),
    ("lane :C_17_0 start", "lane", ":C_17_0", "start", 0.0),
    ("lane W_out_1 end - 10", "lane", "W_out_1", "end", -10.0),
    ("edge X start", "edge", "X", "start", 0.0),
    ("  lane -1000#5_0 end -3 ", "lane", "-1000#5_0", "end", -3.0),
    ("junction -32 - 1e1", "junction", "-32", "start", -10.0),
    ("route end - 20", "route", "", "end", -20.0),
    ("route start", "route", "", "start", 0.0),
])
def test_the_grammar(text, kind, target, anchor, offset):
    ref = parse_reference(text)
    assert (ref.kind, ref.target, ref.anchor, ref.offset_m) == (kind, target, anchor, offset)


@pytest.mark.parametrize("text", ["junction", "junction C -", "junction C middle", "crossing C",
                                  "junction C - 5 m", "route", "route C", "50",
                                  "lane X start + -3", ""])
def test_bad_syntax_says_what_the_grammar_is(text):
    with pytest.raises(ValueError, match="position reference"):
        parse_reference(text)


@pytest.mark.parametrize("text,expected", [
    ("junction C - 50", 328.8), ("junction C", 378.8), ("junction C end + 10", 426.13),
    ("lane :C_17_0 start", 386.97), ("lane W_out_1 end - 10", 784.93),
    ("edge W_out start", 416.13), ("edge S_in end", 378.8), ("route end - 0.93", 794.0),
])
def test_resolution_on_known_lanes(text, expected):
    assert resolve_reference(parse_reference(text), ROUTE) == pytest.approx(expected, abs=1e-9)


@given(st.sampled_from(LANES), st.sampled_from(["start", "end"]),
       st.floats(-1000, 1000, allow_nan=False).map(lambda v: round(v, 3)))
def test_a_lane_reference_is_its_anchor_plus_the_offset(lane, anchor, offset):
    sign = "-" if offset < 0 else "+"
    ref = parse_reference(f"lane {lane.lane_id} {anchor} {sign} {abs(offset)!r}")
    base = lane.start_m if anchor == "start" else lane.end_m
    assert resolve_reference(ref, ROUTE) == pytest.approx(base + offset, abs=1e-9)


def test_a_file_of_numbers_never_builds_the_net():
    def build():
        raise AssertionError("built")

    table = Table({"start_m": 12.5, "p": [0.0, 3.0]}, "m.toml", "maneuver")
    resolve = PositionResolver(build, "m.toml")
    assert read_position(table, "start_m", resolve, minimum=0.0) == 12.5
    assert read_position_list(table, "p", resolve, minimum=0.0) == [0.0, 3.0]


def test_a_reference_is_held_to_the_fields_bounds():
    table = Table({"start_m": "junction C - 500"}, "m.toml", "maneuver")
    with pytest.raises(ConfigError, match=r"m.toml: maneuver.start_m: must be >= 0"):
        read_position(table, "start_m", PositionResolver(lambda: ROUTE, "m.toml"), minimum=0.0)


def test_a_list_names_the_element_at_fault():
    table = Table({"position_m": [0.0, "junction C + 1", "junction Q"]}, "m.toml",
                  "speed_profile")
    resolver = PositionResolver(lambda: ROUTE, "m.toml")
    with pytest.raises(ConfigError, match=r"speed_profile.position_m\[2\]: 'junction Q'"):
        read_position_list(table, "position_m", resolver, minimum=0.0)


def test_bad_syntax_is_one_line_naming_file_and_field():
    table = Table({"end_m": "junktion C"}, "m.toml", "run")
    with pytest.raises(ConfigError) as exc:
        read_position(table, "end_m", PositionResolver(lambda: ROUTE, "m.toml"))
    assert str(exc.value).startswith("m.toml: run.end_m: 'junktion C' is not a number")
    assert "\n" not in str(exc.value)

"""Bends of a curvature profile, heading-kink warnings, the projection rule, table widths and
the built-in sensor profiles behind --scenarios-dir: against analytic cases."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from sim.outputs.report import table_ii
from sim.scenario.built_route import BuiltRoute, RouteLane
from sim.scenario.curvature import curvature_along, find_bends
from sim.scenario.geometry_warnings import kink_warnings
from sim.scenario.lane_map import LaneChain, net_to_lonlat, origin_projection
from sim.scenario.projection_check import projection_problem
from sim.scenario.sensor_profile import BUILTIN_PROFILES, profile_path


def straight_arc_straight(radius: float, turn_deg: float, before: float = 100.0,
                          after: float = 100.0, step: float = 0.5) -> np.ndarray:
    """A polyline: straight east, a left arc, straight on."""
    a = np.column_stack([np.arange(-before, 0.0, step), np.zeros(int(before / step))])
    t = np.linspace(0.0, math.radians(turn_deg), int(radius * math.radians(turn_deg) / step) + 1)
    arc = np.column_stack([radius * np.sin(t), radius * (1 - np.cos(t))])
    h = t[-1]
    s = np.arange(step, after + step / 2, step)
    out = arc[-1] + np.column_stack([s * np.cos(h), s * np.sin(h)])
    return np.vstack([a, arc, out])


def test_one_bend_with_the_arcs_radius_and_turn():
    s, kappa = curvature_along(straight_arc_straight(40.0, 90.0))
    (bend,) = find_bends(s, kappa)
    assert bend.direction == "left"
    assert bend.turn_deg == pytest.approx(90.0, abs=1.0)
    assert bend.min_radius_m == pytest.approx(40.0, rel=0.02)
    assert 100.0 - 3.5 <= bend.start_m <= 100.0 + 1.0
    assert bend.end_m == pytest.approx(100.0 + 40.0 * math.pi / 2, abs=3.5)
    assert bend.safe_speed_mps(2.5) == pytest.approx(math.sqrt(2.5 * bend.min_radius_m))


def test_a_straight_has_no_bend():
    xy = np.column_stack([np.arange(0.0, 300.0, 2.0), np.zeros(150)])
    assert find_bends(*curvature_along(xy)) == []


def kinked_route(kink_deg: float) -> BuiltRoute:
    h = math.radians(kink_deg)
    a = np.column_stack([np.arange(0.0, 200.0, 1.0), np.zeros(200)])
    b = a[-1] + np.column_stack([np.arange(1.0, 200.0) * math.cos(h),
                                 np.arange(1.0, 200.0) * math.sin(h)])
    xy = np.vstack([a, b])
    chain = LaneChain(("A_0", ":J_0_0", "B_0"), (0.0, 190.0, 210.0), xy, xy, "")
    lanes = (RouteLane("A_0", 0.0, 190.0, ""), RouteLane(":J_0_0", 190.0, 210.0, "J"),
             RouteLane("B_0", 210.0, 398.0, ""))
    return BuiltRoute(Path("x"), ("A", "B"), chain, lanes, ())


def test_a_5_degree_kink_at_65_mph_is_flagged_at_a_slow_speed_not():
    fast = kink_warnings(kinked_route(5.0), lambda p: 29.06, (0.0, 398.0), 4.0)
    assert len(fast) == 1 and "heading kink of 5.0 deg at 199.0 m (:J_0_0)" in fast[0]
    cut = 29.06**2 * math.radians(5.0) ** 2 / 32
    assert f"cuts it by {cut:.2f} m" in fast[0] and "arcloc shape" in fast[0]
    assert kink_warnings(kinked_route(5.0), lambda p: 8.0, (0.0, 398.0), 4.0) == []
    assert kink_warnings(kinked_route(0.5), lambda p: 29.06, (0.0, 398.0), 4.0) == []


def test_a_smooth_tight_arc_is_no_kink():
    xy = straight_arc_straight(14.7, 80.0)
    lanes = (RouteLane("A_0", 0.0, 400.0, ""),)
    route = BuiltRoute(Path("x"), ("A",), LaneChain(("A_0",), (0.0,), xy, xy, ""), lanes, ())
    assert kink_warnings(route, lambda p: 5.8, (0.0, 300.0), 4.0) == []


BOX = (-400.0, -400.0, 400.0, 400.0)


def test_a_tmerc_centred_on_the_net_passes():
    proj = origin_projection(40.0798, -83.073)
    assert projection_problem(proj, BOX, net_to_lonlat(proj)) == ""


@pytest.mark.parametrize("proj,match", [
    ("+proj=utm +zone=17 +ellps=WGS84 +datum=WGS84 +units=m +no_defs", "is UTM"),
    ("+proj=merc +lon_0=-83 +ellps=WGS84 +units=m", "not transverse Mercator"),
    ("+proj=tmerc +lat_0=40 +lon_0=-83 +k=0.9996 +ellps=WGS84 +units=m", r"scale \+k=0.9996"),
    ("+proj=tmerc +lat_0=40 +lon_0=-83 +x_0=20000 +ellps=WGS84 +units=m", "19.6 km from the net"),
])
def test_other_projections_fail_with_the_fix(proj, match):
    problem = projection_problem(proj, BOX, net_to_lonlat(proj))
    assert re.search(match, problem), problem
    assert "+proj=tmerc +lat_0=" in problem and "\n" not in problem


def test_a_net_far_from_its_projection_centre_fails():
    # an OSM import whose --proj is centred on another city: the net lies ~150 km away
    proj = origin_projection(39.0, -84.5)
    box = (120_000.0, 90_000.0, 121_000.0, 91_000.0)
    problem = projection_problem(proj, box, net_to_lonlat(proj))
    assert "km from the net" in problem


def test_table_columns_size_to_the_names():
    long = "a_geometry_with_a_long_name/its_maneuver"
    summary = pd.DataFrame([{"scenario": long, "paper_id": float("nan"), **{
        k: 1.0 for k in ("dr_rmse_x", "mm_rmse_x", "improvement_x_pct", "dr_rmse_y",
                         "mm_rmse_y", "improvement_y_pct", "mm_rmse_along", "mm_rmse_cross",
                         "mm_max_error", "mm_final_error")}},
        {"scenario": "x/y", "paper_id": float("nan")}])
    lines = table_ii(summary).splitlines()[1:]
    bars = {line.index("|") for line in lines if "|" in line}
    assert len(bars) == 1 and long in lines[2]


def test_a_scenarios_dir_without_profiles_uses_the_built_in_ones(tmp_path):
    assert profile_path("paper", tmp_path) == BUILTIN_PROFILES / "paper.toml"
    (tmp_path / "sensors").mkdir()
    (tmp_path / "sensors" / "paper.toml").write_text("")
    assert profile_path("paper", tmp_path) == tmp_path / "sensors" / "paper.toml"
    with pytest.raises(Exception, match="known: .*clean.*ideal.*paper"):
        profile_path("nonesuch", tmp_path)

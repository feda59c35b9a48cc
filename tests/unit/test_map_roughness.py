"""A lane's own heading and curvature noise (localizer/map_roughness.py): nil on smooth
geometry, of the size the vertex noise implies on a noisy one."""

from __future__ import annotations

import math

import numpy as np
import pytest

from localizer.map_roughness import lane_roughness as roughness_of
from localizer.polyline import cumulative_arc_length

HALF_WINDOW_M = 2.0  # the matcher's default: heading_smoothing_m / 2


def lane(xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return xy, cumulative_arc_length(xy)


def lane_roughness(lane_arrays: tuple[np.ndarray, np.ndarray], half: float
                   ) -> tuple[float, float]:
    return roughness_of(*lane_arrays, half)


def arc_then_clothoid(step_m: float = 1.0) -> np.ndarray:
    """A straight, a clothoid to R 30 m, an arc and back: every vertex ``step_m`` apart."""
    pieces = [(40.0, lambda u: 0.0), (30.0, lambda u: u / 30.0 / 30.0),
              (40.0, lambda u: 1 / 30.0), (30.0, lambda u: (1.0 - u / 30.0) / 30.0)]
    x = y = psi = 0.0
    out = [(x, y)]
    for length, curvature in pieces:
        for u in np.arange(step_m, length + 1e-9, step_m):
            psi += curvature(u) * step_m
            x += step_m * math.cos(psi)
            y += step_m * math.sin(psi)
            out.append((x, y))
    return np.array(out)


def with_lateral_noise(xy: np.ndarray, std_m: float, seed: int = 0) -> np.ndarray:
    d = np.gradient(xy, axis=0)
    normal = np.column_stack((-d[:, 1], d[:, 0])) / np.hypot(d[:, 0], d[:, 1])[:, None]
    return xy + normal * np.random.default_rng(seed).normal(0.0, std_m, len(xy))[:, None]


def test_smooth_geometry_has_no_noise() -> None:
    heading, curvature = lane_roughness(lane(arc_then_clothoid()), HALF_WINDOW_M)
    assert heading < 1e-3 and curvature < 3e-4
    assert lane_roughness(lane(np.array([[0.0, 0.0], [200.0, 5.0]])), HALF_WINDOW_M) == (0, 0)


@pytest.mark.parametrize("std_m", [0.02, 0.05, 0.1])
def test_vertex_noise_shows_at_its_size(std_m: float) -> None:
    heading, curvature = lane_roughness(lane(with_lateral_noise(arc_then_clothoid(), std_m)),
                                        HALF_WINDOW_M)
    # the chord over 4 m turns by about std·√2 / 4; the heading change over 5 m twice that
    expected = std_m * math.sqrt(2.0) / (2.0 * HALF_WINDOW_M)
    assert 0.4 * expected < heading < 1.6 * expected
    assert 0.4 * expected * math.sqrt(2.0) / 5.0 < curvature < 1.6 * expected * math.sqrt(2.0) / 5.0


def test_the_graph_reads_a_lanes_roughness_from_lon_lat_and_keeps_it() -> None:
    from localizer.lane_graph import LaneGraph
    from localizer.tangent_plane import TangentPlane

    xy = with_lateral_noise(arc_then_clothoid(), 0.05)
    plane = TangentPlane(48.1, 11.6)
    lon, lat = plane.to_geodetic(xy[:, 0], xy[:, 1])
    graph = LaneGraph(("a",), (np.asarray(lon),), (np.asarray(lat),), ((),))
    in_metres = lane_roughness(lane(xy), HALF_WINDOW_M)
    from_map = graph.roughness(0, HALF_WINDOW_M)
    np.testing.assert_allclose(from_map, in_metres, rtol=0.2)  # resampled elsewhere: ~10 %
    assert graph.roughness(0, HALF_WINDOW_M) is from_map

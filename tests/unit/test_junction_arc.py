"""The junction lane's arc: tangent to both lane ends, of the radius the corner allows."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sim.scenario.junction_arc import tangent_arc


def test_a_symmetric_right_angle_is_a_quarter_circle():
    arc = tangent_arc((0.0, -10.0), math.pi / 2, (10.0, 0.0), 0.0, spacing_m=0.5)
    assert arc.radius_m == pytest.approx(10.0)
    assert arc.turn_deg == pytest.approx(-90.0)
    assert arc.straight_before_m == pytest.approx(0.0, abs=1e-9)
    assert np.allclose(np.hypot(*(arc.points - [10.0, -10.0]).T), 10.0)
    assert np.allclose(arc.points[0], [0, -10]) and np.allclose(arc.points[-1], [10, 0])
    assert np.max(np.hypot(*np.diff(arc.points, axis=0).T)) <= 0.5 + 1e-9


def test_the_longer_side_gets_a_straight_piece():
    # corner at (0, 0): 30 m to go on the first ray, 12 m on the second, 60 deg left
    h1 = math.radians(60)
    p1 = (12 * math.cos(h1), 12 * math.sin(h1))
    arc = tangent_arc((-30.0, 0.0), 0.0, p1, h1)
    assert arc.straight_before_m == pytest.approx(18.0)
    assert arc.straight_after_m == pytest.approx(0.0, abs=1e-9)
    assert arc.radius_m == pytest.approx(12.0 / math.tan(math.radians(30)))


@given(st.floats(-math.pi, math.pi), st.floats(math.radians(5), math.radians(170)),
       st.sampled_from([-1, 1]), st.floats(3, 60), st.floats(3, 60))
def test_tangent_to_both_ends_with_the_radius_of_the_corner(h0, turn, side, t, u):
    h1 = h0 + side * turn
    d0, d1 = np.array([math.cos(h0), math.sin(h0)]), np.array([math.cos(h1), math.sin(h1)])
    corner = np.array([10.0, -4.0])
    p0, p1 = corner - t * d0, corner + u * d1
    arc = tangent_arc(tuple(p0), h0, tuple(p1), h1, spacing_m=0.25)
    radius = min(t, u) / math.tan(turn / 2)
    assert arc.radius_m == pytest.approx(radius, rel=1e-9)
    assert np.allclose(arc.points[0], p0) and np.allclose(arc.points[-1], p1)
    centre = np.asarray(arc.centre)
    start = p0 + arc.straight_before_m * d0   # the arc meets the straight pieces ...
    end = p1 - arc.straight_after_m * d1
    # ... where the radius is perpendicular to them: tangent at both ends
    assert abs(float((start - centre) @ d0)) < 1e-6 * radius
    assert abs(float((end - centre) @ d1)) < 1e-6 * radius
    dist = np.hypot(*(arc.points - centre).T)
    on_arc = np.isclose(dist, radius, rtol=1e-9)
    assert on_arc.sum() >= 2
    # every other point lies on a straight piece along a lane end's direction
    off = arc.points[~on_arc]
    cross0 = np.abs((off - p0) @ np.array([-d0[1], d0[0]]))
    cross1 = np.abs((off - p1) @ np.array([-d1[1], d1[0]]))
    assert np.all(np.minimum(cross0, cross1) < 1e-6)
    assert np.max(np.hypot(*np.diff(arc.points, axis=0).T)) <= 0.25 + 1e-9


@pytest.mark.parametrize("p1,h1,match", [
    ((20.0, 3.0), 0.0, "parallel and 3.00 m apart"),
    ((-20.0, 5.0), math.pi / 2, "do not point towards a common corner"),
    ((0.0, 5.0), math.pi, "U-turn"),
])
def test_no_arc_is_said_why(p1, h1, match):
    with pytest.raises(ValueError, match=match):
        tangent_arc((0.0, 0.0), 0.0, p1, h1)

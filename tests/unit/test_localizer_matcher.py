"""ArcLengthMatcher: the paper's arc-length search, against analytic answers."""

import math

import numpy as np
import pytest

from localizer import ArcLengthMatcher, circle_line_roots
from localizer.polyline import cumulative_arc_length

STRAIGHT = np.array([[0.0, 0.0], [100.0, 0.0]])
L_SHAPE = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 20.0]])


def test_start_projects_orthogonally_onto_nearest_segment() -> None:
    matcher = ArcLengthMatcher(STRAIGHT)
    assert matcher.start(30.0, 4.0) == (30.0, 0.0)
    assert matcher.segment_index == 0 and matcher.target_vertex_index == 1
    matcher = ArcLengthMatcher(L_SHAPE)
    assert matcher.start(13.0, 12.0) == (10.0, 12.0)
    assert matcher.segment_index == 1


def test_start_on_an_oblique_segment_uses_the_segment_direction() -> None:
    # Paper Eq. 8 with the typo fixed: the direction is (xT1 - xT0, yT1 - yT0).
    matcher = ArcLengthMatcher(np.array([[0.0, 0.0], [30.0, 40.0]]))
    x1, y1 = matcher.start(10.0, 0.0)
    assert (x1, y1) == (pytest.approx(3.6), pytest.approx(4.8))
    assert (10.0 - x1) * 30.0 + (0.0 - y1) * 40.0 == pytest.approx(0.0, abs=1e-12)


def test_start_is_clamped_to_the_segment() -> None:
    matcher = ArcLengthMatcher(STRAIGHT)
    assert matcher.start(-5.0, 3.0) == (0.0, 0.0)


def test_straight_advance_lands_at_distance_s_along() -> None:
    matcher = ArcLengthMatcher(STRAIGHT)
    matcher.start(10.0, -1.0)
    assert matcher.advance(25.0) == (pytest.approx(35.0), 0.0)
    assert matcher.advance(0.5) == (pytest.approx(35.5), 0.0)
    assert matcher.arc_length_m == pytest.approx(35.5)


def test_zero_advance_leaves_point_unchanged_and_negative_raises() -> None:
    matcher = ArcLengthMatcher(STRAIGHT)
    matcher.start(10.0, 0.0)
    before = (matcher.x, matcher.y, matcher.segment_index)
    matcher.advance(0.0)
    assert (matcher.x, matcher.y, matcher.segment_index) == before
    with pytest.raises(ValueError):
        matcher.advance(-0.1)
    with pytest.raises(ValueError):
        matcher.advance(float("nan"))


def test_advance_before_start_raises() -> None:
    with pytest.raises(RuntimeError):
        ArcLengthMatcher(STRAIGHT).advance(1.0)


def test_leftover_carries_to_the_next_segment() -> None:
    matcher = ArcLengthMatcher(L_SHAPE)
    matcher.start(7.0, 0.0)  # 3 m before the corner
    x, y = matcher.advance(5.0)
    assert matcher.segment_index == 1
    assert (x, y) == (pytest.approx(10.0), pytest.approx(2.0))  # leftover 2 m past the corner


def test_leftover_carries_over_several_segments() -> None:
    zigzag = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 3.0], [14.0, 3.0], [14.0, 50.0]])
    matcher = ArcLengthMatcher(zigzag)
    matcher.start(8.0, 0.0)
    # 2 m to the corner, 3 m and 4 m segments after it, then 1.5 m on the last one.
    x, y = matcher.advance(2.0 + 3.0 + 4.0 + 1.5)
    assert matcher.segment_index == 3
    assert (x, y) == (pytest.approx(14.0), pytest.approx(4.5))


def test_batch_ending_exactly_on_a_vertex() -> None:
    matcher = ArcLengthMatcher(L_SHAPE)
    matcher.start(7.0, 0.0)
    assert matcher.advance(3.0) == (pytest.approx(10.0), pytest.approx(0.0))
    assert matcher.advance(4.0) == (pytest.approx(10.0), pytest.approx(4.0))
    assert matcher.segment_index == 1


def test_arc_polyline_total_arc_length() -> None:
    radius, n = 40.0, 100
    angles = np.linspace(0.0, math.pi, n)
    arc = radius * np.column_stack((np.cos(angles), np.sin(angles)))
    chord_lengths = cumulative_arc_length(arc)
    matcher = ArcLengthMatcher(arc)
    matcher.start(radius, 0.0)
    rng = np.random.default_rng(3)
    batches = rng.uniform(0.05, 2.5, 60)
    for s in batches:
        matcher.advance(float(s))
    total = float(np.sum(batches))
    assert matcher.arc_length_m == pytest.approx(total, abs=1e-9)
    # Expected point: the vertex-chord polyline at arc length `total`.
    k = int(np.searchsorted(chord_lengths, total) - 1)
    frac = (total - chord_lengths[k]) / (chord_lengths[k + 1] - chord_lengths[k])
    expected = arc[k] + frac * (arc[k + 1] - arc[k])
    assert matcher.segment_index == k
    assert (matcher.x, matcher.y) == (pytest.approx(expected[0]), pytest.approx(expected[1]))
    # And within the chord approximation of the true circle: the chord polyline is shorter than
    # the arc by R(θ - 2 sin(θ/2)) per segment and strays at most the sagitta R(1 - cos(θ/2)).
    theta = math.pi / (n - 1)
    deficit_per_segment = radius * (theta - 2.0 * math.sin(theta / 2.0))
    sagitta = radius * (1.0 - math.cos(theta / 2.0))
    true_angle = total / radius
    true_point = radius * np.array([math.cos(true_angle), math.sin(true_angle)])
    tolerance = sagitta + deficit_per_segment * (k + 1) + 1e-9
    assert math.dist((matcher.x, matcher.y), true_point) <= tolerance


def test_circle_line_roots_returns_both_roots() -> None:
    # Circle of radius 5 at (3, 4) on the x axis line through (0, 0) and (10, 0): |x - 3| = 3.
    u_low, u_high = circle_line_roots(3.0, 4.0, 5.0, 0.0, 0.0, 10.0, 0.0)
    assert (u_low, u_high) == (pytest.approx(0.0), pytest.approx(0.6))
    # Centre on the line: roots at the centre's parameter ± r/L.
    u_low, u_high = circle_line_roots(4.0, 0.0, 1.0, 0.0, 0.0, 10.0, 0.0)
    assert (u_low, u_high) == (pytest.approx(0.3), pytest.approx(0.5))
    # Circle missing the line: both roots at the foot of the perpendicular.
    assert circle_line_roots(2.0, 5.0, 1.0, 0.0, 0.0, 10.0, 0.0) == (0.2, 0.2)
    with pytest.raises(ValueError):
        circle_line_roots(0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0)


def test_advance_keeps_the_root_nearer_the_target_vertex() -> None:
    # Point at 40 m of a 100 m segment, batch 30 m: both roots (10 m and 70 m) lie on the
    # segment; the one behind (10 m) is valid on the line but farther from the target vertex.
    matcher = ArcLengthMatcher(np.array([[0.0, 0.0], [100.0, 0.0]]))
    matcher.start(40.0, 0.0)
    u_low, u_high = circle_line_roots(40.0, 0.0, 30.0, 0.0, 0.0, 100.0, 0.0)
    assert (u_low, u_high) == (pytest.approx(0.1), pytest.approx(0.7))
    assert matcher.advance(30.0) == (pytest.approx(70.0), 0.0)
    # Same on a segment pointing the other way (target vertex at the low-u end of the roots).
    matcher = ArcLengthMatcher(np.array([[100.0, 0.0], [0.0, 0.0]]))
    matcher.start(60.0, 0.0)
    assert matcher.advance(30.0) == (pytest.approx(30.0), 0.0)


def test_end_of_map_flags_and_accumulates_leftover() -> None:
    matcher = ArcLengthMatcher(L_SHAPE)
    matcher.start(5.0, 0.0)
    assert matcher.advance(20.0) == (pytest.approx(10.0), pytest.approx(15.0))
    assert not matcher.end_of_map
    assert matcher.advance(8.0) == (10.0, 20.0)  # 5 m left on the map, 3 m beyond
    assert matcher.end_of_map
    assert matcher.leftover_beyond_end_m == pytest.approx(3.0)
    assert matcher.advance(4.0) == (10.0, 20.0)
    assert matcher.leftover_beyond_end_m == pytest.approx(7.0)
    assert matcher.segment_index == 1


def test_lookahead_does_not_move_the_point() -> None:
    matcher = ArcLengthMatcher(L_SHAPE)
    matcher.start(7.0, 0.0)
    assert matcher.lookahead(5.0) == (pytest.approx(10.0), pytest.approx(2.0))
    assert matcher.lookahead(100.0) == (10.0, 20.0)
    assert (matcher.x, matcher.y, matcher.segment_index, matcher.end_of_map) == (
        7.0,
        0.0,
        0,
        False,
    )


def test_duplicate_vertices_are_removed_and_degenerate_maps_rejected() -> None:
    matcher = ArcLengthMatcher(np.array([[0.0, 0.0], [0.0, 0.0], [10.0, 0.0], [10.0, 0.0]]))
    assert len(matcher.vertices_xy) == 2
    with pytest.raises(ValueError):
        ArcLengthMatcher(np.array([[1.0, 1.0], [1.0, 1.0]]))


def test_advance_many_is_advance_batch_after_batch() -> None:
    poly = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 7.0], [3.0, 12.0]])
    lengths = [0.0, 2.5, 9.0, 0.0, 4.2, 6.1, 3.0, 0.7]  # crosses vertices, runs past the end
    one, many = ArcLengthMatcher(poly), ArcLengthMatcher(poly)
    one.start(1.0, 0.3)
    many.start(1.0, 0.3)
    expected = []
    for s in lengths:
        x, y = one.advance(s)
        expected.append((x, y, one.end_of_map))
    xs, ys, ends = many.advance_many(lengths)
    assert list(zip(xs, ys, ends, strict=True)) == expected
    assert (many.segment_index, many.x, many.y, many.end_of_map) == (
        one.segment_index, one.x, one.y, one.end_of_map)
    assert many.leftover_beyond_end_m == one.leftover_beyond_end_m > 0.0
    with pytest.raises(ValueError):
        many.advance_many([1.0, -0.5])

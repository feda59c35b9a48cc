"""One hypothesis of the branch matcher: a path through the lane graph (the lanes driven so far,
concatenated) with an arc-length matched point on it, and its cost so far.

The matched point moves by the DR arc length exactly as the paper's does on a known lane
(:class:`ArcLengthMatcher`); when it nears the end of its path the path grows by the lane's
successors (one hypothesis per successor at a fork). Its lateral filter
(:class:`LaneKeepingFilter`) follows the car across the path; the cost is added by
:class:`~localizer.branch_estimator.BranchEstimator`.
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field, replace

import numpy as np

from localizer.arc_length_matcher import ArcLengthMatcher
from localizer.lane_graph import LocalLane
from localizer.lane_keeping_filter import LaneKeepingFilter
from localizer.polyline import DUPLICATE_POINT_TOLERANCE_M

_TWO_PI = 2.0 * math.pi


def wrap_pi(a: float) -> float:
    """``a`` [rad] wrapped to [-π, π)."""
    return (a + math.pi) % _TWO_PI - math.pi


@dataclass
class Hypothesis:
    """A path through the graph, its matched point and cost.

    ``lanes``: lane indices of the path; ``lane_end_m``: arc length along the path's polyline
    where each ends [m]; ``matcher`` walks the path's polyline; ``history``: per batch end
    (matched x, y [m], map heading [rad], unwrapped) for the window.
    """

    lanes: list[int]
    lane_end_m: list[float]
    matcher: ArcLengthMatcher
    cost: float = 0.0
    theta: float = math.nan
    """Map heading at the matched point [rad], unwrapped along the path."""
    history: list[tuple[float, float, float]] = field(default_factory=list)
    last_lane_change_m: float = -math.inf
    """DR distance of the last lane-change spawn from this path [m]."""
    lane_changes: int = 0
    lateral: LaneKeepingFilter | None = None
    """Where the car is across the path, the DR heading's error and the gyro bias
    (:class:`LaneKeepingFilter`); set at the outage start."""
    _position_key: tuple[float, int] = (math.nan, 0)
    _position: int = 0

    @property
    def s(self) -> float:
        """Arc length of the matched point along the path [m]."""
        return self.matcher.arc_length_m

    @property
    def remaining_m(self) -> float:
        """Path length ahead of the matched point [m]."""
        return self.matcher.total_length_m - self.s

    def lane_position(self) -> int:
        """Position in ``lanes`` of the lane holding the matched point."""
        key = (self.matcher.arc_length_m, len(self.lane_end_m))
        if self._position_key != key:  # asked several times per batch
            self._position_key = key
            self._position = min(bisect.bisect_right(self.lane_end_m, key[0]),
                                 len(self.lanes) - 1)
        return self._position

    @property
    def lane(self) -> int:
        """The lane (graph index) holding the matched point."""
        return self.lanes[self.lane_position()]

    def heading_at(self, s: float, half_window_m: float) -> float:
        """Map heading [rad] at arc length ``s`` [m]: the chord over ± ``half_window_m``."""
        m = self.matcher
        cum = m._cumulative_m
        a = max(s - half_window_m, 0.0)
        b = min(s + half_window_m, cum[-1])
        if b <= a:
            k = min(m.segment_index, len(cum) - 2)
            return math.atan2(m._ys[k + 1] - m._ys[k], m._xs[k + 1] - m._xs[k])
        xa, ya = _point_at(m, a)
        xb, yb = _point_at(m, b)
        return math.atan2(yb - ya, xb - xa)

    def copy(self, **changes: object) -> Hypothesis:
        """A copy with its own lists (the window history), its own lateral filter and
        ``changes``."""
        if "lateral" not in changes and self.lateral is not None:
            changes["lateral"] = self.lateral.copy()
        return replace(self, history=list(self.history), **changes)


def _point_at(m: ArcLengthMatcher, s: float) -> tuple[float, float]:
    """The point at arc length ``s`` [m] of the matcher's polyline (0 ≤ s ≤ its length)."""
    cum = m._cumulative_m
    k = min(max(bisect.bisect_right(cum, s) - 1, 0), len(cum) - 2)
    span = cum[k + 1] - cum[k]
    u = (s - cum[k]) / span if span > 0.0 else 0.0
    return m._xs[k] + u * (m._xs[k + 1] - m._xs[k]), m._ys[k] + u * (m._ys[k + 1] - m._ys[k])


def extended(h: Hypothesis, lane_index: int, lane: LocalLane | None) -> Hypothesis:
    """``h`` with ``lane`` appended to its path (a matcher on the longer polyline, at the same
    point); a degenerate lane (None) adds no length. A successor that does not begin where the
    path ends is joined by a straight segment."""
    if lane is None:
        return h.copy(lanes=[*h.lanes, lane_index], lane_end_m=[*h.lane_end_m,
                      h.lane_end_m[-1]], matcher=_joined_matcher(h.matcher, None))
    matcher = _joined_matcher(h.matcher, lane)
    return h.copy(lanes=[*h.lanes, lane_index], lane_end_m=[*h.lane_end_m,
                  matcher.total_length_m], matcher=matcher)


def _joined_matcher(old: ArcLengthMatcher, lane: LocalLane | None) -> ArcLengthMatcher:
    """A matcher on ``old``'s polyline followed by ``lane``'s (consecutive duplicates dropped,
    as the constructor would), at ``old``'s point; built from ``old``'s lists, not anew."""
    m = ArcLengthMatcher.__new__(ArcLengthMatcher)
    xs, ys, cum = old._xs, old._ys, old._cumulative_m
    if lane is not None:
        lx, ly = lane.xy[:, 0].tolist(), lane.xy[:, 1].tolist()
        gap = math.hypot(lx[0] - xs[-1], ly[0] - ys[-1])
        start = 1 if gap < DUPLICATE_POINT_TOLERANCE_M else 0
        base = cum[-1] + (gap if start == 0 else 0.0)
        xs = xs + lx[start:]
        ys = ys + ly[start:]
        cum = cum + [base + c for c in lane.cumulative_m[start:].tolist()]
        m.vertices_xy = np.vstack((old.vertices_xy, lane.xy[start:]))
    else:
        m.vertices_xy = old.vertices_xy
    m._xs, m._ys, m._cumulative_m = xs, ys, cum
    m.total_length_m = cum[-1]
    m.segment_index, m.x, m.y = old.segment_index, old.x, old.y
    m.end_of_map, m.leftover_beyond_end_m, m._started = False, 0.0, True
    if old.end_of_map and old.leftover_beyond_end_m > 0.0:  # it stood at the old end
        m.advance(old.leftover_beyond_end_m)
    return m


def started(lane_index: int, lane: LocalLane, x0: float, y0: float, cost: float) -> Hypothesis:
    """A hypothesis on ``lane`` alone, its matched point the projection of (x0, y0) [m]."""
    matcher = ArcLengthMatcher(lane.xy)
    matcher.start(x0, y0)
    return Hypothesis([lane_index], [matcher.total_length_m], matcher, cost)


def changed_lane(h: Hypothesis, lane_index: int, lane: LocalLane, cost: float,
                 distance_m: float, t: float) -> Hypothesis:
    """``h`` continued on the neighbouring ``lane`` from the point beside its matched point
    (the projection), keeping ``h``'s history and lateral filter with the car's offset now
    measured from the new lane (so the rest of the move is one the DR must make) and adding
    ``cost``; the change starts at DR distance ``distance_m`` [m], time ``t`` [s]."""
    matcher = ArcLengthMatcher(lane.xy)
    matcher.start(h.matcher.x, h.matcher.y)
    return h.copy(lanes=[lane_index], lane_end_m=[matcher.total_length_m], matcher=matcher,
                  cost=h.cost + cost, last_lane_change_m=distance_m,
                  lane_changes=h.lane_changes + 1,
                  lateral=h.lateral.shifted(lane_shift_m(h, matcher), t))


def lane_shift_m(h: Hypothesis, matcher: ArcLengthMatcher) -> float:
    """How far ``matcher``'s point lies left of ``h``'s matched point, across ``h``'s path [m]."""
    c, s = math.cos(h.theta), math.sin(h.theta)
    return -(matcher.x - h.matcher.x) * s + (matcher.y - h.matcher.y) * c

"""One hypothesis of the branch matcher: a path through the lane graph (the lanes driven so far,
concatenated) with an arc-length matched point on it, and its cost so far.

The matched point moves by the DR arc length exactly as the paper's does on a known lane
(:class:`ArcLengthMatcher`); when it nears the end of its path the path grows by the lane's
successors (one hypothesis per successor at a fork). The cost adds, at each batch end, the
misfit over the last ``window`` metres between the dead reckoning and the path: its heading
change against the map's, and its displacement across the map's direction.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from localizer.arc_length_matcher import ArcLengthMatcher
from localizer.lane_graph import LocalLane

_TWO_PI = 2.0 * math.pi


def wrap_pi(a: float) -> float:
    """``a`` [rad] wrapped to [-π, π)."""
    return (a + math.pi) % _TWO_PI - math.pi


@dataclass
class Hypothesis:
    """A path through the graph, its matched point and cost.

    ``lanes``: lane indices of the path; ``lane_end_m``: arc length along the path's polyline
    where each ends [m]; ``matcher`` walks the path's polyline; ``history``: per batch end
    (DR distance [m], matched x, y [m], map heading [rad], unwrapped) for the window.
    """

    lanes: list[int]
    lane_end_m: list[float]
    matcher: ArcLengthMatcher
    cost: float = 0.0
    theta: float = math.nan
    """Map heading at the matched point [rad], unwrapped along the path."""
    history: list[tuple[float, float, float, float]] = field(default_factory=list)
    last_lane_change_m: float = -math.inf
    """DR distance of the last lane-change spawn from this path [m]."""
    lane_changes: int = 0
    start_cross_m: float = math.nan
    """The last fix's offset across the path at the outage start (left positive) [m]: the
    driver keeps it, so the DR's lateral position on the path is compared with it."""
    lateral_m: float = math.nan
    """The DR's lateral position across the path (left positive) [m], integrated from the
    heading difference to the path less its slow part (the DR's heading error)."""
    heading_offset: float = 0.0
    """The slow part of DR heading minus path heading (ψ0 error, bias drift) [rad]."""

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
        s = self.s
        for k, end in enumerate(self.lane_end_m):
            if s < end:
                return k
        return len(self.lanes) - 1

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
        xa, ya = np.interp(a, cum, m._xs), np.interp(a, cum, m._ys)
        xb, yb = np.interp(b, cum, m._xs), np.interp(b, cum, m._ys)
        return math.atan2(float(yb - ya), float(xb - xa))


def extended(h: Hypothesis, lane_index: int, lane: LocalLane | None, join_gap_m: float = 0.5
             ) -> Hypothesis:
    """``h`` with ``lane`` appended to its path (a new matcher on the longer polyline, at the
    same point); a degenerate lane (None) adds no length. A successor that does not begin where
    the path ends (farther than ``join_gap_m`` [m]) is joined by a straight segment."""
    if lane is None:
        matcher = _moved_matcher(h.matcher, h.matcher.vertices_xy)
        return Hypothesis([*h.lanes, lane_index], [*h.lane_end_m, h.lane_end_m[-1]], matcher,
                          h.cost, h.theta, list(h.history), h.last_lane_change_m, h.lane_changes,
                          h.start_cross_m, h.lateral_m, h.heading_offset)
    old = h.matcher.vertices_xy
    start = 1 if math.hypot(*(lane.xy[0] - old[-1])) < 1e-6 else 0
    poly = np.vstack((old, lane.xy[start:]))
    matcher = _moved_matcher(h.matcher, poly)
    end = matcher.total_length_m
    return Hypothesis([*h.lanes, lane_index], [*h.lane_end_m, end], matcher, h.cost, h.theta,
                      list(h.history), h.last_lane_change_m, h.lane_changes, h.start_cross_m,
                      h.lateral_m, h.heading_offset)


def _moved_matcher(old: ArcLengthMatcher, poly: np.ndarray) -> ArcLengthMatcher:
    """A matcher on ``poly`` (which begins with ``old``'s polyline) at ``old``'s point."""
    matcher = ArcLengthMatcher(poly)
    matcher.segment_index = old.segment_index
    matcher.x, matcher.y = old.x, old.y
    matcher._started = True
    if old.end_of_map:  # it stood at the old end: it goes on from there with nothing lost
        leftover = old.leftover_beyond_end_m
        matcher.segment_index = len(old.vertices_xy) - 2
        if leftover > 0.0:
            matcher.advance(leftover)
    return matcher


def started(lane_index: int, lane: LocalLane, x0: float, y0: float, cost: float) -> Hypothesis:
    """A hypothesis on ``lane`` alone, its matched point the projection of (x0, y0) [m]."""
    matcher = ArcLengthMatcher(lane.xy)
    matcher.start(x0, y0)
    return Hypothesis([lane_index], [matcher.total_length_m], matcher, cost)


def changed_lane(h: Hypothesis, lane_index: int, lane: LocalLane, cost: float,
                 distance_m: float) -> Hypothesis:
    """``h`` continued on the neighbouring ``lane`` from the point beside its matched point
    (the projection), keeping ``h``'s history and start offset (so the jump shows as a lateral
    displacement the DR must make) and adding ``cost``."""
    matcher = ArcLengthMatcher(lane.xy)
    matcher.start(h.matcher.x, h.matcher.y)
    c, s = math.cos(h.theta), math.sin(h.theta)
    shift = -(matcher.x - h.matcher.x) * s + (matcher.y - h.matcher.y) * c  # new lane's, left +
    return Hypothesis([lane_index], [matcher.total_length_m], matcher, h.cost + cost, h.theta,
                      list(h.history), distance_m, h.lane_changes + 1, h.start_cross_m,
                      h.lateral_m - shift, h.heading_offset)

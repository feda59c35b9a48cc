"""Arc-length map matching onto a piecewise-linear lane centerline (paper Section II-A).

The matched point moves along the polyline by exactly the arc length of each dead-reckoning
batch; the DR heading never enters, which is why heading drift is removed entirely.

Notation of the paper: the current segment runs from vertex T_{i-1} to the *target vertex* T_i;
p is the current matched point, always on that segment.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from localizer.polyline import (
    as_polyline,
    cumulative_arc_length,
    project_point,
    remove_duplicate_points,
)

_hypot = math.hypot
_sqrt = math.sqrt


def circle_line_roots(
    cx: float, cy: float, radius: float, ax: float, ay: float, bx: float, by: float
) -> tuple[float, float]:
    """Both roots u of |P(u) - c|² = radius², P(u) = A + u·(B - A) (paper Eq. 10).

    Expanding gives a·u² + b·u + c₀ = 0 with a = |D|², b = 2 f·D, c₀ = |f|² - radius²,
    D = B - A, f = A - c. The discriminant is evaluated through the identity
    b² - 4a·c₀ = 4 (a·radius² - (f x D)²), which has no cancellation when the centre lies on the
    line (the matcher's case) and the radius is small.

    :param cx: circle centre x [m]. :param cy: circle centre y [m]. :param radius: [m], ≥ 0.
    :param ax: line point A x [m]. :param ay: A y [m]. :param bx: B x [m]. :param by: B y [m].
    :return: (u_low, u_high), u_low ≤ u_high, line parameters (0 at A, 1 at B). If the circle
        misses the line both roots collapse to the foot of the perpendicular from the centre.
    :raises ValueError: if A and B coincide.
    """
    dx = bx - ax
    dy = by - ay
    a = dx * dx + dy * dy
    if a == 0.0:
        raise ValueError("the line through A and B is undefined: A == B")
    fx = ax - cx
    fy = ay - cy
    half_b = fx * dx + fy * dy
    cross = fx * dy - fy * dx
    quarter_disc = a * radius * radius - cross * cross
    root = _sqrt(quarter_disc) if quarter_disc > 0.0 else 0.0
    return (-half_b - root) / a, (-half_b + root) / a


class ArcLengthMatcher:
    """Places a point on the lane polyline by arc length, batch after batch.

    :param vertices_xy: lane centerline vertices in the local frame [m], shape (n, 2), in travel
        order. Consecutive duplicates (< 1e-6 m apart) are removed; ≥ 2 distinct vertices needed.

    Attributes: ``segment_index`` (current segment, vertex i → i + 1), ``x``, ``y`` [m] (the
    matched point, NaN before :meth:`start`), ``end_of_map``, ``leftover_beyond_end_m`` [m].
    """

    def __init__(self, vertices_xy: ArrayLike) -> None:
        poly = remove_duplicate_points(as_polyline(vertices_xy))
        if len(poly) < 2:
            raise ValueError("the lane map needs at least 2 distinct vertices")
        poly.setflags(write=False)
        self.vertices_xy: np.ndarray = poly
        # Python floats: the per-batch walk runs in plain math.
        self._xs: list[float] = poly[:, 0].tolist()
        self._ys: list[float] = poly[:, 1].tolist()
        self._cumulative_m: list[float] = cumulative_arc_length(poly).tolist()
        self.total_length_m: float = self._cumulative_m[-1]
        self.segment_index = 0
        self.x = math.nan
        self.y = math.nan
        self.end_of_map = False
        self.leftover_beyond_end_m = 0.0
        self._started = False

    @property
    def arc_length_m(self) -> float:
        """Arc-length coordinate of the matched point along the polyline [m] (0 at vertex 0)."""
        k = self.segment_index
        return self._cumulative_m[k] + _hypot(self.x - self._xs[k], self.y - self._ys[k])

    @property
    def target_vertex_index(self) -> int:
        """Index of the vertex T_i the matched point is heading to."""
        return self.segment_index + 1

    def start(self, x0: float, y0: float) -> tuple[float, float]:
        """Put the first matched point at the projection of (x0, y0) [m] onto the nearest segment.

        The nearest segment becomes the first segment T0 → T1 (paper Eq. 8, direction
        (x_T1 - x_T0, y_T1 - y_T0)); the projection is clamped to the segment.

        :return: the first corrected point (x1, y1) [m].
        """
        k, t, _distance = project_point(self.vertices_xy, float(x0), float(y0))
        ax, ay = self._xs[k], self._ys[k]
        self.segment_index = k
        self.x = ax + t * (self._xs[k + 1] - ax)
        self.y = ay + t * (self._ys[k + 1] - ay)
        self.end_of_map = False
        self.leftover_beyond_end_m = 0.0
        self._started = True
        return self.x, self.y

    def advance(self, s: float) -> tuple[float, float]:
        """Move the matched point along the map by the batch arc length ``s`` [m] ≥ 0.

        :return: the new matched point (x, y) [m]. At the end of the map the point stays at the
            last vertex, ``end_of_map`` is set and the unplaced length accumulates in
            ``leftover_beyond_end_m``.
        """
        if not s >= 0.0:  # also rejects NaN
            raise ValueError(f"batch arc length must be >= 0 and finite, got {s!r}")
        if not self._started:
            raise RuntimeError("call start() before advance()")
        if s == 0.0:
            return self.x, self.y
        if self.end_of_map:
            self.leftover_beyond_end_m += s
            return self.x, self.y
        k, x, y, leftover, end_reached = self._walk(self.segment_index, self.x, self.y, s)
        self.segment_index = k
        self.x = x
        self.y = y
        if end_reached:
            self.end_of_map = True
            self.leftover_beyond_end_m += leftover
        return x, y

    def advance_many(self, lengths: list[float]) -> tuple[list[float], list[float], list[bool]]:
        """:meth:`advance` for each batch arc length [m] in turn (one call for a block's batch
        ends, the same arithmetic); the points (x, y) [m] and ``end_of_map`` after each."""
        if not self._started:
            raise RuntimeError("call start() before advance()")
        xs: list[float] = []
        ys: list[float] = []
        ends: list[bool] = []
        k, x, y, end_of_map, walk = self.segment_index, self.x, self.y, self.end_of_map, self._walk
        for s in lengths:
            if not s >= 0.0:  # also rejects NaN
                self.segment_index, self.x, self.y, self.end_of_map = k, x, y, end_of_map
                raise ValueError(f"batch arc length must be >= 0 and finite, got {s!r}")
            if end_of_map:
                self.leftover_beyond_end_m += s
            elif s != 0.0:
                k, x, y, leftover, end_reached = walk(k, x, y, s)
                if end_reached:
                    end_of_map = True
                    self.leftover_beyond_end_m += leftover
            xs.append(x)
            ys.append(y)
            ends.append(end_of_map)
        self.segment_index, self.x, self.y, self.end_of_map = k, x, y, end_of_map
        return xs, ys, ends

    def lookahead(self, s: float) -> tuple[float, float]:
        """Where :meth:`advance` would put the point for arc length ``s`` [m], without moving it.

        :return: (x, y) [m]; clamped at the last vertex.
        """
        if not self._started:
            raise RuntimeError("call start() before lookahead()")
        if s <= 0.0 or self.end_of_map:
            return self.x, self.y
        _k, x, y, _leftover, _end = self._walk(self.segment_index, self.x, self.y, s)
        return x, y

    def _walk(
        self, k: int, px: float, py: float, s: float
    ) -> tuple[int, float, float, float, bool]:
        """Carry arc length ``s`` from point p on segment k over as many segments as needed.

        :return: (segment index, x, y, leftover beyond the end [m], end of map reached).
        """
        xs = self._xs
        ys = self._ys
        last_segment = len(xs) - 2
        while True:
            tx = xs[k + 1]
            ty = ys[k + 1]
            d = _hypot(tx - px, ty - py)  # paper: d_i, distance to the target vertex
            if s <= d:
                ax = xs[k]
                ay = ys[k]
                u_low, u_high = circle_line_roots(px, py, s, ax, ay, tx, ty)
                # Paper Eq. 11: of the two intersections keep the one nearer the target vertex.
                u = u_low
                if _distance_on_line_to_target(u_high, ax, ay, tx, ty) < (
                    _distance_on_line_to_target(u_low, ax, ay, tx, ty)
                ):
                    u = u_high
                u = 0.0 if u < 0.0 else 1.0 if u > 1.0 else u  # rounding only: s <= d
                return k, ax + u * (tx - ax), ay + u * (ty - ay), 0.0, False
            # The batch overruns this segment: search the leftover on the next one, from T_i.
            s -= d
            px = tx
            py = ty
            if k == last_segment:
                return k, px, py, s, True
            k += 1


def _distance_on_line_to_target(u: float, ax: float, ay: float, tx: float, ty: float) -> float:
    """Distance [m] from P(u) = A + u·(T - A) to T."""
    return _hypot(ax + u * (tx - ax) - tx, ay + u * (ty - ay) - ty)

"""A junction lane's shape between two lane ends: a circular arc tangent to both, with a straight
piece on the side whose tangent is longer (the single arc tangent to two rays at both their
points exists only for equal tangent lengths). Pure geometry, net frame [m]."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

MIN_TURN_RAD = math.radians(0.5)   # below this the lane ends are taken as parallel
MAX_TURN_RAD = math.radians(175.0)  # a U-turn has no tangent-line intersection


@dataclass(frozen=True)
class TangentArc:
    """The shape from ``p0`` heading ``h0`` to ``p1`` heading ``h1``."""

    points: np.ndarray        # (n, 2) [m] from p0 to p1 inclusive
    radius_m: float           # [m] the arc's radius (inf for a straight line)
    turn_deg: float           # [deg] heading change, positive = left
    straight_before_m: float  # [m] straight piece from p0 before the arc
    straight_after_m: float   # [m] straight piece after the arc to p1
    centre: tuple[float, float] | None = None  # [m] the arc's centre (None for a straight)


def tangent_arc(p0: tuple[float, float], h0: float, p1: tuple[float, float], h1: float,
                spacing_m: float = 0.5) -> TangentArc:
    """The arc (plus straight) from ``p0`` leaving with heading ``h0`` [rad] to ``p1`` arriving
    with heading ``h1`` [rad], sampled every ``spacing_m`` [m] or less. A :class:`ValueError`
    says why none exists (lane ends parallel but offset, or not meeting ahead)."""
    a, b = np.asarray(p0, float), np.asarray(p1, float)
    d0 = np.array([math.cos(h0), math.sin(h0)])
    d1 = np.array([math.cos(h1), math.sin(h1)])
    turn = math.atan2(math.sin(h1 - h0), math.cos(h1 - h0))
    chord = b - a
    if abs(turn) < MIN_TURN_RAD:
        side = float(d0[0] * chord[1] - d0[1] * chord[0])
        if abs(side) > 1e-3 or float(chord @ d0) <= 0:
            raise ValueError(f"the lane ends are parallel and {abs(side):.2f} m apart sideways: "
                             "no single arc joins them (an S-curve would)")
        return TangentArc(_straight(a, b, spacing_m), math.inf, math.degrees(turn), 0.0, 0.0)
    if abs(turn) > MAX_TURN_RAD:
        raise ValueError(f"the lane ends turn {math.degrees(turn):.0f} deg: a U-turn has no "
                         "tangent arc")
    # p0 + t d0 = p1 - u d1: the tangent lines' intersection
    t, u = np.linalg.solve(np.column_stack([d0, d1]), chord)
    if t <= 0 or u <= 0:
        raise ValueError("the lane ends do not point towards a common corner (the second lies "
                         "behind the first's direction): no tangent arc")
    tangent = min(t, u)
    radius = tangent / math.tan(abs(turn) / 2)
    start = a + (t - tangent) * d0
    end = b - (u - tangent) * d1
    left = 1.0 if turn > 0 else -1.0
    centre = start + radius * left * np.array([-d0[1], d0[0]])
    n = max(2, int(math.ceil(radius * abs(turn) / spacing_m)) + 1)
    angles = (h0 - left * math.pi / 2) + np.linspace(0.0, turn, n)
    arc = centre + radius * np.column_stack([np.cos(angles), np.sin(angles)])
    arc[0], arc[-1] = start, end
    pieces = [_straight(a, start, spacing_m)[:-1]] if t - tangent > 1e-9 else []
    pieces.append(arc)
    if u - tangent > 1e-9:
        pieces.append(_straight(end, b, spacing_m)[1:])
    return TangentArc(np.vstack(pieces), float(radius), math.degrees(turn),
                      float(t - tangent), float(u - tangent), (float(centre[0]), float(centre[1])))


def _straight(a: np.ndarray, b: np.ndarray, spacing_m: float) -> np.ndarray:
    n = max(2, int(math.ceil(float(np.hypot(*(b - a))) / spacing_m)) + 1)
    return a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)

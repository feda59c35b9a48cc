"""Does the car stay in its lane? The truth's lateral offset from the true lane centerline and the
time it first leaves the lane, over the outage (:func:`lane_keeping_metrics`).

The offset is that of the rear axle (the truth's reference point) from the route's lane chain
(the net's lanes, not the localizer's map), signed + left of the direction of travel. The car
leaves its lane when |offset| > lane width / 2 - vehicle width / 2: a wheel then touches the
lane's edge (the body taken as a rectangle centred on the rear axle's track, its yaw relative
to the lane neglected).
"""

from __future__ import annotations

import math

import numpy as np

_CHUNK = 512  # points projected at once (memory: chunk x segments)


def lateral_offsets(line_xy: np.ndarray, x: np.ndarray, y: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Each point's signed distance from the polyline ``line_xy`` (n, 2) [m], + left of its
    direction, and the arc length of its nearest point [m]: the projection onto the nearest
    segment (ends clamped; the first/last segment's line beyond the polyline's ends)."""
    offsets, arc, _heading = project_on_polyline(line_xy, x, y)
    return offsets, arc


def project_on_polyline(line_xy: np.ndarray, x: np.ndarray, y: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`lateral_offsets` and the heading of the nearest segment [rad] (CCW from +x)."""
    line = np.asarray(line_xy, float)
    a = line[:-1]
    d = np.diff(line, axis=0)
    length = np.hypot(d[:, 0], d[:, 1])
    keep = length > 0.0
    a, d, length = a[keep], d[keep], length[keep]
    cum = np.concatenate([[0.0], np.cumsum(length)])
    u = d / length[:, None]
    last = len(a) - 1
    offsets = np.empty(len(x))
    arc = np.empty(len(x))
    heading = np.empty(len(x))
    seg_heading = np.arctan2(u[:, 1], u[:, 0])
    for c in range(0, len(x), _CHUNK):
        px = np.asarray(x[c:c + _CHUNK], float)[:, None]
        py = np.asarray(y[c:c + _CHUNK], float)[:, None]
        along = (px - a[:, 0]) * u[:, 0] + (py - a[:, 1]) * u[:, 1]
        lo = np.where(np.arange(len(a)) == 0, -np.inf, 0.0)
        hi = np.where(np.arange(len(a)) == last, np.inf, length)
        t = np.clip(along, lo, hi)
        qx = a[:, 0] + t * u[:, 0]
        qy = a[:, 1] + t * u[:, 1]
        dist2 = (px - qx) ** 2 + (py - qy) ** 2
        j = np.argmin(dist2, axis=1)
        rows = np.arange(len(j))
        cross = (u[j, 0] * (py[:, 0] - a[j, 1]) - u[j, 1] * (px[:, 0] - a[j, 0]))
        offsets[c:c + _CHUNK] = cross
        arc[c:c + _CHUNK] = cum[j] + t[rows, j]
        heading[c:c + _CHUNK] = seg_heading[j]
    return offsets, arc, heading


def lane_keeping_metrics(line_xy: np.ndarray, lane_start_m: tuple[float, ...],
                         lane_width_m: tuple[float, ...], vehicle_width_m: float,
                         t: np.ndarray, x: np.ndarray, y: np.ndarray, outage_t0: float
                         ) -> dict[str, float]:
    """``max_lateral_offset_m`` (max |offset| [m] over the samples) and
    ``time_to_lane_departure_s`` (first sample time with |offset| beyond the lane's half width
    minus half the vehicle's, minus ``outage_t0`` [s]; ``inf`` if the car never leaves its lane)
    of the truth at times ``t`` [s], positions ``x``, ``y`` [m] (the frame of ``line_xy``, the
    lane chain whose lanes begin at ``lane_start_m`` [m] and are ``lane_width_m`` [m] wide)."""
    if not len(t):
        return {"max_lateral_offset_m": math.nan, "time_to_lane_departure_s": math.nan}
    offset, arc = lateral_offsets(line_xy, x, y)
    lane = np.clip(np.searchsorted(lane_start_m, arc, side="right") - 1, 0, len(lane_width_m) - 1)
    margin = 0.5 * np.asarray(lane_width_m, float)[lane] - 0.5 * vehicle_width_m
    out = np.flatnonzero(np.abs(offset) > margin)
    return {
        "max_lateral_offset_m": float(np.max(np.abs(offset))),
        "time_to_lane_departure_s": float(t[out[0]] - outage_t0) if len(out) else math.inf,
    }

"""The localizer's map when the route is unknown: every lane of the road network (normal and
junction lanes), each a centerline in lon/lat, and which lanes a lane leads to.

Plain data (no SUMO): the simulator builds it from the net (:mod:`sim.scenario.lane_graph`), a
real car from its map. ``successors[i]`` lists the lanes a car on lane ``i`` drives into at its
end (through junction lanes, which are lanes here too); ``neighbours[i]`` the lanes beside it on
the same road, into which it may change lane.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from localizer.polyline import cumulative_arc_length, remove_duplicate_points
from localizer.tangent_plane import TangentPlane


@dataclass(frozen=True)
class LaneGraph:
    """Lanes (centerlines in lon/lat [deg], travel order) and their connections."""

    lane_ids: tuple[str, ...]
    """A name per lane (e.g. SUMO's lane id)."""
    lon: tuple[np.ndarray, ...]
    """Per lane: the centerline's longitudes [deg]."""
    lat: tuple[np.ndarray, ...]
    """Per lane: the centerline's latitudes [deg], same length."""
    successors: tuple[tuple[int, ...], ...]
    """Per lane: indices of the lanes it leads to at its end."""
    neighbours: tuple[tuple[int, ...], ...] = ()
    """Per lane: indices of the lanes beside it on the same road (lane changes); may be empty."""

    def __post_init__(self) -> None:
        n = len(self.lane_ids)
        if n == 0:
            raise ValueError("lane graph: no lanes")
        if len(self.lon) != n or len(self.lat) != n or len(self.successors) != n:
            raise ValueError("lane graph: lane_ids, lon, lat and successors must have one entry "
                             "per lane")
        if self.neighbours and len(self.neighbours) != n:
            raise ValueError("lane graph: neighbours must be empty or have one entry per lane")
        for i, (lo, la) in enumerate(zip(self.lon, self.lat, strict=True)):
            lo, la = np.asarray(lo), np.asarray(la)
            if lo.ndim != 1 or lo.shape != la.shape or len(lo) < 2:
                raise ValueError(f"lane graph: lane {self.lane_ids[i]!r} needs lon and lat of "
                                 "equal length >= 2")
            if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(la))):
                raise ValueError(f"lane graph: lane {self.lane_ids[i]!r} has non-finite "
                                 "coordinates")
        for links in (self.successors, self.neighbours):
            for i, nxt in enumerate(links):
                if any(not 0 <= j < n for j in nxt):
                    raise ValueError(f"lane graph: lane {self.lane_ids[i]!r} links to a lane "
                                     f"index outside 0..{n - 1}")

    def neighbours_of(self, i: int) -> tuple[int, ...]:
        """The lanes beside lane ``i`` (none if the graph has no neighbour table)."""
        return self.neighbours[i] if self.neighbours else ()

    def index(self, lane_id: str) -> int:
        """The index of lane ``lane_id`` (ValueError if it has none)."""
        return self.lane_ids.index(lane_id)

    @classmethod
    def single_lane(cls, lat: np.ndarray, lon: np.ndarray, lane_id: str = "map") -> LaneGraph:
        """A graph of one lane without successors: the known route's lane chain."""
        return cls((lane_id,), (np.asarray(lon, float),), (np.asarray(lat, float),), ((),), ((),))


@dataclass(frozen=True)
class LocalLane:
    """One lane of the graph in the outage's local frame."""

    xy: np.ndarray
    """Centerline [m], shape (n, 2), consecutive duplicates removed, read-only."""
    cumulative_m: np.ndarray
    """Arc length at each vertex [m], from 0."""

    @property
    def length_m(self) -> float:
        return float(self.cumulative_m[-1])


def local_lanes(graph: LaneGraph, plane: TangentPlane) -> list[LocalLane | None]:
    """Every lane of ``graph`` in the tangent plane ``plane`` [m]; None for a lane shorter than
    a millimetre (a degenerate junction lane: walked through as if of length 0)."""
    out: list[LocalLane | None] = []
    for lon, lat in zip(graph.lon, graph.lat, strict=True):
        x, y = plane.to_local(lon, lat)
        xy = remove_duplicate_points(np.column_stack((x, y)))
        if len(xy) < 2:
            out.append(None)
            continue
        xy.setflags(write=False)
        cum = cumulative_arc_length(xy)
        cum.setflags(write=False)
        out.append(LocalLane(xy, cum))
    return out

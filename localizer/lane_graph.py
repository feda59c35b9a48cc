"""The localizer's map when the route is unknown: every lane of the road network (normal and
junction lanes), each a centerline in lon/lat, and which lanes a lane leads to.

Plain data (no SUMO): the simulator builds it from the net (:mod:`sim.scenario.lane_graph`), a
real car from its map. ``successors[i]`` lists the lanes a car on lane ``i`` drives into at its
end (through junction lanes, which are lanes here too); ``neighbours[i]`` the lanes beside it on
the same road, into which it may change lane.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from localizer.map_roughness import lane_roughness
from localizer.polyline import cumulative_arc_length, remove_duplicate_points
from localizer.tangent_plane import TangentPlane

EARTH_RADIUS_M = 6_371_008.8
"""Mean Earth radius [m]: metres enough to tell a lane's jitter (not for positions)."""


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
    junction: tuple[bool, ...] = ()
    """Per lane: whether it is a junction (internal) lane; may be empty (none is)."""
    roads: tuple[str, ...] = ()
    """Per lane: the road (SUMO edge) it belongs to, which names the branch; may be empty
    (each lane is its own road)."""
    _roughness: dict = field(default_factory=dict, compare=False, repr=False)
    """(lane, half window) → :meth:`roughness`, worked out once per map."""

    def __post_init__(self) -> None:
        n = len(self.lane_ids)
        if n == 0:
            raise ValueError("lane graph: no lanes")
        if len(self.lon) != n or len(self.lat) != n or len(self.successors) != n:
            raise ValueError("lane graph: lane_ids, lon, lat and successors must have one entry "
                             "per lane")
        for name in ("neighbours", "junction", "roads"):
            if getattr(self, name) and len(getattr(self, name)) != n:
                raise ValueError(f"lane graph: {name} must be empty or have one entry per lane")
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

    def is_junction(self, i: int) -> bool:
        """Whether lane ``i`` is a junction lane (False if the graph does not say)."""
        return bool(self.junction[i]) if self.junction else False

    def road_of(self, i: int) -> str:
        """The road of lane ``i`` (its own id if the graph names no roads)."""
        return self.roads[i] if self.roads else self.lane_ids[i]

    def roughness(self, i: int, half_window_m: float) -> tuple[float, float]:
        """The map's own heading [rad] and curvature [1/m] noise on lane ``i``
        (:func:`~localizer.map_roughness.lane_roughness`, headings as chords over
        ± ``half_window_m`` [m]), in a local equirectangular frame of the lane: a property of
        the map alone, worked out the first time it is asked for and kept."""
        key = (i, half_window_m)
        found = self._roughness.get(key)
        if found is None:
            lat = np.radians(np.asarray(self.lat[i], float))
            lon = np.radians(np.asarray(self.lon[i], float))
            xy = remove_duplicate_points(np.column_stack(
                ((lon - lon[0]) * math.cos(lat[0]) * EARTH_RADIUS_M,
                 (lat - lat[0]) * EARTH_RADIUS_M)))
            found = self._roughness[key] = (
                lane_roughness(xy, cumulative_arc_length(xy), half_window_m)
                if len(xy) >= 2 else (0.0, 0.0))
        return found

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
    """Every lane of ``graph`` in the tangent plane ``plane`` [m] (one PROJ call for all); None
    for a lane shorter than a millimetre (a degenerate junction lane: walked through as if of
    length 0)."""
    sizes = [len(lon) for lon in graph.lon]
    x, y = plane.to_local(np.concatenate(graph.lon), np.concatenate(graph.lat))
    xy_all = np.column_stack((np.asarray(x, float), np.asarray(y, float)))
    out: list[LocalLane | None] = []
    for part in np.split(xy_all, np.cumsum(sizes)[:-1]):
        xy = remove_duplicate_points(part)
        if len(xy) < 2:
            out.append(None)
            continue
        xy.setflags(write=False)
        cum = cumulative_arc_length(xy)
        cum.setflags(write=False)
        out.append(LocalLane(xy, cum))
    return out


def nearest_on_lanes(lanes: list[LocalLane | None], x: float, y: float
                     ) -> list[tuple[float, float, int]]:
    """Per usable lane: (distance [m] from (x, y) to the lane, heading of its nearest segment
    [rad], lane index), all segments at once."""
    index = [i for i, lane in enumerate(lanes) if lane is not None]
    if not index:
        return []
    a = np.concatenate([lanes[i].xy[:-1] for i in index])
    b = np.concatenate([lanes[i].xy[1:] for i in index])
    d = b - a
    length2 = np.einsum("ij,ij->i", d, d)
    u = np.clip(np.einsum("ij,ij->i", np.array([x, y]) - a, d) / np.maximum(length2, 1e-300),
                0.0, 1.0)
    dist = np.hypot(a[:, 0] + u * d[:, 0] - x, a[:, 1] + u * d[:, 1] - y)
    heading = np.arctan2(d[:, 1], d[:, 0])
    out = []
    starts = np.concatenate(([0], np.cumsum([len(lanes[i].xy) - 1 for i in index])))
    for k, i in enumerate(index):
        seg = slice(starts[k], starts[k + 1])
        j = int(np.argmin(dist[seg]))
        out.append((float(dist[seg][j]), float(heading[seg][j]), i))
    return out

"""The ego route's lane chain from the SUMO net (sumolib): the lanes driven in order, junction
(internal) lanes included, and their concatenated centerline — the localizer's digital map.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from sim.errors import ConfigError

if TYPE_CHECKING:
    import sumolib


@dataclass(frozen=True)
class LaneChain:
    """Lanes of a route in driving order and their centerline in net coordinates [m]."""

    lane_ids: tuple[str, ...]
    lane_start_m: tuple[float, ...]  # [m] route position where each lane begins
    xy: np.ndarray                   # (n, 2) [m] centerline polyline, net (projected) frame
    lonlat: np.ndarray               # (n, 2) [deg] the same polyline in WGS84 lon/lat
    proj_parameter: str              # the net's PROJ string
    lane_width_m: tuple[float, ...] = ()  # [m] each lane's width (the net's), same order

    @property
    def length_m(self) -> float:
        return float(np.sum(np.hypot(*np.diff(self.xy, axis=0).T)))

    def lane_at(self, route_pos_m: float) -> tuple[int, float]:
        """The index of the lane holding route position ``route_pos_m`` [m] and the position
        along that lane [m] (a position on a lane boundary belongs to the lane it begins)."""
        i = int(np.searchsorted(self.lane_start_m, route_pos_m, side="right")) - 1
        i = min(max(i, 0), len(self.lane_ids) - 1)
        return i, route_pos_m - self.lane_start_m[i]


@lru_cache(maxsize=16)
def net_to_lonlat(proj_parameter: str) -> Callable[[Any, Any], tuple[Any, Any]]:
    """Net (projected) metres -> WGS84 lon/lat; built once per projection (costly to build)."""
    import pyproj

    return pyproj.Transformer.from_crs(pyproj.CRS.from_proj4(proj_parameter), "EPSG:4326",
                                       always_xy=True).transform


@lru_cache(maxsize=16)
def read_net(net_file: Path) -> sumolib.net.Net:
    import sumolib

    return sumolib.net.readNet(str(net_file), withInternal=True)


def route_edges(net_file: Path, edges: tuple[str, ...], route_from: str, route_to: str,
                source: str | Path = "") -> tuple[str, ...]:
    """The route's (non-internal) edges: as given, or the shortest path from/to (sumolib). An
    OpenStreetMap way id that is not an edge stands for its edges ``<way>#0..#n`` when they
    form one chain (``from``: its first, ``to``: its last)."""
    from sim.scenario.osm_ways import nearest_edges, way_chain

    net = read_net(net_file)
    if edges:
        expanded: list[str] = []
        for edge_id in edges:
            chain = () if net.hasEdge(edge_id) else way_chain(net, edge_id)
            expanded += list(chain or (edge_id,))
        return tuple(expanded)
    ends = []
    for field, edge_id, pick in (("route.from", route_from, 0), ("route.to", route_to, -1)):
        if not net.hasEdge(edge_id):
            chain = way_chain(net, edge_id)
            if not chain:
                raise ConfigError(source, field, f"no edge {edge_id!r} in the net"
                                  + nearest_edges(net, edge_id))
            edge_id = chain[pick]
        ends.append(edge_id)
    path, _cost = net.getShortestPath(net.getEdge(ends[0]), net.getEdge(ends[1]))
    if not path:
        raise ConfigError(source, "route.to", f"edge {route_to!r} cannot be reached from "
                          f"{route_from!r}")
    return tuple(e.getID() for e in path if not e.getID().startswith(":"))


def build_lane_chain(net_file: Path, edges: tuple[str, ...], lane: int,
                     source: str | Path = "",
                     origin: tuple[float, float] | None = None) -> LaneChain:
    """Follow connections from ``edges[0]_<lane>`` through every route edge without a lane
    change (via junction lanes, which may chain), and concatenate the lane shapes.

    A route that needs a lane change, an unknown edge or lane, or a missing projection is a
    :class:`ConfigError` naming ``source`` (the scenario file).
    """
    net = read_net(net_file)
    for i, edge_id in enumerate(edges):
        if not net.hasEdge(edge_id):
            from sim.scenario.osm_ways import nearest_edges

            raise ConfigError(source, f"route.edges[{i}]", f"no edge {edge_id!r} in the net"
                              + nearest_edges(net, edge_id))
    first = net.getEdge(edges[0])
    if lane >= first.getLaneNumber():
        raise ConfigError(source, "route.lane", f"edge {edges[0]!r} has lanes "
                          f"0..{first.getLaneNumber() - 1}, got {lane}")
    current = first.getLane(lane)
    lanes = [current]
    for i in range(1, len(edges)):
        target = edges[i]
        conns = [c for c in current.getOutgoing() if c.getToLane().getEdge().getID() == target]
        if not conns:
            reachable = sorted({c.getToLane().getEdge().getID() for c in current.getOutgoing()})
            any_lane = any(
                c.getTo().getID() == target
                for ln in current.getEdge().getLanes() for c in ln.getOutgoing()
            )
            why = ("needs a lane change (another lane of the edge connects)" if any_lane
                   else "is not connected")
            raise ConfigError(source, f"route.edges[{i}]",
                              f"lane {current.getID()} {why} to edge {target!r}; it leads to "
                              f"{', '.join(reachable) or 'nothing'}")
        conn = conns[0]
        via = conn.getViaLaneID()
        while via:  # a junction lane may itself continue into another junction lane
            via_lane = net.getLane(via)
            lanes.append(via_lane)
            nxt = [c for c in via_lane.getOutgoing()]
            via = nxt[0].getViaLaneID() if nxt and nxt[0].getViaLaneID() else ""
        current = conn.getToLane()
        lanes.append(current)

    points: list[tuple[float, float]] = []
    starts: list[float] = []
    position = 0.0
    for ln in lanes:
        shape = ln.getShape()
        starts.append(position)
        for p in shape:
            if not points or np.hypot(p[0] - points[-1][0], p[1] - points[-1][1]) > 1e-6:
                points.append((float(p[0]), float(p[1])))
        position += float(np.sum(np.hypot(*np.diff(np.asarray(shape), axis=0).T)))
    xy = np.asarray(points, dtype=float)
    proj = net_projection(net_file, origin, source)
    lon, lat = net_to_lonlat(proj)(xy[:, 0], xy[:, 1])
    lonlat = np.column_stack([np.asarray(lon, dtype=float), np.asarray(lat, dtype=float)])
    return LaneChain(tuple(ln.getID() for ln in lanes), tuple(starts), xy, lonlat, proj,
                     tuple(float(ln.getWidth()) for ln in lanes))


def origin_projection(lat_deg: float, lon_deg: float) -> str:
    """Transverse Mercator centred at a geometry's origin: metric plain XML -> lon/lat with no
    grid rotation at the junction."""
    return (f"+proj=tmerc +lat_0={lat_deg!r} +lon_0={lon_deg!r} +k=1 +x_0=0 +y_0=0 "
            "+ellps=WGS84 +datum=WGS84 +units=m +no_defs")


def net_projection(net_file: Path, origin: tuple[float, float] | None = None,
                   source: str | Path = "") -> str:
    """The PROJ string that maps the net's x/y to lon/lat: the net's own ``<location>``, else the
    geometry's declared ``[location]`` origin; neither is a :class:`ConfigError`."""
    net = read_net(net_file)
    offset = net.getLocationOffset()
    if abs(offset[0]) > 1e-9 or abs(offset[1]) > 1e-9:
        raise ConfigError(source, "location", f"netOffset {offset} must be 0 (netconvert "
                          "--offset.disable-normalization): the truth needs one frame")
    if net.hasGeoProj():
        return net._location["projParameter"]
    if origin is not None:
        return origin_projection(*origin)
    raise ConfigError(source, "location", "the net has no projection: add <location "
                      "projParameter=...> to the .nod.xml, --proj for an .osm, or a [location] "
                      "lat/lon (the x/y origin) to geometry.toml")

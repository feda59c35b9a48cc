"""The lane graph of a SUMO net (sumolib) as the localizer's map when the route is unknown
(:class:`localizer.lane_graph.LaneGraph`): every lane, junction lanes included, its centerline in
lon/lat with the profile's map error, the lanes it leads to and the lanes beside it.

Map errors (:mod:`sim.scenario.map_error`) apply lane by lane, in the same order as to the route's
chain: simplification, rotation and scale about the net's origin, lateral offset (left of each
lane's travel) and vertex noise (one draw per vertex, lanes in the net's order). Source
``road_centerline`` is not rebuilt for the graph (a road-line map has no junction lanes to join
the branches): the graph keeps SUMO's lane shapes with the other errors, and says so in
:data:`ROAD_CENTERLINE_NOTE`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from localizer.lane_graph import LaneGraph
from sim.scenario.lane_map import net_to_lonlat, read_net
from sim.scenario.map_error import MapError, apply_map_error

ROAD_CENTERLINE_NOTE = ("map.source = road_centerline: the lane graph keeps SUMO's lane shapes "
                        "(with the other map errors)")


def net_lanes(net_file: Path) -> tuple[list, dict[str, int]]:
    """Every lane of the net (normal edges' then junction lanes, in the net's order) and each
    lane id's index."""
    net = read_net(net_file)
    lanes = [lane for edge in net.getEdges(withInternal=True) for lane in edge.getLanes()]
    return lanes, {lane.getID(): i for i, lane in enumerate(lanes)}


def successors(lane, index: dict[str, int]) -> tuple[int, ...]:
    """The lanes ``lane`` leads to: each connection's junction lane, or its target lane where
    it has none (sumolib gives internal lanes their own outgoing connections)."""
    out: list[int] = []
    for conn in lane.getOutgoing():
        via = conn.getViaLaneID()
        target = via if via else conn.getToLane().getID()
        j = index.get(target)
        if j is not None and j not in out:
            out.append(j)
    return tuple(out)


def neighbours(lane, index: dict[str, int]) -> tuple[int, ...]:
    """The lanes beside ``lane`` on its (normal) edge, left and right: a lane change's targets."""
    edge = lane.getEdge()
    if edge.getFunction() == "internal":
        return ()
    k = lane.getIndex()
    out = [edge.getLane(j).getID() for j in (k - 1, k + 1) if 0 <= j < edge.getLaneNumber()]
    return tuple(index[i] for i in out if i in index)


def build_lane_graph(net_file: Path, proj_parameter: str, error: MapError,
                     rng: np.random.Generator) -> LaneGraph:
    """The net's :class:`LaneGraph` in lon/lat [deg] (PROJ string ``proj_parameter``), every
    lane with ``error`` applied (``rng`` draws the vertex noise)."""
    lanes, index = net_lanes(net_file)
    to_lonlat = net_to_lonlat(proj_parameter)
    lons, lats = [], []
    for lane in lanes:
        xy = distinct_vertices(np.asarray(lane.getShape(), float)[:, :2])
        if not error.is_exact and len(xy) >= 2:
            xy = apply_map_error(xy, lane_error(error), rng)
        lon, lat = to_lonlat(xy[:, 0], xy[:, 1])
        lons.append(np.asarray(lon, float))
        lats.append(np.asarray(lat, float))
    return LaneGraph(tuple(lane.getID() for lane in lanes), tuple(lons), tuple(lats),
                     tuple(successors(lane, index) for lane in lanes),
                     tuple(neighbours(lane, index) for lane in lanes),
                     tuple(lane.getEdge().getFunction() == "internal" for lane in lanes),
                     tuple(lane.getEdge().getID() for lane in lanes))


def distinct_vertices(xy: np.ndarray) -> np.ndarray:
    """``xy`` without consecutive repeats (< 1 µm apart), which have no direction."""
    step = np.hypot(*np.diff(xy, axis=0).T)
    return xy[np.concatenate([[True], step > 1e-6])]


def lane_error(error: MapError) -> MapError:
    """The error as applied to one lane of the graph: source ``lane`` (see the module)."""
    if error.source == "lane":
        return error
    return MapError("lane", error.assumed_lane_width_m, error.simplify_tolerance_m,
                    error.rotation_deg, error.scale_error, error.offset_m,
                    error.vertex_noise_std_m)


def fork_route_position(graph: LaneGraph, chain_lane_ids: tuple[str, ...],
                        chain_lane_start_m: tuple[float, ...], from_m: float) -> float:
    """Route position [m] where the chain first leaves a lane that leads to more than one lane
    at or after ``from_m`` [m] (the start of the lane it takes there); ``from_m`` if the chain
    passes no fork after it."""
    ends = (*chain_lane_start_m[1:], np.inf)
    for k in range(len(chain_lane_ids) - 1):
        if ends[k] < from_m:
            continue
        if len(graph.successors[graph.index(chain_lane_ids[k])]) > 1:
            return max(float(chain_lane_start_m[k + 1]), from_m)
    return from_m

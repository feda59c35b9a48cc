"""The path of a lane change the scenario asks of the driver
(:class:`~sim.scenario.lane_change.LaneChange`): the path he pursues leaves the route's lane
chain sideways by the lane offset over ``length_m``, as a smooth (cosine) transition.

SUMO keeps the ego on its lane (it only sets the speed); the truth, driven by the world's
driver on this path, is what changes lane.
"""

from __future__ import annotations

import math

import numpy as np

from sim.scenario.lane_change import LaneChange
from sim.scenario.map_error import offset_polyline
from sim.world.path_follower import resample


def lane_change_offset(s: np.ndarray, change: LaneChange, shift_m: float) -> np.ndarray:
    """Lateral offset [m] (left positive) of the pursued path at route positions ``s`` [m]:
    0 before ``at_m``, ``shift_m`` after ``at_m + length_m``, a half cosine in between."""
    u = np.clip((np.asarray(s, float) - change.at_m) / change.length_m, 0.0, 1.0)
    return shift_m * 0.5 * (1.0 - np.cos(math.pi * u))


def lane_change_centerline(chain_xy: np.ndarray, change: LaneChange, shift_m: float
                           ) -> np.ndarray:
    """The chain's centerline [m] resampled every metre and moved by the lane change's offset:
    the path the driver's pursuit is built on."""
    xy = resample(np.asarray(chain_xy, float), 1.0)
    s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))])
    return offset_polyline(xy, lane_change_offset(s, change, shift_m))

"""The world of a run, a block of steps at a time: the ground truth, and the motion the car's
sensors see (:class:`BodyMotion`), for the profile's ``[world] vehicle_model``.

- ``kinematic``: :class:`~sim.world.bicycle_truth.BicycleTruth`, the kinematic bicycle moved at
  SUMO's speed along the driver's distance-domain path, on a flat road. It is the dead
  reckoning's own model (the closure world, the committed profiles' world).
- ``dynamic``: :class:`~sim.world.dynamic_truth.DynamicTruth`, the driver in the time domain
  steering the single-track car along the same pursued target (lane centerline + wander), at
  SUMO's speed over the route's 3D road (:mod:`sim.world.surface_progress`): the body's yaw rate
  lags the steering, the rear axle slides, and a gyro on the body measures its z rate
  (:meth:`Road3D.gyro_z_rate`), not the map's heading rate.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from sim.errors import ScenarioRunError
from sim.world.bicycle_truth import BicycleTruth, TruthBlock
from sim.world.dynamic_truth import DynamicTruth, DynamicTruthBlock, PursuitDriver
from sim.world.road_3d import Road3D
from sim.world.single_track import SingleTrackParams
from sim.world.surface_progress import SurfaceProgress

# [rad] beyond this rear-axle sideslip the car spins: the run fails rather than go on with a
# driver who has lost the car (assumed; stable runs stay below 1°, ESC intervenes at a few)
MAX_SIDESLIP_RAD = math.radians(15.0)
# the dynamic world's truth columns beyond the kinematic one's: trace name -> truth field
DYNAMIC_COLUMNS = {"truth_course": "course", "truth_sideslip": "sideslip",
                   "truth_lat_accel": "lat_accel", "truth_lon_accel": "lon_accel"}


class BodyMotion(NamedTuple):
    """What the car's motion sensors see over a block of n steps (at the start of each step)."""

    surface_speed: np.ndarray     # [m/s] n + 1: along the road surface (SUMO's), one step ahead
    speed: np.ndarray             # [m/s] n: the body's horizontal longitudinal speed (rear axle)
    surface_factor: np.ndarray | float  # [-] n: road surface length per map length
    grade: np.ndarray | float     # [-] n: dz/ds, > 0 climbing
    angular_rate_z: np.ndarray    # [rad/s] n: the body's angular rate about its own z axis
    delta: np.ndarray             # [rad] n: road-wheel angle
    delta_rate: np.ndarray        # [rad/s] n: its rate over the step


def flat_motion(speed: np.ndarray, truth: TruthBlock | DynamicTruthBlock) -> BodyMotion:
    """The body's motion on a flat road: SUMO's speed, and the z rate is the heading rate."""
    n = len(truth.x)
    return BodyMotion(speed, speed[:n], 1.0, 0.0, truth.yaw_rate, truth.delta, truth.delta_rate)


class KinematicWorld:
    """The kinematic bicycle on a flat road: the body's z rate is the path's heading rate."""

    def __init__(self, truth: BicycleTruth) -> None:
        self.truth = truth

    def block(self, speed: np.ndarray) -> tuple[TruthBlock, BodyMotion]:
        """The truth and the body's motion for ``len(speed) - 1`` steps at SUMO's ``speed``
        [m/s] (one sample beyond the steps)."""
        tr = self.truth.block(speed)
        return tr, flat_motion(speed, tr)

    @staticmethod
    def columns(truth: TruthBlock, motion: BodyMotion) -> dict[str, np.ndarray]:
        """The truth's columns beyond the trace's fixed ones: none."""
        return {}


class DynamicWorld:
    """The single-track car driven along ``target_xy`` (N, 2) [m] (the pursued path, from the
    chain position ``-target_offset_m`` [m] on), starting with its rear axle at surface distance
    ``start_surface_m`` [m] from the chain's start; ``road`` None is a flat road."""

    def __init__(self, target_xy: np.ndarray, target_offset_m: float, start_surface_m: float,
                 params: SingleTrackParams, driver: PursuitDriver, step_s: float,
                 road: Road3D | None) -> None:
        self.target_xy = xy = np.asarray(target_xy, float)
        target_s = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))])
        self.road = road
        self.progress = None if road is None else SurfaceProgress(road, start_surface_m, step_s)
        start = start_surface_m if self.progress is None else self.progress.start_s_m
        self.truth = DynamicTruth(xy, target_s, start + target_offset_m, params, driver, step_s)

    def steer_estimate_along(self, target_xy: np.ndarray) -> None:
        """The target of the driver when it steers on an estimate
        (:meth:`DynamicTruth.steer_estimate_along`), same frame and extension as the truth's."""
        self.truth.steer_estimate_along(target_xy)

    def block(self, speed: np.ndarray,
              believed: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
              ) -> tuple[DynamicTruthBlock, BodyMotion]:
        """As :meth:`KinematicWorld.block`; on a 3D road the car moves horizontally at SUMO's
        speed times the road's 2D/3D length ratio. ``believed``: the pose per step the driver
        steers from (:meth:`DynamicTruth.block`), None: the truth's."""
        if self.progress is None:
            tr = self._truth_block(speed, believed)
            return tr, flat_motion(speed, tr)
        s, horizontal = self.progress.block(speed)
        tr = self._truth_block(horizontal, believed)
        n = len(tr.x)
        road, here = self.road, s[:n]
        gyro = road.gyro_z_rate(tr.yaw_rate, here, horizontal[:n])
        return tr, BodyMotion(speed, horizontal[:n], road.surface_factor(here),
                              road.grade_at(here), gyro, tr.delta, tr.delta_rate)

    def _truth_block(self, speed: np.ndarray,
                     believed: tuple[np.ndarray, np.ndarray, np.ndarray] | None
                     ) -> DynamicTruthBlock:
        tr = self.truth.block(speed, believed)
        if len(tr.x) and np.max(np.abs(tr.sideslip)) > MAX_SIDESLIP_RAD:
            k = int(np.argmax(np.abs(tr.sideslip) > MAX_SIDESLIP_RAD))
            raise ScenarioRunError(
                f"the driver lost the dynamic car (rear sideslip beyond "
                f"{math.degrees(MAX_SIDESLIP_RAD):.0f} deg at {speed[k]:.1f} m/s): the "
                f"profile's [driver] (look-ahead, steering lag) is unstable on it")
        return tr

    @staticmethod
    def columns(truth: DynamicTruthBlock, motion: BodyMotion) -> dict[str, np.ndarray]:
        """The truth's columns beyond the trace's fixed ones (:class:`sim.loop.trace.Trace`):
        course, sideslip, accelerations, the horizontal speed and the grade."""
        n = len(truth.x)
        out = {name: getattr(truth, field) for name, field in DYNAMIC_COLUMNS.items()}
        out["truth_speed"] = motion.speed
        out["truth_grade"] = np.broadcast_to(motion.grade, n)
        return out

"""Curvature of a lane chain's centerline and the bends it makes: what ``arcloc route`` shows and
``arcloc check`` holds the speed profile to."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

CURVATURE_WINDOW_M = 5.0      # [m] curvature measured over this length (polyline kinks)
BEND_CURVATURE = 1.0 / 1000.0  # [1/m] a bend is where the radius is below 1 km ...
BEND_MIN_TURN_DEG = 5.0       # [deg] ... and it turns at least this much
BEND_MERGE_GAP_M = 10.0       # [m] bends the same way closer than this are one bend
SAFE_LATERAL_ACCEL_MPS2 = 2.5  # [m/s^2] the "safe speed" of a bend: the paper's maneuvers
                              # stay at or below ~2.4 m/s^2 lateral


def curvature_along(xy: np.ndarray, spacing_m: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Arc length [m] and curvature [1/m] (positive = left) of a polyline, resampled every
    ``spacing_m`` [m] and measured as the heading change over :data:`CURVATURE_WINDOW_M`."""
    seg = np.hypot(*np.diff(xy, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    grid = np.arange(0.0, s[-1], spacing_m)
    x, y = np.interp(grid, s, xy[:, 0]), np.interp(grid, s, xy[:, 1])
    heading = np.unwrap(np.arctan2(np.gradient(y), np.gradient(x)))
    half = max(1, int(round(CURVATURE_WINDOW_M / spacing_m / 2)))
    kappa = np.zeros_like(grid)
    kappa[half:-half] = (heading[2 * half:] - heading[:-2 * half]) / (2 * half * spacing_m)
    return grid, kappa


@dataclass(frozen=True)
class Bend:
    """A stretch of the route that curves one way."""

    start_m: float            # [m] route position
    end_m: float              # [m]
    turn_deg: float           # [deg] heading change, positive = left
    min_radius_m: float       # [m] the tightest radius in it
    tightest_at_m: float      # [m] where

    @property
    def direction(self) -> str:
        return "left" if self.turn_deg > 0 else "right"

    def safe_speed_mps(self, lateral_accel_mps2: float = SAFE_LATERAL_ACCEL_MPS2) -> float:
        """[m/s] the speed at which the tightest point takes ``lateral_accel_mps2``."""
        return math.sqrt(lateral_accel_mps2 * self.min_radius_m)


def find_bends(s: np.ndarray, kappa: np.ndarray) -> list[Bend]:
    """The bends of a curvature profile (``s`` [m] evenly spaced, ``kappa`` [1/m]): runs of one
    sign above :data:`BEND_CURVATURE`, joined across gaps under :data:`BEND_MERGE_GAP_M`, kept
    when they turn at least :data:`BEND_MIN_TURN_DEG`."""
    if len(s) < 2:
        return []
    ds = float(s[1] - s[0])
    sign = np.where(kappa > BEND_CURVATURE, 1, np.where(kappa < -BEND_CURVATURE, -1, 0))
    runs: list[list[int]] = []  # [first, last, sign]
    for i, sg in enumerate(sign):
        if sg == 0:
            continue
        if runs and runs[-1][2] == sg and (i - runs[-1][1]) * ds <= BEND_MERGE_GAP_M:
            runs[-1][1] = i
        else:
            runs.append([i, i, int(sg)])
    bends = []
    for first, last, _ in runs:
        part = kappa[first:last + 1]
        turn = math.degrees(float(np.sum(part)) * ds)
        if abs(turn) < BEND_MIN_TURN_DEG:
            continue
        k = int(np.argmax(np.abs(part)))
        bends.append(Bend(float(s[first]), float(s[last]), turn,
                          1.0 / float(abs(part[k])), float(s[first + k])))
    return bends

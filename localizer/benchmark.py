"""Cost per step of each localizer on a recorded drive, fed as the closed loop feeds it: the CAN
frames and GPS receiver outputs of ``block_steps`` steps at a time through ``feed_block`` (a
step's output after the step's frames). For ``arcloc bench``; numbers, no verdict."""

from __future__ import annotations

import time
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from localizer.config import LocalizerConfig
from localizer.lane_graph import LaneGraph
from localizer.registry import LOCALIZERS, make_localizer


@dataclass(frozen=True)
class RecordedDrive:
    """What a localizer is fed over one drive, in arrival order: CAN frames (the step each
    arrives at, time [s], signal code, value in CAN units) and GPS receiver outputs (the step,
    time [s], lat, lon [deg], validity), and the lane it is matched to."""

    lane_lat: np.ndarray
    """Lane centerline latitudes [deg]."""
    lane_lon: np.ndarray
    """Lane centerline longitudes [deg]."""
    steps: int
    """Steps of the drive [-]."""
    frame_step: np.ndarray
    """Step each CAN frame arrives at (non-decreasing)."""
    t: np.ndarray
    """Frame times [s]."""
    code: np.ndarray
    """Signal codes (:data:`localizer.SIGNAL_CODES`)."""
    value: np.ndarray
    """Values in CAN units."""
    gps_step: np.ndarray
    """Step of each receiver output (non-decreasing)."""
    gps_t: np.ndarray
    """Output times [s]."""
    gps_lat: np.ndarray
    """Latitudes [deg] (NaN where invalid)."""
    gps_lon: np.ndarray
    """Longitudes [deg]."""
    gps_valid: np.ndarray
    """Validity."""

    def blocks(self, block_steps: int) -> list[tuple]:
        """The ``feed_block`` arguments of each run of ``block_steps`` steps."""
        out = []
        for k0 in range(0, self.steps, block_steps):
            k1 = min(self.steps, k0 + block_steps)
            f0, f1 = np.searchsorted(self.frame_step, [k0, k1])
            g0, g1 = np.searchsorted(self.gps_step, [k0, k1])
            delivered = self.frame_step[f0:f1]
            at = delivered.searchsorted(self.gps_step[g0:g1], side="right")
            out.append((self.t[f0:f1], self.code[f0:f1], self.value[f0:f1], at,
                        self.gps_t[g0:g1], self.gps_lat[g0:g1], self.gps_lon[g0:g1],
                        self.gps_valid[g0:g1]))
        return out


def localizer_cost_per_step(
    drive: RecordedDrive,
    config: LocalizerConfig | None = None,
    names: Iterable[str] | None = None,
    block_steps: int = 500,
    rounds: int = 5,
    lane_graph: LaneGraph | None = None,
) -> dict[str, float]:
    """µs per step of each localizer (``names``, default all of :data:`LOCALIZERS`) over the
    whole drive, a fresh localizer per round, the best of ``rounds`` (rounds alternate between
    the localizers, so a busy machine affects them alike); ``lane_graph`` is the map with
    ``config.route = "unknown"``."""
    blocks = drive.blocks(block_steps)
    names = list(LOCALIZERS if names is None else names)
    best = dict.fromkeys(names, float("inf"))
    for _ in range(rounds):
        for name in names:
            loc = make_localizer(name, drive.lane_lat, drive.lane_lon, config, lane_graph)
            t0 = time.perf_counter()
            for block in blocks:
                loc.feed_block(*block)
            best[name] = min(best[name], time.perf_counter() - t0)
    return {name: seconds / drive.steps * 1e6 for name, seconds in best.items()}
